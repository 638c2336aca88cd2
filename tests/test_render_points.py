"""Rendering at scale: a large herd of cows narrower than a pixel is drawn as points, one pixel a
cow; everything else is drawn as it always was, discs and all."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.io.loading import load_world, parse_world
from herdphys.render import style, use_dummy_drivers
from herdphys.schema.rows import Row
from tests.conftest import PAPER_WORLD, minimal_world

use_dummy_drivers()

from herdphys.render._pygame import pygame  # noqa: E402
from herdphys.render.scene import POINT_HERD, Scene, cows_as_points_at  # noqa: E402
from herdphys.render.timeline import History, frame_from_row  # noqa: E402


def big_herd_world(**output):
    """10 000 cows on a 4 km map: a 0.75 m cow is a quarter of a pixel wide at 640 px."""
    raw = minimal_world(map={"width": 4000, "height": 4000},
                        herd={"count": 10_000, "start": {"center": [2000, 2000], "radius": 150}},
                        danger=[{"name": "pond", "circle": {"center": [1200, 1200],
                                                            "radius": 200}}])
    if output:
        raw["output"] = {"record_every": 1, **output}
    return parse_world(raw, "big")


def grid(n=100, spacing=20.0, origin=(1000.0, 1000.0)):
    """``n * n`` cows ``spacing`` metres apart (about 3 pixels here), each in its own pixel."""
    x, y = np.meshgrid(np.arange(n) * spacing, np.arange(n) * spacing)
    return np.column_stack([x.ravel() + origin[0], y.ravel() + origin[1]])


def draw(scene, cows, danger_counts=(0,), herd_center=None):
    row = Row.of(t=0.0, step=0, cows=cows, danger_counts=np.array(danger_counts),
                 herd_center=cows.mean(axis=0) if herd_center is None else herd_center)
    return scene.draw(frame_from_row(row, History()))


def pixel_of(scene, cows):
    px = scene.view.px(cows)
    return np.floor(px).astype(int)


def test_a_10000_cow_frame_draws_every_cow_as_its_pixel():
    world = big_herd_world()
    scene = Scene(world, (640, 640))
    assert scene.cows_as_points
    assert 2 * world.herd.radius * scene.view.scale < 1.0
    cows = grid()
    surface = draw(scene, cows)
    rgb = pygame.surfarray.array3d(surface)
    ix, iy = pixel_of(scene, cows).T
    colors = rgb[ix, iy]
    inside = (cows[:, 0] - 1200) ** 2 + (cows[:, 1] - 1200) ** 2 < 200 ** 2
    assert inside.any() and not inside.all()
    # Every cow's pixel is its colour (red in the pond), but those under the herd-centre mark.
    cow = np.all(colors == style.COW, axis=1)
    red = np.all(colors == style.COW_IN_DANGER, axis=1)
    assert np.count_nonzero(cow & ~inside) >= 0.99 * np.count_nonzero(~inside)
    assert np.all(red[inside])
    # Only the cows' pixels: a pixel beside each is not a cow.
    beside = rgb[ix + 1, iy]
    assert not np.any(np.all(beside == style.COW, axis=1) & ~inside)


def test_cows_off_the_frame_are_left_out():
    scene = Scene(big_herd_world(), (640, 640))
    cows = np.vstack([grid(), [[-1e6, 5.0], [2000.0, 1e6], [1e6, -1e6]]])
    surface = draw(scene, cows)
    assert surface.get_size() == (640, 640)


def test_points_and_discs_differ_only_where_the_herd_is():
    world = big_herd_world()
    points = Scene(world, (640, 640))
    discs = Scene(world, (640, 640), cows_as_points=False)
    assert points.cows_as_points and not discs.cows_as_points
    cows = grid()
    a = pygame.surfarray.array3d(draw(points, cows)).copy()
    b = pygame.surfarray.array3d(draw(discs, cows)).copy()
    assert not np.array_equal(a, b)
    # Away from the herd (the map, the panel, the pond), the two frames are the same pixels.
    ix, iy = pixel_of(points, cows).T
    x0, x1, y0, y1 = ix.min() - 5, ix.max() + 5, iy.min() - 5, iy.max() + 5
    a[x0:x1, y0:y1] = b[x0:x1, y0:y1] = 0
    np.testing.assert_array_equal(a, b)


def test_cows_wider_than_a_pixel_are_still_discs():
    world = load_world(PAPER_WORLD)
    scene = Scene(world, (1280, 864))
    assert not scene.cows_as_points
    cow = np.array([[300.0, 200.0]])
    surface = draw(scene, cow, danger_counts=(0, 0, 0, 0), herd_center=np.array([100.0, 100.0]))
    x, y = scene.view.point(300.0, 200.0)
    # A disc: the cow's colour a pixel and more away from its centre, on every side.
    for dx, dy in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)):
        assert tuple(surface.get_at((round(x) + dx, round(y) + dy))[:3]) == style.COW


@pytest.mark.parametrize("size", [(1280, 864), (320, 208)])
def test_a_frame_that_draws_discs_is_the_same_pixels_as_before(size):
    """Forcing discs is the drawing as it was before points existed: a world that does not
    draw points gives exactly that frame, at any scale (a 30-cow herd is never points, not
    even at 320 px where a cow is 0.8 px wide)."""
    world = load_world(PAPER_WORLD)
    cows = np.random.default_rng(0).uniform((0, 0), (600, 400), (30, 2))
    frames = []
    for mode in (None, False):
        scene = Scene(world, size, cows_as_points=mode)
        assert not scene.cows_as_points
        frames.append(pygame.surfarray.array3d(draw(scene, cows, (0, 0, 0, 0))).copy())
    np.testing.assert_array_equal(*frames)


def test_points_need_a_large_herd_of_cows_narrower_than_a_pixel():
    small = load_world(PAPER_WORLD)
    assert not cows_as_points_at(small, 0.1)       # 30 cows: discs, whatever the scale
    big = big_herd_world()
    assert cows_as_points_at(big, 0.5)             # 0.75 m cows, 0.75 px wide
    assert not cows_as_points_at(big, 1.0)         # 1.5 px wide: discs
    # The cows drawn are the recorded ones: 500 of the 10 000 keep their discs.
    assert not cows_as_points_at(big_herd_world(record_cows={"every": 20}), 0.1)
    assert cows_as_points_at(big_herd_world(record_cows={"first": POINT_HERD}), 0.1)
