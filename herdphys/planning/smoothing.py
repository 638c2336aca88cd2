"""Corners a herd can follow: each sharp corner of a planned polyline becomes a circular arc.

A herd walks some tens of metres behind its leader and cuts every corner the leader turns (the
straying of the paper's Fig. 4). Around an arc of radius ``rho`` a herd trailing by ``L`` cuts
inside by about ``L^2 / (2 rho)``, so a larger radius keeps it nearer the path.

The method is the fillet: at a corner turning by ``theta`` the two legs are cut back by
``rho tan(theta / 2)`` and joined by the arc tangent to both, sampled so that the polyline turns
at most :data:`MAX_KINK` at any waypoint. The radius is the requested one, as large as fits in
half of each leg (the whole leg at the path's two ends), and shrunk by bisection where the arc
would leave the free space, since an arc lies inside its corner, toward the obstacle the
corner turns around. A corner that cannot be rounded at all stays a corner (the clearance is
never traded for a wider turn), and :func:`tightest_turn` reports it.

The shortest path around inflated obstacles already turns along their arcs (radius at least
the clearance, at most :data:`MAX_KINK` per vertex), so it passes through unchanged; the
corners that get rounded are those of sampled (RRT*) paths.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

MAX_KINK = math.radians(10.0)
"""The largest turn at one waypoint of a rounded path (a sampled arc's step)."""

_KINK_TOLERANCE = 1.02
"""A turn up to 2 % over :data:`MAX_KINK` is still an arc's sample: rounding waypoints to the
millimetre moves a 10 degree step by hundredths of a degree."""

_BISECTIONS = 12

Point = tuple[float, float]


def cleaned(points: Sequence[Sequence[float]], tolerance: float = 1e-9) -> np.ndarray:
    """The polyline without repeated points and without vertices that do not turn."""
    pts = [np.asarray(points[0], dtype=float)]
    for p in points[1:]:
        q = np.asarray(p, dtype=float)
        if np.hypot(*(q - pts[-1])) > tolerance:
            pts.append(q)
    out = [pts[0]]
    for i in range(1, len(pts) - 1):
        a, b, c = out[-1], pts[i], pts[i + 1]
        cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
        dot = (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1])
        if abs(cross) > tolerance * np.hypot(*(b - a)) * np.hypot(*(c - b)) or dot < 0:
            out.append(b)
    out.append(pts[-1])
    return np.array(out)


def turn_angles(points: np.ndarray) -> np.ndarray:
    """The heading change (radians, 0 to pi) at each interior vertex."""
    seg = np.diff(points, axis=0)
    heading = np.arctan2(seg[:, 1], seg[:, 0])
    turn = np.diff(heading)
    return np.abs((turn + math.pi) % (2 * math.pi) - math.pi)


def tightest_turn(points: Sequence[Sequence[float]]) -> float | None:
    """The tightest turn radius along a polyline (m); None if it does not turn.

    A vertex turning by at most :data:`MAX_KINK` is a sample of an arc: its radius is that of the
    arc tangent to both legs at their midpoints (a sampled arc's own radius, to within
    ``cos(MAX_KINK / 2)``). A vertex turning more is a corner: radius 0.
    """
    pts = cleaned(points)
    if len(pts) < 3:
        return None
    angles = turn_angles(pts)
    lengths = np.hypot(*np.diff(pts, axis=0).T)
    radii = []
    for i, theta in enumerate(angles):
        if theta > MAX_KINK * _KINK_TOLERANCE:
            radii.append(0.0)
        elif theta > 1e-12:
            radii.append(min(lengths[i], lengths[i + 1]) / 2.0 / math.tan(theta / 2.0))
    return float(min(radii)) if radii else None


def turns_as_asked(tightest: float | None, turn_radius: float) -> bool:
    """Whether a path whose :func:`tightest_turn` is ``tightest`` turns no tighter than asked,
    to within 1 %: the measure reads a sampled arc of radius ``rho`` as ``rho cos(step / 2)``
    (0.4 % less), and millimetre waypoints move short chords' angles a little more."""
    return tightest is None or tightest >= 0.99 * turn_radius - 1e-3


def rounded(points: Sequence[Sequence[float]], turn_radius: float,
            clear: Callable[[list[Point]], bool]) -> list[Point]:
    """The polyline with each corner sharper than :data:`MAX_KINK` filleted (see the module).

    ``clear(polyline)`` says whether a piece of path keeps the clearance; the legs of the input
    are taken to keep it.
    """
    pts = cleaned(points)
    n = len(pts)
    out: list[Point] = [_pt(pts[0])]
    if n < 3 or turn_radius <= 0.0:
        return [_pt(p) for p in pts]
    lengths = np.hypot(*np.diff(pts, axis=0).T)
    angles = turn_angles(pts)
    for i in range(1, n - 1):
        theta = float(angles[i - 1])
        if theta <= MAX_KINK * _KINK_TOLERANCE:
            out.append(_pt(pts[i]))
            continue
        room_in = lengths[i - 1] * (1.0 if i == 1 else 0.5)
        room_out = lengths[i] * (1.0 if i == n - 2 else 0.5)
        room = min(room_in, room_out) * (1.0 - 1e-9)
        tangent = min(turn_radius * math.tan(theta / 2.0), room)
        arc = _fillet(pts[i - 1], pts[i], pts[i + 1], theta, tangent)
        if not clear(arc):
            lo, hi, best = 0.0, tangent, None
            for _ in range(_BISECTIONS):
                mid = 0.5 * (lo + hi)
                candidate = _fillet(pts[i - 1], pts[i], pts[i + 1], theta, mid)
                if clear(candidate):
                    lo, best = mid, candidate
                else:
                    hi = mid
            arc = best if best is not None else [_pt(pts[i])]
        out.extend(arc)
    out.append(_pt(pts[-1]))
    return [_pt(p) for p in cleaned(out)]


def _fillet(a: np.ndarray, corner: np.ndarray, b: np.ndarray, theta: float, tangent: float
            ) -> list[Point]:
    """The arc tangent to legs a-corner and corner-b, ``tangent`` back from the corner."""
    u_in = (corner - a) / np.hypot(*(corner - a))
    u_out = (b - corner) / np.hypot(*(b - corner))
    radius = tangent / math.tan(theta / 2.0)
    left = u_in[0] * u_out[1] - u_in[1] * u_out[0] > 0.0
    normal = np.array([-u_in[1], u_in[0]]) if left else np.array([u_in[1], -u_in[0]])
    t1 = corner - u_in * tangent
    centre = t1 + normal * radius
    steps = max(1, math.ceil(theta / MAX_KINK - 1e-9))
    sign = 1.0 if left else -1.0
    r0 = t1 - centre
    arc = []
    for j in range(steps + 1):
        phi = sign * theta * j / steps
        c, s = math.cos(phi), math.sin(phi)
        arc.append(_pt(centre + np.array([c * r0[0] - s * r0[1], s * r0[0] + c * r0[1]])))
    return arc


def _pt(p: Sequence[float] | np.ndarray) -> Point:
    return (float(p[0]), float(p[1]))
