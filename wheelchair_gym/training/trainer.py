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
statistics, the env mid-episode, the RNGs, replay buffer: see training.checkpoints) and trains
the remaining ``total_timesteps - num_timesteps`` steps with ``reset_num_timesteps=False``, ending
with the agent an uninterrupted run ends with; a larger ``total_timesteps`` trains a finished run
further. ``total_timesteps`` is rounded up to what SB3 runs (whole rollouts), so that the
progress bar and the result agree. A folder holding a run of another config or seed is refused,
naming what differs, and so is a final agent without a checkpoint to resume from (training from
step 0 would overwrite it). ``eval_history.json`` is rewritten before every checkpoint, so a
killed run keeps the evaluations its checkpoint has seen. Ctrl-C raises :class:`Interrupted`,
which says where a rerun resumes.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import torch
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
from stable_baselines3.common.type_aliases import TrainFrequencyUnit
from stable_baselines3.common.vec_env import VecNormalize

from wheelchair_gym.envs.config import make_config
from wheelchair_gym.evaluation.policies import sb3_algorithm
from wheelchair_gym.io import folder_lock, write_json_atomic
from wheelchair_gym.training.callbacks import CheckpointCallback, EvalCallback
from wheelchair_gym.training.checkpoints import latest_checkpoint, load_checkpoint, save_agent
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


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`train`; the message says where a rerun of it resumes."""

    def __init__(self, step: int, resume: str) -> None:
        super().__init__(f"training interrupted at step {step}; {resume}")


def _resume_point(root: Path) -> str:
    """Where a rerun resumes from the checkpoints on disk under ``root``."""
    try:
        found = latest_checkpoint(root)
    except ValueError as exc:
        return f"a rerun will refuse: {exc}"
    if found is None:
        return "before the first checkpoint: a rerun starts from step 0"
    return f"a rerun resumes from the checkpoint at step {found[1]['num_timesteps']}"


def _policy_kwargs(cfg: TrainConfig) -> dict:
    kwargs = dict(cfg.policy_kwargs)
    if "activation_fn" in kwargs:
        kwargs["activation_fn"] = getattr(torch.nn, ACTIVATIONS[kwargs["activation_fn"]])
    return kwargs


def agent_metadata(cfg: TrainConfig, seed: int) -> dict[str, Any]:
    """The agent sidecar: what the evaluator needs to drive the env as the agent was trained."""
    env_cfg = make_config(**cfg.train_env_kwargs)
    policy = env_cfg.policy
    return {
        "algorithm": cfg.algorithm,
        "robot": env_cfg.task.robot,
        "env_id": cfg.env_id,
        "env_kwargs": {
            **cfg.env_kwargs,
            "action_mode": policy.action_mode,
            "base_controller": policy.base_controller,
            "residual_fraction": policy.residual_fraction,
            "obs_history": policy.obs_history,
        },
        "seed": seed,
        "config": cfg.source,
    }


def _run_record(cfg: TrainConfig, seed: int) -> dict[str, Any]:
    return {"config": cfg.to_dict(), "seed": seed}


def _read_json(path: Path, what: str, fix: str) -> Any:
    """The JSON in ``path``; a ValueError naming it, as ``what``, and ``fix`` if unreadable."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(
            f"{path}: unreadable {what} ({type(exc).__name__}: {exc}); {fix}"
        ) from None


def _read_run_record(path: Path) -> dict[str, Any]:
    """``run.json``: an object with the ``config`` mapping and the ``seed`` of the folder's run."""
    fix = (
        f"it tells which run {path.parent} holds: restore it, delete it if that folder holds a "
        "run of this config and seed, or give a new --out"
    )
    old = _read_json(path, "run record", fix)
    if not isinstance(old, dict) or not isinstance(old.get("config"), dict) or "seed" not in old:
        raise ValueError(
            f"{path}: not a run record (a JSON object with 'config' and 'seed' expected, got "
            f"{json.dumps(old)[:80]}); {fix}"
        )
    return old


def _check_out_dir(out: Path, record: dict[str, Any]) -> None:
    """Refuse ``out`` when it holds a run of another config or seed; another
    ``total_timesteps`` is the same run, trained further (``seeds`` only names the default
    seed: the seed used is compared)."""
    path = out / "run.json"
    if not path.exists():
        return
    old = _read_run_record(path)
    old_cfg, new_cfg = old["config"], record["config"]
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


def _check_no_agent(out: Path) -> None:
    """Refuse to train ``out`` from step 0 when it holds a final agent, which that would
    overwrite."""
    agent = out / "agent.zip"
    if agent.exists():
        raise ValueError(
            f"{agent} exists but {out / 'checkpoints'} holds no checkpoint to resume from: "
            "training from step 0 would overwrite that agent; give a new --out, or move "
            "agent.zip, agent.json and agent_vecnormalize.pkl away to train afresh"
        )


def make_model(cfg: TrainConfig, seed: int, out: Path):
    """``(normalizer, model, state)``: the VecNormalize-wrapped training env and a model loaded
    from the last checkpoint under ``out`` (``state`` its ``state.json``), or a new model
    (``state`` None) with ``zero_init_action`` applied if the config asks."""
    found = latest_checkpoint(out / "checkpoints")
    if found is None:
        _check_no_agent(out)
    venv = make_vec_env(cfg.env_id, cfg.n_envs, cfg.env_kwargs, seed)
    algo = sb3_algorithm(cfg.algorithm, f"training {cfg.algorithm}")
    if found is not None:
        folder, state = found
        try:
            normalizer, model = load_checkpoint(folder, venv, algo)
        except BaseException:
            venv.close()
            raise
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


def _earlier_history(path: Path, resumed_from: int) -> list[dict[str, Any]]:
    """The evaluations in ``eval_history.json`` up to the checkpoint at ``resumed_from``."""
    fix = (
        f"delete it to resume without the evaluations before step {resumed_from} (the "
        "tensorboard log keeps them)"
    )
    if not path.exists():
        return []
    history = _read_json(path, "evaluation history", fix)
    if not isinstance(history, list) or not all(
        isinstance(h, dict) and isinstance(h.get("num_timesteps"), int) for h in history
    ):
        raise ValueError(
            f"{path}: not an evaluation history (a JSON list of objects with num_timesteps "
            f"expected); {fix}"
        )
    return [h for h in history if h["num_timesteps"] <= resumed_from]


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
    out = Path(out_dir)
    record = _run_record(cfg, cfg.seed)
    _check_out_dir(out, record)
    out.mkdir(parents=True, exist_ok=True)
    with folder_lock(out):  # a second run into the same folder is refused, naming this one
        return _train_in(cfg, out, record, progress, extra_callbacks, start)


def _train_in(
    cfg: TrainConfig,
    out: Path,
    record: dict[str, Any],
    progress: bool,
    extra_callbacks: list[BaseCallback] | None,
    start: float,
) -> TrainResult:
    """:func:`train`'s run, with ``out`` checked and locked."""
    seed = cfg.seed
    # One intra-op thread: the MLPs are small, and two threads on a busy 2-core machine made
    # SAC ten times slower (OpenMP workers waiting for a core), see training/NOTES.md.
    torch.set_num_threads(1)
    torch.manual_seed(seed)
    normalizer, model, state = make_model(cfg, seed, out)
    resumed_from = model.num_timesteps if state else None
    history_path = out / "eval_history.json"
    earlier = _earlier_history(history_path, resumed_from) if state else []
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
        last_step=state["last_eval"] if state else None,
    )
    remaining = whole_rollouts(model, cfg.total_timesteps) - model.num_timesteps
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
    except KeyboardInterrupt:
        raise Interrupted(model.num_timesteps, _resume_point(out / "checkpoints")) from None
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
