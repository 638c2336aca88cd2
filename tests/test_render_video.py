"""Videos and frames of runs: what files come out, their size and length, and that a saved run
renders to exactly the frames the running simulation drew."""

from __future__ import annotations

from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image

from tests.conftest import PAPER_WORLD, as_at_a_terminal, let_it_work, run_cli, wait_for

SHORT = ("--set", "time.duration=200")
# 200 s at 20 sim s per video second and 10 fps: a frame every 2 s, t = 0, 2, ..., 200.
TIMING = ("--fps", "10", "--speed", "20")
FRAMES = 101
SMALL = ("--size", "480")  # 480x320 for the paper map: quick to encode and compare


def frames_in(folder: Path) -> list[Path]:
    return sorted(folder.glob("frame_*.png"))


def pixels(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One short run of the paper world with an MP4 and PNG frames drawn while it ran."""
    base = tmp_path_factory.mktemp("recorded")
    done = run_cli(PAPER_WORLD, "--headless", "--quiet", "--out", base / "run", *SHORT,
                   "--video", base / "run.mp4", "--frames", base / "live", *TIMING, *SMALL)
    assert done.returncode == 0, done.stderr
    return base


def test_an_mp4_holds_one_frame_per_frame_time_at_the_asked_size(recorded):
    count, seconds = imageio_ffmpeg.count_frames_and_secs(str(recorded / "run.mp4"))
    reader = imageio_ffmpeg.read_frames(str(recorded / "run.mp4"))
    meta = next(reader)
    reader.close()
    assert count == FRAMES
    assert seconds == pytest.approx(FRAMES / 10, abs=0.15)
    assert tuple(meta["size"]) == (480, 320)


def test_png_frames_are_written_and_change_as_the_herd_moves(recorded):
    frames = frames_in(recorded / "live")
    assert len(frames) == FRAMES
    first, middle, last = (pixels(frames[i]) for i in (0, FRAMES // 2, -1))
    assert first.shape == (320, 480, 3)
    assert (first != middle).any(axis=2).sum() > 100
    assert (middle != last).any(axis=2).sum() > 100


def test_rendering_the_saved_run_gives_the_same_frames_bit_for_bit(recorded):
    out = recorded / "again"
    done = run_cli("render", recorded / "run", "--frames", out, *TIMING, *SMALL, "--quiet")
    assert done.returncode == 0, done.stderr
    live, saved = frames_in(recorded / "live"), frames_in(out)
    assert [p.name for p in saved] == [p.name for p in live]
    for a, b in zip(live, saved, strict=True):
        assert a.read_bytes() == b.read_bytes(), f"{a.name} differs"


def test_a_gif_has_the_expected_frames_and_its_smaller_default_size(tmp_path, recorded):
    gif = tmp_path / "run.gif"
    done = run_cli("render", recorded / "run", "--video", gif, "--frames", tmp_path / "f",
                   *TIMING)
    assert done.returncode == 0, done.stderr
    assert f"{FRAMES} frames, 640x432, 10 fps" in done.stdout
    pngs = frames_in(tmp_path / "f")
    with Image.open(gif) as im:
        assert im.n_frames == FRAMES
        assert im.size == (640, 432)
        assert im.info["loop"] == 0
        # Each GIF frame stores only what changed; put together, it is the picture again,
        # up to the 256-colour palette.
        for k in (1, FRAMES // 2, FRAMES - 1):
            im.seek(k)
            shown = np.asarray(im.convert("RGB")).astype(int)
            drawn = pixels(pngs[k]).astype(int)
            assert np.abs(shown - drawn).mean() < 2.0, f"GIF frame {k}"


def test_frame_sizes_are_kept_to_multiples_of_16(tmp_path, recorded):
    done = run_cli("render", recorded / "run", "--frames", tmp_path / "f", "--size", "1000x700",
                   "--fps", "1", "--speed", "100", "--quiet")
    assert done.returncode == 0, done.stderr
    frames = frames_in(tmp_path / "f")
    assert len(frames) == 3  # t = 0, 100, 200
    assert pixels(frames[0]).shape == (704, 1008, 3)

    done = run_cli("render", recorded / "run", "--frames", tmp_path / "g", "--size", "500",
                   "--fps", "1", "--speed", "200", "--quiet")
    assert done.returncode == 0, done.stderr
    height, width, _ = pixels(frames_in(tmp_path / "g")[0]).shape
    assert (width, height) == (496, 336)


def test_a_slow_playback_interpolates_between_recorded_rows(tmp_path, recorded):
    # Rows are 10 s apart; at 5 sim s per video second and 10 fps a frame is 0.5 s of sim
    # time, so 19 frames fall between two rows, and the cows move in each of them.
    done = run_cli("render", recorded / "run", "--frames", tmp_path / "f", "--fps", "10",
                   "--speed", "5", "--size", "320", "--quiet")
    assert done.returncode == 0, done.stderr
    frames = frames_in(tmp_path / "f")
    assert len(frames) == 401
    a, b = pixels(frames[201]), pixels(frames[202])  # t = 100.5 s, 101 s: between rows
    assert (a != b).any()


def test_unsupported_video_formats_are_refused_before_simulating(tmp_path):
    done = run_cli(PAPER_WORLD, "--headless", "--out", tmp_path / "run", *SHORT,
                   "--video", tmp_path / "run.avi")
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and ".mp4 or .gif" in done.stderr
    assert not (tmp_path / "run").exists()


def test_an_existing_video_is_replaced_only_with_force(tmp_path, recorded):
    video = tmp_path / "v.mp4"
    video.write_bytes(b"keep me")
    done = run_cli("render", recorded / "run", "--video", video, *TIMING)
    assert done.returncode == 2 and "--force" in done.stderr
    assert video.read_bytes() == b"keep me"
    done = run_cli("render", recorded / "run", "--video", video, *TIMING, *SMALL, "--force",
                   "--quiet")
    assert done.returncode == 0, done.stderr
    assert imageio_ffmpeg.count_frames_and_secs(str(video))[0] == FRAMES
    assert not list(tmp_path.glob(".*partial*")), "no temporary file is left behind"


def test_render_needs_a_run_folder(tmp_path):
    done = run_cli("render", tmp_path)
    assert done.returncode == 2
    assert "not a run folder" in done.stderr and "Traceback" not in done.stderr


def test_render_without_outputs_writes_the_video_into_the_run_folder(tmp_path, recorded):
    run = tmp_path / "run"
    run.mkdir()
    for name in ("world.yaml", "trajectory.npz"):
        (run / name).write_bytes((recorded / "run" / name).read_bytes())
    done = run_cli("render", run, "--fps", "5", "--speed", "200", "--quiet")
    assert done.returncode == 0, done.stderr
    assert imageio_ffmpeg.count_frames_and_secs(str(run / "video.mp4"))[0] == 6


def test_ctrl_c_during_a_run_still_finishes_the_video_with_the_last_recorded_row(tmp_path):
    """A real Ctrl-C goes to the whole foreground process group: herdphys and its encoder."""
    import os
    import signal
    import subprocess
    import sys

    from herdphys.io.record import load_trajectory
    from herdphys.render.timeline import frame_count

    out, video = tmp_path / "run", tmp_path / "run.mp4"
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "herdphys", str(PAPER_WORLD), "--headless", "--quiet",
         "--out", str(out), "--set", "goal=null", "--set", "time.duration=20000000",
         "--video", str(video), "--size", "320", "--fps", "30", "--speed", "3000"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        start_new_session=True, preexec_fn=as_at_a_terminal)
    wait_for(lambda: bool(list(tmp_path.glob(".run.partial-*.mp4"))), proc)
    let_it_work(proc, 1.0)   # well past the first frames, however busy the machine is
    os.killpg(proc.pid, signal.SIGINT)
    _, stderr = proc.communicate()
    assert proc.returncode == 130, stderr
    t = load_trajectory(out)["t"]
    count, _ = imageio_ffmpeg.count_frames_and_secs(str(video))
    assert count == frame_count(float(t[0]), float(t[-1]), 30, 3000) > 10
    assert not list(tmp_path.glob(".*partial*"))


def test_a_failing_encoder_lets_the_run_finish_and_leaves_no_video(tmp_path):
    from herdphys.io.loading import load_world
    from herdphys.render.movie import Movie
    from herdphys.render.options import RenderOptions
    from herdphys.run import run_world
    from herdphys.schema.errors import HerdphysError

    world = load_world(PAPER_WORLD, ["time.duration=100"])
    movie = Movie(world, tmp_path / "run.mp4", None, RenderOptions(size=(320, None)))
    sink = movie.sinks[0]
    real_write = sink.write
    calls = []

    def write(surface):
        calls.append(1)
        if len(calls) == 5:  # of 11 frames
            raise OSError(28, "No space left on device")
        real_write(surface)

    sink.write = write  # type: ignore[method-assign]
    result = run_world(world, out=tmp_path / "run", observers=[movie])
    assert result.metrics["complete"] and (tmp_path / "run" / "metrics.json").is_file()
    with pytest.raises(HerdphysError, match="No space left on device"):
        movie.close()
    assert not (tmp_path / "run.mp4").exists()
    assert not list(tmp_path.glob(".*partial*"))


def test_render_can_keep_to_a_part_of_the_run(tmp_path, recorded):
    done = run_cli("render", recorded / "run", "--frames", tmp_path / "f", "--fps", "1",
                   "--speed", "20", "--start", "50", "--end", "115", "--size", "320")
    assert done.returncode == 0, done.stderr
    assert len(frames_in(tmp_path / "f")) == 5  # t = 50, 70, 90, 110, 115
    done = run_cli("render", recorded / "run", "--start", "80", "--end", "40")
    assert done.returncode == 2 and "--end 40: must not be before --start 80" in done.stderr


def test_the_same_start_and_end_render_the_one_frame_at_that_time(tmp_path, recorded):
    done = run_cli("render", recorded / "run", "--frames", tmp_path / "f", *TIMING, *SMALL,
                   "--start", "100", "--end", "100")
    assert done.returncode == 0, done.stderr
    assert "1 frame," in done.stdout
    (only,) = frames_in(tmp_path / "f")
    assert (pixels(only) == pixels(frames_in(recorded / "live")[50])).all()  # t = 100


def test_every_k_keeps_every_kth_frame_and_the_last_numbered_on(tmp_path, recorded):
    done = run_cli("render", recorded / "run", "--frames", tmp_path / "f", *TIMING, *SMALL,
                   "--every", "30")
    assert done.returncode == 0, done.stderr
    kept = frames_in(tmp_path / "f")
    assert [p.name for p in kept] == [f"frame_{i:06d}.png" for i in range(5)]
    every = frames_in(recorded / "live")
    for frame, i in zip(kept, [0, 30, 60, 90, FRAMES - 1], strict=True):
        assert (pixels(frame) == pixels(every[i])).all()
    assert "5 of 101 frames: one in 30 and the last" in done.stdout


def test_every_needs_frames_and_a_whole_number(tmp_path, recorded):
    done = run_cli("render", recorded / "run", "--video", tmp_path / "v.mp4", "--every", "3")
    assert done.returncode == 2 and "--every 3" in done.stderr and "--frames" in done.stderr
    done = run_cli("render", recorded / "run", "--frames", tmp_path / "f", "--every", "0")
    assert done.returncode == 2 and "--every" in done.stderr
