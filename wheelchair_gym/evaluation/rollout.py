"""The one episode loop: reset an env with a seed, drive it with a policy until the episode ends,
and keep what its ``info`` reported. The evaluator, the thesis reproduction, the sim-to-sim
comparison and the GIF renderer all run episodes through :func:`rollout`."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

Policy = Callable[[np.ndarray], np.ndarray]
"""observation -> action."""


@dataclass(frozen=True, eq=False)
class Episode:
    """One episode: the reset ``info``, each recorded step ``info`` key stacked along axis 0
    (one row per control step, after the step), and how it ended."""

    reset_info: dict
    steps: dict[str, np.ndarray]
    terminated: bool
    truncated: bool

    @property
    def last(self) -> dict[str, np.ndarray]:
        """The last step's info values."""
        return {key: value[-1] for key, value in self.steps.items()}


def zero_action(env: gym.Env) -> Policy:
    """The policy that always acts 0: a built-in controller driving the env as its base
    controller (``action_mode="residual"``)."""
    zero = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    return lambda obs: zero


def rollout(
    env: gym.Env,
    policy: Policy,
    seed: int,
    keys: Sequence[str] | None = None,
    on_step: Callable[[int], None] | None = None,
) -> Episode:
    """Run one episode of ``policy`` in ``env`` from ``reset(seed=seed)``.

    :param keys: the step ``info`` keys to keep (default: all).
    :param on_step: called with the step number after the reset (0) and after each step (1, 2,
        ...), e.g. to render.
    """
    obs, reset_info = env.reset(seed=seed)
    rows: dict[str, list] = {}
    step = 0
    if on_step is not None:
        on_step(step)
    while True:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        step += 1
        for key in info if keys is None else keys:
            rows.setdefault(key, []).append(info[key])
        if on_step is not None:
            on_step(step)
        if terminated or truncated:
            break
    steps = {key: np.asarray(values) for key, values in rows.items()}
    return Episode(reset_info, steps, bool(terminated), bool(truncated))
