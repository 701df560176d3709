"""Callbacks of a training run: periodic evaluation through the shared evaluator, and checkpoints.

Both act at the start of a rollout (after the previous rollout's gradient steps, so the saved or
evaluated parameters are those of a whole number of updates) once ``freq`` env steps have passed
since they last acted, and again when training ends.
"""

from __future__ import annotations

from abc import abstractmethod
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecNormalize

from wheelchair_gym.evaluation.policies import episode_actor
from wheelchair_gym.evaluation.runner import record_episode
from wheelchair_gym.io import write_json_atomic
from wheelchair_gym.training.checkpoints import save_agent, save_checkpoint

EVAL_METRICS = ("iae_v", "iae_w", "rmse_pos", "tv_torque")
"""Evaluator metrics logged as ``eval/<name>`` (means over the evaluation episodes), beside the
shares ``eval/tipped``, ``eval/path_lost`` and ``eval/success``."""


def best_key(summary: dict[str, float]) -> tuple[float, float, float]:
    """The best-model criterion, lower is better: fewest tip-overs, then fewest lost paths, then
    lowest mean rmse_pos (an episode cut short when the path is lost has a small rmse_pos over
    its few seconds; histories written before ``path_lost`` was logged count none)."""
    return (summary["tipped"], summary.get("path_lost", 0.0), summary["rmse_pos"])


class _Periodic(BaseCallback):
    """Calls :meth:`_act` at rollout starts every ``freq`` env steps and at training end.

    :param last_step: the step it last acted at in an earlier, resumed part of the run (None:
        the step training starts at).
    """

    def __init__(self, freq: int, last_step: int | None = None) -> None:
        super().__init__()
        self.freq = freq
        self.last_step = last_step

    def _on_training_start(self) -> None:
        if self.last_step is None:
            self.last_step = self.num_timesteps

    def _on_rollout_start(self) -> None:
        if self.num_timesteps - self.last_step >= self.freq:
            self._fire()

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        if self.num_timesteps != self.last_step:
            self._fire()

    def _fire(self) -> None:
        self.last_step = self.num_timesteps
        self._act()

    @abstractmethod
    def _act(self) -> None:
        """What the subclass does every ``freq`` steps."""


class EvalCallback(_Periodic):
    """Evaluate the current policy with :func:`~wheelchair_gym.evaluation.runner.record_episode`.

    At step 0 of a new run, then every ``freq`` env steps: one episode per seed on ``env``
    (deterministic actions; observations normalised with the training VecNormalize's current
    statistics, which the evaluation does not update). Means are logged to tensorboard as
    ``eval/*`` and kept in :attr:`history`; the best evaluation so far (:func:`best_key`) is
    saved as the agent ``best_dir/agent``.

    :param env: a single tracking env (``gym.make``), reset with each seed.
    :param normalizer: the training env's VecNormalize.
    :param seeds: evaluation seeds.
    :param freq: env steps between evaluations.
    :param best_dir: where the best agent goes.
    :param metadata: the agent sidecar's contents (``num_timesteps`` is added).
    :param best: the best summary of an earlier, resumed part of this run.
    :param last_step: the step of that part's last evaluation.
    """

    def __init__(
        self,
        env: gym.Env,
        normalizer: VecNormalize,
        seeds: tuple[int, ...],
        freq: int,
        best_dir: Path,
        metadata: dict[str, Any],
        best: dict[str, float] | None = None,
        last_step: int | None = None,
    ) -> None:
        super().__init__(freq, last_step)
        self.env, self.normalizer, self.seeds = env, normalizer, seeds
        self.best_dir, self.metadata, self.best = Path(best_dir), metadata, best
        self.history: list[dict[str, Any]] = []
        self.last_results: list = []

    def _on_training_start(self) -> None:
        super()._on_training_start()
        if self.num_timesteps == 0:
            self._fire()  # the untrained policy: for a residual agent, the base controller

    def evaluate(self) -> dict[str, float]:
        """Run one episode per seed; mean metrics plus ``tipped``, ``path_lost`` and ``success``
        shares."""
        self.last_results = [
            record_episode(
                self.env,
                episode_actor(self.model, self.normalizer.normalize_obs),
                seed,
                "training",
                "eval",
            )[0]
            for seed in self.seeds
        ]
        metrics = [r.metrics for r in self.last_results]
        summary = {k: float(np.mean([m[k] for m in metrics])) for k in EVAL_METRICS}
        summary["tipped"] = float(np.mean([bool(m["tipped"]) for m in metrics]))
        summary["path_lost"] = float(np.mean([bool(m["path_lost"]) for m in metrics]))
        summary["success"] = float(np.mean([bool(m["success"]) for m in metrics]))
        return summary

    def _act(self) -> None:
        summary = self.evaluate()
        for key, value in summary.items():
            self.logger.record(f"eval/{key}", value)
        self.logger.dump(self.num_timesteps)
        self.history.append({"num_timesteps": self.num_timesteps, **summary})
        if self.best is None or best_key(summary) < best_key(self.best):
            self.best = {"num_timesteps": self.num_timesteps, **summary}
            meta = {**self.metadata, "num_timesteps": self.num_timesteps, "eval": self.best}
            save_agent(self.model, self.normalizer, self.best_dir / "agent", meta)


class CheckpointCallback(_Periodic):
    """Save a resumable checkpoint every ``freq`` env steps and at training end, each after
    rewriting the run's evaluation history (a run killed after a checkpoint keeps every
    evaluation up to it; a resumed run drops those after its checkpoint).

    :param root: the checkpoints folder.
    :param normalizer: the training env's VecNormalize (saved with the model).
    :param evaluation: the run's EvalCallback, whose best summary and last step go into the
        checkpoint.
    :param history_path: the run's ``eval_history.json``.
    :param earlier: the evaluations of an earlier, resumed part of this run.
    """

    def __init__(
        self,
        root: Path,
        normalizer: VecNormalize,
        freq: int,
        evaluation: EvalCallback,
        history_path: Path,
        earlier: list[dict[str, Any]],
    ) -> None:
        super().__init__(freq)
        self.root, self.normalizer, self.evaluation = Path(root), normalizer, evaluation
        self.history_path, self.earlier = Path(history_path), earlier

    def _act(self) -> None:
        write_json_atomic(self.history_path, self.earlier + self.evaluation.history)
        state = {"best": self.evaluation.best, "last_eval": self.evaluation.last_step}
        save_checkpoint(self.model, self.normalizer, self.root, state)
