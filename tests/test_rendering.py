"""Rendering: a clear error instead of a killed process on a machine without a display, the real
frame rate for video wrappers, and ``wheelchair-gym render`` writing GIF and MP4."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest

import wheelchair_gym  # noqa: F401  (registers the ids)

REPO = Path(__file__).resolve().parents[1]


def test_human_render_without_a_display_raises_instead_of_killing_the_process():
    # gymnasium's check_env makes the env once per declared render mode, "human" included; on a
    # headless machine PyBullet's GUI connect used to end the interpreter (exit 1, no exception).
    probe = (
        "import gymnasium as gym, wheelchair_gym\n"
        "from gymnasium.utils.env_checker import check_env\n"
        "env = gym.make('wheelchair_gym/DDMRTrack-v0', episode_length=0.05)\n"
        "try:\n"
        "    check_env(env.unwrapped)\n"
        "except ValueError as exc:\n"
        "    print('ValueError:', exc)\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["PYTHONPATH"] = str(REPO)
    out = subprocess.run(
        [sys.executable, "-c", probe], env=env, capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert "ValueError: render_mode='human'" in out.stdout
    assert "no display" in out.stdout and "render_mode='rgb_array'" in out.stdout


def test_human_render_needs_pybullet_and_rgb_array_gives_the_plan_view():
    """``human`` shows PyBullet's GUI window (and ``render()`` returns None, as gymnasium has
    it); the analytic backend has no window, so it is refused there, and its ``rgb_array`` frame
    is the plan view."""
    with pytest.raises(ValueError, match="analytic backend has none: use render_mode='rgb_array'"):
        gym.make("wheelchair_gym/DDMRTrack-v0", backend="analytic", render_mode="human")
    env = gym.make("wheelchair_gym/DDMRTrack-v0", backend="analytic", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    env.close()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype.name == "uint8"


AGENT = REPO / "wheelchair_gym" / "agents" / "residual_ppo_stack_real.zip"


def _video_seconds(path: Path) -> tuple[int, float]:
    """(frames, seconds of playback) of an MP4 or GIF."""
    if path.suffix == ".gif":
        from PIL import Image

        with Image.open(path) as gif:
            durations = []
            for i in range(gif.n_frames):
                gif.seek(i)
                durations.append(gif.info["duration"])
        return len(durations), sum(durations) / 1000
    from moviepy import VideoFileClip

    with VideoFileClip(str(path)) as clip:
        return sum(1 for _ in clip.iter_frames()), clip.duration


@pytest.mark.parametrize("rate", [100.0, 50.0])
def test_render_fps_is_the_control_rate(rate):
    env = gym.make("wheelchair_gym/DDMRTrack-v0", backend="analytic", control_rate=rate)
    assert env.metadata["render_fps"] == rate
    env.close()


def test_record_video_plays_in_real_time(tmp_path):
    env = gym.make(
        "wheelchair_gym/DDMRTrack-v0",
        backend="analytic",
        render_mode="rgb_array",
        episode_length=0.4,
    )
    env = gym.wrappers.RecordVideo(env, str(tmp_path / "v"), episode_trigger=lambda _: True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample() * 0)
        done = terminated or truncated
    env.close()
    (video,) = (tmp_path / "v").glob("*.mp4")
    frames, seconds = _video_seconds(video)
    assert frames == 41 and seconds == pytest.approx(0.41, abs=0.02)  # 40 steps + the reset


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_render_cli_drives_an_sb3_agent(tmp_path, suffix, capsys):
    from wheelchair_gym.cli import main

    out = tmp_path / f"agent{suffix}"
    argv = ["render", "--controller", str(AGENT), "--backend", "analytic", "--seconds", "0.5"]
    assert main([*argv, "--fps", "10", "--out", str(out)]) == 0
    assert f"wrote {out}" in " ".join(capsys.readouterr().out.split())
    frames, seconds = _video_seconds(out)  # frames at t = 0, 0.1, ..., 0.5 s, 0.1 s each
    assert seconds == pytest.approx(0.6, abs=0.02)
    assert frames == 6 or suffix == ".gif"  # a GIF merges identical consecutive frames


def test_mp4_without_moviepy_is_a_clear_error_before_simulating(tmp_path, monkeypatch, capsys):
    from wheelchair_gym.cli import main

    monkeypatch.setitem(sys.modules, "moviepy", None)  # import moviepy raises ImportError
    out = tmp_path / "x.mp4"
    assert main(["render", "--controller", "2tsm", "--out", str(out)]) == 2
    text = " ".join(capsys.readouterr().out.split())
    assert "needs moviepy, the package's video extra" in text and not out.exists()
    assert main(["render", "--out", str(tmp_path / "x.avi")]) == 2
    assert "must name a .gif or .mp4 file" in capsys.readouterr().out
