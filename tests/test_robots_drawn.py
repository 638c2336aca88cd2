"""Unicycles and terrain on the map: robots drawn as their footprint turned to their heading,
terrain drawn on the frame and in the figures."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.io.loading import parse_world
from herdphys.schema.rows import Row
from tests.conftest import minimal_world

MUD = {"name": "mud", "polygon": [[20, 20], [80, 20], [80, 80], [20, 80]], "speed_factor": 0.3}


def box_world(**changes: object) -> dict:
    raw = minimal_world(
        herd={"positions": [[180.0, 180.0]]},
        robots={"positions": [[100.0, 100.0]], "dynamics": "unicycle",
                "unicycle": {"shape": "box", "length": 16.0, "width": 4.0}},
        **changes)
    return raw


@pytest.mark.parametrize("heading, along, across", [
    (0.0, (1, 0), (0, 1)), (np.pi / 2, (0, 1), (1, 0)),
], ids=["heading east", "heading north"])
def test_a_box_robot_is_drawn_long_along_its_heading_and_narrow_across(heading, along, across):
    from herdphys.render import style
    from herdphys.render.scene import Scene
    from herdphys.render.timeline import History, frame_from_row

    world = parse_world(box_world(), "test")
    scene = Scene(world, (480, 480))
    row = Row.of(t=0.0, cows=np.array([[180.0, 180.0]]), robots=np.array([[100.0, 100.0]]),
                 robot_headings=np.array([heading]))
    surface = scene.draw(frame_from_row(row, History()))

    def colour(dx: float, dy: float) -> tuple[int, ...]:
        x, y = scene.view.point(100.0 + dx, 100.0 + dy)
        return tuple(surface.get_at((round(x), round(y)))[:3])

    six_along = colour(6 * along[0] + across[0], 6 * along[1] + across[1])  # beside the nose
    six_back = colour(-6 * along[0], -6 * along[1])         # 6 m out, inside the 8 m half
    six_across = colour(6 * across[0], 6 * across[1])       # beyond the 2 m half width
    assert six_along == style.LEADER and six_back == style.LEADER
    assert six_across != style.LEADER


def test_holonomic_robots_are_still_drawn_as_discs():
    from herdphys.render import style
    from herdphys.render.scene import Scene
    from herdphys.render.timeline import History, frame_from_row

    world = parse_world(minimal_world(robots={"positions": [[100.0, 100.0]]}), "test")
    scene = Scene(world, (480, 480))
    row = Row.of(t=0.0, cows=np.array([[180.0, 180.0]]), robots=np.array([[100.0, 100.0]]))
    assert np.isnan(row.robot_headings).all()
    surface = scene.draw(frame_from_row(row, History()))
    x, y = scene.view.point(100.0, 100.0)
    assert tuple(surface.get_at((round(x), round(y)))[:3]) == style.LEADER


def test_terrain_is_tinted_on_the_frame():
    from herdphys.render import style
    from herdphys.render.scene import Scene
    from herdphys.render.timeline import History, frame_from_row

    world = parse_world(box_world(terrain=[MUD]), "test")
    scene = Scene(world, (480, 480))
    row = Row.of(t=0.0, cows=np.array([[180.0, 180.0]]), robots=np.array([[100.0, 100.0]]),
                 robot_headings=np.array([0.0]))
    surface = scene.draw(frame_from_row(row, History()))
    x, y = scene.view.point(30.0, 70.0)
    mud = np.array(surface.get_at((round(x), round(y)))[:3], dtype=float)
    x, y = scene.view.point(150.0, 150.0)
    field = np.array(surface.get_at((round(x), round(y)))[:3], dtype=float)
    assert np.allclose(field, style.MAP_FILL, atol=3)
    toward = np.array(style.TERRAIN) - np.array(style.MAP_FILL)
    assert (mud - field) @ toward > 0.2 * toward @ toward   # a good way from field to mud


def test_the_map_figure_draws_and_labels_the_terrain():
    from matplotlib.figure import Figure

    from herdphys.render.plots import draw_map

    world = parse_world(box_world(terrain=[MUD]), "test")
    fig = Figure()
    ax = fig.add_subplot()
    draw_map(ax, world)
    assert any(t.get_text() == "mud ×0.3" for t in ax.texts)
    assert len(ax.patches) >= 2                      # the map's rectangle and the mud
