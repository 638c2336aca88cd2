"""What a frame is made of: its size, its timing, and what it shows."""

from __future__ import annotations

import numpy as np
import pytest

from herdphys.io.loading import load_world, parse_world
from herdphys.render.options import round16
from herdphys.render.timeline import Timeline, frame_count
from herdphys.render.view import View, frame_size, world_extent
from herdphys.schema.rows import Row
from tests.conftest import PAPER_WORLD, WORLDS, minimal_world


def rows(times, m=2):
    for t in times:
        yield Row.of(t=float(t), cows=np.full((m, 2), float(t)), robots=np.zeros((1, 2)),
                     herd_center=np.array([float(t), 0.0]), telemetry={"gain": float(t)})


def test_the_paper_map_fills_the_default_1280x864_frame_to_scale():
    world = load_world(PAPER_WORLD)
    size = frame_size(world_extent(world), None)
    assert size == (1280, 864)
    view = View.fit(world_extent(world), size)
    assert view.scale == pytest.approx(2.08)  # pixels per metre, the same both ways
    assert view.point(0, 0) == pytest.approx((16, 848))  # y points up
    assert view.point(600, 400) == pytest.approx((1264, 16))


@pytest.mark.parametrize(("request_", "expected"), [
    ((1000, 700), (1008, 704)), ((640, None), (640, 432)), ((500, None), (496, 336)),
    ((17, 17), (16, 16)),
])
def test_sizes_are_rounded_to_multiples_of_16(request_, expected):
    world = load_world(PAPER_WORLD)
    assert frame_size(world_extent(world), request_) == expected


def test_a_square_map_gets_a_square_frame_in_the_default_box():
    world = load_world(WORLDS / "calibration.yaml")
    assert frame_size(world_extent(world), None) == (864, 864)


def test_round16_rounds_halves_up():
    assert [round16(x) for x in (8, 23.9, 24, 1000, 1)] == [16, 16, 32, 1008, 16]


def test_frames_fall_every_speed_over_fps_sim_seconds_and_end_on_the_last_row():
    timeline = Timeline(fps=10, speed=30)  # a frame every 3 s
    frames = [f for row in rows([0, 10, 20, 25]) for f in timeline.push(row)]
    frames += list(timeline.finish())
    assert [f.t for f in frames] == pytest.approx([0, 3, 6, 9, 12, 15, 18, 21, 24, 25])
    assert [f.index for f in frames] == list(range(10))
    assert len(frames) == frame_count(0, 25, 10, 30)
    # between rows, positions are interpolated and the panel shows the earlier row
    f = frames[1]
    assert f.cows[0, 0] == pytest.approx(3.0) and f.row["gain"] == 0.0
    assert frames[-1].row["gain"] == 25.0 and frames[-1].cows[0, 0] == 25.0


def test_no_extra_last_frame_when_the_frame_rate_lands_on_the_last_row():
    timeline = Timeline(fps=1, speed=10)
    frames = [f for row in rows([0, 10, 20]) for f in timeline.push(row)]
    assert [f.t for f in frames] == [0.0, 10.0, 20.0]
    assert list(timeline.finish()) == []
    assert frame_count(0, 20, 1, 10) == 3


def test_trails_run_through_every_recorded_row_before_the_frame():
    timeline = Timeline(fps=1, speed=25)
    frames = [f for row in rows([0, 10, 20, 30, 40, 50]) for f in timeline.push(row)]
    f = frames[1]  # t = 25: rows 0, 10, 20 are behind it, row 30 ahead
    assert f.trail == 3
    assert list(f.history.centers[: f.trail, 0]) == [0.0, 10.0, 20.0]


def test_cows_inside_a_danger_region_are_drawn_red_and_the_others_not():
    from herdphys.render import style
    from herdphys.render.scene import Scene
    from herdphys.render.timeline import History, frame_from_row

    raw = minimal_world(herd={"positions": [[50, 50], [150, 150]], "radius": 3.0},
                        danger=[{"name": "pond", "circle": {"center": [50, 50], "radius": 20}}])
    world = parse_world(raw, "test")
    scene = Scene(world, (480, 480))
    cows = np.array([[50.0, 50.0], [150.0, 150.0]])
    row = Row.of(t=0.0, cows=cows, danger_counts=np.array([1]))
    surface = scene.draw(frame_from_row(row, History()))
    inside = surface.get_at(tuple(round(v) for v in scene.view.point(50, 50)))[:3]
    outside = surface.get_at(tuple(round(v) for v in scene.view.point(150, 150)))[:3]
    assert tuple(inside) == style.COW_IN_DANGER
    assert tuple(outside) == style.COW


def test_the_panel_names_the_controllers_gain_and_s_min_for_method_2():
    from herdphys.controllers.adaptive_gain import AdaptiveGain
    from herdphys.render.scene import Scene

    world = load_world(WORLDS / "paper-adaptive-gain.yaml")
    scene = Scene(world, (640, 432))
    labels = [label for _, label in scene._panel_rows(AdaptiveGain.telemetry_names)]
    assert labels == ["time", "k_L(s_min)", "s_min", "deviation", "lead", "formation error",
                      "in danger"]


def test_the_panel_shows_a_plugin_controllers_telemetry_in_the_units_it_declares():
    from herdphys.render.scene import Scene
    from herdphys.render.timeline import History, frame_from_row
    from herdphys.schema.rows import Telemetry

    world = load_world(WORLDS / "crossing.yaml", ["controller.method=hold"])
    scene = Scene(world, (640, 432))
    reach = Telemetry("reach", unit="m", label="reach ahead", digits=2)
    names = (reach, Telemetry("pushing", label="robots pushing"), "plain_value")
    rows = scene._panel_rows(names)
    assert [label for _, label in rows][1:4] == ["reach ahead", "robots pushing", "plain value"]
    panel = scene._make_panel(names)
    row = Row.of(t=12.0, cows=np.zeros((2, 2)), robots=np.zeros((1, 2)),
                 telemetry={reach: 3.14159, "pushing": 2.0, "plain_value": 0.123456})
    values = [text for text, _ in scene._panel_values(panel, frame_from_row(row, History()))]
    assert values[1:4] == ["3.14 m", "2", "0.123"]   # a value with no unit: three figures


def test_a_part_of_a_run_starts_at_start_ends_at_end_and_keeps_the_earlier_trail():
    timeline = Timeline(fps=1, speed=10, start=25, end=58)
    frames = []
    for row in rows(range(0, 100, 10)):
        frames += list(timeline.push(row))
        if timeline.done(row):
            break
    frames += list(timeline.finish())
    assert [f.t for f in frames] == pytest.approx([25, 35, 45, 55, 58])
    assert [f.index for f in frames] == [0, 1, 2, 3, 4]
    assert frames[0].trail == 3  # the rows at 0, 10, 20 are already on the trail
    assert frames[-1].cows[0, 0] == pytest.approx(58.0)  # between the rows at 50 and 60


def test_a_stacked_controller_title_wraps_to_fit_the_panel_at_the_default_size():
    from herdphys.render.scene import Scene

    world = load_world(WORLDS / "crossing.yaml",
                       ["controller.collision_aware=[unblock, slide, gentle]"])
    assert world.controller.title == "Method 1 · fixed gain + unblock + slide + gentle"
    scene = Scene(world, frame_size(world_extent(world), None))
    panel = scene._make_panel(())
    room = panel.rect.width - 2 * panel.label_x
    whole = scene.fonts.text(world.controller.title, (0, 0, 0)).get_width()
    assert whole > room                               # on one line it would be cut
    assert len(panel.title_widths) == 3               # the name, then the title on two lines
    assert max(panel.title_widths) <= room


def test_titles_break_before_a_layers_plus_and_cut_a_word_too_long_for_any_line():
    from herdphys.render.scene import Fonts

    fonts = Fonts(16)
    size = fonts.regular.size
    title = "Method 1 · fixed gain + unblock + slide + gentle"
    width = max(size("Method 1 · fixed gain")[0], size("+ unblock + slide")[0])
    assert size("+ unblock + slide + gentle")[0] > width
    assert fonts.lines(title, width) == ["Method 1 · fixed gain", "+ unblock + slide",
                                         "+ gentle"]
    cut = fonts.lines("a-world-name-far-too-long-for-any-panel", 120)
    assert len(cut) == 1 and cut[0].endswith("…") and size(cut[0])[0] <= 120
