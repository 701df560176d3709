"""Training RL agents on the tracking tasks with stable-baselines3 (docs/architecture.md §2).

:func:`train` reads a YAML config (:mod:`.config`), builds the VecEnv (:mod:`.vec_env`), evaluates
periodically through the shared evaluator and checkpoints (:mod:`.callbacks`,
:mod:`.checkpoints`), and resumes a killed run (:mod:`.trainer`). :mod:`.curves` draws learning
curves from the tensorboard logs; :mod:`.cli` adds the ``train`` command.
"""

import importlib

_EXPORTS = {
    "TrainConfig": "config",
    "load_config": "config",
    "TrainResult": "trainer",
    "train": "trainer",
}
"""The package's names and their modules, imported on first use: the trainer imports torch and
stable-baselines3 (the rl extra), which commands that train nothing never need."""

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
