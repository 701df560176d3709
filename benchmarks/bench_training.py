"""PPO training throughput, in env-steps per second, on each backend and on a trivial env.

The same PPO (stable-baselines3, ``MlpPolicy`` pi/vf [64, 64] tanh, ``n_steps`` 256 per env,
batch 512, 10 epochs, VecNormalize on observations and rewards, CPU, one torch thread) trains on
``wheelchair_gym/WheelchairTrackResidual-v0`` (the residual-PPO task) through:

- ``analytic``: :class:`wheelchair_gym.training.vec_env.TrackingSB3VecEnv`, 16 robots in one
  batched numpy call (the training setup of ``training/*.yaml``);
- ``pybullet``: SB3's ``DummyVecEnv`` of 2 PyBullet envs (100 Hz control, 1 kHz physics);
- ``trivial``: ``DummyVecEnv`` of 16 envs with the same spaces that do nothing (zero
  observation, zero reward, 2000-step episodes): the cost of PPO itself.

For each: ``env-only`` (``venv.step`` with fixed random actions, no learning) and ``ppo``
(``model.learn`` over whole rollouts, after one warm-up rollout) in env-steps/s; the share of
PPO's time spent in the env is estimated two ways: ``ppo / env-only`` (the env as fast inside PPO
as alone) and ``1 - ppo / ppo_trivial`` (all time beyond PPO's own cost on the trivial env: the
env as PPO's actions drive it). Timed with ``time.perf_counter`` on one core.

Run: ``.venv/bin/python benchmarks/bench_training.py``; writes ``benchmarks/results/training.json``.
"""

from _common import environment, limit_threads, pin_to_one_core, write_results

limit_threads()  # OMP_NUM_THREADS=1 etc.: must run before numpy is imported
CPUS = pin_to_one_core()

import time  # noqa: E402

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecNormalize  # noqa: E402

import wheelchair_gym  # noqa: E402, F401  (registers the ids)
from wheelchair_gym.training.vec_env import make_vec_env  # noqa: E402

ENV_ID = "wheelchair_gym/WheelchairTrackResidual-v0"
N_STEPS = 256
PPO_KWARGS = {
    "n_steps": N_STEPS,
    "batch_size": 512,
    "n_epochs": 10,
    "policy_kwargs": {"net_arch": {"pi": [64, 64], "vf": [64, 64]}, "activation_fn": torch.nn.Tanh},
}
CASES = {"analytic": 16, "pybullet": 2, "trivial": 16}
"""Case -> number of envs."""
ROLLOUTS = {"analytic": 4, "pybullet": 2, "trivial": 4}
"""Timed PPO rollouts (each n_envs x N_STEPS env steps) per case."""


class TrivialEnv(gym.Env):
    """The residual task's spaces; every step returns zeros; truncated after 2000 steps."""

    def __init__(self, observation_space, action_space) -> None:
        self.observation_space, self.action_space = observation_space, action_space
        self._zero = np.zeros(observation_space.shape, dtype=np.float32)
        self._t = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._t = 0
        return self._zero, {}

    def step(self, action):
        self._t += 1
        return self._zero, 0.0, False, self._t >= 2000, {}


def make_case(name: str) -> VecEnv:
    n = CASES[name]
    if name == "analytic":
        return make_vec_env(ENV_ID, n, {"backend": "analytic"}, seed=0)
    if name == "pybullet":
        return make_vec_env(ENV_ID, n, {"backend": "pybullet"}, seed=0)
    template = gym.make(ENV_ID, backend="analytic")
    obs_space, act_space = template.observation_space, template.action_space
    template.close()
    venv = DummyVecEnv([lambda: TrivialEnv(obs_space, act_space) for _ in range(n)])
    venv.seed(0)
    return venv


def env_only(venv: VecEnv, vector_steps: int) -> float:
    """env-steps/s of ``venv.step`` under fixed random actions, after as many warm-up steps
    (the first steps load the compiled loops from numba's cache)."""
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.1, 0.1, (vector_steps, venv.num_envs, 2)).astype(np.float32)
    venv.reset()
    for a in actions:
        venv.step(a)
    start = time.perf_counter()
    for a in actions:
        venv.step(a)
    return vector_steps * venv.num_envs / (time.perf_counter() - start)


def ppo_rate(venv: VecEnv, rollouts: int) -> float:
    """env-steps/s of ``PPO.learn`` over ``rollouts`` whole rollouts, after a warm-up one."""
    model = PPO("MlpPolicy", VecNormalize(venv), seed=0, device="cpu", **PPO_KWARGS)
    per_rollout = N_STEPS * venv.num_envs
    model.learn(per_rollout)
    start = time.perf_counter()
    model.learn(rollouts * per_rollout, reset_num_timesteps=False)
    return rollouts * per_rollout / (time.perf_counter() - start)


def main() -> None:
    torch.set_num_threads(1)
    results = {}
    for name in CASES:
        venv = make_case(name)
        env_rate = env_only(venv, N_STEPS)
        train_rate = ppo_rate(venv, ROLLOUTS[name])
        venv.close()
        results[name] = {
            "n_envs": CASES[name],
            "env_only_steps_per_s": env_rate,
            "ppo_steps_per_s": train_rate,
            "env_share_of_ppo_time": train_rate / env_rate,
        }
    trivial = results["trivial"]["ppo_steps_per_s"]
    for r in results.values():
        # the time per step beyond PPO's own (the trivial env's): the env as PPO drives it
        r["time_beyond_trivial"] = 1.0 - r["ppo_steps_per_s"] / trivial
    print(
        f"{'case':10} {'n_envs':>6} {'env-only/s':>11} {'PPO/s':>9} {'env share':>9} "
        f"{'vs trivial':>10} {'beyond trivial':>14}"
    )
    for name, r in results.items():
        r["ppo_vs_trivial"] = r["ppo_steps_per_s"] / trivial
        print(
            f"{name:10} {r['n_envs']:6d} {r['env_only_steps_per_s']:11.0f} "
            f"{r['ppo_steps_per_s']:9.0f} {r['env_share_of_ppo_time']:9.2f} "
            f"{r['ppo_vs_trivial']:10.2f} {r['time_beyond_trivial']:14.2f}"
        )
    path = write_results(
        "training",
        {
            "benchmark": "bench_training",
            "env_id": ENV_ID,
            "ppo": {**PPO_KWARGS, "policy_kwargs": "pi/vf [64, 64] tanh"},
            "rollouts_timed": ROLLOUTS,
            "results": results,
            "environment": environment(CPUS),
        },
    )
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
