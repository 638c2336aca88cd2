"""A saved run in the Rerun viewer: the map, the bodies, the events and the numbers on one clock.

Everything is read from the run folder (``world.yaml``, ``trajectory.npz``, ``events.npz``):
nothing is simulated again. The recording has one time line, ``sim_time`` (the simulation's
seconds), and these entities:

* ``map/``: static: ``border``, ``fences``, ``danger`` (outlines, named), ``path`` and its
  ``bound`` band, ``A`` and ``goal`` (B); over time: ``cows`` (discs at their radius, evaders
  pink, followers brown), ``robots/leader`` and ``robots/followers`` (with ``headings`` arrows
  for unicycles), ``herd_center`` and, static, the centre's whole ``herd_track``;
* ``map/contacts`` and ``map/strikes``: each robot-cow contact begun, at the moment it began
  (a segment from the robot to the cow; strikes apart, in yellow);
* ``events/log``: one text line per strike (who, how fast, how hard);
* ``series/``: every recorded per-step quantity (``herd``: herd speed, path deviation, lead
  distance, formation error, contacts, cumulative strikes, flight cow-seconds, ...;
  ``robots/R``: commanded and achieved speed; ``controller``: its telemetry;
  ``events``: each contact's impact impulse and speed toward the cow, at its time).

Rerun draws a 2-D view with y down, as images are; ``map`` carries a mirror transform so the map
shows with y up (north up), as the frames do, while every logged value stays in world metres.

Import only where the ``viewer`` extra is installed (``rerun-sdk``); the core never imports it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from herdphys.render import style
from herdphys.schema.errors import UsageError
from herdphys.schema.rows import COLUMNS, complete_trajectory, cow_ids, telemetry_names
from herdphys.schema.world import World

TIMELINE = "sim_time"
CIRCLE_SEGMENTS = 72
STRIKE_COLOR = style.COW_STRUCK
CONTACT_COLOR = (150, 150, 150)
ABOVE_BODIES = 40.0     # contact segments run between two discs' centres: draw them on top


@dataclass(frozen=True)
class SavedRun:
    """What a run folder holds, read once."""

    folder: Path
    world: World
    trajectory: dict[str, np.ndarray]
    events: dict[str, np.ndarray]

    @classmethod
    def read(cls, folder: Path) -> SavedRun:
        from herdphys.io.record import load_events, read_run_folder

        world, trajectory = read_run_folder(folder)
        try:
            events = load_events(folder)
        except (OSError, ValueError) as exc:
            raise UsageError(f"{Path(folder) / 'events.npz'}: cannot read: {exc}") from None
        return cls(Path(folder), world, trajectory, events)


@dataclass(frozen=True)
class MapBox:
    """A part of the map for the map view to show, in world metres (x east, y north)."""

    x: tuple[float, float]
    y: tuple[float, float]
    map_height: float

    def bounds(self) -> rrb.VisualBounds2D:
        """The box in the view's space, where the map's mirror has turned y over."""
        return rrb.VisualBounds2D(x_range=[self.x[0], self.x[1]],
                                  y_range=[self.map_height - self.y[1],
                                           self.map_height - self.y[0]])


def blueprint(box: MapBox | None = None, side_panels: bool = True) -> rrb.Blueprint:
    """The map beside the plots, the strike log under them.

    The map view's space is the root, not ``/map``: a view ignores the transform of its own
    origin, so with ``/map`` as the origin the map's mirror would not apply and north would be
    drawn at the bottom. ``box`` zooms the map view; without ``side_panels`` the blueprint and
    selection panels start folded away (a picture of the viewer shows more of the run).
    """
    panels = () if side_panels else (rrb.BlueprintPanel(state="collapsed"),
                                     rrb.SelectionPanel(state="collapsed"))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial2DView(origin="/", contents="/map/**", name="map",
                              visual_bounds=None if box is None else box.bounds()),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="/series/herd", name="herd"),
                rrb.TimeSeriesView(origin="/series/robots", name="robots"),
                rrb.TimeSeriesView(origin="/series/events", name="contacts"),
                rrb.TextLogView(origin="/events", name="strikes"),
            ),
            column_shares=[3, 2],
        ),
        *panels,
        collapse_panels=False,
    )


def recording(run: SavedRun) -> rr.RecordingStream:
    """A recording stream for the run (its id is the run's, so reopening it replaces it)."""
    name = "herdphys-" + "".join(c if c.isalnum() or c in "-_" else "-" for c in run.world.name)
    return rr.RecordingStream(name, recording_id=f"{run.folder.resolve()}:{run.world.seed}")


def log_run(run: SavedRun, rec: rr.RecordingStream, every: int = 1) -> None:
    """Log the whole run to ``rec``: the map, then each ``every``-th recorded row, then every
    event (events are never thinned)."""
    if every < 1:
        raise UsageError(f"--every {every}: must be at least 1")
    log_map(run.world, rec)
    traj = complete_trajectory(run.trajectory)
    rows = np.arange(0, len(traj["t"]), every)
    if rows[-1] != len(traj["t"]) - 1:
        rows = np.append(rows, len(traj["t"]) - 1)     # the end of the run is always there
    log_bodies(run.world, run.trajectory, traj, rows, rec)
    log_series(run.world, run.trajectory, traj, rows, rec)
    log_events(run.events, rec)


# -- the map ---------------------------------------------------------------------------------


def _circle(center: tuple[float, float], radius: float) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * math.pi, CIRCLE_SEGMENTS + 1)
    return np.column_stack([center[0] + radius * np.cos(a), center[1] + radius * np.sin(a)])


def _closed(points: Any) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    return np.vstack([pts, pts[:1]])


def log_map(world: World, rec: rr.RecordingStream) -> None:
    """The static map, with y up."""
    w, h = world.map.width, world.map.height
    rec.log("map", rr.Transform3D(translation=[0.0, h, 0.0], scale=[1.0, -1.0, 1.0]),
            static=True)
    rec.log("map/border", rr.LineStrips2D([_closed([(0, 0), (w, 0), (w, h), (0, h)])],
                                          colors=[style.MAP_EDGE], radii=[0.3]), static=True)
    if world.path is not None:
        pts = np.asarray(world.path.waypoints, dtype=float)
        rec.log("map/path/bound", rr.LineStrips2D(
            [pts], radii=[world.path.bound], colors=[(*style.BOUND_FILL, 120)]), static=True)
        rec.log("map/path/line", rr.LineStrips2D([pts], colors=[style.PATH], radii=[0.4]),
                static=True)
    if world.danger:
        outlines = [_circle(d.circle.center, d.circle.radius) if d.circle is not None
                    else _closed(d.polygon) for d in world.danger]
        rec.log("map/danger", rr.LineStrips2D(
            outlines, colors=[style.DANGER], radii=[0.6], labels=[d.name for d in world.danger],
            show_labels=True), static=True)
    if world.fences:
        rec.log("map/fences", rr.LineStrips2D(
            [np.asarray(f.points, dtype=float) for f in world.fences], colors=[style.FENCE],
            radii=[max(f.thickness / 2, 0.3) for f in world.fences]), static=True)
    start = (world.path.waypoints[0] if world.path is not None
             else world.herd.start.center if world.herd.start is not None else None)
    if start is not None:
        rec.log("map/A", rr.Points2D([start], labels=["A"], show_labels=True, radii=[1.0],
                                     colors=[style.TEXT]), static=True)
    if world.goal is not None:
        goal = world.goal
        outline = (_closed(goal.polygon) if goal.polygon is not None
                   else _circle(goal.center, goal.radius or 0.0))
        rec.log("map/goal", rr.LineStrips2D([outline], colors=[style.GOAL], radii=[0.6],
                                            labels=["B"], show_labels=True), static=True)


# -- the bodies ------------------------------------------------------------------------------


def _times(traj: Mapping[str, np.ndarray], rows: np.ndarray) -> rr.TimeColumn:
    return rr.TimeColumn(TIMELINE, duration=np.asarray(traj["t"][rows], dtype=np.float64))


def _points(rec: rr.RecordingStream, entity: str, times: rr.TimeColumn, positions: np.ndarray,
            radius: float, colors: np.ndarray) -> None:
    """(T, k, 2) positions as one point cloud per time (k may be 0)."""
    steps, k = positions.shape[:2]
    if k == 0:
        return
    rec.send_columns(entity, indexes=[times], columns=rr.Points2D.columns(
        positions=positions.reshape(-1, 2), colors=colors.reshape(-1, colors.shape[-1]),
        radii=np.full(steps * k, max(radius, 0.2)),
    ).partition(np.full(steps, k)))


def log_bodies(world: World, saved: Mapping[str, np.ndarray], traj: Mapping[str, np.ndarray],
               rows: np.ndarray, rec: rr.RecordingStream) -> None:
    """Cows, robots, headings and the herd centre at each logged row."""
    times = _times(traj, rows)
    cows = traj["cows"][rows]
    roles = traj["cow_roles"][rows]
    cow_colors = np.where(roles[..., None] == 1, np.array(style.COW_EVADER, np.uint8),
                          np.array(style.COW, np.uint8)).astype(np.uint8)
    _points(rec, "map/cows", times, cows, world.herd.radius, cow_colors)
    ids = cow_ids(saved)
    if len(ids):
        rec.log("map/cows", rr.AnyValues(cow_id=ids), static=True)
    robots = traj["robots"][rows]
    n = robots.shape[1]
    radius = world.robots.radius
    if n:
        _points(rec, "map/robots/leader", times, robots[:, :1],
                radius, np.tile(np.array(style.LEADER, np.uint8), (len(rows), 1, 1)))
        _points(rec, "map/robots/followers", times, robots[:, 1:],
                radius, np.tile(np.array(style.ROBOT, np.uint8), (len(rows), n - 1, 1)))
        headings = traj["robot_headings"][rows]
        if np.isfinite(headings).any():
            length = max(2.0 * radius, 1.0)
            vectors = np.stack([np.cos(headings), np.sin(headings)], axis=-1) * length
            vectors = np.nan_to_num(vectors)
            rec.send_columns("map/robots/headings", indexes=[times], columns=rr.Arrows2D.columns(
                origins=robots.reshape(-1, 2), vectors=vectors.reshape(-1, 2),
            ).partition(np.full(len(rows), n)))
    center = traj["herd_center"][rows]
    _points(rec, "map/herd_center", times, center[:, None, :], 1.2,
            np.tile(np.array(style.HERD_CENTER, np.uint8), (len(rows), 1, 1)))
    rec.log("map/herd_track", rr.LineStrips2D([traj["herd_center"]], colors=[
        (*style.HERD_CENTER, 160)], radii=[0.3]), static=True)


# -- the numbers -----------------------------------------------------------------------------


def _scalar(rec: rr.RecordingStream, entity: str, times: rr.TimeColumn, values: np.ndarray,
            name: str, color: tuple[int, int, int] | None = None) -> None:
    values = np.asarray(values, dtype=np.float64)
    if not np.isfinite(values).any():
        return                 # the quantity does not apply to this run (NaN throughout)
    rec.log(entity, rr.SeriesLines(names=[name], colors=None if color is None else [color]),
            static=True)
    rec.send_columns(entity, indexes=[times], columns=rr.Scalars.columns(scalars=values))


def log_series(world: World, saved: Mapping[str, np.ndarray], traj: Mapping[str, np.ndarray],
               rows: np.ndarray, rec: rr.RecordingStream) -> None:
    """Every recorded per-step quantity as a time series on the run's clock."""
    times = _times(traj, rows)
    t = traj["t"]
    center = traj["herd_center"]
    speed = np.full(len(t), np.nan)
    if len(t) > 1:
        gaps = np.diff(t)
        speed[1:] = np.hypot(*np.diff(center, axis=0).T) / np.where(gaps > 0, gaps, np.nan)
    _scalar(rec, "series/herd/herd_speed", times, speed[rows], "herd speed (m/s)",
            style.HERD_CENTER)
    for column in COLUMNS:
        if column.per != "step" or column.name in ("step", "t", "herd_center"):
            continue
        unit = column.unit.strip()
        label = column.label or column.name.replace("_", " ")
        _scalar(rec, f"series/herd/{column.name}", times, traj[column.name][rows],
                f"{label} ({unit})" if unit else label)
    for name in telemetry_names(saved):
        _scalar(rec, f"series/controller/{name}", times, saved[name][rows],
                f"{name.panel_label} ({name.unit})" if name.unit else name.panel_label)
    commands, velocities = traj["robot_commands"][rows], traj["robot_velocities"][rows]
    for j in range(commands.shape[1]):
        who = "leader" if j == 0 else f"robot {j}"
        _scalar(rec, f"series/robots/{j}/commanded_speed", times,
                np.hypot(*commands[:, j].T), f"{who}: commanded speed (m/s)")
        _scalar(rec, f"series/robots/{j}/achieved_speed", times,
                np.hypot(*velocities[:, j].T), f"{who}: achieved speed (m/s)")


# -- the events ------------------------------------------------------------------------------


def log_events(events: Mapping[str, np.ndarray], rec: rr.RecordingStream) -> None:
    """Each robot-cow contact begun, at its own time: a segment on the map, its impulse and
    speed as series, and a line of text per strike."""
    t = np.asarray(events["t"], dtype=np.float64)
    if len(t) == 0:
        return
    strike = np.asarray(events["strike"], dtype=bool)
    segments = np.stack([np.column_stack([events["robot_x"], events["robot_y"]]),
                         np.column_stack([events["cow_x"], events["cow_y"]])], axis=1)
    for mask, entity, color in ((~strike, "map/contacts", CONTACT_COLOR),
                                (strike, "map/strikes", STRIKE_COLOR)):
        if not mask.any():
            continue
        when = rr.TimeColumn(TIMELINE, duration=t[mask])
        rec.send_columns(entity, indexes=[when], columns=rr.LineStrips2D.columns(
            strips=list(segments[mask]), colors=np.tile(np.array(color, np.uint8),
                                                        (int(mask.sum()), 1)),
            radii=np.full(int(mask.sum()), 0.35),
            draw_order=np.full(int(mask.sum()), ABOVE_BODIES)))
    when = rr.TimeColumn(TIMELINE, duration=t)
    rec.log("series/events/impulse", rr.SeriesPoints(names=["impact impulse (N s)"]),
            static=True)
    rec.send_columns("series/events/impulse", indexes=[when],
                     columns=rr.Scalars.columns(scalars=events["impulse"]))
    rec.log("series/events/speed", rr.SeriesPoints(names=["speed toward the cow (m/s)"]),
            static=True)
    rec.send_columns("series/events/speed", indexes=[when],
                     columns=rr.Scalars.columns(scalars=events["speed"]))
    if strike.any():
        lines = [f"robot {r} struck cow {c} at {s:.3f} m/s (impulse {j:.3g} N s)"
                 for r, c, s, j in zip(events["robot"][strike], events["cow"][strike],
                                       events["speed"][strike], events["impulse"][strike],
                                       strict=True)]
        rec.send_columns("events/log", indexes=[rr.TimeColumn(TIMELINE, duration=t[strike])],
                         columns=rr.TextLog.columns(text=lines, level=["WARN"] * len(lines)))


def save_recording(run_dir: Path, path: Path, every: int = 1) -> SavedRun:
    """Write the run's recording to ``path`` (an ``.rrd`` file), opening nothing."""
    run = SavedRun.read(run_dir)
    rec = recording(run)
    rec.save(str(path), default_blueprint=blueprint())
    log_run(run, rec, every)
    rec.flush()
    rec.disconnect()
    return run


def show(run_dir: Path, every: int = 1, web: bool = False, web_port: int = 9090) -> int:
    """Open the run in a viewer: the native one (spawned, it outlives this command), or, with
    ``web``, Rerun's web viewer served from this process until Ctrl-C."""
    run = SavedRun.read(run_dir)
    rec = recording(run)
    if not web:
        rec.spawn(default_blueprint=blueprint())
        log_run(run, rec, every)
        rec.flush()
        print(f"{run.world.name}: sent to the Rerun viewer")
        return 0
    uri = rec.serve_relay(default_blueprint=blueprint())
    log_run(run, rec, every)
    rr.serve_web_viewer(web_port=web_port, open_browser=False, connect_to=uri)
    print(f"{run.world.name}: open http://127.0.0.1:{web_port}/?url={uri} in a browser "
          "(Ctrl-C to stop); without a GPU, add &renderer=webgl to the address", flush=True)
    try:
        import time

        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        return 0
