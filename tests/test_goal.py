"""The goal: a disc or a pen (``goal.polygon``), its end rule (``goal.until``) and
``cows_in_goal``."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from herdphys.engine.sim import Simulation
from herdphys.io.loading import load_world
from herdphys.io.safe_yaml import dump_world
from herdphys.model.goal import Goal
from herdphys.run import run_world
from herdphys.schema.world import GoalSpec, World
from tests.conftest import PAPER_WORLD, minimal_world, run_cli

PEN = [[100.0, 80.0], [125.0, 80.0], [125.0, 120.0], [100.0, 120.0]]
"""A pen over the east half of the minimal world's herd (which starts in a 10 m disc about
(100, 100))."""


def in_pen(xy: np.ndarray) -> np.ndarray:
    """The pen's inside, written out for the test."""
    return (xy[:, 0] > 100) & (xy[:, 0] < 125) & (xy[:, 1] > 80) & (xy[:, 1] < 120)


def world_with(goal: dict, **sections: object) -> World:
    return World.model_validate(minimal_world(goal=goal, **sections))


def test_a_disc_goal_resolves_to_the_same_file_as_before_the_new_keys():
    world = World.model_validate(minimal_world(goal={"center": [150, 100], "radius": 10}))
    assert yaml.safe_load(dump_world(world))["goal"] == {"center": [150.0, 100.0],
                                                         "radius": 10.0}


def test_a_pen_without_a_center_aims_at_its_centroid():
    goal = GoalSpec.model_validate({"polygon": PEN})
    assert goal.center == pytest.approx((112.5, 100.0))
    assert goal.radius is None and goal.until == "center"


def test_a_pen_whose_centroid_is_outside_it_aims_at_a_point_inside():
    u_shape = [[0, 0], [30, 0], [30, 30], [20, 30], [20, 5], [10, 5], [10, 30], [0, 30]]
    goal = GoalSpec.model_validate({"polygon": u_shape})
    x, y = goal.center
    assert not (10 <= x <= 20 and y >= 5)      # not in the U's notch
    assert Goal.of(goal).contains(np.array([goal.center]))[0]


def test_a_pen_goal_is_the_inside_of_its_polygon():
    goal = Goal.of(GoalSpec.model_validate({"polygon": PEN}))
    points = np.random.default_rng(0).uniform(90, 130, size=(500, 2))
    assert np.array_equal(goal.contains(points), in_pen(points))
    assert goal.radius == pytest.approx(12.5)  # the aim point's disc inside the pen


@pytest.mark.parametrize("goal, message", [
    ({"polygon": PEN, "until": {"cows": 0}}, "goal.until.cows: must be in (0, 1]"),
    ({"polygon": PEN, "until": {"cows": 1.5}}, "goal.until.cows: must be in (0, 1]"),
    ({"polygon": PEN, "until": "centre"}, "goal.until: must be 'center' or {cows: F}"),
    ({"polygon": PEN, "until": {"cow": 0.9}}, "unknown key 'cow' (did you mean 'cows'?)"),
    ({"polygon": PEN, "radius": 5}, "goal: give radius (a disc about center) or polygon"),
    ({"center": [100, 100]}, "goal: give radius (a disc about center) or polygon"),
    ({"polygon": PEN, "center": [50, 50]}, "goal.center: (50, 50) is outside the polygon"),
    ({"polygon": [[0, 0], [10, 10], [10, 0], [0, 10]]}, "goal.polygon: edges 0 and 2 cross"),
    ({"polygon": [[150, 150], [250, 150], [150, 190]]},
     "goal.polygon[1]: (250, 150) is outside the 200 x 200 map"),
])
def test_a_bad_goal_is_one_line_naming_the_key(write_world, goal, message):
    result = run_cli("check", write_world(minimal_world(goal=goal)))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr


B_PEN = "[[500, 300], [600, 300], [600, 400], [500, 400]]"
"""A pen about the paper map's B (550, 340), up to the map's corner."""


def in_b_pen(xy: np.ndarray) -> np.ndarray:
    return (xy[:, 0] > 500) & (xy[:, 0] < 600) & (xy[:, 1] > 300) & (xy[:, 1] < 400)


def run_by_hand(world: World) -> tuple[Simulation, list[np.ndarray], list[np.ndarray]]:
    """Step ``world`` to its end; every state's cows and herd centre."""
    sim = Simulation(world)
    cows, centres = [sim.state.cows.copy()], [sim.metrics.center.copy()]
    while not sim.goal_reached and sim.state.step < world.max_steps:
        sim.step()
        cows.append(sim.state.cows.copy())
        centres.append(sim.metrics.center.copy())
    return sim, cows, centres


def test_until_cows_ends_the_run_at_the_first_step_with_that_share_in_the_pen():
    world = load_world(PAPER_WORLD, [f"goal={{polygon: {B_PEN}, until: {{cows: 0.8}}}}"])
    sim, cows, _ = run_by_hand(world)
    inside = [in_b_pen(c).mean() for c in cows]
    assert sim.goal_reached
    assert inside[-1] >= 0.8 and all(f < 0.8 for f in inside[:-1])
    assert sim.metrics.time_to_goal == sim.state.t


def test_until_center_on_a_pen_ends_when_the_herd_centre_is_in_it():
    world = load_world(PAPER_WORLD, [f"goal={{polygon: {B_PEN}}}"])
    sim, _, centres = run_by_hand(world)
    inside = in_b_pen(np.array(centres))
    assert sim.goal_reached and inside[-1] and not inside[:-1].any()


def test_cows_in_goal_is_the_share_inside_at_the_end_for_a_disc_and_a_pen():
    every = {"cows": 1.0}     # so that the run goes its whole duration
    for goal, inside in (({"polygon": PEN, "until": every}, in_pen),
                         ({"center": [105, 100], "radius": 6, "until": every},
                          lambda xy: np.hypot(xy[:, 0] - 105, xy[:, 1] - 100) < 6)):
        world = world_with(goal, time={"dt": 1.0, "duration": 50})
        sim = Simulation(world)
        metrics = run_world(world, record=False, simulation=sim).metrics
        assert metrics["steps"] == 50
        assert metrics["cows_in_goal"] == pytest.approx(inside(sim.state.cows).mean())
        assert 0.0 < metrics["cows_in_goal"] < 1.0


def test_a_world_without_a_goal_has_no_cows_in_goal():
    assert run_world(World.model_validate(minimal_world())).metrics["cows_in_goal"] is None


def test_the_default_rule_on_a_disc_is_todays():
    """The paper's world ends where it always did; the herd is partly in B at the end."""
    world = load_world(PAPER_WORLD)
    metrics = run_world(world).metrics
    assert metrics["time_to_goal"] == 12503.0
    assert 0.0 < metrics["cows_in_goal"] < 1.0


def test_a_pen_goal_is_drawn_as_its_polygon_and_a_disc_as_a_disc():
    pytest.importorskip("matplotlib")
    from matplotlib import patches
    from matplotlib.figure import Figure

    from herdphys.render.plots import draw_map

    for goal, kind in (({"polygon": PEN}, patches.Polygon),
                       ({"center": [150, 100], "radius": 10}, patches.Circle)):
        ax = Figure().add_subplot()
        draw_map(ax, world_with(goal))
        (shape,) = [p for p in ax.patches if isinstance(p, kind)]
        if kind is patches.Polygon:
            assert np.allclose(shape.get_xy()[:4], PEN)
