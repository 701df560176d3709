"""PPO training throughput, in env-steps per second, on each backend and on a trivial env, for
two recipes.

The same PPO (stable-baselines3, ``MlpPolicy`` pi/vf [64, 64] tanh, VecNormalize on
observations and rewards, CPU, one torch thread) trains on
``wheelchair_gym/WheelchairTrackResidual-v0`` (the residual-PPO task) with two recipes:

- ``shipped``: ``n_steps`` 256 per env, batch 512, 10 epochs (the shape of ``configs/*.yaml``);
- ``large``: 1024 envs, ``n_steps`` 16, batch 8192, 4 epochs (large-batch PPO: the same
  16,384 steps a rollout, a tenth of the gradient steps per sample).

The cases: ``analytic`` (:class:`wheelchair_gym.training.vec_env.TrackingSB3VecEnv`, the robots
in one batched numpy call), ``pybullet`` (SB3's ``DummyVecEnv`` of 2 PyBullet envs, 100 Hz
control, 1 kHz physics; shipped recipe only) and ``trivial`` (envs with the same spaces that do
nothing: zero observation, zero reward; the cost of PPO itself, the ceiling of each recipe:
a ``DummyVecEnv`` of 16 for ``shipped``, one batched VecEnv of 1024 for ``large``, since 1024
Python envs would time Python's loop instead of PPO).

For each: ``env-only`` (``venv.step`` with fixed random actions, no learning) and ``ppo``
(``model.learn`` over whole rollouts, after one warm-up rollout) in env-steps/s; the share of
PPO's time spent in the env is estimated two ways: ``ppo / env-only`` (the env as fast inside PPO
as alone) and ``1 - ppo / ppo_trivial`` with the trivial env of the same recipe (all time beyond
PPO's own cost: the env as PPO's actions drive it). Timed with ``time.perf_counter`` on one core.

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
POLICY = {"net_arch": {"pi": [64, 64], "vf": [64, 64]}, "activation_fn": torch.nn.Tanh}
RECIPES = {
    "shipped": {"n_steps": 256, "batch_size": 512, "n_epochs": 10},
    "large": {"n_steps": 16, "batch_size": 8192, "n_epochs": 4},
}
"""Recipe -> PPO's rollout and update shape."""
CASES = {  # case -> (env, recipe, number of envs, timed rollouts)
    "analytic": ("analytic", "shipped", 16, 4),
    "pybullet": ("pybullet", "shipped", 2, 2),
    "trivial": ("trivial", "shipped", 16, 4),
    "analytic-large": ("analytic", "large", 1024, 4),
    "trivial-large": ("trivial-batched", "large", 1024, 4),
}


class TrivialVecEnv(VecEnv):
    """``n`` do-nothing envs stepped as one batch: zero observations and rewards, never done."""

    def __init__(self, n: int, observation_space, action_space) -> None:
        super().__init__(n, observation_space, action_space)
        self._obs = np.zeros((n, *observation_space.shape), dtype=np.float32)
        self._reward = np.zeros(n, dtype=np.float32)
        self._done = np.zeros(n, dtype=bool)
        self._infos = [{} for _ in range(n)]

    def reset(self):
        return self._obs

    def step_async(self, actions) -> None:
        pass

    def step_wait(self):
        return self._obs, self._reward, self._done, self._infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name, indices=None):
        return [None] * self.num_envs

    def set_attr(self, attr_name, value, indices=None) -> None:
        pass

    def env_method(self, method_name, *args, indices=None, **kwargs):
        return [None] * self.num_envs

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * self.num_envs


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


def make_case(kind: str, n: int) -> VecEnv:
    if kind in ("analytic", "pybullet"):
        return make_vec_env(ENV_ID, n, {"backend": kind}, seed=0)
    template = gym.make(ENV_ID, backend="analytic")
    obs_space, act_space = template.observation_space, template.action_space
    template.close()
    if kind == "trivial-batched":
        return TrivialVecEnv(n, obs_space, act_space)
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


def ppo_rate(venv: VecEnv, recipe: dict, rollouts: int) -> float:
    """env-steps/s of ``PPO.learn`` over ``rollouts`` whole rollouts, after a warm-up one."""
    model = PPO(
        "MlpPolicy", VecNormalize(venv), seed=0, device="cpu", policy_kwargs=POLICY, **recipe
    )
    per_rollout = recipe["n_steps"] * venv.num_envs
    model.learn(per_rollout)
    start = time.perf_counter()
    model.learn(rollouts * per_rollout, reset_num_timesteps=False)
    return rollouts * per_rollout / (time.perf_counter() - start)


def main() -> None:
    torch.set_num_threads(1)
    results = {}
    for name, (kind, recipe, n, rollouts) in CASES.items():
        venv = make_case(kind, n)
        env_rate = env_only(venv, 256)
        train_rate = ppo_rate(venv, RECIPES[recipe], rollouts)
        venv.close()
        results[name] = {
            "env": kind,
            "recipe": recipe,
            "n_envs": n,
            "env_only_steps_per_s": env_rate,
            "ppo_steps_per_s": train_rate,
            "env_share_of_ppo_time": train_rate / env_rate,
        }
    ceiling = {r["recipe"]: r["ppo_steps_per_s"] for r in results.values() if "trivial" in r["env"]}
    print(
        f"{'case':15} {'recipe':8} {'n_envs':>6} {'env-only/s':>11} {'PPO/s':>9} "
        f"{'env share':>9} {'vs trivial':>10} {'beyond trivial':>14}"
    )
    for name, r in results.items():
        # the time per step beyond PPO's own (the same recipe's trivial env): the env as PPO
        # drives it
        r["ppo_vs_trivial"] = r["ppo_steps_per_s"] / ceiling[r["recipe"]]
        r["time_beyond_trivial"] = 1.0 - r["ppo_vs_trivial"]
        print(
            f"{name:15} {r['recipe']:8} {r['n_envs']:6d} {r['env_only_steps_per_s']:11.0f} "
            f"{r['ppo_steps_per_s']:9.0f} {r['env_share_of_ppo_time']:9.2f} "
            f"{r['ppo_vs_trivial']:10.2f} {r['time_beyond_trivial']:14.2f}"
        )
    path = write_results(
        "training",
        {
            "benchmark": "bench_training",
            "env_id": ENV_ID,
            "ppo": {"recipes": RECIPES, "policy_kwargs": "pi/vf [64, 64] tanh"},
            "cases": {
                k: dict(zip(("env", "recipe", "n_envs", "rollouts_timed"), v, strict=True))
                for k, v in CASES.items()
            },
            "results": results,
            "environment": environment(CPUS),
        },
    )
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
