"""The live window under SDL's dummy driver, driven by scripted key events."""

from __future__ import annotations

import json

import pytest

from herdphys.cli import main
from herdphys.io.loading import load_world
from herdphys.io.record import load_trajectory
from herdphys.render._pygame import pygame
from herdphys.render.live import LiveWindow
from herdphys.render.options import RenderOptions
from herdphys.run import run_world
from tests.conftest import PAPER_WORLD


@pytest.fixture
def display():
    """SDL's video system (the dummy driver, from conftest), so that keys can be queued."""
    pygame.display.init()
    pygame.event.clear()
    yield
    pygame.display.quit()


def press(*keys: int) -> None:
    for key in keys:
        pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=key, unicode=""))


class FakeTime:
    """A clock that only moves when the window sleeps: playback speed without waiting."""

    def __init__(self) -> None:
        self.now = 0.0

    def clock(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds


def short_world(duration: int = 200):
    return load_world(PAPER_WORLD, [f"time.duration={duration}"])


def test_pause_step_step_quit_stops_the_run_two_rows_in_and_writes_its_folder(display, tmp_path):
    world = short_world()
    window = LiveWindow(world, RenderOptions(speed=1e6))
    press(pygame.K_SPACE, pygame.K_PERIOD, pygame.K_PERIOD, pygame.K_q)
    result = run_world(world, str(PAPER_WORLD), tmp_path / "run", observers=[window])
    window.close()
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["end_reason"] == "stopped" and metrics["complete"] is False
    every = world.output.record_every
    assert result.metrics["steps"] == 2 * every  # rows at steps 0, 10, 20: quit on the third
    assert list(load_trajectory(tmp_path / "run")["step"]) == [0, every, 2 * every]
    assert window.frames_drawn == 3


def test_quit_from_the_command_still_writes_the_run_folder(display, tmp_path):
    press(pygame.K_ESCAPE)
    code = main([str(PAPER_WORLD), "--out", str(tmp_path / "run"), "--quiet",
                 "--set", "time.duration=200"])
    assert code == 0
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["end_reason"] == "stopped"
    assert (tmp_path / "run" / "trajectory.npz").is_file()


def test_closing_the_window_is_quitting(display, tmp_path):
    world = short_world()
    window = LiveWindow(world, RenderOptions(speed=1e6))
    pygame.event.post(pygame.event.Event(pygame.QUIT))
    result = run_world(world, observers=[window])
    window.close()
    assert result.metrics["end_reason"] == "stopped"


def test_playback_keeps_to_the_speed_and_plus_minus_change_it(display):
    world = short_world(duration=400)
    for keys, speed in (((), 100.0), ((pygame.K_PLUS,), 200.0),
                        ((pygame.K_PLUS, pygame.K_PLUS, pygame.K_MINUS), 200.0),
                        ((pygame.K_MINUS,), 50.0)):
        fake = FakeTime()
        window = LiveWindow(world, RenderOptions(speed=100.0), clock=fake.clock,
                            sleep=fake.sleep)
        press(*keys)
        result = run_world(world, observers=[window])
        window.close()
        assert result.metrics["end_reason"] == "duration"
        assert window.speed == speed
        # 400 s of simulation at `speed` sim seconds per wall second (keys queued before the
        # run are read at its first row).
        assert fake.now == pytest.approx(400.0 / speed, abs=0.03)


def test_a_run_that_ends_by_itself_closes_without_waiting_under_the_dummy_driver(display):
    world = short_world(duration=50)
    window = LiveWindow(world, RenderOptions(speed=1e6))
    result = run_world(world, observers=[window])
    window.close()
    assert result.metrics["end_reason"] == "duration"
    assert not pygame.display.get_init()


def test_without_size_the_window_fits_the_desktop(display):
    width, height = pygame.display.get_desktop_sizes()[0]
    window = LiveWindow(short_world(), RenderOptions())
    w, h = window.screen.get_size()
    window.close()
    assert w <= max(0.9 * width, 16) and h <= max(0.9 * height, 16)
    assert w % 16 == 0 and h % 16 == 0

