"""Training RL agents on the tracking tasks with stable-baselines3 (docs/architecture.md §2).

:func:`train` reads a YAML config (:mod:`.config`), builds the VecEnv (:mod:`.vec_env`), evaluates
periodically through the shared evaluator and checkpoints (:mod:`.callbacks`,
:mod:`.checkpoints`), and resumes a killed run (:mod:`.trainer`). :mod:`.curves` draws learning
curves from the tensorboard logs; :mod:`.cli` adds the ``train`` command.
"""

from wheelchair_gym.training.config import TrainConfig, load_config
from wheelchair_gym.training.trainer import TrainResult, train

__all__ = ["TrainConfig", "TrainResult", "load_config", "train"]
