"""Animated GIFs of a controller driving a registered env (headless)."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
from PIL import Image

from wheelchair_gym.evaluation.rollout import rollout, zero_action
from wheelchair_gym.io import save_atomic


def record_gif(
    env_id: str,
    out: Path,
    *,
    controller: str = "2tsm",
    backend: str = "pybullet",
    seconds: float = 10.0,
    fps: float = 10.0,
    seed: int = 0,
) -> Path:
    """Run ``controller`` (as the env's base controller, zero residual) for ``seconds`` and
    write every ``1/fps`` s of the ``rgb_array`` render to the GIF ``out`` (atomically)."""
    if not (np.isfinite(seconds) and seconds > 0):
        raise ValueError(f"seconds must be > 0, got {seconds}")
    if not (np.isfinite(fps) and 0 < fps <= 50):
        raise ValueError(f"fps must be in (0, 50], got {fps}")
    out = Path(out)
    if out.suffix.lower() != ".gif":
        raise ValueError(f"out must name a .gif file, got {out}")
    env = gym.make(
        env_id,
        backend=backend,
        action_mode="residual",
        base_controller=controller,
        render_mode="rgb_array",
        episode_length=seconds,
    )
    every = max(1, int(round(env.unwrapped.config.control_rate / fps)))
    frames = []

    def capture(step: int) -> None:
        if step % every == 0:
            frames.append(env.render())

    try:
        rollout(env, zero_action(env), seed, keys=(), on_step=capture)
    finally:
        env.close()
    images = [Image.fromarray(f) for f in frames]
    return save_atomic(
        out,
        lambda tmp: images[0].save(
            tmp, save_all=True, append_images=images[1:], duration=1000 / fps, loop=0
        ),
    )
