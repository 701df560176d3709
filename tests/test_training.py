"""Training: configs, the SB3 VecEnv adapter, smoke training, resume, saved agents, evaluation."""

from __future__ import annotations

import argparse
import dataclasses
import json
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml
from gymnasium.vector import AutoresetMode
from rich.console import Console
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from support import Interrupt

import wheelchair_gym  # noqa: F401  (registers the ids)
from wheelchair_gym.envs.tracking_env import TrackingVectorEnv
from wheelchair_gym.evaluation.policies import make_actor, resolve_policy
from wheelchair_gym.evaluation.runner import check_policy, record_episode
from wheelchair_gym.evaluation.suites import Scenario
from wheelchair_gym.training import load_config, train
from wheelchair_gym.training.agents import publish_best
from wheelchair_gym.training.callbacks import EVAL_METRICS, best_key
from wheelchair_gym.training.cli import register_cli
from wheelchair_gym.training.config import parse_config
from wheelchair_gym.training.curves import plot_all, read_scalars, training_cost
from wheelchair_gym.training.trainer import make_model
from wheelchair_gym.training.vec_env import TrackingSB3VecEnv

CONFIGS = Path(__file__).resolve().parent.parent / "wheelchair_gym" / "configs"
SHIPPED = CONFIGS.parent / "agents"
WHEELCHAIR = {
    "robot": "power_wheelchair",
    "trajectory": "figure_eight",
    "trajectory_kwargs": {"size": 3.0, "speed": 0.8},
}


def small_config(tmp_path: Path, name: str, **changes) -> Path:
    """The shipped config ``name`` with one short evaluation at the end (1 s episodes) and
    ``changes`` merged in (dict values merged one level deep)."""
    data = yaml.safe_load((CONFIGS / f"{name}.yaml").read_text())
    data["eval"] = {"freq": 10**9, "seeds": [7, 8], "env_kwargs": {"episode_length": 1.0}}
    for key, value in changes.items():
        data[key] = {**data[key], **value} if isinstance(value, dict) else value
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


class Capture(BaseCallback):
    """Keeps the model and its VecNormalize when training ends."""

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        self.final = self.model


@pytest.fixture(scope="module")
def residual_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("residual")
    config = small_config(tmp, "residual_ppo", n_envs=8, hyperparameters={"n_steps": 128})
    capture = Capture()
    out = tmp / "runs" / "residual_ppo_s0"
    result = train(config, out, timesteps=2048, progress=False, extra_callbacks=[capture])
    return config, result, capture.final


# ------------------------------------------------------------------------------ configs


def test_shipped_configs_load():
    for name in ("ppo", "residual_ppo", "sac"):
        cfg = load_config(CONFIGS / f"{name}.yaml")
        assert cfg.total_timesteps > 0 and len(cfg.seeds) == 3
    assert load_config(CONFIGS / "residual_ppo.yaml").zero_init_action


BASE = {"algorithm": "PPO", "env_id": "wheelchair_gym/WheelchairTrack-v0", "total_timesteps": 10}


@pytest.mark.parametrize(
    ("changes", "named"),
    [
        ({"algorithm": "DQN"}, "algorithm"),
        ({"learning_rate": 0.1}, "learning_rate"),
        ({"env_id": None}, "env_id"),
        ({"env_id": "wheelchair_gym/Nope-v0"}, "env_id"),
        ({"env_kwargs": {"backend": "mujoco"}}, "backend"),
        ({"env_kwargs": {"gravity": 1.0}}, "gravity"),
        ({"hyperparameters": {"n_stepz": 8}}, "n_stepz"),
        ({"normalize": {"norm_obz": True}}, "norm_obz"),
        ({"eval": {"every": 5}}, "every"),
        ({"n_envs": 0}, "n_envs"),
        ({"total_timesteps": -1}, "total_timesteps"),
        ({"policy_kwargs": {"activation_fn": "sigmoid"}}, "activation_fn"),
    ],
)
def test_bad_config_names_the_key(tmp_path, changes, named):
    data = {**BASE, **changes}
    data = {k: v for k, v in data.items() if v is not None}
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=named):
        train(path, tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()  # refused before anything was built


def test_missing_config_file(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_config(tmp_path / "nope.yaml")


def test_overrides():
    cfg = parse_config(BASE).with_overrides(timesteps=77, seed=5)
    assert (cfg.total_timesteps, cfg.seed) == (77, 5)
    with pytest.raises(ValueError, match="timesteps"):
        parse_config(BASE).with_overrides(timesteps=0)


def test_cli_registers_train(tmp_path):
    parser = argparse.ArgumentParser()
    register_cli(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["train", "--config", str(tmp_path / "x.yaml"), "--out", "o"])
    assert (args.timesteps, args.seed) == (None, None)
    with pytest.raises(ValueError, match="does not exist"):
        args.func(args, Console())


# ------------------------------------------------------------------------------ vec env


def test_same_step_autoreset():
    vec = TrackingVectorEnv(
        2, autoreset_mode=AutoresetMode.SAME_STEP, episode_length=0.05, **WHEELCHAIR
    )
    first, _ = vec.reset(seed=3)
    zero = np.zeros((2, 2), dtype=np.float32)
    for _ in range(4):
        _, _, terminated, truncated, info = vec.step(zero)
        assert not info["_final_obs"].any()
    obs, _, terminated, truncated, info = vec.step(zero)
    assert truncated.all() and not terminated.any() and info["_final_obs"].all()
    assert not np.allclose(obs, info["final_obs"])
    np.testing.assert_allclose(obs[:, :4], first[:, :4])  # back at the start, on the path
    with pytest.raises(ValueError, match="autoreset_mode"):
        TrackingVectorEnv(1, autoreset_mode="sometimes")


def test_sb3_adapter_infos():
    venv = TrackingSB3VecEnv(3, episode_length=0.05, **WHEELCHAIR)
    venv.seed(0)
    venv.reset()
    for _ in range(5):
        obs, reward, done, infos = venv.step(np.zeros((3, 2), dtype=np.float32))
    assert done.all() and obs.shape == (3, 20) and reward.dtype == np.float32
    for info in infos:
        assert info["TimeLimit.truncated"] and info["episode"]["l"] == 5
        assert info["terminal_observation"].shape == (20,)


# ------------------------------------------------------------------------------ training


@pytest.mark.parametrize(
    ("name", "changes", "steps"),
    [
        ("ppo", {"n_envs": 8, "hyperparameters": {"n_steps": 128}}, 4096),
        ("sac", {"hyperparameters": {"batch_size": 64}}, 2000),
    ],
)
def test_config_smoke_trains(tmp_path, name, changes, steps):
    result = train(
        small_config(tmp_path, name, **changes), tmp_path, timesteps=steps, progress=False
    )
    assert result.num_timesteps >= steps and result.resumed_from is None
    meta = json.loads((tmp_path / "agent.json").read_text())
    assert meta["algorithm"] == name.upper() and meta["robot"] == "power_wheelchair"
    assert (tmp_path / "agent_vecnormalize.pkl").exists() and (tmp_path / "best/agent.zip").exists()
    tags = set(read_scalars(tmp_path))
    assert {f"eval/{k}" for k in (*EVAL_METRICS, "tipped")} <= tags
    assert any(t.startswith("train/") for t in tags)  # SB3's own scalars, in the same log


def test_residual_smoke_trains(residual_run):
    _, result, _ = residual_run
    assert result.num_timesteps == 2048
    assert set(result.history[-1]) >= {*EVAL_METRICS, "tipped", "path_lost", "num_timesteps"}
    meta = json.loads(result.agent.with_suffix(".json").read_text())
    assert meta["env_kwargs"]["action_mode"] == "residual"


def test_resume_after_kill(tmp_path):
    config = small_config(
        tmp_path,
        "residual_ppo",
        n_envs=8,
        hyperparameters={"n_steps": 64},
        checkpoint_freq=1024,
    )
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        train(config, out, timesteps=2048, progress=False, extra_callbacks=[Interrupt(1200)])
    assert json.loads((out / "checkpoints/latest.json").read_text())["num_timesteps"] == 1024
    assert not (out / "agent.zip").exists()
    result = train(config, out, timesteps=2048, progress=False)
    assert result.resumed_from == 1024 and result.num_timesteps == 2048
    assert json.loads((out / "agent.json").read_text())["num_timesteps"] == 2048
    again = train(config, out, timesteps=2048, progress=False)  # finished: nothing to do
    assert again.resumed_from == 2048 and again.num_timesteps == 2048


class KillSnapshot(Interrupt):
    """Interrupt that first copies ``eval_history.json`` as it is on disk at the kill (what a
    SIGKILL, which runs no ``finally``, would leave)."""

    def __init__(self, after: int, out: Path) -> None:
        super().__init__(after)
        self.out = out

    def _on_step(self) -> bool:
        if self.num_timesteps > self.after:
            history = self.out / "eval_history.json"
            self.on_disk = json.loads(history.read_text()) if history.exists() else None
        return super()._on_step()


class BarTotal(BaseCallback):
    """Records the total SB3's progress bar is sized to (``total_timesteps`` of ``learn`` less
    the steps already done)."""

    def _on_training_start(self) -> None:
        self.total = self.locals["total_timesteps"] - self.model.num_timesteps

    def _on_step(self) -> bool:
        return True


def _steps(out: Path) -> list[int]:
    return [h["num_timesteps"] for h in json.loads((out / "eval_history.json").read_text())]


def test_killed_run_keeps_its_evaluations_and_trains_further(tmp_path):
    config = small_config(
        tmp_path,
        "residual_ppo",
        n_envs=8,
        hyperparameters={"n_steps": 64},
        checkpoint_freq=1024,
        eval={"freq": 512},
    )
    out = tmp_path / "out"
    kill = KillSnapshot(1200, out)
    with pytest.raises(KeyboardInterrupt):
        train(config, out, timesteps=2048, progress=False, extra_callbacks=[kill])
    assert [h["num_timesteps"] for h in kill.on_disk] == [0, 512, 1024]
    (out / "eval_history.json").write_text(json.dumps(kill.on_disk))  # as SIGKILL left it
    train(config, out, timesteps=2048, progress=False)
    assert _steps(out) == [0, 512, 1024, 1536, 2048]
    more = train(config, out, timesteps=3072, progress=False)  # a finished run, trained further
    assert (more.resumed_from, more.num_timesteps) == (2048, 3072)
    assert json.loads((out / "agent.json").read_text())["num_timesteps"] == 3072
    assert _steps(out) == [0, 512, 1024, 1536, 2048, 2560, 3072]
    with pytest.raises(ValueError, match=r"another seed \(0 there, 5 now\)"):
        train(config, out, timesteps=3072, seed=5, progress=False)
    other = small_config(tmp_path, "residual_ppo", n_envs=4, hyperparameters={"n_steps": 64})
    with pytest.raises(ValueError, match="another n_envs, eval, checkpoint_freq"):
        train(other, out, timesteps=3072, progress=False)


@pytest.mark.parametrize(("name", "asked", "runs"), [("ppo", 1500, 2048), ("sac", 1001, 1004)])
def test_progress_bar_total_is_what_runs(tmp_path, name, asked, runs):
    changes = {"n_envs": 8, "hyperparameters": {"n_steps": 128}} if name == "ppo" else {}
    bar = BarTotal()
    result = train(
        small_config(tmp_path, name, **changes),
        tmp_path / "out",
        timesteps=asked,
        progress=False,
        extra_callbacks=[bar],
    )
    assert bar.total == result.num_timesteps == runs and result.requested == asked


def test_reloaded_agent_acts_identically(residual_run):
    config, result, model = residual_run
    cfg = load_config(config)
    env = gym.make(cfg.env_id, **cfg.eval_env_kwargs)
    act = make_actor(resolve_policy(str(result.agent)), env)
    normalizer = model.get_vec_normalize_env()
    obs, _ = env.reset(seed=1)
    for _ in range(50):
        live, _ = model.predict(normalizer.normalize_obs(obs), deterministic=True)
        loaded = act(obs)
        np.testing.assert_array_equal(live, loaded)
        obs, *_ = env.step(loaded)
    env.close()


def test_eval_callback_equals_evaluator(residual_run):
    config, result, _ = residual_run
    cfg = load_config(config)
    env = gym.make(cfg.env_id, **cfg.eval_env_kwargs)
    act = make_actor(resolve_policy(str(result.agent)), env)
    metrics = [record_episode(env, act, s, "agent", "eval")[0].metrics for s in cfg.eval.seeds]
    env.close()
    logged = result.history[-1]
    assert logged["num_timesteps"] == result.num_timesteps
    for key in EVAL_METRICS:
        assert logged[key] == pytest.approx(np.mean([m[key] for m in metrics]), rel=1e-12)
    assert logged["tipped"] == np.mean([m["tipped"] for m in metrics])


@pytest.mark.parametrize("name", ["residual_ppo", "sac"])
def test_zero_residual_is_2tsm(tmp_path, name):
    cfg = load_config(CONFIGS / f"{name}.yaml").with_overrides(seed=4)
    normalizer, model, state = make_model(cfg, cfg.seed, tmp_path)
    assert state is None
    env = gym.make(cfg.env_id, **{**cfg.train_env_kwargs, "plant": "ideal"})
    obs, _ = env.reset(seed=2)
    for _ in range(100):
        action, _ = model.predict(normalizer.normalize_obs(obs), deterministic=True)
        obs, _, _, _, info = env.step(action)
        np.testing.assert_allclose(info["torque"], info["base_torque"], rtol=0, atol=1e-12)
    noisy = np.array([model.predict(normalizer.normalize_obs(obs))[0] for _ in range(200)])
    assert np.abs(noisy).max() < 0.3 and 0.02 < noisy.std() < 0.08  # log_std_init -3: std 0.05
    env.close()
    normalizer.close()


def test_agent_in_other_spaces_fails_clearly(residual_run, tmp_path):
    _, result, _ = residual_run
    bare = tmp_path / "no_sidecar.zip"  # without its JSON the agent is driven in torque mode
    shutil.copy(result.agent, bare)
    spec = resolve_policy(str(bare))
    scenario = Scenario("wc", "wheelchair_gym/WheelchairTrack-v0", {"payload": {"mass": 75.0}})
    with pytest.raises(ValueError, match=r"observation space Box.*\(22,\).*vs env Box.*\(20,\)"):
        check_policy(scenario, spec)
    torque = dataclasses.replace(spec, env_kwargs={"action_mode": "torque"})
    with pytest.raises(ValueError, match="does not fit"):
        check_policy(scenario, torque)


def test_an_agent_is_checked_against_a_scenario_with_terrain_and_slopes(residual_run):
    _, result, _ = residual_run
    spec = resolve_policy(str(result.agent))
    kerb = {"type": "bump", "x": 2.3, "height": 0.05, "depth": 2.0, "bevel": 0.1}
    env = {"payload": {"mass": 75.0}, "slope": 0.0831, "terrain": [kerb]}
    scenario = Scenario("kerb", "wheelchair_gym/WheelchairTrackResidual-v0", env)
    assert check_policy(scenario, spec) is None  # the agent fits; terrain is no reason to refuse
    torque = dataclasses.replace(spec, env_kwargs={"action_mode": "torque"})
    with pytest.raises(ValueError, match="does not fit"):  # and the check still checks there
        check_policy(scenario, torque)


def test_agent_needs_its_vecnormalize_statistics(residual_run, tmp_path):
    _, result, _ = residual_run
    agent = tmp_path / "agent.zip"
    shutil.copy(result.agent, agent)
    shutil.copy(result.agent.with_suffix(".json"), tmp_path / "agent.json")
    assert json.loads((tmp_path / "agent.json").read_text())["vecnormalize"] is True
    spec = resolve_policy(str(agent))
    scenario = Scenario("wc", "wheelchair_gym/WheelchairTrack-v0", {"payload": {"mass": 75.0}})
    stats = tmp_path / "agent_vecnormalize.pkl"
    with pytest.raises(ValueError, match=rf"{stats} is missing; copy"):
        check_policy(scenario, spec)
    stats.write_bytes(b"not a pickle")
    with pytest.raises(ValueError, match=rf"{stats}: not the VecNormalize.*UnpicklingError"):
        check_policy(scenario, spec)
    shutil.copy(SHIPPED / "ppo_real_vecnormalize.pkl", stats)  # a velocity agent's: 20 observations
    with pytest.raises(ValueError, match=r"AssertionError.*\(20,\) != \(22,\)"):
        check_policy(scenario, spec)
    shutil.copy(result.agent.with_name("agent_vecnormalize.pkl"), stats)
    check_policy(scenario, spec)


def test_residual_run_starts_with_a_step_0_evaluation(residual_run):
    _, result, _ = residual_run
    assert [h["num_timesteps"] for h in result.history] == [0, 2048]


def test_curves_and_publish(residual_run, tmp_path):
    _, result, _ = residual_run
    runs = result.agent.parent.parent
    (png,) = plot_all(runs, tmp_path / "curves")
    assert png.name == "residual_ppo.png" and png.read_bytes()[:4] == b"\x89PNG"
    history = json.loads((runs / "residual_ppo_s0" / "eval_history.json").read_text())
    cost = training_cost(runs / "residual_ppo_s0")
    assert cost["level"] == pytest.approx(history[0]["rmse_pos"], rel=1e-6)  # float32 in tb
    assert cost["steps"] == history[-1]["num_timesteps"] and cost["seconds"] > 0
    assert training_cost(runs / "residual_ppo_s0", level=0.0)["steps_to_level"] is None
    easy = training_cost(runs / "residual_ppo_s0", level=10.0)
    assert easy["steps_to_level"] == history[1]["num_timesteps"]
    assert 0 < easy["seconds_to_level"] <= cost["seconds"]
    index = (tmp_path / "curves" / "README.md").read_text()
    assert "| residual_ppo | 0 | " in index and "env steps to it" in index
    (agent,) = publish_best(runs, tmp_path / "agents")
    meta = json.loads(agent.with_suffix(".json").read_text())
    assert meta["run"] == "residual_ppo_s0" and meta["seeds_trained"] == [0]
    assert (tmp_path / "agents/residual_ppo_vecnormalize.pkl").exists()
    assert resolve_policy(str(agent)).env_kwargs["action_mode"] == "residual"


def test_same_seed_same_agent(tmp_path):
    config = small_config(tmp_path, "ppo", n_envs=4, hyperparameters={"n_steps": 128})
    params = []
    for run in ("a", "b"):
        train(config, tmp_path / run, timesteps=512, seed=3, progress=False)
        model = PPO.load(tmp_path / run / "agent.zip", device="cpu")
        params.append(model.policy.state_dict())
    for key, value in params[0].items():
        assert torch.equal(value, params[1][key]), key


def test_the_best_model_is_one_that_kept_the_path_before_one_with_a_small_rmse_over_a_short_run():
    lost_early = {"tipped": 0.0, "path_lost": 1.0, "rmse_pos": 0.2}  # cut short at 0.5 m
    completed = {"tipped": 0.0, "path_lost": 0.0, "rmse_pos": 0.3}
    assert best_key(completed) < best_key(lost_early)
    assert best_key({"tipped": 0.0, "rmse_pos": 0.3}) == best_key(completed)  # older histories
    assert best_key({**lost_early, "tipped": 0.0}) < best_key({**completed, "tipped": 1 / 3})
