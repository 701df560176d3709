"""Rendering: a clear error instead of a killed process on a machine without a display, the real
frame rate for video wrappers, and ``wheelchair-gym render`` writing GIF and MP4."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym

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


def test_human_render_on_the_analytic_backend_needs_no_display(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    env = gym.make("wheelchair_gym/DDMRTrack-v0", backend="analytic", render_mode="human")
    env.close()
