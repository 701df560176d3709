"""The policies the evaluator scores: built-in controllers, stable-baselines3 models, callables.

A policy decides how the env is driven (its ``action_mode`` and ``base_controller``) and maps
observations to actions. Built-in controllers run as the env's base controller with a zero
residual, so every policy goes through the same env loop and recorder.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from gymnasium import spaces

from wheelchair_gym.control.factory import CONTROLLER_NAMES
from wheelchair_gym.envs.config import POLICY_KEYS
from wheelchair_gym.evaluation.rollout import zero_action
from wheelchair_gym.io import check_name

SB3_ALGORITHMS = ("PPO", "SAC", "TD3", "A2C", "DDPG", "RecurrentPPO")
CONTRIB_ALGORITHMS = ("RecurrentPPO",)
"""The algorithms of ``sb3_contrib`` (the rest are ``stable_baselines3``'s)."""
RL_EXTRA = 'pip install "wheelchair-gym[rl]"'
RL_MODULES = ("stable_baselines3", "sb3_contrib", "torch")
"""The top-level modules of the ``rl`` extra."""


def needs_rl(what: str, exc: ImportError) -> ValueError:
    """The error for ``what``, which needs the ``rl`` extra that failed to import (``exc``)."""
    return ValueError(
        f"{what} needs stable-baselines3 and torch, the rl extra, which is not installed "
        f"({exc}): {RL_EXTRA}"
    )


def is_rl_missing(exc: ImportError) -> bool:
    """Whether ``exc`` is the failed import of a module of the ``rl`` extra."""
    return isinstance(exc, ModuleNotFoundError) and (exc.name or "").split(".")[0] in RL_MODULES


def import_sb3(what: str):
    """The ``stable_baselines3`` module, or a ValueError naming the extra that installs it."""
    try:
        import stable_baselines3
    except ImportError as exc:
        if not is_rl_missing(exc):
            raise
        raise needs_rl(what, exc) from None
    return stable_baselines3


def sb3_algorithm(name: str, what: str):
    """The class of the SB3 algorithm ``name`` (one of :data:`SB3_ALGORITHMS`), from
    ``stable_baselines3`` or, for :data:`CONTRIB_ALGORITHMS`, ``sb3_contrib``; a ValueError
    naming the extra that installs it."""
    if name not in SB3_ALGORITHMS:
        raise ValueError(f"{what}: unknown algorithm {name!r}; expected one of {SB3_ALGORITHMS}")
    module = import_sb3(what)
    if name in CONTRIB_ALGORITHMS:
        try:
            import sb3_contrib as module
        except ImportError as exc:
            if not is_rl_missing(exc):
                raise
            raise needs_rl(what, exc) from None
    return getattr(module, name)


def episode_actor(model, normalize: Callable[[np.ndarray], np.ndarray] | None = None):
    """One episode's deterministic ``observation -> action`` of the SB3 ``model`` (its
    observations scaled by ``normalize`` first). A recurrent model's LSTM state is carried from
    step to step from a fresh start, so a new actor is needed for every episode; for the other
    models the state is None throughout."""
    state, start, going = None, np.ones((1,), dtype=bool), np.zeros((1,), dtype=bool)

    def act(obs: np.ndarray) -> np.ndarray:
        nonlocal state, start
        if normalize is not None:
            obs = normalize(obs)
        action, state = model.predict(obs, state=state, episode_start=start, deterministic=True)
        start = going
        return action

    return act


@dataclass(frozen=True)
class PolicySpec:
    """What to evaluate, picklable so that worker processes can rebuild it.

    :param label: the name in reports (controller name, model file stem, ``module:function``);
        model files of the same stem are told apart by their folders (:func:`resolve_policies`).
    :param kind: ``controller``, ``sb3`` or ``callable``.
    :param target: controller name, path of the model zip, or ``module:function``.
    :param env_kwargs: what the policy needs of the env (its
        :data:`~wheelchair_gym.envs.config.POLICY_KEYS`).
    :param robot: the robot a learned policy was trained for (it is scored on that robot's
        scenarios only); None for policies that drive any robot.
    """

    label: str
    kind: str
    target: str
    env_kwargs: dict = field(default_factory=dict)
    robot: str | None = None

    @property
    def folder(self) -> str:
        """The folder of this policy's episode files (the label, ``/`` and ``:`` made ``_``)."""
        return self.label.replace("/", "_").replace(":", "_")

    def files(self) -> list[Path]:
        """The files whose contents are the policy: an SB3 model and the normalisation statistics
        beside it, or the module file of a callable."""
        if self.kind == "sb3":
            model = Path(self.target)
            return [model, model.with_name(model.stem + "_vecnormalize.pkl")]
        if self.kind == "callable":
            spec = importlib.util.find_spec(self.target.partition(":")[0])
            return [Path(spec.origin)] if spec is not None and spec.has_location else []
        return []


def _sb3_metadata(path: Path) -> dict:
    """The sidecar ``<model>.json`` written by ``wheelchair-gym train`` (algorithm, env kwargs)."""
    meta_path = path.with_suffix(".json")
    if not meta_path.exists():
        return {}
    try:
        return json.loads(meta_path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{meta_path}: not a readable JSON metadata file ({exc})") from None


def resolve_policy(text: str) -> PolicySpec:
    """``2tsm`` (a controller name), ``path/to/model.zip`` or ``package.module:function``."""
    if text in CONTROLLER_NAMES:
        return PolicySpec(
            text, "controller", text, {"action_mode": "residual", "base_controller": text}
        )
    path = Path(text)
    if path.suffix == ".zip":
        if not path.is_file():
            raise ValueError(f"model file {path} does not exist")
        meta = _sb3_metadata(path)
        trained = meta.get("env_kwargs", {})
        env_kwargs = {k: trained[k] for k in POLICY_KEYS if k in trained}
        return PolicySpec(path.stem, "sb3", str(path.resolve()), env_kwargs, meta.get("robot"))
    if ":" in text:
        module, _, name = text.partition(":")
        try:
            found = getattr(importlib.import_module(module), name)
        except (ImportError, AttributeError, ValueError) as exc:
            raise ValueError(f"cannot import policy callable {text!r}: {exc}") from None
        if not callable(found):
            raise ValueError(
                f"policy {text!r} is a {type(found).__name__}, not callable: give "
                "package.module:function, a function (or a class whose instances are) mapping an "
                "observation to an action"
            )
        return PolicySpec(text, "callable", text, {})
    raise ValueError(
        f"unknown policy {text!r}: give a controller name {list(CONTROLLER_NAMES)}, the path of "
        "a stable-baselines3 model .zip, or a callable as package.module:function"
    )


def resolve_policies(texts: Sequence[str]) -> list[PolicySpec]:
    """:func:`resolve_policy` of each of ``texts``, labelled apart: model files of the same stem
    (every ``train`` run writes ``agent.zip``) get the folders above them in their labels until
    the labels differ, so ``runs/a/agent.zip`` and ``runs/b/agent.zip`` become ``a/agent`` and
    ``b/agent``."""
    specs = [resolve_policy(text) for text in texts]
    depth = 0
    while True:
        counts = Counter(s.label for s in specs)
        depth += 1
        relabelled = [
            _with_folders(s, depth) if s.kind == "sb3" and counts[s.label] > 1 else s for s in specs
        ]
        if relabelled == specs:
            return specs
        specs = relabelled


def _with_folders(spec: PolicySpec, depth: int) -> PolicySpec:
    path = Path(spec.target)
    label = "/".join([*path.parent.parts[1:][-depth:], path.stem])
    return replace(spec, label=label)


def check_policies(specs: Sequence[PolicySpec]) -> None:
    """Fail unless every policy has a label of its own that is usable as a folder name (its
    episode files are written under it)."""
    seen: dict[str, PolicySpec] = {}
    for spec in specs:
        check_name(spec.folder, f"policy {spec.target!r}: label")
        other = seen.setdefault(spec.folder, spec)
        if other is spec:
            continue
        if other.target == spec.target:
            raise ValueError(f"policy {spec.target!r} is given more than once; give it once")
        raise ValueError(
            f"policies {other.target!r} (label {other.label!r}) and {spec.target!r} (label "
            f"{spec.label!r}) would write their episodes to the same folder {spec.folder!r}; "
            "rename one of them"
        )


def _check_spaces(label: str, model_obs, model_act, env_obs, env_act) -> None:
    if model_obs != env_obs or model_act != env_act:
        raise ValueError(
            f"policy {label!r} does not fit the scenario: model observation space {model_obs} vs "
            f"env {env_obs}; model action space {model_act} vs env {env_act}. Evaluate it on "
            "the env (robot, action_mode) it was trained on."
        )


def _load_normalizer(path: Path, env):
    """The VecNormalize statistics ``<model>_vecnormalize.pkl`` beside the model ``path``, frozen,
    or None. The sidecar's ``vecnormalize`` says whether the model needs them; a model without
    that key uses the file when it is there (as SB3's zoo does)."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    stats = path.with_name(path.stem + "_vecnormalize.pkl")
    needed = _sb3_metadata(path).get("vecnormalize")
    if needed is False or (needed is None and not stats.exists()):
        return None
    if not stats.is_file():
        raise ValueError(
            f"{path} was trained on VecNormalize-scaled observations but {stats} is missing; "
            f"copy the {stats.name} saved with the model beside it (without it the agent sees "
            "unscaled observations and scores far worse)"
        )
    try:
        normalizer = VecNormalize.load(str(stats), DummyVecEnv([lambda: env]))
    except Exception as exc:  # a corrupt pickle or another env's statistics raise many kinds
        raise ValueError(
            f"{stats}: not the VecNormalize statistics of {path.name} for this env "
            f"({type(exc).__name__}: {exc}); copy the file saved with the model beside it"
        ) from None
    normalizer.training = False
    return normalizer


def _load_sb3(spec: PolicySpec, env) -> Callable[[np.ndarray], np.ndarray]:
    path = Path(spec.target)
    algo = _sb3_metadata(path).get("algorithm", "PPO")
    cls = sb3_algorithm(algo, f"policy {path}")
    try:
        model = cls.load(path, device="cpu")
    except Exception as exc:  # a corrupt zip raises many kinds
        raise ValueError(
            f"{path}: cannot load a {algo} model ({type(exc).__name__}: {exc})"
        ) from None
    _check_spaces(
        spec.label,
        model.observation_space,
        model.action_space,
        env.observation_space,
        env.action_space,
    )
    normalizer = _load_normalizer(path, env)
    return episode_actor(model, None if normalizer is None else normalizer.normalize_obs)


def make_actor(spec: PolicySpec, env) -> Callable[[np.ndarray], np.ndarray]:
    """One episode's observation -> action for ``env`` (a recurrent agent's state starts
    fresh); checks that the policy fits the env's spaces."""
    if spec.kind == "controller":
        return zero_action(env)
    if spec.kind == "sb3":
        return _load_sb3(spec, env)
    module, _, name = spec.target.partition(":")
    fn = getattr(importlib.import_module(module), name)
    if isinstance(fn, type):
        fn = fn()
    try:
        probe = np.asarray(fn(env.observation_space.sample()))
    except TypeError as exc:
        raise ValueError(
            f"policy {spec.label!r} cannot be called with an observation ({exc}): give a "
            "function of one argument, the observation, that returns an action"
        ) from None
    if not isinstance(env.action_space, spaces.Box) or probe.shape != env.action_space.shape:
        raise ValueError(
            f"policy {spec.label!r} returned an action of shape {probe.shape}; the env's action "
            f"space is {env.action_space}"
        )
    return fn
