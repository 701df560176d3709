"""Files of a training run, each written atomically: agents, checkpoints, the resume pointer.

An **agent** is what the evaluator loads
(:func:`wheelchair_gym.evaluation.policies.resolve_policy`): ``X.zip`` (the SB3 model),
``X_vecnormalize.pkl`` (the observation statistics) and ``X.json`` (algorithm, robot, env id
and kwargs, step count, and ``vecnormalize: true``: the model needs those statistics).

A **checkpoint** is a folder ``checkpoints/step_<num_timesteps>/`` with ``model.zip``,
``vecnormalize.pkl``, ``replay_buffer.pkl`` (off-policy algorithms) and ``state.json``; the
pointer ``checkpoints/latest.json`` is rewritten only after the folder is complete, so a run
killed at any moment resumes from a whole checkpoint. The two newest checkpoints are kept.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecNormalize

from wheelchair_gym.io import save_atomic, write_json_atomic

KEEP_CHECKPOINTS = 2
LATEST = "latest.json"


def save_agent(
    model: BaseAlgorithm, normalizer: VecNormalize, stem: Path, metadata: dict[str, Any]
) -> Path:
    """Write the agent ``stem.zip``, ``stem_vecnormalize.pkl``, ``stem.json``; returns the zip."""
    stem = Path(stem)
    zip_path = stem.with_name(stem.name + ".zip")
    save_atomic(stem.with_name(stem.name + "_vecnormalize.pkl"), lambda p: normalizer.save(p))
    save_atomic(zip_path, lambda p: model.save(p))
    write_json_atomic(stem.with_name(stem.name + ".json"), {**metadata, "vecnormalize": True})
    return zip_path


def save_checkpoint(
    model: BaseAlgorithm, normalizer: VecNormalize, root: Path, state: dict[str, Any]
) -> Path:
    """Write a checkpoint of ``model`` at ``model.num_timesteps`` under ``root`` and point
    ``root/latest.json`` at it; ``state`` is stored in its ``state.json``."""
    root = Path(root)
    folder = root / f"step_{model.num_timesteps:010d}"
    folder.mkdir(parents=True, exist_ok=True)
    save_atomic(folder / "model.zip", lambda p: model.save(p))
    save_atomic(folder / "vecnormalize.pkl", lambda p: normalizer.save(p))
    if isinstance(model, OffPolicyAlgorithm):
        save_atomic(folder / "replay_buffer.pkl", lambda p: model.save_replay_buffer(p))
    write_json_atomic(folder / "state.json", {**state, "num_timesteps": model.num_timesteps})
    write_json_atomic(root / LATEST, {"folder": folder.name, "num_timesteps": model.num_timesteps})
    for old in sorted(root.glob("step_*"))[:-KEEP_CHECKPOINTS]:
        shutil.rmtree(old, ignore_errors=True)
    return folder


def latest_checkpoint(root: Path) -> tuple[Path, dict[str, Any]] | None:
    """The folder and ``state.json`` of the last complete checkpoint under ``root``, or None."""
    pointer = Path(root) / LATEST
    if not pointer.exists():
        return None
    try:
        folder = Path(root) / json.loads(pointer.read_text())["folder"]
        state = json.loads((folder / "state.json").read_text())
    except (OSError, KeyError, json.JSONDecodeError) as exc:
        raise ValueError(
            f"{pointer}: unreadable checkpoint pointer ({exc}); delete {root} to start afresh"
        ) from None
    return folder, state
