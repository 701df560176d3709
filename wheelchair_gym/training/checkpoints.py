"""Files of a training run, each written atomically: agents, checkpoints, the resume pointer.

An **agent** is what the evaluator loads
(:func:`wheelchair_gym.evaluation.policies.resolve_policy`): ``X.zip`` (the SB3 model),
``X_vecnormalize.pkl`` (the observation statistics) and ``X.json`` (algorithm, robot, env id
and kwargs, step count, and ``vecnormalize: true``: the model needs those statistics).

A **checkpoint** is a folder ``checkpoints/step_<num_timesteps>/`` holding all that ``learn``
needs to go on as if it had never stopped, so that a resumed run ends with the agent an
uninterrupted one ends with, bit for bit:

- ``model.zip``: the SB3 model: weights, optimizer state, step, update and episode counters,
  and the last observations and episode starts it acts on next;
- ``vecnormalize.pkl``: the observation and return statistics;
- ``resume.pkl``: the training env mid-episode
  (:meth:`~wheelchair_gym.training.vec_env.TrackingSB3VecEnv.state`), VecNormalize's running
  discounted returns, and the state of every RNG training draws from (Python's, NumPy's global,
  torch's, the action space's). PyBullet's physics cannot be saved: there the env entry is None
  and a resumed run restarts its episodes, with a warning;
- ``replay_buffer.pkl`` (off-policy algorithms);
- ``state.json``, written last: the step count, the files above, the best evaluation so far and
  the step of the last evaluation.

The pointer ``checkpoints/latest.json`` is rewritten only after the folder is complete, so a run
killed at any moment resumes from a whole checkpoint; with the pointer lost, the newest folder
whose ``state.json`` was written is used. The two newest checkpoints are kept. A damaged file is
refused with an error that names it and says which older checkpoint a rerun can resume from.
"""

from __future__ import annotations

import json
import pickle
import random
import re
import shutil
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from wheelchair_gym.io import save_atomic, write_json_atomic
from wheelchair_gym.training.vec_env import TrackingSB3VecEnv

KEEP_CHECKPOINTS = 2
LATEST = "latest.json"
STATE = "state.json"
MODEL, STATISTICS, RESUME = "model.zip", "vecnormalize.pkl", "resume.pkl"
REPLAY = "replay_buffer.pkl"
STEP_FOLDER = re.compile(r"step_\d{10}")
RESUME_KEYS = ("env", "returns", "rngs")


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


def _rng_states(model: BaseAlgorithm) -> dict[str, Any]:
    """The states of the RNGs that SB3 draws from while training ``model`` (NumPy's legacy
    global one shuffles PPO's minibatches and samples SAC's replay buffer)."""
    return {
        "python": random.getstate(),
        "numpy": np.random.get_state(),  # noqa: NPY002
        "torch": torch.get_rng_state(),
        "action_space": model.action_space.np_random.bit_generator.state,
    }


def _set_rng_states(model: BaseAlgorithm, rngs: dict[str, Any]) -> None:
    """Put back the RNG states of :func:`_rng_states`."""
    random.setstate(rngs["python"])
    np.random.set_state(rngs["numpy"])  # noqa: NPY002
    torch.set_rng_state(rngs["torch"])
    model.action_space.np_random.bit_generator.state = rngs["action_space"]


def resume_state(model: BaseAlgorithm, normalizer: VecNormalize) -> dict[str, Any]:
    """What ``resume.pkl`` holds (the module docstring)."""
    venv = normalizer.venv
    return {
        "env": venv.state() if isinstance(venv, TrackingSB3VecEnv) else None,
        "returns": normalizer.returns.copy(),
        "rngs": _rng_states(model),
    }


def save_checkpoint(
    model: BaseAlgorithm, normalizer: VecNormalize, root: Path, state: dict[str, Any]
) -> Path:
    """Write a checkpoint of ``model`` at ``model.num_timesteps`` under ``root``, point
    ``root/latest.json`` at it and prune older ones; ``state`` goes into its ``state.json``."""
    root = Path(root)
    folder = root / f"step_{model.num_timesteps:010d}"
    folder.mkdir(parents=True, exist_ok=True)
    save_atomic(folder / MODEL, lambda p: model.save(p))
    save_atomic(folder / STATISTICS, lambda p: normalizer.save(p))
    resume = pickle.dumps(resume_state(model, normalizer))
    save_atomic(folder / RESUME, lambda p: p.write_bytes(resume))
    files = [MODEL, STATISTICS, RESUME]
    if isinstance(model, OffPolicyAlgorithm):
        save_atomic(folder / REPLAY, lambda p: model.save_replay_buffer(p))
        files.append(REPLAY)
    record = {**state, "num_timesteps": model.num_timesteps, "files": files}
    write_json_atomic(folder / STATE, record)
    write_json_atomic(root / LATEST, {"folder": folder.name, "num_timesteps": model.num_timesteps})
    _prune(root, folder)
    return folder


def _step_folders(root: Path) -> list[Path]:
    """The checkpoint folders under ``root``, oldest first."""
    if not root.is_dir():
        return []
    return sorted(p for p in root.iterdir() if p.is_dir() and STEP_FOLDER.fullmatch(p.name))


def _prune(root: Path, newest: Path) -> None:
    """Remove the checkpoints older than ``newest`` but the ``KEEP_CHECKPOINTS - 1`` newest of
    them (a folder of a later step, left by an odd history, is kept)."""
    older = [p for p in _step_folders(root) if p.name < newest.name]
    for old in older[: max(len(older) - (KEEP_CHECKPOINTS - 1), 0)]:
        shutil.rmtree(old, ignore_errors=True)


def _newest_written(root: Path, below: Path | None = None) -> Path | None:
    """The newest checkpoint folder under ``root`` (older than ``below`` if given) whose
    ``state.json`` was written; a folder without one was being written when the run stopped."""
    folders = [p for p in _step_folders(root) if below is None or p.name < below.name]
    return next((p for p in reversed(folders) if (p / STATE).exists()), None)


def _fix(root: Path, folder: Path) -> str:
    """How to get past the damaged checkpoint ``folder``."""
    older = _newest_written(root, below=folder)
    if older is None:
        return (
            f"no older checkpoint is left to resume from: give a new --out, or delete {root} to "
            "train from step 0"
        )
    return f"delete {folder} and {root / LATEST} to resume from the older {older}"


def _pointed_folder(pointer: Path) -> Path:
    """The checkpoint folder ``latest.json`` names; ValueError naming it if it is damaged."""
    root = pointer.parent
    fix = f"delete {pointer}: the run then resumes from the newest complete checkpoint in {root}"
    try:
        name = json.loads(pointer.read_text())["folder"]
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError) as exc:
        raise ValueError(
            f"{pointer}: not a checkpoint pointer ({type(exc).__name__}: {exc}); {fix}"
        ) from None
    if not isinstance(name, str) or not STEP_FOLDER.fullmatch(name):
        raise ValueError(f"{pointer}: {name!r} is not a checkpoint folder name; {fix}")
    if not (root / name).is_dir():
        raise ValueError(f"{pointer} names {root / name}, which does not exist; {fix}")
    return root / name


def _state_problem(state: object) -> str | None:
    """What is wrong with a parsed ``state.json``, or None."""
    if not isinstance(state, dict):
        return f"a JSON object expected, got {type(state).__name__}"
    if not isinstance(state.get("num_timesteps"), int):
        return "no integer num_timesteps"
    files = state.get("files")
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        return "no list of files (a checkpoint of an older wheelchair_gym lacks the resume state)"
    if not isinstance(state.get("best"), (dict, type(None))):
        return "best is not an object or null"
    if not isinstance(state.get("last_eval"), int):
        return "no integer last_eval"
    return None


def checked_state(root: Path, folder: Path) -> dict[str, Any]:
    """The ``state.json`` of checkpoint ``folder``, with every file it lists present; a
    ValueError naming what is damaged and the way past it otherwise."""
    path = folder / STATE
    try:
        state = json.loads(path.read_text())
        problem = _state_problem(state)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        problem = f"{type(exc).__name__}: {exc}"
    if problem is not None:
        raise ValueError(f"{path}: not a checkpoint state ({problem}); {_fix(root, folder)}")
    missing = [f for f in state["files"] if not (folder / f).is_file()]
    if missing:
        raise ValueError(
            f"checkpoint {folder} is incomplete: {', '.join(missing)} missing; {_fix(root, folder)}"
        )
    return state


def latest_checkpoint(root: Path) -> tuple[Path, dict[str, Any]] | None:
    """The folder and ``state.json`` of the checkpoint to resume from under ``root``: the one
    ``latest.json`` names, or without that pointer the newest one whose ``state.json`` was
    written; None where there is none. A damaged pointer or checkpoint is a ValueError."""
    root = Path(root)
    pointer = root / LATEST
    folder = _pointed_folder(pointer) if pointer.exists() else _newest_written(root)
    if folder is None:
        return None
    return folder, checked_state(root, folder)


def _read(path: Path, what: str, load: Callable[[Path], Any]) -> Any:
    """``load(path)``, or a ValueError naming ``path`` as an unreadable ``what``."""
    try:
        return load(path)
    except Exception as exc:  # unpickling and unzipping raise anything
        raise ValueError(
            f"{path}: unreadable {what} ({type(exc).__name__}: {exc}); "
            f"{_fix(path.parent.parent, path.parent)}"
        ) from None


def _load_resume(path: Path) -> dict[str, Any]:
    """The contents of ``resume.pkl``."""
    resume = pickle.loads(path.read_bytes())
    if not isinstance(resume, dict) or set(resume) != set(RESUME_KEYS):
        raise ValueError(f"a dict of {list(RESUME_KEYS)} expected")
    return resume


def _restore(model: BaseAlgorithm, normalizer: VecNormalize, resume: dict[str, Any]) -> None:
    """Put the training env, VecNormalize's returns and the RNGs back as ``resume`` has them."""
    if resume["env"] is None:
        warnings.warn(
            "resuming a PyBullet run: its physics is not in the checkpoint, so the envs restart "
            "their episodes and the run is not bit-identical to an uninterrupted one",
            stacklevel=3,
        )
        model._last_obs = None  # make learn() reset the envs
    else:
        normalizer.venv.restore(resume["env"])
    normalizer.returns = resume["returns"]
    _set_rng_states(model, resume["rngs"])


def load_checkpoint(
    folder: Path, venv: VecEnv, algorithm: type[BaseAlgorithm]
) -> tuple[VecNormalize, BaseAlgorithm]:
    """The VecNormalize around the new ``venv`` and the model of checkpoint ``folder``, with the
    env, the RNGs and (off-policy) the replay buffer as they were when it was written."""
    normalizer = _read(
        folder / STATISTICS, "VecNormalize statistics", lambda p: VecNormalize.load(str(p), venv)
    )
    model = _read(
        folder / MODEL,
        f"{algorithm.__name__} model",
        lambda p: algorithm.load(p, env=normalizer, device="cpu", force_reset=False),
    )
    if isinstance(model, OffPolicyAlgorithm):
        _read(folder / REPLAY, "replay buffer", model.load_replay_buffer)
    _restore(model, normalizer, _read(folder / RESUME, "resume state", _load_resume))
    return normalizer, model
