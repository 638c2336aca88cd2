"""Path planning: ``path: {plan: ...}`` becomes waypoints that keep their clearance, or one line."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from shapely.geometry import LineString, Point, Polygon

from herdphys import cli
from herdphys.io.loading import dump_world, load_world, parse_world, read_yaml
from herdphys.model.spread import expected_herd_radius
from herdphys.planning import sampling
from herdphys.planning.smoothing import MAX_KINK, rounded, tightest_turn, turn_angles
from herdphys.run import run_world
from herdphys.schema.errors import WorldError
from tests.conftest import minimal_world

CIRCLE = {"name": "C", "circle": {"center": [150.0, 100.0], "radius": 20.0}}
TRIANGLE = {"name": "T", "polygon": [[230.0, 0.0], [270.0, 0.0], [250.0, 120.0]]}


def field(**sections: Any) -> dict[str, Any]:
    """A 400 x 200 m field: the herd at (50, 100), the goal at (350, 100), a small herd."""
    raw = minimal_world(
        map={"width": 400.0, "height": 200.0},
        herd={"count": 6, "start": {"center": [50.0, 100.0], "radius": 5.0}},
        robots={"count": 1, "start": {"center": [60.0, 100.0], "radius": 0.0}},
        path={"plan": {"clearance": 25.0}, "bound": 10.0},
        danger=[CIRCLE, TRIANGLE],
        goal={"center": [350.0, 100.0], "radius": 10.0},
        controller={"method": "fixed_gain"},
    )
    raw.update(sections)
    return raw


def distance_to(region: dict[str, Any], line: LineString) -> float:
    if "circle" in region:
        return Point(region["circle"]["center"]).distance(line) - region["circle"]["radius"]
    return Polygon(region["polygon"]).distance(line)


def test_a_planned_path_runs_from_the_herd_start_to_the_goal_and_keeps_its_clearance():
    world = parse_world(field(), "field.yaml")
    points = world.path.waypoints
    assert points[0] == (50.0, 100.0) and points[-1] == (350.0, 100.0)
    line = LineString(points)
    for region in (CIRCLE, TRIANGLE):
        assert distance_to(region, line) >= 25.0
    assert edge_distance(points, 400.0, 200.0) >= 25.0
    assert world.path.planned.clearance >= 25.0
    assert world.path.planned.length == pytest.approx(line.length, abs=0.01)


def edge_distance(points: list[tuple[float, float]], width: float, height: float) -> float:
    return min(min(x, y, width - x, height - y) for x, y in points)


def test_the_path_keeps_its_clearance_from_the_maps_edge_and_goes_the_long_way_if_it_must():
    """Under the disc the gap to the south edge is 35 m: short, but it holds no path that keeps
    25 m from both. The path goes over the disc instead."""
    disc = {"name": "D", "circle": {"center": [200.0, 75.0], "radius": 40.0}}
    raw = field(danger=[disc], herd={"count": 6, "start": {"center": [50.0, 30.0],
                                                          "radius": 5.0}},
                robots={"count": 1, "start": {"center": [60.0, 30.0], "radius": 0.0}},
                goal={"center": [350.0, 30.0], "radius": 10.0})
    world = parse_world(raw, "field.yaml")
    points = world.path.waypoints
    assert edge_distance(points, 400.0, 200.0) >= 25.0
    assert world.path.planned.edge_clearance >= 25.0
    assert max(y for _, y in points) > 75.0 + 40.0 + 25.0 - 0.01     # over the disc's top
    assert distance_to(disc, LineString(points)) >= 25.0


def test_a_start_within_the_clearance_of_the_edge_leaves_the_band_the_shortest_way():
    """The herd starts 20 m from the west edge, inside the 25 m band: the path's first leg runs
    straight east out of the band, and from there on it keeps the 25 m."""
    raw = field(herd={"count": 6, "start": {"center": [20.0, 100.0], "radius": 5.0}},
                robots={"count": 1, "start": {"center": [30.0, 100.0], "radius": 0.0}})
    world = parse_world(raw, "field.yaml")
    points = world.path.waypoints
    assert points[0] == (20.0, 100.0) and points[-1] == (350.0, 100.0)
    (x1, y1) = points[1]
    assert y1 == pytest.approx(100.0, abs=1e-3) and 25.0 <= x1 < 25.1    # due east, just out
    assert edge_distance(points[1:], 400.0, 200.0) >= 25.0
    line = LineString(points[1:])
    for region in (CIRCLE, TRIANGLE):
        assert distance_to(region, line) >= 25.0
    planned = world.path.planned
    assert planned.edge_clearance >= 25.0 and planned.clearance >= 25.0
    assert planned.length == pytest.approx(LineString(points).length, abs=0.01)


def test_a_herd_starting_40_m_from_the_border_of_a_generated_size_map_is_planned():
    """The default clearance of a 30-cow herd with a 30 m bound is 74 m; a herd 40 m from the
    south border and 50 m from the east one, and a goal in the far corner (both in the band),
    plan: each end leaves the band by a straight leg to the nearest corner of the free map."""
    raw = minimal_world(
        map={"width": 500.0, "height": 500.0},
        herd={"count": 30, "start": {"center": [450.0, 40.0], "radius": 15.0}},
        robots={"count": 1, "start": {"center": [450.0, 60.0], "radius": 0.0}},
        path={"plan": {}, "bound": 30.0},
        goal={"center": [60.0, 450.0], "radius": 20.0},
        controller={"method": "fixed_gain"})
    world = parse_world(raw, "corner.yaml")
    planned = world.path.planned
    asked = planned.plan.clearance
    assert asked > 70.0
    points = world.path.waypoints
    assert points[0] == (450.0, 40.0) and points[-1] == (60.0, 450.0)
    assert points[1] == pytest.approx((500.0 - asked, asked), abs=0.1)
    assert points[-2] == pytest.approx((asked, 500.0 - asked), abs=0.1)
    assert len(points) == 4                 # across the open field in one straight line
    assert edge_distance(points[1:-1], 500.0, 500.0) >= asked
    assert planned.edge_clearance >= asked


def test_a_goal_within_a_regions_clearance_is_reached_by_a_leg_out_of_it():
    goal_by_disc = {"center": [190.0, 100.0], "radius": 5.0}       # 20 m from C's edge
    world = parse_world(field(goal=goal_by_disc, danger=[CIRCLE]), "field.yaml")
    points = world.path.waypoints
    assert points[-1] == (190.0, 100.0)
    assert distance_to(CIRCLE, LineString(points[:-1])) >= 25.0
    last = LineString(points[-2:])
    assert distance_to(CIRCLE, last) >= 19.99       # the leg runs away from the disc


def test_a_start_inside_a_region_itself_still_has_no_path():
    raw = field(herd={"count": 6, "start": {"center": [150.0, 100.0], "radius": 5.0}},
                robots={"count": 1, "start": {"center": [160.0, 100.0], "radius": 0.0}})
    with pytest.raises(WorldError) as caught:
        parse_world(raw, "field.yaml")
    assert "the herd start is inside danger region 'C'" in str(caught.value)


def test_the_papers_map_plans_from_its_own_a_and_b():
    """The paper's own path keeps 58 m from its regions and runs 50 m from the edge. Planned at
    58 m, A = (50, 50) is 50 m from two edges and B = (550, 340) 50 m from the east one, both
    inside the band: each leaves it, and the rest keeps the 58 m from regions and edge."""
    raw = read_yaml(Path("worlds/paper-fixed-gain.yaml").read_text(), "paper.yaml")
    raw["path"] = {"plan": {"clearance": 58.0}, "bound": raw["path"]["bound"]}
    world = parse_world(raw, "paper.yaml")
    points = world.path.waypoints
    assert points[0] == (50.0, 50.0) and points[-1] == (550.0, 340.0)
    assert points[1] == pytest.approx((58.0, 58.0), abs=0.1)     # out of the corner
    planned = world.path.planned
    assert planned.clearance >= 58.0 and planned.edge_clearance >= 58.0
    assert edge_distance(points[1:-1], 600.0, 400.0) >= 58.0


def test_the_papers_map_plans_from_a_and_b_at_the_default_clearance():
    """92 m (the bound 48 plus the herd's clearance) leaves of the paper's map only pockets
    between its regions and the edges; the one both A and B can reach by a straight leg lies
    south of D2 and D4, its nearest point to B its tip. The path leaves A's band into that
    pocket and B's band out of it, and the part between keeps the 92 m."""
    raw = read_yaml(Path("worlds/paper-fixed-gain.yaml").read_text(), "paper.yaml")
    raw["path"] = {"plan": {}, "bound": raw["path"]["bound"]}
    world = parse_world(raw, "paper.yaml")
    planned = world.path.planned
    asked = planned.plan.clearance
    assert asked > 92.0
    points = world.path.waypoints
    assert points[0] == (50.0, 50.0) and points[-1] == (550.0, 340.0)
    assert planned.clearance >= asked and planned.edge_clearance >= asked
    assert edge_distance(points[1:-1], 600.0, 400.0) >= asked
    discs = raw["danger"]
    for region in discs:                        # the legs cross no region
        assert distance_to(region, LineString(points)) > 0.0


def test_a_leg_to_the_tip_of_a_pocket_ends_inside_the_pocket():
    """A narrow spike of free space whose nearest point to an end is its tip: the leg carried
    straight on past the tip would miss the spike, so it ends at the nearest point 2 cm inside
    it instead."""
    from herdphys.planning import obstacles as obs

    spike = Polygon([(-1.0, 0.0), (1.0, 0.0), (0.0, 10.0)])
    open_map = Polygon([(-50.0, -50.0), (50.0, -50.0), (50.0, 50.0), (-50.0, 50.0)])
    end = (5.0, 12.0)
    entry = obs._way_in(spike, end, False, open_map)
    assert entry is not None
    assert spike.buffer(-obs.ENTRY_DEPTH + 1e-9).covers(Point(entry))
    assert math.dist(entry, (0.0, 10.0)) < 0.5            # just inside the tip
    assert obs._way_in(spike, (0.0, 20.0), False, open_map) == pytest.approx(
        (0.0, 10.0 - obs.ENTRY_DEPTH), abs=1e-9)          # in line with the tip: straight on


def test_the_shipped_s_bends_keep_their_clearance_from_the_maps_edge_in_both_modes():
    """planned-s-edge.yaml: the short way runs under D2, 6 m from the south edge; the planned
    path goes over D2, as far from the edge as from the regions."""
    for name in ("planned-s-edge.yaml", "planned-s-bend.yaml"):
        for contact in ("false", "true"):
            world = load_world(Path(__file__).parent.parent / "worlds" / name,
                               [f"physics.collisions={contact}"])
            planned = world.path.planned
            asked = planned.plan.clearance
            assert edge_distance(world.path.waypoints, world.map.width,
                                 world.map.height) >= asked
            assert planned.edge_clearance >= asked and planned.clearance >= asked
            if name == "planned-s-edge.yaml":
                d2 = Polygon(world.danger[1].polygon)
                line = LineString(world.path.waypoints)
                beside = line.intersection(Polygon([(395, 0), (425, 0), (425, 400), (395, 400)]))
                assert beside.bounds[1] > d2.bounds[3]        # over D2, not under it


def test_the_straight_line_is_the_plan_when_nothing_is_in_the_way():
    world = parse_world(field(danger=[]), "field.yaml")
    assert world.path.waypoints == [(50.0, 100.0), (350.0, 100.0)]
    assert world.path.planned.clearance is None and world.path.planned.tightest_turn is None


def test_the_planned_path_is_the_shortest_way_around():
    """Around one disc the shortest path is two tangents and an arc of radius r + c."""
    world = parse_world(field(danger=[CIRCLE]), "field.yaml")
    r = 20.0 + 25.0
    a, c = math.hypot(100.0, 0.0), math.hypot(200.0, 0.0)
    tangents = math.sqrt(a * a - r * r) + math.sqrt(c * c - r * r)
    arc = r * (math.pi - math.acos(r / a) - math.acos(r / c))
    assert world.path.planned.length == pytest.approx(tangents + arc, rel=3e-3)


def test_the_default_clearance_is_the_bound_plus_one_and_a_half_expected_herd_radii():
    raw = field(path={"plan": {}, "bound": 10.0}, danger=[CIRCLE])
    unplanned = parse_world(raw, "field.yaml", plan=False)
    world = parse_world(raw, "field.yaml")
    radius = expected_herd_radius(unplanned)
    expected = 10.0 + 1.5 * radius
    assert world.path.planned.plan.clearance == pytest.approx(expected, abs=1e-3)
    assert world.path.planned.herd_radius == pytest.approx(radius, abs=1e-3)
    assert distance_to(CIRCLE, LineString(world.path.waypoints)) >= expected - 1e-3
    assert world.path.planned.plan.turn_radius == 10.0


def test_the_herds_expected_radius_grows_with_the_herd_and_with_bodies():
    def radius(count: int, contact: bool, noise: float = 0.0122) -> float:
        raw = minimal_world(herd={"count": count, "start": {"center": [100, 100], "radius": 50},
                                  "model": {"noise_var": noise}},
                            physics={"collisions": contact})
        return expected_herd_radius(parse_world(raw, "w"))

    assert radius(10, False) < radius(30, False) < radius(300, False)
    assert radius(30, True) > radius(30, False)
    assert radius(30, False, noise=0.0) == pytest.approx(0.0732 / 0.0225)   # theta2 / theta1


GATED = [{"polyline": [[200.0, 0.0], [200.0, 120.0]], "thickness": 1.0},
         {"polyline": [[200.0, 180.0], [200.0, 200.0]], "thickness": 1.0}]


def test_in_contact_mode_the_path_goes_through_the_fence_gate_and_keeps_clear_of_its_posts():
    raw = field(danger=[], fences=GATED, physics={"collisions": True},
                path={"plan": {"clearance": 25.0, "fence_clearance": 20.0}, "bound": 10.0})
    world = parse_world(raw, "field.yaml")
    line = LineString(world.path.waypoints)
    crossing = line.intersection(LineString([(200.0, 0.0), (200.0, 200.0)]))
    assert 120.0 < crossing.y < 180.0
    for fence in GATED:
        assert LineString(fence["polyline"]).distance(line) - 0.5 >= 20.0
    assert world.path.planned.fence_clearance >= 20.0


def test_in_paper_mode_fences_do_not_bend_the_path():
    world = parse_world(field(danger=[], fences=GATED), "field.yaml")
    assert world.path.waypoints == [(50.0, 100.0), (350.0, 100.0)]


def test_a_gate_too_narrow_for_the_clearance_names_the_fence_clearance_that_fits():
    raw = field(danger=[], fences=GATED, physics={"collisions": True},
                path={"plan": {"clearance": 25.0, "fence_clearance": 40.0}, "bound": 10.0})
    with pytest.raises(WorldError) as caught:
        parse_world(raw, "field.yaml")
    message = str(caught.value)
    assert message.startswith("field.yaml: path.plan: no path from the herd start (50, 100)")
    assert ("keeps 25 m from the map's edge and 40 m from fences; it works with clearance 25 m "
            "and fence clearance ") in message
    workable = float(message.split("fence clearance ")[1].split(" m")[0])
    # The gate is 60 m between posts 0.5 m thick: 29.5 m either side of its middle.
    assert 29.0 < workable <= 29.5
    assert message.endswith(f"(set path.plan.fence_clearance: {workable:g})")


def test_with_two_clearances_the_one_that_blocks_is_named():
    """The gate blocks 40 m of fence clearance; the 25 m from the disc are kept."""
    raw = field(danger=[CIRCLE], fences=GATED, physics={"collisions": True},
                path={"plan": {"clearance": 25.0, "fence_clearance": 40.0}, "bound": 10.0})
    with pytest.raises(WorldError) as caught:
        parse_world(raw, "field.yaml")
    assert "keeps 25 m from danger and the map's edge and 40 m from fences; it works with " \
        "clearance 25 m and fence clearance 29.3 m (set path.plan.fence_clearance: 29.3)" \
        in str(caught.value)


def blocked(clearance: float) -> dict[str, Any]:
    """A wall of two discs across the field leaves a 60 m gap: 30 m of clearance fits."""
    wall = [{"name": "N", "circle": {"center": [200.0, 180.0], "radius": 50.0}},
            {"name": "S", "circle": {"center": [200.0, 20.0], "radius": 50.0}}]
    return field(danger=wall, path={"plan": {"clearance": clearance}, "bound": 10.0})


def test_a_blocked_goal_is_one_line_naming_path_plan_and_the_clearance_that_works(
        write_world, capsys):
    path = write_world(blocked(45.0), "blocked.yaml")
    code = cli.main(["plan", str(path)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"error: {path}: path.plan: no path from the herd start (50, 100) "
                          "to the goal (350, 100) keeps 45 m from danger and the map's edge; "
                          "the largest "
                          "clearance that works is ")
    workable = float(err.split("works is ")[1].split(" m")[0])
    assert 29.0 < workable < 30.0          # the gap is 60 m wide
    assert err.endswith(f"(set path.plan.clearance: {workable:g})\n")
    assert parse_world(blocked(workable), "w").path.planned.clearance >= workable
    with pytest.raises(WorldError):
        parse_world(blocked(workable + 0.2), "w")


def test_a_goal_inside_a_danger_region_says_so():
    raw = field(goal={"center": [150.0, 100.0], "radius": 5.0})
    with pytest.raises(WorldError, match=r"path\.plan: .*: the goal is inside danger region 'C'"):
        parse_world(raw, "field.yaml")


def test_a_plan_needs_a_goal():
    raw = field()
    del raw["goal"]
    with pytest.raises(WorldError, match=r"path\.plan: needs a goal section"):
        parse_world(raw, "field.yaml")


@pytest.mark.parametrize("path", [
    {"bound": 10.0},
    {"waypoints": [[50, 100], [350, 100]], "plan": {}, "bound": 10.0},
])
def test_a_path_has_exactly_one_of_waypoints_or_plan(path):
    with pytest.raises(WorldError, match="path: give exactly one of waypoints or plan"):
        parse_world(field(path=path), "field.yaml")


def test_iterations_belong_to_rrt_star_only():
    raw = field(path={"plan": {"iterations": 100}, "bound": 10.0})
    with pytest.raises(WorldError, match=r"path\.plan\.iterations: only method rrt_star"):
        parse_world(raw, "field.yaml")


def test_the_resolved_world_reloads_to_the_same_world_without_planning(monkeypatch):
    world = parse_world(field(), "field.yaml")
    text = dump_world(world)

    def no_planning(*args: Any) -> Any:
        raise AssertionError("a resolved world was planned again")

    monkeypatch.setattr("herdphys.planning.plan_path", no_planning)
    again = parse_world(read_yaml(text, "again"), "again")
    assert again == world
    assert dump_world(again) == text


def test_a_run_folder_records_the_planned_waypoints_and_how_they_were_made(tmp_path):
    world = parse_world(field(time={"dt": 1.0, "duration": 20.0}), "field.yaml")
    run_world(world, out=tmp_path / "run")
    saved = yaml.safe_load((tmp_path / "run" / "world.yaml").read_text())
    assert [tuple(p) for p in saved["path"]["waypoints"]] == world.path.waypoints
    assert saved["path"]["plan"] is None
    assert saved["path"]["planned"]["plan"]["method"] == "visibility"
    assert load_world(tmp_path / "run" / "world.yaml") == world


def test_the_plan_command_prints_the_plan_and_draws_it(write_world, tmp_path, capsys):
    path = write_world(field(), "field.yaml")
    out = tmp_path / "plan.png"
    assert cli.main(["plan", str(path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    world = parse_world(field(), "field.yaml")
    assert "method: visibility" in printed
    assert f"length: {world.path.planned.length:.1f} m" in printed
    assert f"clearance from danger: {world.path.planned.clearance:.2f} m (asked 25 m)" in printed
    assert "planning time: " in printed
    assert f"waypoints ({len(world.path.waypoints)}):" in printed
    assert "  [50, 100]" in printed and "  [350, 100]" in printed
    assert out.read_bytes().startswith(b"\x89PNG")


def test_the_plan_command_measures_a_path_drawn_by_hand(write_world, capsys):
    raw = field(path={"waypoints": [[50, 100], [150, 170], [350, 100]], "bound": 10.0})
    assert cli.main(["plan", str(write_world(raw))]) == 0
    printed = capsys.readouterr().out
    assert "path: drawn by hand (path.waypoints)" in printed
    line = LineString([(50, 100), (150, 170), (350, 100)])
    kept = min(distance_to(CIRCLE, line), distance_to(TRIANGLE, line))
    assert f"clearance from danger: {kept:.2f} m" in printed
    assert "tightest turn: a sharp corner" in printed


def test_a_plan_command_with_a_bad_out_suffix_is_one_line(write_world, capsys):
    assert cli.main(["plan", str(write_world(field())), "--out", "plan.jpg"]) == 2
    assert "--out plan.jpg: must end in .png or .svg" in capsys.readouterr().err


def test_a_sharp_corner_is_rounded_to_the_turn_radius_where_it_is_free():
    corner = [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0)]
    path = rounded(corner, 30.0, lambda points: True)
    assert np.degrees(turn_angles(np.array(path))).max() <= math.degrees(MAX_KINK) + 1e-6
    assert tightest_turn(path) == pytest.approx(30.0, rel=0.01)
    assert path[0] == (0.0, 0.0) and path[-1] == (100.0, 100.0)


def test_a_rounded_corner_shrinks_where_the_full_arc_would_cut_the_clearance():
    corner = [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0)]
    post = Point(85.0, 15.0)        # 15 m from the legs; the full 30 m arc passes 8.8 m off
    path = rounded(corner, 30.0, lambda points: LineString(points).distance(post) >= 12.0)
    radius = tightest_turn(path)
    assert 0.0 < radius < 30.0
    assert LineString(path).distance(post) >= 12.0


def test_rrt_star_without_ompl_is_one_line_with_the_install_command(monkeypatch, write_world,
                                                                    capsys):
    def missing() -> Any:
        raise sampling.PlannerMissing(sampling.INSTALL)

    monkeypatch.setattr(sampling, "_ompl", missing)
    raw = field(path={"plan": {"method": "rrt_star"}, "bound": 10.0})
    path = write_world(raw, "sampled.yaml")
    assert cli.main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err == (f"error: {path}: path.plan.method: rrt_star needs OMPL: "
                   "pip install 'ompl>=2.0,<3' (herdphys's planning extra)\n")


needs_ompl = pytest.mark.skipif(not sampling.available(), reason="OMPL is not installed")


@needs_ompl
def test_rrt_star_keeps_the_clearance_and_gives_the_same_path_for_the_same_seed():
    raw = field(path={"plan": {"method": "rrt_star", "clearance": 25.0, "iterations": 1500},
                      "bound": 10.0})
    first = parse_world(raw, "field.yaml")
    line = LineString(first.path.waypoints)
    for region in (CIRCLE, TRIANGLE):
        assert distance_to(region, line) >= 25.0
    assert parse_world(raw, "field.yaml").path.waypoints == first.path.waypoints
    other = parse_world({**raw, "seed": 2}, "field.yaml")
    assert other.path.waypoints != first.path.waypoints
    shortest = parse_world(field(), "field.yaml").path.planned.length
    assert shortest <= first.path.planned.length < 1.1 * shortest


def test_the_shipped_planned_world_keeps_its_herd_out_of_danger_for_a_while():
    world = load_world(Path(__file__).parent.parent / "worlds" / "planned-s-bend.yaml",
                       ["time.duration=1500", "herd.count=10"])
    assert world.path.planned.clearance >= world.path.planned.plan.clearance
    metrics = run_world(world).metrics
    assert metrics["danger_entries"] == 0


def test_a_planned_turn_tighter_than_asked_is_a_warning():
    from herdphys.io.world_warnings import world_warnings

    world = parse_world(field(path={"plan": {"clearance": 5.0, "turn_radius": 60.0},
                                    "bound": 10.0}), "field.yaml")
    assert world.path.planned.tightest_turn < 60.0
    (warning,) = list(world_warnings(world, "field.yaml"))
    assert warning.startswith("field.yaml: the planned path has a turn of radius ")
    assert "tighter than path.plan.turn_radius 60 m" in warning
    assert list(world_warnings(parse_world(field(), "field.yaml"), "field.yaml")) == []
