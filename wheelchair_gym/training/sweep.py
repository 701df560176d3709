"""Training sweeps: seeds x configs (a grid) or an Optuna search (docs/scaling.md §5).

Every run is a :func:`~wheelchair_gym.training.trainer.train` of its own, in its own folder
``OUT/runs/<config id>-seed<seed>/`` (its resolved ``config.yaml`` beside the train outputs), so
a sweep started again resumes each run from its checkpoint and skips finished ones. The
objective is the shared evaluator's metric of the run's last periodic evaluation
(``eval/<metric>``, lower is better), averaged over the seeds of a config.

- **Grid** (``--grid key=v1,v2 ...``, dotted config keys): every combination x every seed, one
  run each; locally one after another, on Ray one Ray Tune trial per run.
- **Search** (``--search N --space FILE``): N Optuna trials, each a config sampled from the
  space and trained for every seed in turn, reporting each evaluation; an unpromising trial is
  pruned (Optuna's MedianPruner locally; Ray Tune's ASHA scheduler with Tune's OptunaSearch on
  Ray). The study lives in ``OUT/study.db``: a sweep started again runs the trials still missing
  and retries a trial that was killed with the same config. Every entry of the space is checked
  before the first trial: its every choice and both ends of its range must make a valid config
  (:meth:`Sweep.resolve`, hyperparameter ranges included). Locally, a trial whose combination
  of values the config checks refuse is failed and the search goes on; one that raises is
  failed (not queued again) and the error stops the search.

The summary (:func:`summarize`: every run's config, seed, status and final metrics; per config
the objective's mean over seeds; the best config among those whose every seed completed) is
written to ``OUT/summary.json`` and ``OUT/summary.csv``.
"""

from __future__ import annotations

import copy
import csv
import hashlib
import inspect
import io
import itertools
import json
import math
import numbers
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import KVWriter

from wheelchair_gym.io import write_json_atomic, write_text_atomic
from wheelchair_gym.training.callbacks import EVAL_METRICS
from wheelchair_gym.training.config import TrainConfig, load_config, parse_config
from wheelchair_gym.training.trainer import train
from wheelchair_gym.validation import finite, flag, integer, load_yaml, number, positive_int

OBJECTIVES = (*EVAL_METRICS, "tipped")
"""Metrics a sweep may minimise (the ``eval/*`` means of the training evaluations)."""
STUDY = "sweep"
Report = Callable[[float], None]


# ---------------------------------------------------------------------------- arguments


def parse_seeds(text: str) -> tuple[int, ...]:
    """``0-4`` -> (0, 1, 2, 3, 4); ``0,2,5`` -> (0, 2, 5); ``3`` -> (3,)."""
    problem = (
        f"--seeds must be a range A-B or a comma-separated list of distinct integers >= 0 "
        f"(e.g. 0-4 or 0,2,5), got {text!r}"
    )
    try:
        if "-" in text:
            low, high = (int(part) for part in text.split("-"))
            seeds = tuple(range(low, high + 1))
        else:
            seeds = tuple(int(part) for part in text.split(","))
    except ValueError:
        raise ValueError(problem) from None
    if not seeds or min(seeds) < 0 or len(set(seeds)) != len(seeds):
        raise ValueError(problem)
    return seeds


def _value(text: str) -> Any:
    """A grid value: an integer, a float (``3e-4`` too), or what YAML makes of it."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return yaml.safe_load(text)


def parse_grid(items: Sequence[str]) -> dict[str, list]:
    """``["hyperparameters.learning_rate=1e-4,3e-4", "n_envs=8,16"]`` -> key -> values."""
    grid: dict[str, list] = {}
    for item in items:
        key, sep, values = item.partition("=")
        parts = [v.strip() for v in values.split(",")]
        if not sep or not key.strip() or not all(parts):
            raise ValueError(
                f"--grid {item!r} is not KEY=V1,V2,...: give a dotted config key and "
                "comma-separated values, e.g. --grid hyperparameters.learning_rate=1e-4,3e-4"
            )
        if key.strip() in grid:
            raise ValueError(f"--grid names {key.strip()!r} twice; list all its values once")
        grid[key.strip()] = [_value(v) for v in parts]
    return grid


def load_space(path: str | Path) -> dict:
    """The search space file: dotted config key -> ``{low, high[, log]}`` (an integer range
    when both bounds are integers) or ``{choices: [...]}``, as Optuna distributions."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(
            f"--space {path} does not exist; give a YAML file of dotted config keys, e.g. "
            "'hyperparameters.learning_rate: {low: 1.0e-5, high: 1.0e-3, log: true}'"
        )
    data = load_yaml(path.read_text(encoding="utf-8"), f"--space {path}")
    return space_from_dict(data, f"--space {path}")


def space_from_dict(data: object, where: str) -> dict:
    """A search space (key -> ``{low, high[, log]}`` or ``{choices: [...]}``) as Optuna
    distributions, each entry checked; ``where`` names its source in errors."""
    if not isinstance(data, dict) or not data:
        raise ValueError(f"{where} must map keys to ranges, got {data!r}")
    space = {}
    for key, spec in data.items():
        if not isinstance(key, str) or not key:
            raise ValueError(f"{where}: the key {key!r} must be a dotted config key")
        space[key] = _distribution(f"{where}: {key}", spec)
    return space


def _distribution(at: str, spec: object):
    """One entry of a search space as an Optuna distribution: ``{choices: [...]}``, or an
    integer range when both bounds are integers, else a float range."""
    import optuna

    form = "{low, high[, log]} or {choices: [...]}"
    if isinstance(spec, dict) and set(spec) == {"choices"}:
        return optuna.distributions.CategoricalDistribution(_choices(at, spec["choices"]))
    if not (isinstance(spec, dict) and {"low", "high"} <= set(spec) <= {"low", "high", "log"}):
        raise ValueError(f"{at} must be {form}, got {spec!r}")
    low, high = spec["low"], spec["high"]
    for end, value in (("low", low), ("high", high)):
        finite(f"{at}: {end}", value)
    if low > high:
        raise ValueError(f"{at}: low {low!r} is above high {high!r}; swap them")
    log = flag(f"{at}: log (unquoted true or false)", spec.get("log", False))
    whole = all(isinstance(v, numbers.Integral) for v in (low, high))
    kind = optuna.distributions.IntDistribution if whole else optuna.distributions.FloatDistribution
    try:
        return kind(low, high, log=log)
    except ValueError as exc:
        raise ValueError(f"{at}: {exc}") from None


def _choices(at: str, choices: object) -> list:
    """``choices``: a non-empty list of what Optuna can store (numbers, strings, booleans,
    null)."""
    if not isinstance(choices, list) or not choices:
        raise ValueError(f"{at}: choices must be a non-empty list, got {choices!r}")
    for i, choice in enumerate(choices):
        if choice is not None and not isinstance(choice, (bool, int, float, str)):
            raise ValueError(
                f"{at}: choices[{i}] = {choice!r} is a {type(choice).__name__}; a choice must "
                "be a number, a string, true/false or null"
            )
    return choices


def check_space(sweep: Sweep, space: dict) -> None:
    """ValueError unless every choice and both ends of every range of ``space`` make a valid
    config (:meth:`Sweep.resolve`), naming the entry and the value."""
    for key, dist in space.items():
        for label, value in _extremes(dist):
            try:
                sweep.resolve({key: value})
            except ValueError as exc:
                raise ValueError(
                    f"--space entry {key}: its {label} {value!r} is refused: {exc}"
                ) from None


def _extremes(dist) -> list[tuple[str, Any]]:
    """The values of a distribution that bound what it samples: its choices, or its ends."""
    if hasattr(dist, "choices"):
        return [(f"choices[{i}]", choice) for i, choice in enumerate(dist.choices)]
    return [("low", dist.low), ("high", dist.high)]


# ---------------------------------------------------------------------------- hyperparameters


def _defaults(config: TrainConfig) -> dict[str, Any]:
    """The algorithm's hyperparameters and their defaults (its constructor's signature)."""
    from wheelchair_gym.evaluation.policies import sb3_algorithm

    cls = sb3_algorithm(config.algorithm, f"algorithm {config.algorithm}")
    parameters = inspect.signature(cls).parameters
    return {name: p.default for name, p in parameters.items()}


def check_hyperparameters(config: TrainConfig) -> None:
    """ValueError naming a hyperparameter of the wrong type or outside its valid range."""
    _check_hyperparameter_types(config)
    _check_hyperparameter_ranges(config)


def _check_hyperparameter_types(config: TrainConfig) -> None:
    """Each hyperparameter given of its default's kind: a bool, an integer or a number."""
    defaults = _defaults(config)
    for name, value in config.hyperparameters.items():
        default, at = defaults[name], f"hyperparameters.{name}"
        if isinstance(default, bool):
            flag(at, value)
        elif isinstance(default, int):
            integer(at, value)
        elif isinstance(default, float):
            finite(at, value)


def _check_hyperparameter_ranges(config: TrainConfig) -> None:
    """A learning rate in (0, 1], a discount or smoothing factor in [0, 1], counts >= 1, a PPO
    rollout (``n_steps x n_envs``) no longer than the training, a batch no larger than the
    data it is drawn from (the rollout, or SAC's replay buffer)."""
    given, defaults = config.hyperparameters, _defaults(config)
    if "learning_rate" in given:
        number("hyperparameters.learning_rate", given["learning_rate"], 0.0, 1.0, open_low=True)
    for name in ("gamma", "gae_lambda", "tau"):
        if name in given:
            number(f"hyperparameters.{name}", given[name], 0.0, 1.0)
    for name in ("n_epochs", "n_steps", "buffer_size", "batch_size"):
        if name in given:
            positive_int(f"hyperparameters.{name}", given[name])
    size = {**defaults, **given}
    if config.algorithm == "PPO":
        pool = size["n_steps"] * config.n_envs
        source = f"the rollout it is drawn from (n_steps x n_envs = {size['n_steps']} x "
        source += f"{config.n_envs})"
        if pool > config.total_timesteps:
            raise ValueError(
                f"hyperparameters.n_steps {size['n_steps']} x n_envs {config.n_envs} = {pool} "
                f"steps a rollout, more than total_timesteps {config.total_timesteps}; at most "
                f"{config.total_timesteps // config.n_envs}"
            )
    else:
        pool, source = size["buffer_size"], "the replay buffer it is drawn from (buffer_size)"
    if size["batch_size"] > pool:
        raise ValueError(
            f"hyperparameters.batch_size {size['batch_size']} is more than {source}, {pool}; "
            f"at most {pool}"
        )


# ---------------------------------------------------------------------------- runs


def apply_overrides(data: dict, overrides: dict[str, Any]) -> dict:
    """A copy of the config mapping ``data`` with each dotted key set."""
    data = copy.deepcopy(data)
    for key, value in overrides.items():
        node, *path = data, *key.split(".")
        for part in path[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ValueError(f"config key {key!r}: {part!r} is not a mapping")
            node = child
        node[path[-1]] = value
    return data


def config_id(overrides: dict[str, Any]) -> str:
    """A stable folder-safe name of a config: ``base``, or ``c`` and 8 hex digits."""
    if not overrides:
        return "base"
    text = json.dumps(overrides, sort_keys=True)
    return "c" + hashlib.sha256(text.encode()).hexdigest()[:8]


@dataclass(frozen=True)
class Sweep:
    """What a sweep trains: the base config's mapping, the seeds, the objective, the folder."""

    base: dict
    source: str
    seeds: tuple[int, ...]
    metric: str
    out: Path

    def resolve(self, overrides: dict[str, Any]) -> TrainConfig:
        """The validated config of ``overrides`` (hyperparameter ranges included,
        :func:`check_hyperparameters`); a ValueError naming the key otherwise."""
        try:
            config = parse_config(apply_overrides(self.base, overrides), self.source)
            check_hyperparameters(config)
        except ValueError as exc:
            raise ValueError(f"config {overrides}: {exc}") from None
        return config

    def folder(self, overrides: dict[str, Any], seed: int) -> Path:
        return self.out / "runs" / f"{config_id(overrides)}-seed{seed}"

    def train_run(self, overrides: dict[str, Any], seed: int, report: Report | None) -> float:
        """Train (or resume) one run, calling ``report(value)`` at each evaluation; the final
        evaluation's objective. A run stopped by an exception (a pruning, an interrupt) is
        marked ``stopped``; its checkpoints stay, so it resumes."""
        folder = self.folder(overrides, seed)
        config = folder / "config.yaml"
        write_text_atomic(config, yaml.safe_dump(apply_overrides(self.base, overrides)))
        record = {"config": overrides, "seed": seed, "status": "running"}
        write_json_atomic(folder / "sweep_run.json", record)
        callbacks = [_Reporter(self.metric, report)] if report else []
        try:
            train(config, folder, seed=seed, progress=False, extra_callbacks=callbacks)
        except BaseException:
            write_json_atomic(folder / "sweep_run.json", {**record, "status": "stopped"})
            raise
        write_json_atomic(folder / "sweep_run.json", {**record, "status": "complete"})
        return _final(folder)[self.metric]

    def train_config(self, overrides: dict[str, Any], report: Report | None = None) -> float:
        """Every seed of one config in turn; the objective's mean over the seeds."""
        return _mean([self.train_run(overrides, seed, report) for seed in self.seeds])


def _final(folder: Path) -> dict[str, float]:
    return json.loads((folder / "eval_history.json").read_text())[-1]


def _mean(values: Sequence[float]) -> float:
    return math.fsum(values) / len(values)


class _Writer(KVWriter):
    """An SB3 logger output that passes each dumped ``eval/<metric>`` on to ``report``."""

    def __init__(self, metric: str, report: Report) -> None:
        self.key, self.report = f"eval/{metric}", report

    def write(self, key_values: dict, key_excluded: dict, step: int = 0) -> None:
        if self.key in key_values:
            self.report(float(key_values[self.key]))

    def close(self) -> None:
        """Nothing to close."""


class _Reporter(BaseCallback):
    """Adds a :class:`_Writer` to the model's logger, where the evaluations are logged."""

    def __init__(self, metric: str, report: Report) -> None:
        super().__init__()
        self.writer = _Writer(metric, report)

    def _on_training_start(self) -> None:
        self.model.logger.output_formats.append(self.writer)

    def _on_step(self) -> bool:
        return True


def grid_points(grid: dict[str, list]) -> list[dict[str, Any]]:
    """Every combination of the grid's values (one config without a grid)."""
    return [dict(zip(grid, values, strict=True)) for values in itertools.product(*grid.values())]


def make_sweep(config: str, seeds: str | None, metric: str, out: str | Path) -> Sweep:
    """The sweep of ``--config`` (a shipped name or a file), checked before any training."""
    if metric not in OBJECTIVES:
        raise ValueError(f"--metric {metric!r} is not an objective; choose one of {OBJECTIVES}")
    cfg = load_config(config)
    chosen = parse_seeds(seeds) if seeds is not None else cfg.seeds
    return Sweep(cfg.to_dict(), cfg.source, chosen, metric, Path(out))


# ---------------------------------------------------------------------------- executors


def run_grid(sweep: Sweep, grid: dict[str, list], executor: str, address: str | None) -> None:
    """Train every grid point for every seed (docs/scaling.md §5)."""
    points = grid_points(grid)
    for point in points:
        sweep.resolve(point)
    if executor == "local":
        for point in points:
            for seed in sweep.seeds:
                sweep.train_run(point, seed, None)
        return
    from ray import tune

    runs = [{"overrides": p, "seed": s} for p in points for s in sweep.seeds]
    _fit(
        sweep,
        address,
        tune.with_parameters(_tune_run, sweep=sweep),
        param_space={"run": tune.grid_search(runs)},
        tune_config=tune.TuneConfig(),
        name="grid",
    )


def _tune_run(config: dict, sweep: Sweep) -> None:
    """A Ray Tune trial of a grid: one run."""
    from ray import tune

    run = config["run"]
    value = sweep.train_run(run["overrides"], run["seed"], None)
    tune.report({"objective": value})


def _tune_trial(config: dict, sweep: Sweep) -> None:
    """A Ray Tune trial of a search: one config, every seed, each evaluation reported."""
    from ray import tune

    value = sweep.train_config(config, lambda v: tune.report({"objective": v}))
    tune.report({"objective": value, "done": 1})


def _fit(sweep: Sweep, address: str | None, trainable, **kwargs) -> None:
    """Run ``trainable`` as Ray Tune trials of one CPU each, the experiment under
    ``OUT/tune/<name>``."""
    import ray
    from ray import tune

    from wheelchair_gym.evaluation.executors import connect_ray

    name = kwargs.pop("name")
    started = connect_ray(address)
    try:
        tuner = tune.Tuner(
            tune.with_resources(trainable, {"cpu": 1}),
            run_config=tune.RunConfig(
                name=name, storage_path=str(sweep.out.resolve() / "tune"), verbose=0
            ),
            **kwargs,
        )
        results = tuner.fit()
        if results.errors:
            raise ValueError(f"{len(results.errors)} sweep trial(s) failed: {results.errors[0]}")
    finally:
        if started:
            ray.shutdown()


def _study(sweep: Sweep):
    """The sweep's Optuna study in ``OUT/study.db`` (:func:`open_study`, TPE from seed 0)."""
    import optuna

    return open_study(sweep.out, STUDY, 0, optuna.pruners.MedianPruner())


def open_study(folder: Path, name: str, seed: int, pruner):
    """The Optuna study ``name`` in ``folder/study.db`` (created, or loaded to resume), TPE
    sampling from ``seed``; trials killed while running are marked failed and queued again with
    their parameters. Returns the study and its storage URL."""
    import optuna

    folder.mkdir(parents=True, exist_ok=True)
    storage = f"sqlite:///{folder.resolve() / 'study.db'}"
    study = optuna.create_study(
        storage=storage,
        study_name=name,
        direction="minimize",
        sampler=optuna.samplers.TPESampler(seed=seed),
        pruner=pruner,
        load_if_exists=True,
    )
    for trial in study.get_trials(states=(optuna.trial.TrialState.RUNNING,)):
        study.tell(trial.number, state=optuna.trial.TrialState.FAIL)
        study.enqueue_trial(trial.params)
    return study, storage


def _fits(params: dict[str, Any], space: dict) -> bool:
    """Whether every parameter of ``params`` is one ``space`` can sample."""
    for key, value in params.items():
        dist = space.get(key)
        if dist is None:
            return False
        if hasattr(dist, "choices"):
            if value not in dist.choices:
                return False
        elif not (isinstance(value, (int, float)) and dist.low <= value <= dist.high):
            return False
    return True


def _ask(study, space: dict):
    """The study's next trial over ``space``; a queued trial whose parameters do not fit it
    (queued under another space) is failed, not run."""
    import optuna

    waiting = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.WAITING,))
    for queued in waiting:  # in the order the study hands them out
        params = queued.system_attrs.get("fixed_params", {})
        if _fits(params, space):
            break
        study.tell(study.ask(), state=optuna.trial.TrialState.FAIL)
        warnings.warn(
            f"trial {queued.number} of the study was queued with {params}, which --space cannot "
            "sample; it is failed instead of run",
            stacklevel=2,
        )
    return study.ask(space)


def _run_trial(sweep: Sweep, study, trial) -> None:
    """Train a trial's config for every seed, reporting each evaluation, and tell the study how
    it ended: complete, pruned, or failed: a combination of values the config checks refuse
    (the search goes on) or an error (raised). An interrupt leaves it running: the next sweep
    queues it again."""
    import optuna

    try:
        sweep.resolve(trial.params)
    except ValueError as exc:
        study.tell(trial, state=optuna.trial.TrialState.FAIL)
        warnings.warn(f"trial {trial.number} is failed, not trained: {exc}", stacklevel=2)
        return
    steps = itertools.count()

    def report(value: float) -> None:
        trial.report(value, next(steps))
        if trial.should_prune():
            raise optuna.TrialPruned()

    try:
        value = sweep.train_config(trial.params, report)
    except optuna.TrialPruned:
        study.tell(trial, state=optuna.trial.TrialState.PRUNED)
        return
    except Exception:
        study.tell(trial, state=optuna.trial.TrialState.FAIL)
        raise
    study.tell(trial, value)


def _finished(study) -> int:
    import optuna

    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    return len(study.get_trials(states=states))


def run_search(
    sweep: Sweep, n_trials: int, space: dict, executor: str, address: str | None
) -> None:
    """N Optuna trials over ``space`` with pruning (docs/scaling.md §5)."""
    import optuna

    if not isinstance(n_trials, int) or n_trials < 1:
        raise ValueError(f"--search must be a number of trials >= 1, got {n_trials!r}")
    check_space(sweep, space)
    study, storage = _study(sweep)
    remaining = n_trials - _finished(study)
    if remaining <= 0:
        return
    if executor == "local":
        for _ in range(remaining):
            _run_trial(sweep, study, _ask(study, space))
        return
    from ray import tune
    from ray.tune.schedulers import ASHAScheduler
    from ray.tune.search.optuna import OptunaSearch

    _fit(
        sweep,
        address,
        tune.with_parameters(_tune_trial, sweep=sweep),
        tune_config=tune.TuneConfig(
            search_alg=OptunaSearch(
                space,
                metric="objective",
                mode="min",
                storage=optuna.storages.RDBStorage(storage),
                study_name=STUDY,
                seed=0,
            ),
            scheduler=ASHAScheduler(
                metric="objective", mode="min", max_t=10**6, grace_period=2, reduction_factor=3
            ),
            num_samples=remaining,
        ),
        name="search",
    )


# ---------------------------------------------------------------------------- summary


def summarize(sweep: Sweep) -> dict[str, Any]:
    """Every run under ``OUT/runs`` (config, seed, status, final metrics), the objective's
    mean over seeds per config, and the best config among those whose every seed completed."""
    runs = []
    for marker in sorted(sweep.out.glob("runs/*/sweep_run.json")):
        record = json.loads(marker.read_text())
        history = marker.parent / "eval_history.json"
        final = json.loads(history.read_text())[-1] if history.exists() else {}
        runs.append({"run": marker.parent.name, **record, "metrics": final})
    configs: dict[str, dict] = {}
    for run in runs:
        entry = configs.setdefault(
            config_id(run["config"]), {"config": run["config"], "seeds": [], "values": []}
        )
        if run["status"] == "complete":
            entry["seeds"].append(run["seed"])
            entry["values"].append(run["metrics"][sweep.metric])
    table = []
    for cid, entry in sorted(configs.items()):
        whole = sorted(entry["seeds"]) == sorted(sweep.seeds)
        mean = _mean(entry["values"]) if entry["values"] else None
        table.append(
            {
                "config_id": cid,
                "config": entry["config"],
                "seeds": sorted(entry["seeds"]),
                "objective": mean,
                "all_seeds": whole,
            }
        )
    eligible = [c for c in table if c["all_seeds"]]
    best = min(eligible, key=lambda c: c["objective"]) if eligible else None
    return {
        "metric": sweep.metric,
        "seeds": list(sweep.seeds),
        "runs": runs,
        "configs": table,
        "best": best,
    }


def write_summary(summary: dict[str, Any], out: Path) -> dict[str, Path]:
    """``OUT/summary.json`` and ``OUT/summary.csv`` (one row per run), atomically."""
    keys = sorted({k for r in summary["runs"] for k in r["metrics"]})
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["run", "config", "seed", "status", *keys])
    for r in summary["runs"]:
        config = json.dumps(r["config"], sort_keys=True)
        metrics = [r["metrics"].get(k, "") for k in keys]
        writer.writerow([r["run"], config, r["seed"], r["status"], *metrics])
    return {
        "json": write_json_atomic(out / "summary.json", summary),
        "csv": write_text_atomic(out / "summary.csv", buffer.getvalue()),
    }
