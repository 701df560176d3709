"""The ideal plant's episode pinned on both backends: the compiled loops of the speed-up keep
numpy's arithmetic, so the record is the one the numpy implementation gave.

The golden file was recorded by the package before its task core was compiled (git `3cc4fa4`;
``python tests/test_golden_ideal_plant.py --write`` writes it). On the machine that recorded it
the records are equal bit for bit (measured); the tolerance, 1e-12 of each signal's largest
magnitude, leaves room for another CPU on which numpy dispatches other SIMD kernels for
``tanh``, ``exp`` and ``arctan2`` (their last bit differs; docs/equations.md §4).
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import wheelchair_gym  # noqa: F401  (registers the ids)
from wheelchair_gym.evaluation.rollout import rollout, zero_action

GOLDEN = Path(__file__).parent / "golden" / "ideal_plant_chair_3s.npz"
KEYS = ("pose", "velocity", "torque", "stability_margin", "reward_tracking")
RELATIVE = 1e-12


def record(backend: str) -> dict[str, np.ndarray]:
    """The ideal chair on the env's defaults, seed 0, 2TSM driving, 3 s."""
    env = gym.make(
        "wheelchair_gym/WheelchairTrackResidual-v0",
        backend=backend,
        plant="ideal",
        episode_length=3.0,
    )
    try:
        episode = rollout(env, zero_action(env), seed=0, keys=KEYS)
    finally:
        env.close()
    return {f"{backend}/{key}": np.asarray(episode.steps[key], float) for key in KEYS}


@pytest.mark.parametrize("backend", ["analytic", "pybullet"])
def test_the_ideal_plant_reproduces_its_golden_episode(backend):
    golden = np.load(GOLDEN)
    for key, value in record(backend).items():
        expected = golden[key]
        assert value.shape == expected.shape, key
        scale = np.abs(expected).max()
        np.testing.assert_allclose(value, expected, rtol=0, atol=RELATIVE * scale, err_msg=key)


if __name__ == "__main__" and "--write" in sys.argv:
    np.savez_compressed(GOLDEN, **record("analytic"), **record("pybullet"))
    print(f"wrote {GOLDEN}")
