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


def _nose_reach(world: dict, size: tuple[int, int] | None = None) -> tuple[float, float]:
    """How far (px) the leader's heading line reaches from its centre, heading east, and the
    leader body's own reach, on a frame of ``size`` (default: the default frame)."""
    from herdphys.render import style
    from herdphys.render.scene import Scene
    from herdphys.render.timeline import History, frame_from_row
    from herdphys.render.view import frame_size, world_extent

    loaded = parse_world(world, "test")
    scene = Scene(loaded, size or frame_size(world_extent(loaded), None))
    robot = np.array(loaded.robots.positions[0])
    row = Row.of(t=0.0, cows=np.array([[180.0, 180.0]]), robots=robot[None],
                 robot_headings=np.array([0.0]))
    surface = scene.draw(frame_from_row(row, History()))
    x, y = (round(v) for v in scene.view.point(*robot))
    reach = 0
    while tuple(surface.get_at((x + reach + 1, y))[:3]) == style.ROBOT_NOSE:
        reach += 1
    body = max(loaded.robots.radius * scene.view.scale, scene._robot_r * 1.45)
    return reach, body


def test_a_unicycles_heading_line_is_clearly_visible_at_the_default_frame_size():
    # The paper's map at the default 1280 px: a 0.5 m robot is about 1 px to scale.
    world = minimal_world(map={"width": 600, "height": 400}, herd={"positions": [[180, 180]]},
                          robots={"positions": [[100.0, 100.0]], "dynamics": "unicycle"})
    reach, body = _nose_reach(world)
    assert reach >= body + 9       # about ten pixels past the body, not the two it was


def test_a_unicycles_heading_line_grows_with_the_body_when_zoomed_in():
    world = minimal_world(map={"width": 60, "height": 40}, herd={"positions": [[50, 30]]},
                          robots={"positions": [[20.0, 20.0]], "radius": 2.0,
                                  "dynamics": "unicycle"})
    reach, body = _nose_reach(world, (1280, 864))
    assert body > 30               # the body is drawn to scale, large
    assert reach >= 1.7 * body     # and its heading line reaches most of a body further
