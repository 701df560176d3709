"""The real plant's physics pinned by a recorded episode on both backends: a speed-up (compiled
loops, fewer PyBullet calls) must leave it unchanged.

The golden file was recorded by the numpy implementation of the drive and the casters before
they were compiled (``python tests/test_golden_real_plant.py`` writes it). The compiled loops
evaluate the same expressions in another order and with LLVM's ``exp``/``tanh``/``sqrt`` instead
of numpy's, so the records agree to rounding, not bit for bit: within 1e-9 of each signal's
largest magnitude over these 3 s (measured 1e-12 analytic, 1e-10 PyBullet; over 5 s the PyBullet
gap grows to 8e-10 as the casters' stick-slip amplifies the rounding).
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import wheelchair_gym  # noqa: F401  (registers the ids)
from wheelchair_gym.evaluation.rollout import rollout, zero_action

GOLDEN = Path(__file__).parent / "golden" / "real_plant_chair_3s.npz"
KEYS = ("pose", "velocity", "wheel_torque", "torque", "estimated_pose")
RELATIVE = 1e-9


def record(backend: str) -> dict[str, np.ndarray]:
    """The default real chair (every stage on, seed 0's draws), 2TSM driving, 3 s."""
    env = gym.make("wheelchair_gym/WheelchairTrackResidual-v0", backend=backend, episode_length=3.0)
    try:
        episode = rollout(env, zero_action(env), seed=0, keys=KEYS)
    finally:
        env.close()
    return {f"{backend}/{key}": np.asarray(episode.steps[key], float) for key in KEYS}


@pytest.mark.parametrize("backend", ["analytic", "pybullet"])
def test_the_real_plant_reproduces_its_golden_episode(backend):
    golden = np.load(GOLDEN)
    for key, value in record(backend).items():
        expected = golden[key]
        assert value.shape == expected.shape, key
        scale = np.abs(expected).max()
        np.testing.assert_allclose(value, expected, rtol=0, atol=RELATIVE * scale, err_msg=key)


if __name__ == "__main__" and "--write" in sys.argv:
    np.savez_compressed(GOLDEN, **record("analytic"), **record("pybullet"))
    print(f"wrote {GOLDEN}")
