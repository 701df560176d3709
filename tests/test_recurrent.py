"""RecurrentPPO (sb3-contrib): its config, a short training run, and the evaluator carrying the
LSTM state through an episode (docs/architecture.md §6)."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import wheelchair_gym  # noqa: F401  (registers the ids)
from wheelchair_gym.evaluation.policies import episode_actor, make_actor, resolve_policy
from wheelchair_gym.evaluation.rollout import rollout, zero_action
from wheelchair_gym.evaluation.runner import record_episode
from wheelchair_gym.training import load_config, train
from wheelchair_gym.training.config import parse_config
from wheelchair_gym.training.trainer import make_model

CONFIGS = Path(__file__).resolve().parent.parent / "wheelchair_gym" / "configs"
RECURRENT = CONFIGS / "residual_recurrent_ppo_real.yaml"
SHORT = {"episode_length": 1.5}


@pytest.fixture(scope="module")
def recurrent_run(tmp_path_factory):
    """A RecurrentPPO agent trained for two updates, its policy not zeroed (so that its actions,
    and what its LSTM carries, are not all zero)."""
    tmp = tmp_path_factory.mktemp("recurrent")
    data = yaml.safe_load(RECURRENT.read_text())
    data.update(n_envs=4, zero_init_action=False)
    data["hyperparameters"].update(n_steps=32, batch_size=64, n_epochs=2)
    data["policy_kwargs"].update(lstm_hidden_size=16, log_std_init=-1.0)
    data["eval"] = {"freq": 10**9, "seeds": [7], "env_kwargs": SHORT}
    config = tmp / "recurrent.yaml"
    config.write_text(yaml.safe_dump(data))
    result = train(config, tmp / "run", timesteps=256, progress=False)
    return load_config(config), result


def _hand_rollout(cfg, agent: Path, seed: int, carry: bool) -> np.ndarray:
    """The episode's actions from the model and statistics loaded by hand, the LSTM state carried
    from step to step (or, with ``carry`` False, started afresh at every step)."""
    from sb3_contrib import RecurrentPPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    env = gym.make(cfg.env_id, **cfg.eval_env_kwargs)
    model = RecurrentPPO.load(agent, device="cpu")
    stats = agent.with_name(agent.stem + "_vecnormalize.pkl")
    normalizer = VecNormalize.load(str(stats), DummyVecEnv([lambda: env]))
    obs, _ = env.reset(seed=seed)
    state, start, actions = None, np.ones((1,), dtype=bool), []
    while True:
        action, new_state = model.predict(
            normalizer.normalize_obs(obs), state=state, episode_start=start, deterministic=True
        )
        if carry:
            state, start = new_state, np.zeros((1,), dtype=bool)
        actions.append(action)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    env.close()
    return np.asarray(actions)


def _evaluator_actions(cfg, agent: Path, seed: int) -> np.ndarray:
    """The actions the shared evaluator takes in the episode (a fresh actor, as it makes for
    every episode)."""
    env = gym.make(cfg.env_id, **cfg.eval_env_kwargs)
    act = make_actor(resolve_policy(str(agent)), env)
    taken = []

    def spy(obs: np.ndarray) -> np.ndarray:
        taken.append(act(obs))
        return taken[-1]

    record_episode(env, spy, seed, "recurrent", "eval")
    env.close()
    return np.asarray(taken)


def test_the_shipped_recurrent_config_loads_with_its_lstm_policy():
    cfg = load_config(RECURRENT)
    assert cfg.algorithm == "RecurrentPPO" and cfg.policy == "MlpLstmPolicy"
    assert cfg.policy_kwargs["lstm_hidden_size"] == 64 and len(cfg.seeds) == 5


def test_a_recurrent_config_with_a_feed_forward_policy_names_the_lstm_policy():
    base = {"algorithm": "RecurrentPPO", "env_id": "wheelchair_gym/WheelchairTrack-v0"}
    with pytest.raises(ValueError, match="MlpLstmPolicy"):
        parse_config({**base, "total_timesteps": 10, "policy": "MlpPolicy"})
    with pytest.raises(ValueError, match="n_stepz"):
        parse_config({**base, "total_timesteps": 10, "hyperparameters": {"n_stepz": 8}})


def test_a_zero_initialised_recurrent_residual_drives_the_real_chair_as_its_base_controller(
    tmp_path,
):
    cfg = load_config(RECURRENT).with_overrides(seed=3)
    normalizer, model, _ = make_model(cfg, cfg.seed, tmp_path)
    kwargs = {**cfg.train_env_kwargs, **SHORT}
    agent = rollout(
        gym.make(cfg.env_id, **kwargs),
        episode_actor(model, normalizer.normalize_obs),
        seed=2,
        keys=("pose", "torque"),
    )
    env = gym.make(cfg.env_id, **kwargs)
    base = rollout(env, zero_action(env), seed=2, keys=("pose", "torque"))
    for key in ("pose", "torque"):  # the same episode, bit for bit, drive and sensing included
        np.testing.assert_array_equal(agent.steps[key], base.steps[key])
    normalizer.close()


def test_the_evaluator_carries_a_recurrent_agents_state_through_the_episode(recurrent_run):
    cfg, result = recurrent_run
    carried = _hand_rollout(cfg, result.agent, seed=11, carry=True)
    np.testing.assert_array_equal(_evaluator_actions(cfg, result.agent, 11), carried)
    # the state matters: started afresh at every step, the same agent acts otherwise ...
    assert not np.array_equal(_hand_rollout(cfg, result.agent, 11, carry=False), carried)
    # ... and the evaluator starts it afresh at the next episode
    np.testing.assert_array_equal(_evaluator_actions(cfg, result.agent, 11), carried)


def test_a_recurrent_run_writes_its_agent_and_evaluation(recurrent_run):
    _, result = recurrent_run
    assert result.num_timesteps >= 256
    assert result.history and {"rmse_pos", "success"} <= set(result.history[-1])
