"""The shortest path through the free space, on its visibility graph (shapely + networkx).

The free space is a polygon with holes (the map minus the inflated obstacles). The shortest
path between two of its points is a polyline through its reflex vertices (the corners that
bulge into it: every vertex of an inflated obstacle's arc), so it is found exactly on the
graph of which of those vertices see each other: an edge is kept when it is tangent at both
ends (a shortest path only grazes a corner; this drops most pairs before any geometry) and
shapely says the free space covers the segment, and networkx's A* searches the graph.

extremitypathfinder does the same job as a library; measured on generated maps
(``tools/benchmarks/bench_planning.py``, docs/planning.md) it found the same paths 40 to 50
times more slowly (its graph is built vertex by vertex in Python, where shapely tests every
candidate edge in one vectorised call), and with numba installed, as herdphys has it, it also needs
scipy. So this is the default.
"""

from __future__ import annotations

from collections.abc import Sequence

import networkx as nx
import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient


def ring_coordinates(ring: npt.ArrayLike) -> np.ndarray:
    """A closed ring's vertices once each: no closing repeat, no repeated neighbours."""
    pts = np.asarray(ring, dtype=float)[:-1]
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.any(np.abs(np.diff(pts, axis=0)) > 1e-9, axis=1)
    pts = pts[keep]
    if len(pts) > 1 and np.all(np.abs(pts[0] - pts[-1]) <= 1e-9):
        pts = pts[:-1]
    return pts


def shortest_path(piece: Polygon, start: Sequence[float], goal: Sequence[float]
                  ) -> list[tuple[float, float]] | None:
    """The shortest polyline from start to goal inside ``piece`` (None if there is none)."""
    piece = orient(piece, sign=1.0)
    shapely.prepare(piece)
    nodes: list[np.ndarray] = []
    prev: list[np.ndarray] = []
    nxt: list[np.ndarray] = []
    for ring in [piece.exterior, *piece.interiors]:
        pts = ring_coordinates(ring.coords)
        a, b = np.roll(pts, 1, axis=0), np.roll(pts, -1, axis=0)
        cross = (pts[:, 0] - a[:, 0]) * (b[:, 1] - pts[:, 1]) - \
            (pts[:, 1] - a[:, 1]) * (b[:, 0] - pts[:, 0])
        reflex = cross < 0.0          # a right turn with the free space on the left
        nodes.append(pts[reflex])
        prev.append(a[reflex])
        nxt.append(b[reflex])
    ends = np.array([start, goal], dtype=float)     # nodes 0 and 1; any edge may touch them
    points = np.concatenate([ends, *nodes])
    before = np.concatenate([ends, *prev])
    after = np.concatenate([ends, *nxt])
    n = len(points)
    i, j = np.triu_indices(n, k=1)

    def tangent(v: np.ndarray, w: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        d = w - v
        ca = d[:, 0] * (a[:, 1] - v[:, 1]) - d[:, 1] * (a[:, 0] - v[:, 0])
        cb = d[:, 0] * (b[:, 1] - v[:, 1]) - d[:, 1] * (b[:, 0] - v[:, 0])
        return ca * cb >= 0.0

    keep = np.ones(len(i), dtype=bool)
    inner_i, inner_j = i >= 2, j >= 2
    keep[inner_i] &= tangent(points[i], points[j], before[i], after[i])[inner_i]
    keep[inner_j] &= tangent(points[j], points[i], before[j], after[j])[inner_j]
    i, j = i[keep], j[keep]
    lines = shapely.linestrings(np.stack([points[i], points[j]], axis=1))
    visible = shapely.covers(piece, lines)
    graph: nx.Graph[int] = nx.Graph()
    for u, v in zip(i[visible], j[visible], strict=True):
        graph.add_edge(int(u), int(v), weight=float(np.hypot(*(points[u] - points[v]))))
    if 0 not in graph or 1 not in graph:
        return None
    try:
        route = nx.astar_path(graph, 0, 1, weight="weight",
                              heuristic=lambda u, v: float(np.hypot(*(points[u] - points[v]))))
    except nx.NetworkXNoPath:
        return None
    return [(float(points[k][0]), float(points[k][1])) for k in route]
