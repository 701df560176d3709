"""What several test files share: a tiny PPO config, a Ctrl-C in the middle of training, and the
CLI in a process of its own with a wait on what it writes."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from stable_baselines3.common.callbacks import BaseCallback

ROOT = Path(__file__).resolve().parents[1]

TINY_PPO = """
algorithm: PPO
env_id: wheelchair_gym/DDMRTrack-v0
env_kwargs: {backend: analytic, episode_length: 2.0}
n_envs: 4
seeds: [0]
total_timesteps: 256
policy_kwargs: {net_arch: [16, 16]}
hyperparameters: {n_steps: 64, batch_size: 64, n_epochs: 1}
eval: {freq: 128, seeds: [100], env_kwargs: {episode_length: 1.0}}
checkpoint_freq: 256
"""
"""A PPO config that trains in a second or two on the analytic backend."""


class Interrupt(BaseCallback):
    """Raises KeyboardInterrupt once more than ``after`` env steps have passed (a Ctrl-C or a
    kill in the middle of a run)."""

    def __init__(self, after: int) -> None:
        super().__init__()
        self.after = after

    def _on_step(self) -> bool:
        if self.num_timesteps > self.after:
            raise KeyboardInterrupt("simulated Ctrl-C")
        return True


def start_cli(argv: list[str], **popen) -> subprocess.Popen:
    """``python -m wheelchair_gym.cli ARGV`` from the checkout, in a process of its own (its
    output on a pipe unless ``popen`` says otherwise)."""
    options = {"stdout": subprocess.PIPE, "stderr": subprocess.STDOUT, "text": True, **popen}
    return subprocess.Popen(
        [sys.executable, "-m", "wheelchair_gym.cli", *argv],
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        **options,
    )


def wait_for(proc: subprocess.Popen, ready: Callable[[], bool], timeout: float) -> None:
    """Return once ``ready()``; fail with the process's output if it ends first or ``timeout``
    seconds pass (a bound on a hang, not a measure of speed)."""
    deadline = time.monotonic() + timeout
    while not ready():
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            output = proc.communicate()[0] if proc.stdout else ""
            pytest.fail(f"the process ended or hung before it was ready: {output}")
        time.sleep(0.05)
