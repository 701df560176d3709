"""Training configs: one YAML file per agent, validated strictly. The shipped ones
(``wheelchair_gym/configs/<name>.yaml``, installed with the package) load by name.

A config file::

    algorithm: PPO                    # PPO | SAC | RecurrentPPO (sb3-contrib)
    env_id: wheelchair_gym/WheelchairTrackResidual-v0
    env_kwargs: {backend: analytic, residual_fraction: 0.25}
    n_envs: 16                        # robots stepped together (analytic: one batched call)
    normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}   # VecNormalize kwargs
    seeds: [0, 1, 2]                  # the seeds this agent is trained with (first = default)
    total_timesteps: 300000
    policy: MlpPolicy                 # MlpLstmPolicy for RecurrentPPO (the default)
    policy_kwargs: {net_arch: [64, 64], log_std_init: -3.0, activation_fn: tanh}
    zero_init_action: true            # zero the last policy layer: the mean action starts at 0
    hyperparameters: {learning_rate: 3.0e-4, n_steps: 256, ...}   # the algorithm's kwargs
    eval: {freq: 50000, seeds: [1000, 1001], env_kwargs: {}}      # periodic evaluation
    checkpoint_freq: 50000            # env steps between checkpoints

Every mistake (unknown key, unknown algorithm, unknown env id, a wrong env keyword, a wrong
hyperparameter name) raises ValueError naming the key, before any env or model is built.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from wheelchair_gym.envs import ENV_IDS
from wheelchair_gym.envs.config import env_config, registered_kwargs
from wheelchair_gym.evaluation.policies import sb3_algorithm
from wheelchair_gym.validation import integer, positive_int

POLICIES = {"PPO": "MlpPolicy", "SAC": "MlpPolicy", "RecurrentPPO": "MlpLstmPolicy"}
"""The algorithms a config may name, each with the one policy class it takes for the flat
observation vector."""
CONFIG_KEYS = {
    "algorithm",
    "env_id",
    "env_kwargs",
    "n_envs",
    "normalize",
    "seeds",
    "total_timesteps",
    "policy",
    "policy_kwargs",
    "zero_init_action",
    "hyperparameters",
    "eval",
    "checkpoint_freq",
}
REQUIRED_KEYS = ("algorithm", "env_id", "total_timesteps")
NORMALIZE_KEYS = {"norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma", "epsilon"}
EVAL_KEYS = {"freq", "seeds", "env_kwargs"}
ACTIVATIONS = {"tanh": "Tanh", "relu": "ReLU", "elu": "ELU", "leaky_relu": "LeakyReLU"}
"""Names accepted for ``policy_kwargs.activation_fn`` -> the torch.nn class."""
RESERVED_HYPERPARAMETERS = ("policy", "env", "seed", "tensorboard_log", "verbose", "device")
"""Algorithm arguments the trainer sets itself."""


@dataclass(frozen=True)
class EvalSettings:
    """Periodic evaluation: every ``freq`` env steps, one episode per seed on the training env id
    with ``env_kwargs`` merged over the training kwargs."""

    freq: int = 50_000
    seeds: tuple[int, ...] = (1000, 1001)
    env_kwargs: dict = field(default_factory=dict)


@dataclass(frozen=True)
class TrainConfig:
    """One agent's training recipe; see the module docstring for the file format."""

    algorithm: str
    env_id: str
    total_timesteps: int
    env_kwargs: dict = field(default_factory=dict)
    n_envs: int = 1
    normalize: dict = field(default_factory=lambda: {"norm_obs": True, "norm_reward": True})
    seeds: tuple[int, ...] = (0,)
    policy: str = "MlpPolicy"
    policy_kwargs: dict = field(default_factory=dict)
    zero_init_action: bool = False
    hyperparameters: dict = field(default_factory=dict)
    eval: EvalSettings = EvalSettings()
    checkpoint_freq: int = 50_000
    source: str = ""

    @property
    def seed(self) -> int:
        """The default seed (the first of ``seeds``)."""
        return self.seeds[0]

    @property
    def train_env_kwargs(self) -> dict:
        """The env keywords: the id's registered defaults, then ``env_kwargs``."""
        return registered_kwargs(self.env_id, **self.env_kwargs)

    @property
    def eval_env_kwargs(self) -> dict:
        return {**self.train_env_kwargs, **self.eval.env_kwargs}

    def with_overrides(self, timesteps: int | None = None, seed: int | None = None):
        """This config with ``total_timesteps`` and the seed replaced (None keeps them)."""
        cfg = self
        if timesteps is not None:
            cfg = replace(cfg, total_timesteps=positive_int("timesteps", timesteps))
        if seed is not None:
            cfg = replace(cfg, seeds=(integer("seed", seed),))
        return cfg

    def to_dict(self) -> dict[str, Any]:
        """Plain data (the YAML file's keys), for the run record and the agent sidecar."""
        return {
            "algorithm": self.algorithm,
            "env_id": self.env_id,
            "env_kwargs": self.env_kwargs,
            "n_envs": self.n_envs,
            "normalize": self.normalize,
            "seeds": list(self.seeds),
            "total_timesteps": self.total_timesteps,
            "policy": self.policy,
            "policy_kwargs": self.policy_kwargs,
            "zero_init_action": self.zero_init_action,
            "hyperparameters": self.hyperparameters,
            "eval": {
                "freq": self.eval.freq,
                "seeds": list(self.eval.seeds),
                "env_kwargs": self.eval.env_kwargs,
            },
            "checkpoint_freq": self.checkpoint_freq,
        }


def _mapping(name: str, value: object, allowed: set[str] | None = None) -> dict:
    if not isinstance(value, dict):
        raise ValueError(f"{name} must be a mapping, got {value!r}")
    if allowed is not None:
        unknown = sorted(set(value) - allowed)
        if unknown:
            raise ValueError(f"unknown {name} key(s) {unknown}; accepted: {sorted(allowed)}")
    return dict(value)


def _seeds(name: str, value: object) -> tuple[int, ...]:
    if not isinstance(value, (list, tuple)) or not value:
        raise ValueError(f"{name} must be a non-empty list of integers, got {value!r}")
    return tuple(integer(f"{name}[{i}]", v) for i, v in enumerate(value))


def _check_env_kwargs(name: str, env_id: str, kwargs: dict) -> None:
    try:
        env_config(env_id, **kwargs)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None
    except TypeError as exc:
        raise ValueError(f"{name}: {exc}") from None


def _check_hyperparameters(algorithm: str, params: dict) -> None:
    cls = sb3_algorithm(algorithm, f"algorithm {algorithm}")
    accepted = set(inspect.signature(cls.__init__).parameters) - {"self"}
    accepted -= set(RESERVED_HYPERPARAMETERS) | {"policy_kwargs"}
    unknown = sorted(set(params) - accepted)
    if unknown:
        raise ValueError(
            f"unknown hyperparameters key(s) {unknown} for {algorithm}; accepted: "
            f"{sorted(accepted)}"
        )


def _check_policy_kwargs(kwargs: dict) -> None:
    act = kwargs.get("activation_fn")
    if act is not None and act not in ACTIVATIONS:
        raise ValueError(
            f"policy_kwargs.activation_fn={act!r} is not allowed; choose one of {list(ACTIVATIONS)}"
        )


def parse_config(data: object, source: str = "") -> TrainConfig:
    """Validate the parsed YAML ``data`` into a :class:`TrainConfig`."""
    where = f"{source}: " if source else ""
    try:
        return _parse(data, source)
    except ValueError as exc:
        raise ValueError(f"{where}{exc}") from None


def _parse(data: object, source: str) -> TrainConfig:
    data = _mapping("config", data, CONFIG_KEYS)
    for key in REQUIRED_KEYS:
        if key not in data:
            raise ValueError(f"missing required key {key!r}")
    algorithm = data["algorithm"]
    if algorithm not in POLICIES:
        raise ValueError(
            f"algorithm={algorithm!r} is not allowed; choose one of {list(POLICIES)}"
        )
    env_id = data["env_id"]
    if env_id not in ENV_IDS:
        raise ValueError(f"env_id={env_id!r} is not a known env id; choose one of {list(ENV_IDS)}")
    env_kwargs = _mapping("env_kwargs", data.get("env_kwargs", {}))
    _check_env_kwargs("env_kwargs", env_id, env_kwargs)
    normalize = _mapping("normalize", data.get("normalize", {}), NORMALIZE_KEYS)
    ev = _mapping("eval", data.get("eval", {}), EVAL_KEYS)
    eval_settings = EvalSettings(
        freq=positive_int("eval.freq", ev.get("freq", EvalSettings.freq)),
        seeds=_seeds("eval.seeds", ev.get("seeds", list(EvalSettings().seeds))),
        env_kwargs=_mapping("eval.env_kwargs", ev.get("env_kwargs", {})),
    )
    _check_env_kwargs("eval.env_kwargs", env_id, {**env_kwargs, **eval_settings.env_kwargs})
    policy_kwargs = _mapping("policy_kwargs", data.get("policy_kwargs", {}))
    _check_policy_kwargs(policy_kwargs)
    hyper = _mapping("hyperparameters", data.get("hyperparameters", {}))
    _check_hyperparameters(algorithm, hyper)
    zero_init = data.get("zero_init_action", False)
    if not isinstance(zero_init, bool):
        raise ValueError(f"zero_init_action must be true or false, got {zero_init!r}")
    policy = data.get("policy", POLICIES[algorithm])
    if policy != POLICIES[algorithm]:
        raise ValueError(
            f"policy={policy!r} is not allowed; {algorithm} on the flat observations needs "
            f"{POLICIES[algorithm]!r}"
        )
    return TrainConfig(
        algorithm=algorithm,
        env_id=env_id,
        total_timesteps=positive_int("total_timesteps", data["total_timesteps"]),
        env_kwargs=env_kwargs,
        n_envs=positive_int("n_envs", data.get("n_envs", 1)),
        normalize=normalize,
        seeds=_seeds("seeds", data.get("seeds", [0])),
        policy=policy,
        policy_kwargs=policy_kwargs,
        zero_init_action=zero_init,
        hyperparameters=hyper,
        eval=eval_settings,
        checkpoint_freq=positive_int("checkpoint_freq", data.get("checkpoint_freq", 50_000)),
        source=source,
    )


def config_names() -> list[str]:
    """The configs shipped in the package (``wheelchair_gym/configs/<name>.yaml``)."""
    root = resources.files("wheelchair_gym") / "configs"
    return sorted(p.name[: -len(".yaml")] for p in root.iterdir() if p.name.endswith(".yaml"))


def load_config(name_or_path: str | Path) -> TrainConfig:
    """Read and validate a training config: a file by path, or a shipped config by name
    (``residual_ppo``; its ``source`` is then the name)."""
    source = str(name_or_path)
    if Path(source).is_file():
        file = Path(source)
    elif source in config_names():
        file = resources.files("wheelchair_gym") / "configs" / f"{source}.yaml"
    else:
        raise ValueError(
            f"config file {source} does not exist; give the path of a YAML config or a shipped "
            f"config name {config_names()}"
        )
    try:
        data = yaml.safe_load(file.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ValueError(f"{source}: not valid YAML ({exc})") from None
    return parse_config(data, source)
