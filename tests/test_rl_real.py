"""RL on the real plant: what the agent sees (the estimate, never the true state) and a zeroed
residual agent driving exactly as its base controller (docs/architecture.md §1)."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import wheelchair_gym  # noqa: F401  (registers the ids)
from wheelchair_gym.training import load_config
from wheelchair_gym.training.trainer import make_model

CONFIGS = Path(__file__).resolve().parent.parent / "wheelchair_gym" / "configs"
RESIDUAL = "wheelchair_gym/WheelchairTrackResidual-v0"


def _twin_rollouts(plant_kwargs: dict, steps: int = 60, perturb_at: int = 20):
    """Two identical envs under zero actions; at ``perturb_at`` the true pose of the second is
    moved (0.3 m, -0.2 m, 0.5 rad) in the backend, the wheel angles and the estimate held.
    Returns both observation sequences and both true poses."""
    envs = [gym.make(RESIDUAL, backend="analytic", **plant_kwargs) for _ in range(2)]
    runs = []
    for k, env in enumerate(envs):
        obs, _ = env.reset(seed=5)
        observations, poses = [obs], []
        for i in range(steps):
            if k == 1 and i == perturb_at:
                env.unwrapped.backend.state[:, :3] += (0.3, -0.2, 0.5)
            obs, _, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
            assert not (terminated or truncated)
            observations.append(obs)
            poses.append(info["pose"])
        runs.append((np.array(observations), np.array(poses)))
        env.close()
    return runs


def test_observation_holds_no_true_state():
    # odometry only (no position fix): the estimate integrates the encoders, which the pose
    # jump does not touch, so an observation built from the estimate cannot see the jump
    (obs_a, pose_a), (obs_b, pose_b) = _twin_rollouts(
        {"plant": "real", "real_plant": {"localization": "odometry"}}
    )
    assert np.abs(pose_a[-1] - pose_b[-1]).max() > 0.19  # the true poses differ ...
    np.testing.assert_array_equal(obs_a, obs_b)  # ... the observations do not, bit for bit


def test_true_state_observation_sees_the_perturbation():
    # the same check on the ideal plant (exact pose) fails: the test can see a true-state leak
    (obs_a, _), (obs_b, _) = _twin_rollouts({"plant": "ideal"})
    assert not np.array_equal(obs_a, obs_b)


@pytest.mark.parametrize(
    "name", ["residual_ppo_real", "residual_ppo_stack_real", "residual_sac_real"]
)
def test_zeroed_residual_agent_is_the_base_controller_on_the_real_plant(tmp_path, name):
    cfg = load_config(CONFIGS / f"{name}.yaml").with_overrides(seed=3)
    assert cfg.train_env_kwargs["plant"] == "real" and cfg.zero_init_action
    normalizer, model, _ = make_model(cfg, cfg.seed, tmp_path)
    agent_env, base_env = (gym.make(cfg.env_id, **cfg.train_env_kwargs) for _ in range(2))
    obs, _ = agent_env.reset(seed=11)
    base_env.reset(seed=11)
    for _ in range(300):
        action, _ = model.predict(normalizer.normalize_obs(obs), deterministic=True)
        obs, _, _, _, info = agent_env.step(action)
        _, _, _, _, base_info = base_env.step(np.zeros(2, dtype=np.float32))
        np.testing.assert_array_equal(info["torque"], base_info["torque"])
        np.testing.assert_array_equal(info["pose"], base_info["pose"])
    assert np.abs(info["pose"][:2]).max() > 0.5  # it drove somewhere
    for env in (agent_env, base_env):
        env.close()
    normalizer.close()


REAL_CONFIGS = ("residual_ppo_real", "residual_ppo_stack_real", "residual_sac_real", "ppo_real")


@pytest.mark.parametrize("name", REAL_CONFIGS)
def test_real_plant_configs_train_randomised_on_the_analytic_model(name):
    cfg = load_config(name)  # a shipped config, by name
    kwargs = cfg.train_env_kwargs
    assert (kwargs["plant"], kwargs["backend"], kwargs["robot"]) == (
        "real",
        "analytic",
        "power_wheelchair",
    )
    assert kwargs.get("randomize", True) and "payload" not in kwargs  # user and plant drawn
    assert len(cfg.seeds) >= 5 and not set(cfg.seeds) & set(cfg.eval.seeds)


def test_obs_history_stacks_the_last_frames_oldest_first():
    kwargs = {"backend": "analytic", "plant": "real"}
    single = gym.make(RESIDUAL, **kwargs)
    stacked = gym.make(RESIDUAL, obs_history=3, **kwargs)
    assert stacked.observation_space.shape == (3 * single.observation_space.shape[0],)
    frames = [single.reset(seed=4)[0]]
    obs, _ = stacked.reset(seed=4)
    np.testing.assert_array_equal(obs, np.concatenate(frames * 3))  # filled with the first
    action = np.array([0.3, -0.2], dtype=np.float32)
    for _ in range(5):
        frames.append(single.step(action)[0])
        obs = stacked.step(action)[0]
        np.testing.assert_array_equal(obs, np.concatenate(([frames[0]] * 3 + frames)[-3:]))
    for env in (single, stacked):
        env.close()


@pytest.mark.parametrize("bad", [0, 2.5, True, 33])
def test_bad_obs_history_names_the_key(bad):
    with pytest.raises(ValueError, match="obs_history"):
        gym.make(RESIDUAL, backend="analytic", obs_history=bad)


def test_learning_curve_band_is_the_seed_iqm_at_common_steps():
    from wheelchair_gym.training.curves import seed_band

    curves = [([0, 10, 20], [1.0, 2.0, 3.0]), ([0, 10], [1.5, 2.5]), ([0, 10, 30], [0.5, 3.0, 9.0])]
    steps, mid, low, high = seed_band(curves)
    assert steps == [0, 10] and mid == [1.0, 2.5]  # the middle of three values
    assert all(lo <= m <= hi for lo, m, hi in zip(low, mid, high, strict=True))
    assert seed_band(curves[:1]) is None
