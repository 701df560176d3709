"""``train``: one config, one seed, one output folder; resumes where a killed run stopped.

Output folder layout::

    run.json                     the resolved config (overrides applied) and the seed
    tb/<ALGO>_1/                 tensorboard: SB3's scalars and eval/* from the evaluator
    checkpoints/                 resumable checkpoints (see training.checkpoints)
    best/agent.{zip,json}        best evaluation so far (fewest tip-overs, then rmse_pos)
    best/agent_vecnormalize.pkl
    agent.zip, agent.json, agent_vecnormalize.pkl   the final agent
    eval_history.json            every evaluation's means

Started again with the same arguments, ``train`` loads the last checkpoint (model, VecNormalize
statistics, replay buffer) and trains the remaining ``total_timesteps - num_timesteps`` steps
with ``reset_num_timesteps=False``; a larger ``total_timesteps`` trains a finished run further.
``total_timesteps`` is rounded up to what SB3 runs (whole rollouts), so that the progress bar and
the result agree. A folder holding a run of another config or seed is refused, naming what
differs. ``eval_history.json`` is rewritten before every checkpoint, so a killed run keeps the
evaluations its checkpoint has seen.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import stable_baselines3 as sb3
import torch
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
from stable_baselines3.common.type_aliases import TrainFrequencyUnit
from stable_baselines3.common.vec_env import VecNormalize

from wheelchair_gym.envs.config import make_config
from wheelchair_gym.io import write_json_atomic
from wheelchair_gym.training.callbacks import CheckpointCallback, EvalCallback
from wheelchair_gym.training.checkpoints import latest_checkpoint, save_agent
from wheelchair_gym.training.config import ACTIVATIONS, TrainConfig, load_config
from wheelchair_gym.training.init import zero_init_action
from wheelchair_gym.training.vec_env import make_vec_env


@dataclass(frozen=True)
class TrainResult:
    """What a call of :func:`train` did.

    :param agent: the final agent's zip.
    :param num_timesteps: env steps trained in total (a whole number of rollouts: at least the
        config's ``total_timesteps``).
    :param requested: the config's ``total_timesteps`` (after ``--timesteps``).
    :param resumed_from: the checkpoint's step count this call started from, or None.
    :param wall_s: seconds this call spent.
    :param history: the evaluations of this call.
    """

    agent: Path
    num_timesteps: int
    requested: int
    resumed_from: int | None
    wall_s: float
    history: list[dict[str, Any]]


def _policy_kwargs(cfg: TrainConfig) -> dict:
    kwargs = dict(cfg.policy_kwargs)
    if "activation_fn" in kwargs:
        kwargs["activation_fn"] = getattr(torch.nn, ACTIVATIONS[kwargs["activation_fn"]])
    return kwargs


def agent_metadata(cfg: TrainConfig, seed: int) -> dict[str, Any]:
    """The agent sidecar: what the evaluator needs to drive the env as the agent was trained."""
    env_cfg = make_config(**cfg.train_env_kwargs)
    return {
        "algorithm": cfg.algorithm,
        "robot": env_cfg.robot,
        "env_id": cfg.env_id,
        "env_kwargs": {
            **cfg.env_kwargs,
            "action_mode": env_cfg.action_mode,
            "base_controller": env_cfg.base_controller,
            "residual_fraction": env_cfg.residual_fraction,
            "obs_history": env_cfg.obs_history,
        },
        "seed": seed,
        "config": cfg.source,
    }


def _run_record(cfg: TrainConfig, seed: int) -> dict[str, Any]:
    return {"config": cfg.to_dict(), "seed": seed}


def _check_out_dir(out: Path, record: dict[str, Any]) -> None:
    """Refuse ``out`` when it holds a run of another config or seed; another
    ``total_timesteps`` is the same run, trained further (``seeds`` only names the default
    seed: the seed used is compared)."""
    path = out / "run.json"
    if not path.exists():
        return
    old = json.loads(path.read_text())
    old_cfg, new_cfg = old.get("config", {}), record["config"]
    differ = [
        k
        for k in dict.fromkeys([*new_cfg, *old_cfg])
        if k not in ("total_timesteps", "seeds") and old_cfg.get(k) != new_cfg.get(k)
    ]
    if old.get("seed") != record["seed"]:
        differ.append(f"seed ({old.get('seed')} there, {record['seed']} now)")
    if differ:
        raise ValueError(
            f"out dir {out} holds a run with another {', '.join(differ)} ({path}); give a new "
            "--out or delete that folder"
        )


def whole_rollouts(model, total: int) -> int:
    """``total`` env steps rounded up to what ``model.learn`` runs: whole rollouts of
    ``n_steps x n_envs`` (on-policy), whole collections of ``train_freq`` vector steps
    (off-policy; one vector step when ``train_freq`` counts episodes)."""
    if isinstance(model, OnPolicyAlgorithm):
        chunk = model.n_steps * model.n_envs
    else:
        freq = model.train_freq
        chunk = model.n_envs * (freq.frequency if freq.unit == TrainFrequencyUnit.STEP else 1)
    return -(-total // chunk) * chunk


def make_model(cfg: TrainConfig, seed: int, out: Path):
    """``(normalizer, model, state)``: the VecNormalize-wrapped training env and a model loaded
    from the last checkpoint under ``out`` (``state`` its ``state.json``), or a new model
    (``state`` None) with ``zero_init_action`` applied if the config asks."""
    venv = make_vec_env(cfg.env_id, cfg.n_envs, cfg.env_kwargs, seed)
    algo = getattr(sb3, cfg.algorithm)
    found = latest_checkpoint(out / "checkpoints")
    if found is not None:
        folder, state = found
        normalizer = VecNormalize.load(str(folder / "vecnormalize.pkl"), venv)
        normalizer.training = True
        model = algo.load(folder / "model.zip", env=normalizer, device="cpu")
        model._last_obs = None  # the env is new: make learn() reset it
        if isinstance(model, OffPolicyAlgorithm):
            model.load_replay_buffer(folder / "replay_buffer.pkl")
        return normalizer, model, state
    normalizer = VecNormalize(venv, **cfg.normalize)
    model = algo(
        cfg.policy,
        normalizer,
        seed=seed,
        device="cpu",
        verbose=0,
        tensorboard_log=str(out / "tb"),
        policy_kwargs=_policy_kwargs(cfg),
        **cfg.hyperparameters,
    )
    if cfg.zero_init_action:
        zero_init_action(model)
    return normalizer, model, None


def train(
    config_path: str | Path,
    out_dir: str | Path,
    timesteps: int | None = None,
    seed: int | None = None,
    progress: bool = True,
    extra_callbacks: list[BaseCallback] | None = None,
) -> TrainResult:
    """Train the agent of ``config_path`` into ``out_dir`` (resuming a run found there).

    :param timesteps: replaces the config's ``total_timesteps``.
    :param seed: replaces the config's default seed (the first of ``seeds``).
    :param progress: show SB3's progress bar.
    :param extra_callbacks: more SB3 callbacks, run after evaluation and checkpointing.
    """
    start = time.perf_counter()
    cfg = load_config(config_path).with_overrides(timesteps, seed)
    seed = cfg.seed
    out = Path(out_dir)
    record = _run_record(cfg, seed)
    _check_out_dir(out, record)
    # One intra-op thread: the MLPs are small, and two threads on a busy 2-core machine made
    # SAC ten times slower (OpenMP workers waiting for a core), see training/NOTES.md.
    torch.set_num_threads(1)
    torch.manual_seed(seed)
    normalizer, model, state = make_model(cfg, seed, out)
    write_json_atomic(out / "run.json", record)
    metadata = agent_metadata(cfg, seed)
    eval_env = gym.make(cfg.env_id, **cfg.eval_env_kwargs)
    evaluation = EvalCallback(
        eval_env,
        normalizer,
        cfg.eval.seeds,
        cfg.eval.freq,
        out / "best",
        metadata,
        best=state["best"] if state else None,
    )
    resumed_from = model.num_timesteps if state else None
    remaining = whole_rollouts(model, cfg.total_timesteps) - model.num_timesteps
    history_path = out / "eval_history.json"
    earlier = []
    if state and history_path.exists():
        earlier = [
            h for h in json.loads(history_path.read_text()) if h["num_timesteps"] <= resumed_from
        ]
    checkpoint = CheckpointCallback(
        out / "checkpoints", normalizer, cfg.checkpoint_freq, evaluation, history_path, earlier
    )
    try:
        if remaining > 0:
            model.learn(
                remaining,
                callback=CallbackList([evaluation, checkpoint, *(extra_callbacks or [])]),
                reset_num_timesteps=state is None,
                tb_log_name=cfg.algorithm,
                progress_bar=progress,
            )
        agent = save_agent(
            model, normalizer, out / "agent", {**metadata, "num_timesteps": model.num_timesteps}
        )
    finally:
        write_json_atomic(history_path, earlier + evaluation.history)
        eval_env.close()
        normalizer.close()
    return TrainResult(
        agent,
        model.num_timesteps,
        cfg.total_timesteps,
        resumed_from,
        time.perf_counter() - start,
        evaluation.history,
    )
