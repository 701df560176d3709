"""Same-budget tuning of the baselines' gains (docs/baselines.md §4).

Every controller is tuned the same way: an Optuna study (TPE sampler from ``seed``, the same
number of trials) over its search space in ``control/tuned/spaces.yaml``, each trial scored by
the shared evaluator on the ``tune`` suite, whose scenarios and seeds appear in no test suite.
The objective, lower is better::

    J = IQM(rmse_pos, mm) + 0.05 IQM(tv_torque, N m/s) + 100 (1 - success rate)
        + 100 step_error + 1000 yaw_rate_std (rad/s) + 2 torque_std (N m)
        + 100 (line shortfall + step shortfall)

(1 mm of tracking error weighs as much as 20 N m/s of torque total variation: the chattering
that a wheelchair user feels; a failed episode as 100 mm). The shortfalls are how far the line
and the step miss the servo checks' targets (:meth:`StraightLine.shortfall`,
:meth:`VelocityStep.shortfall`: 0 when met; a target missed by its own size weighs as a failed
episode), so that the search is pulled to gains that pass the checks. ``step_error`` is the servo's
:attr:`~wheelchair_gym.evaluation.servo_checks.VelocityStep.settled_error` on a velocity step
of its own (:data:`TUNE_STEP`: a 90 kg user, ``[0.4, -0.4]``; not the step the checks report),
so that a controller is also tuned to follow a joystick, as a chair's servo must;
``yaw_rate_std`` and ``torque_std`` are the cruise statistics of a straight line of its own
(:data:`TUNE_LINE`: 90 kg sitting 5 cm forward, 12 m at 1.2 m/s; not the line the checks
report), so that a controller is also tuned to hold a line without a limit cycle (0.01 rad/s
of yaw-rate wobble weighs as 10 mm). The line is driven at both ends and the middle of the
casters' swivel-friction range (:func:`line_frictions`) and scored by its worst: gains tuned on
one chair's casters alone hunted at 0.06-0.07 rad/s on casters at either end of the range,
leaning on a friction the next chair may not have. Gains that lose a line score
:data:`LOST_LINE_SCORE` without the suite being run. The outer loop's gains are tuned with the
inner loop's. 2TSM is searched within its design rule (thesis 3.17): ``alpha`` and the
convergence time ``t_conv`` from ``x0 = DESIGN_X0`` give ``gamma1`` and ``gamma2``.

A study lives in ``OUT/<controller>/study.db`` and each trial's episodes under
``OUT/<controller>/trials/<number>/``, so a study started again runs only the trials still
missing (a trial killed half way keeps its finished episodes). Its result, with the study's
settings, is ``OUT/<controller>/best.json``; :func:`write_defaults` stores the best gains of
every tuned controller as the plant's defaults (``control/tuned/<robot>-<plant>.yaml``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import yaml

from wheelchair_gym.control.design import design_2tsm
from wheelchair_gym.control.tuned import TUNED_DIR, tuned_file
from wheelchair_gym.evaluation.policies import PolicySpec
from wheelchair_gym.evaluation.runner import run_suite
from wheelchair_gym.evaluation.servo_checks import (
    LineLost,
    StraightLine,
    VelocityStep,
    straight_line,
    velocity_step,
)
from wheelchair_gym.evaluation.statistics import iqm
from wheelchair_gym.evaluation.suites import Suite, load_suite
from wheelchair_gym.io import write_json_atomic, write_text_atomic
from wheelchair_gym.robots import RobotSpec, get_robot

SPACES = TUNED_DIR / "spaces.yaml"
DESIGN_X0 = 0.1
"""The reference error (m, rad of the integrated velocity error) that 2TSM's convergence time
is designed for (thesis 3.17)."""
TV_WEIGHT = 0.05
FAILURE_WEIGHT = 100.0
STEP_WEIGHT = 100.0
TUNE_STEP = {"action": (0.4, -0.4), "payload": {"mass": 90.0, "offset_x": 0.05}}
"""The tuning's velocity step (apart from the one :mod:`servo_checks` reports)."""
TUNE_LINE = {
    "payload": {"mass": 90.0, "offset_x": 0.05},
    "trajectory_kwargs": {"length": 12.0, "speed": 1.2, "ramp_time": 2.0},
}
"""The tuning's straight line (apart from the one :mod:`servo_checks` reports)."""
YAW_WEIGHT = 1000.0
TORQUE_STD_WEIGHT = 2.0
SHORTFALL_WEIGHT = 100.0
LOST_LINE_SCORE = 1000.0
"""``J`` of gains that lose a tuning line (or tip on it), given without running the suite: worse
than every study's best (the stored ones 106-393), though a trial that holds its lines and
misses their targets by far can score more."""
STUDY = "tune"


def objective(
    metrics: list[dict[str, float]], step: VelocityStep, lines: list[StraightLine]
) -> float:
    """``J`` of the module docstring over the episodes' metrics, the step and the worst of the
    lines' statistics (each statistic's worst)."""
    if not metrics:
        raise ValueError("no episodes to score; the tuning suite is empty")
    rmse = iqm(np.array([m["rmse_pos"] for m in metrics]) * 1000.0)
    tv = iqm(np.array([m["tv_torque"] for m in metrics]))
    success = float(np.mean([m["success"] for m in metrics]))
    penalty = FAILURE_WEIGHT * (1.0 - success) + STEP_WEIGHT * step.settled_error
    if not lines:
        raise ValueError("no straight line to score")
    worst = StraightLine(
        *(max(getattr(line, f.name) for line in lines) for f in fields(StraightLine))
    )
    penalty += YAW_WEIGHT * worst.yaw_rate_std + TORQUE_STD_WEIGHT * worst.torque_std
    penalty += SHORTFALL_WEIGHT * (worst.shortfall() + step.shortfall())
    return float(rmse + TV_WEIGHT * tv + penalty)


def load_spaces(path: Path = SPACES) -> dict[str, dict]:
    """Each controller's search space: parameter -> ``{low, high[, log]}`` (Optuna
    distributions through the sweep's parser)."""
    from wheelchair_gym.training.sweep import space_from_dict

    data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    if not isinstance(data, dict):
        raise ValueError(f"{path} must map controller names to search spaces")
    return {name: space_from_dict(space, f"{path}: {name}") for name, space in data.items()}


def trial_gains(controller: str, params: dict, robot: RobotSpec) -> dict:
    """The ``controller_gains`` of a trial's parameters: ``outer.*`` to the outer loop,
    ``switching_scale_v``/``_w`` paired, ``lipschitz_scale`` times ``robot``'s design jerk, 2TSM's
    ``t_conv`` through its design rule with ``alpha``."""
    gains: dict = {"outer": {}}
    derived = ("switching_scale_v", "switching_scale_w", "t_conv", "lipschitz_scale")
    for key, value in params.items():
        if key.startswith("outer."):
            gains["outer"][key[len("outer.") :]] = float(value)
        elif key not in derived:
            gains[key] = float(value)
    if "switching_scale_v" in params:
        gains["switching_scale"] = [
            float(params["switching_scale_v"]),
            float(params["switching_scale_w"]),
        ]
    if "t_conv" in params:
        design = design_2tsm(float(params["alpha"]), float(params["t_conv"]), DESIGN_X0)
        gains.update(gamma1=design.gamma1, gamma2=design.gamma2, alpha=design.alpha)
    if "lipschitz_scale" in params:
        jerk = np.asarray(robot.envelope.jerk, dtype=float)
        gains["lipschitz"] = (float(params["lipschitz_scale"]) * jerk).tolist()
    return gains


def _plant_of(suite: Suite) -> tuple[str, str]:
    """The one (robot, plant) of every scenario of ``suite``: tuned gains are stored per pair."""
    pairs = {(sc.config.task.robot, sc.config.plant.plant) for sc in suite.scenarios}
    if len(pairs) != 1:
        raise ValueError(
            f"a tuning suite must hold one robot on one plant, {suite.name!r} has {sorted(pairs)}"
        )
    return pairs.pop()


@dataclass(frozen=True)
class TuneResult:
    """A finished study: its best trial and what made it."""

    controller: str
    best_trial: int
    best_value: float
    best_params: dict
    gains: dict
    trials: int
    seed: int
    suite: str
    robot: str
    plant: str
    start: dict | None = None
    """The first trial's parameters of a warm-started study (:func:`incumbent`), else None."""

    def to_dict(self) -> dict:
        return {
            "controller": self.controller,
            "best_trial": self.best_trial,
            "best_value": self.best_value,
            "best_params": self.best_params,
            "gains": self.gains,
            "trials": self.trials,
            "seed": self.seed,
            "suite": self.suite,
            "robot": self.robot,
            "plant": self.plant,
            "start": self.start,
        }


def _open_study(folder: Path, seed: int):
    """The controller's study in ``folder/study.db`` (trials killed while running are failed
    and queued again with their parameters)."""
    import optuna

    from wheelchair_gym.training.sweep import open_study

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return open_study(folder, STUDY, seed, pruner=optuna.pruners.NopPruner())[0]


def score_trial(
    suite: Suite, controller: str, gains: dict, folder: Path, workers: int
) -> tuple[float, list[dict]]:
    """Run ``controller`` with ``gains`` on the tuning lines (:data:`TUNE_LINE` at
    :func:`line_frictions`), the tuning step (:data:`TUNE_STEP`) and every scenario and seed of
    ``suite``; the objective and the episodes' metrics. Gains that lose a line score
    :data:`LOST_LINE_SCORE` with no episodes, the suite not run (the lines are the cheap part)."""
    try:
        lines = [
            straight_line(
                controller, controller_gains=gains, real_plant={"caster_friction": f}, **TUNE_LINE
            )
            for f in line_frictions()
        ]
    except LineLost:
        return LOST_LINE_SCORE, []
    step = velocity_step(controller, controller_gains=gains, **TUNE_STEP)
    policy = PolicySpec(
        controller,
        "controller",
        controller,
        {"action_mode": "residual", "base_controller": controller, "controller_gains": gains},
    )
    results = run_suite(suite, [policy], folder, workers=workers, progress=False)
    metrics = [r.metrics for r in results]
    return objective(metrics, step, lines), metrics


def line_frictions() -> tuple[float, float, float]:
    """N m: the power chair's casters' swivel friction at the low end, the nominal value and
    the high end of its per-episode range (docs/robots.md §6), where the tuning line is run."""
    real = get_robot("power_wheelchair").real
    low, high = real.spread["caster_friction"]
    return low, real.caster_friction, high


def tune(
    controller: str,
    trials: int,
    out: Path,
    *,
    suite: str | Path = "tune",
    seed: int = 0,
    workers: int = 1,
    spaces: Path = SPACES,
    warm_start: bool = False,
) -> TuneResult:
    """Run (or resume) ``controller``'s study to ``trials`` finished trials; write and return
    its best. With ``warm_start`` a new study's first trial is the stored tuning's best
    (:func:`incumbent`), the same start for every controller."""
    import optuna

    if not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials must be an integer >= 1, got {trials!r}")
    space = load_spaces(spaces).get(controller)
    if space is None:
        raise ValueError(
            f"no search space for controller {controller!r} in {spaces}; tunable: "
            f"{sorted(load_spaces(spaces))}"
        )
    tune_suite = load_suite(suite)
    robot, plant = _plant_of(tune_suite)
    folder = Path(out) / controller
    study = _open_study(folder, seed)
    if warm_start and not study.trials:
        study.enqueue_trial(incumbent(controller, robot, plant, space))
    done = optuna.trial.TrialState.COMPLETE
    caps = switching_caps(controller, tune_suite)
    while len(study.get_trials(states=(done,))) < trials:
        trial = study.ask(space)
        gains = _capped(trial_gains(controller, trial.params, get_robot(robot)), caps)
        try:
            value, _ = score_trial(
                tune_suite, controller, gains, folder / "trials" / str(trial.number), workers
            )
        except ValueError as exc:  # gains the controller refuses: a failed trial
            trial.set_user_attr("error", str(exc))
            study.tell(trial, state=optuna.trial.TrialState.FAIL)
            continue
        study.tell(trial, value)
    best = study.best_trial
    start = dict(study.trials[0].params) if warm_start else None  # the enqueued first trial
    result = TuneResult(
        controller,
        best.number,
        float(best.value),
        dict(best.params),
        _capped(trial_gains(controller, best.params, get_robot(robot)), caps),
        trials,
        seed,
        tune_suite.name,
        robot,
        plant,
        start,
    )
    write_json_atomic(folder / "best.json", result.to_dict())
    return result


def _capped(gains: dict, caps: list[float] | None) -> dict:
    """``gains`` with the study's switching cap (:func:`switching_caps`) where they scale a
    switching gain: every trial runs, and the study stores, the gains it names in full, so that
    no trial inherits a key from the tuning stored when it runs (``controller_gains`` merges over
    that)."""
    if caps is not None and "switching_scale" in gains:
        return {**gains, "switching_cap": caps}
    return gains


def incumbent(controller: str, robot: str, plant: str, space: dict) -> dict:
    """Where a warm-started study of ``controller`` begins: the stored study's own start when
    it was warm-started (so that its command, run again, repeats it), else the stored best
    parameters; within ``space``: a parameter the stored study did not search takes its lower
    bound (``outer.dead_band`` 0: the plain law), each value clipped into its range. A
    ValueError when nothing is stored for it."""
    from wheelchair_gym.control.tuned import load_tuned

    stored = load_tuned(robot, plant)["study"].get("controllers", {}).get(controller)
    if stored is None:
        raise ValueError(
            f"no stored tuning of {controller} on {robot}/{plant} to start from; run without "
            "--warm-start"
        )
    params = stored.get("start", stored["params"])
    return {
        name: min(max(float(params.get(name, dist.low)), dist.low), dist.high)
        for name, dist in space.items()
    }


def switching_caps(controller: str, suite: Suite) -> list[float] | None:
    """The largest model part of ``controller``'s computed switching gain, per channel, over
    every env its study ran (the suite's scenarios, :data:`TUNE_LINE`, :data:`TUNE_STEP`): the
    envelope within which its tuned ``switching_scale`` was validated; None for a controller
    without one (docs/baselines.md §4)."""
    from wheelchair_gym.control.dynamic import CONTROLLERS, SlidingModeController
    from wheelchair_gym.control.factory import switching_gains
    from wheelchair_gym.envs.config import env_config
    from wheelchair_gym.envs.core import ENVELOPE_MARGIN
    from wheelchair_gym.envs.stages import Reference
    from wheelchair_gym.evaluation.servo_checks import STRAIGHT_LINE, WHEELCHAIR

    cls = CONTROLLERS[controller].cls
    if not issubclass(cls, SlidingModeController):
        return None
    line = {**STRAIGHT_LINE, **TUNE_LINE}
    step = {"payload": TUNE_STEP["payload"], "allow_infeasible": True}
    configs = [sc.config for sc in suite.scenarios]
    configs += [env_config(WHEELCHAIR, **line), env_config(WHEELCHAIR, **step)]
    caps = np.zeros(2)
    for cfg in configs:
        task = cfg.task
        steps = int(round(task.episode_length / task.control_dt))
        reference = Reference(task.make_trajectory(), task.control_dt, steps)
        gains = switching_gains(
            task.robot_spec, reference.envelope(ENVELOPE_MARGIN), cfg.plant.payload_range
        )
        caps = np.maximum(caps, gains.second_order if cls.integral_switching else gains.first_order)
    return caps.tolist()


def write_defaults(results: list[TuneResult], command: str) -> Path:
    """Store the best gains of ``results`` (one robot and plant) as that plant's defaults
    (merged into what is stored for other controllers), with each study's settings and
    ``command``."""
    from wheelchair_gym.control.tuned import load_tuned

    if not results or len({(r.robot, r.plant) for r in results}) != 1:
        raise ValueError("write_defaults needs the results of one robot on one plant")
    robot, plant = results[0].robot, results[0].plant
    load_tuned.cache_clear()  # what another study's process stored since this one started
    stored = load_tuned(robot, plant)
    controllers = {k: dict(v) for k, v in stored["controllers"].items()}
    studies = dict(stored["study"].get("controllers", {}))
    for r in results:
        controllers[r.controller] = dict(r.gains)
        studies[r.controller] = {
            "best_trial": r.best_trial,
            "objective": round(r.best_value, 4),
            "params": r.best_params,
        }
        if r.start is not None:
            studies[r.controller]["start"] = r.start
    first = results[0]
    study = {
        "suite": first.suite,
        "trials": first.trials,
        "seed": first.seed,
        "objective": (
            "IQM rmse_pos (mm) + 0.05 IQM tv_torque (N m/s) + 100 (1 - success) + 100 step_error"
            " + 1000 yaw_rate_std (rad/s) + 2 torque_std (N m) + 100 (line shortfall + step"
            " shortfall); the line the worst of three at the casters' friction range"
        ),
        "command": command,
        "controllers": studies,
    }
    path = tuned_file(robot, plant)
    header = "# Written by `wheelchair-gym tune --write-defaults`; see docs/baselines.md §4.\n"
    text = yaml.safe_dump({"study": study, "controllers": controllers}, sort_keys=False)
    write_text_atomic(path, header + text)
    load_tuned.cache_clear()
    return path
