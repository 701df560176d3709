"""The engineered baselines (docs/baselines.md): Levant's differentiator on the encoder counts,
conditional-integration anti-windup, and the same-budget tuning study."""

from __future__ import annotations

import json

import numpy as np
import pytest

from wheelchair_gym.control.differentiator import LevantDifferentiator
from wheelchair_gym.control.dynamic import AccelerationEstimator
from wheelchair_gym.control.factory import make_controller
from wheelchair_gym.dynamics.model import DDMRModel
from wheelchair_gym.plant.sensors import Encoders
from wheelchair_gym.robots import POWER_WHEELCHAIR

DT = 0.01
R, L = POWER_WHEELCHAIR.params.wheel_radius, POWER_WHEELCHAIR.params.half_track


def encoder_yaw_rates(t: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """The chair's yaw rate as its 2048-count wheel encoders report it (count differences over
    each period, the nominal forward kinematics) while it turns on the spot through
    ``heading``."""
    encoders = Encoders(1, POWER_WHEELCHAIR.real.counts_per_rev)
    encoders.reset([0], np.random.default_rng(0), phase=[[0.3, 0.7]])
    rates = []
    for angle in heading * L / R:
        _, speed = encoders.step(np.array([[angle, -angle]]), DT)
        rates.append(R * (speed[0, 0] - speed[0, 1]) / (2 * L))
    return np.array(rates)


def test_levant_differentiator_recovers_a_sinusoids_derivative_through_the_encoders():
    # heading 0.5 sin(2 t): yaw rate amplitude 1 rad/s, acceleration 2 rad/s^2, jerk 4 rad/s^3;
    # the encoders quantise the yaw rate to 0.097 rad/s per period
    t = np.arange(0.0, 10.0, DT)
    measured = encoder_yaw_rates(t, 0.5 * np.sin(2 * t))
    levant = LevantDifferentiator(DT, (1.0, 3 * 4.0))  # the default: 3 x the jerk
    levant.reset(1)
    estimates = np.array([np.hstack(levant(np.array([[0.0, w]])))[0] for w in measured])
    velocity, acceleration = estimates[:, 1], estimates[:, 3]
    backward = AccelerationEstimator(DT)
    backward.reset(1)
    raw = np.array([backward(np.array([[0.0, w]]))[0, 1] for w in measured])
    settled = t > 3.0
    lag = 0.02  # s, the acceleration estimate's delay at this bound
    error = np.abs(acceleration + 2.0 * np.sin(2 * (t - lag)))[settled].max()
    assert error < 0.75  # rad/s^2, a third of the amplitude, from one count of heading
    assert np.abs(raw + 2.0 * np.sin(2 * t))[settled].max() > 10 * error  # backward difference
    # the velocity estimate without lag, within 0.06 rad/s (below the 0.097 of one count)
    assert np.abs(velocity - np.cos(2 * t))[settled].max() < 0.06


def test_levant_differentiator_is_exact_on_a_parabola_after_convergence():
    # velocity 0.5 t^2, acceleration t, jerk 1 < L; the input is each period's mean speed, as
    # count differences give it, so the summed position is exact
    levant = LevantDifferentiator(DT, (2.0, 2.0))
    levant.reset(1)
    for k in range(1, 301):
        mean_speed = ((k * DT) ** 3 - ((k - 1) * DT) ** 3) / 6 / DT
        qd, qdd = levant(np.array([[mean_speed, mean_speed]]))
    # the estimates are of the next sample instant, t = 3.01 s (a one-period prediction)
    assert qdd[0] == pytest.approx([3.01, 3.01], abs=0.03)  # its chattering: k3 L dt = 0.022
    assert qd[0] == pytest.approx([0.5 * 3.01**2] * 2, abs=0.001)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"lipschitz": -1.0}, "lipschitz"), ({"lipschitz": (1.0, np.nan)}, "lipschitz")],
)
def test_levant_differentiator_rejects_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LevantDifferentiator(DT, **kwargs)


def saturated_turn(name: str, seconds: float = 4.0) -> tuple[np.ndarray, object]:
    """A 100 kg chair (thesis 2.16) driven by controller ``name`` towards a yaw-rate step it cannot
    follow at once (1.5 rad/s with an acceleration command of 20 rad/s^2, held for 0.3 s, then
    steady): the yaw rate over time and the controller."""
    ctrl = make_controller(name, POWER_WHEELCHAIR, DT)
    ctrl.reset(1)
    user = POWER_WHEELCHAIR.payload_range.payload(100.0, 0.1, 0.0)  # heavier than nominal
    model = DDMRModel.from_bodies(POWER_WHEELCHAIR.params.rigid_body(user))
    qd = np.zeros((1, 2))
    rates, bounds = [], []
    for k in range(int(seconds / DT)):
        accel = np.array([[0.0, 20.0 if k * DT < 0.3 else 0.0]])
        ref = np.array([[0.0, min(1.5, 20.0 * (k + 1) * DT)]])
        torque = ctrl(qd, ref, accel)
        qd = qd + DT * model.solve(model.generalised_force(torque) + model.coriolis(qd))
        rates.append(qd[0, 1])
        if hasattr(ctrl, "switching_torque"):
            bounds.append(np.abs(ctrl.switching_torque).max())
    return np.array(rates), np.array(bounds)


def test_engineered_2tsm_winds_no_integral_through_saturation():
    rates, switching = saturated_turn("2tsm")
    limit = POWER_WHEELCHAIR.params.torque_limit
    assert switching.max() <= 2 * limit  # within the bound the limit leaves
    assert rates.max() < 1.5 * 1.10  # overshoot below 10 %
    assert abs(rates[-1] - 1.5) < 0.02
    thesis, _ = saturated_turn("2tsm-thesis")
    assert thesis.max() > rates.max()  # the thesis law, pulled down by its clamp, overshoots more


def test_pid_conditional_integration_limits_overshoot_after_saturation():
    ctrl = make_controller("pid", POWER_WHEELCHAIR, DT)
    ctrl.reset(1)
    rates, _ = saturated_turn("pid")
    assert rates.max() < 1.5 * 1.10
    lim = POWER_WHEELCHAIR.params.torque_limit
    assert np.all(np.abs(ctrl.ki * ctrl.integral) <= 2 * lim)


@pytest.mark.parametrize("controller", ["pid", "lsm-bl", "2tsm"])
def test_caster_friction_feedforward_adds_the_moment_in_the_commanded_turns_direction(controller):
    qd, qdd_ref = np.array([[0.8, 0.0]]), np.zeros((1, 2))
    qd_ref = np.array([[0.8, 0.01], [0.8, -0.2]])  # inside the band, then beyond it
    torques = {}
    for moment in (0.0, 20.0):
        ctrl = make_controller(
            controller, POWER_WHEELCHAIR, DT, yaw_friction=moment, friction_band=0.02
        )
        ctrl.reset(2)
        torques[moment] = ctrl(np.repeat(qd, 2, axis=0), qd_ref, qdd_ref)
    expected = ctrl.model.wheel_torque(np.array([[0.0, 20.0 * 0.5], [0.0, -20.0]]))
    np.testing.assert_allclose(torques[20.0] - torques[0.0], expected, atol=1e-9)


@pytest.mark.parametrize(
    "kwargs, match",
    [({"yaw_friction": -1.0}, "yaw_friction"), ({"friction_band": 0.0}, "friction_band")],
)
def test_caster_friction_feedforward_rejects_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_controller("pid", POWER_WHEELCHAIR, DT, **kwargs)


def test_tuning_rerun_from_its_seed_gives_the_same_best_trial(tmp_path):
    from wheelchair_gym.evaluation.tuning import incumbent, load_spaces, tune

    suite = tmp_path / "tiny.yaml"
    suite.write_text(
        "name: tiny\nseeds: [7]\nscenarios:\n"
        "  - name: tiny-line\n    env_id: wheelchair_gym/WheelchairTrack-v0\n"
        "    env: {backend: analytic, trajectory: line, "
        "trajectory_kwargs: {length: 1.0, speed: 0.4, ramp_time: 1.0}, episode_length: 2.0}\n"
    )
    first = tune("lsm-bl", 2, tmp_path / "a", suite=suite, seed=3)
    second = tune("lsm-bl", 2, tmp_path / "b", suite=suite, seed=3)
    assert first.to_dict() == second.to_dict()
    assert first.best_trial in (0, 1) and np.isfinite(first.best_value)
    stored = json.loads((tmp_path / "a" / "lsm-bl" / "best.json").read_text())
    assert stored["gains"] == first.gains
    again = tune("lsm-bl", 2, tmp_path / "a", suite=suite, seed=3)  # finished: nothing to run
    assert again.to_dict() == first.to_dict()
    warm = tune("lsm-bl", 1, tmp_path / "c", suite=suite, seed=3, warm_start=True)
    space = load_spaces()["lsm-bl"]
    assert warm.start == incumbent("lsm-bl", "power_wheelchair", "real", space)
    assert warm.best_params == warm.start  # its one trial is the start


def test_switching_scale_multiplies_the_model_part_and_leaves_the_pushes_bound():
    from wheelchair_gym.control.factory import switching_gains
    from wheelchair_gym.envs.stages import PushBound

    push = PushBound(force=120.0, lever=0.37, duration=0.3)
    quiet = switching_gains(POWER_WHEELCHAIR)
    pushed = switching_gains(POWER_WHEELCHAIR, disturbances=[push])
    assert np.all(pushed.second_order > quiet.second_order)
    scale = np.array([2.0, 8.0])
    expected = scale * quiet.second_order + (pushed.second_order - quiet.second_order)
    np.testing.assert_allclose(pushed.scaled(True, scale), expected)
    ctrl = make_controller("2tsm", POWER_WHEELCHAIR, DT, gains=pushed, switching_scale=scale)
    np.testing.assert_allclose(ctrl.switching_gain, expected)


def test_switching_scale_margin_stops_at_the_envelope_the_tuning_saw():
    from wheelchair_gym.control.factory import switching_gains

    gains = switching_gains(POWER_WHEELCHAIR)
    model = gains.second_order
    scale = np.array([2.0, 8.0])
    np.testing.assert_allclose(gains.scaled(True, scale, cap=2 * model), scale * model)
    cap = model / 2  # a scenario beyond the tuning's envelope: the margin is the cap's
    np.testing.assert_allclose(gains.scaled(True, scale, cap=cap), model + (scale - 1) * cap)
    with pytest.raises(ValueError, match="switching_cap"):
        make_controller("2tsm", POWER_WHEELCHAIR, DT, switching_cap=(-1.0, 1.0))


def test_tuned_defaults_written_by_two_studies_keep_each_others_gains(tmp_path, monkeypatch):
    """Two `tune` processes, each with its own controllers, write into one file: the second
    keeps what the first stored after the second had read the file."""
    import yaml

    from wheelchair_gym.control import tuned
    from wheelchair_gym.evaluation import tuning

    path = tmp_path / "power_wheelchair-real.yaml"
    monkeypatch.setattr(tuned, "tuned_file", lambda robot, plant: path)
    monkeypatch.setattr(tuning, "tuned_file", lambda robot, plant: path)
    tuned.load_tuned.cache_clear()
    assert tuned.load_tuned("power_wheelchair", "real")["controllers"] == {}  # read, cached
    first = {"study": {"controllers": {"pid": {}}}, "controllers": {"pid": {"kp": 20.0}}}
    path.write_text(yaml.safe_dump(first))  # the other process stores its study meanwhile
    result = tuning.TuneResult(
        "lsm", 0, 1.0, {"gamma": 4.0}, {"gamma": 4.0}, 1, 0, "tune", "power_wheelchair", "real",
        start={"gamma": 3.0},
    )  # fmt: skip
    tuning.write_defaults([result], "wheelchair-gym tune --controller lsm")
    stored = tuned.load_tuned("power_wheelchair", "real")
    tuned.load_tuned.cache_clear()
    assert stored["controllers"] == {"pid": {"kp": 20.0}, "lsm": {"gamma": 4.0}}
    assert stored["study"]["controllers"]["lsm"]["start"] == {"gamma": 3.0}  # what repeats it


def test_tuning_objective_scores_the_worst_of_its_straight_lines():
    from wheelchair_gym.evaluation.servo_checks import StraightLine
    from wheelchair_gym.evaluation.tuning import line_frictions, objective

    metrics = [{"rmse_pos": 0.01, "tv_torque": 100.0, "success": 1.0}]
    quiet = StraightLine(yaw_rate_std=0.01, torque_std=3.0, energy_wh_per_km=20, rmse_lateral=0)
    hunting = StraightLine(yaw_rate_std=0.05, torque_std=2.0, energy_wh_per_km=20, rmse_lateral=0)
    step = _step(share_1s=0.9, share_2s=1.0)
    alone = objective(metrics, step, [quiet])
    both = objective(metrics, step, [quiet, hunting])
    # the worse wobble (0.04 rad/s more), and its miss of the 0.02 rad/s target (1.5 of it)
    assert both - alone == pytest.approx(1000.0 * 0.04 + 100.0 * 1.5)
    low, nominal, high = line_frictions()
    assert low < nominal < high  # the casters' range and its nominal value
    with pytest.raises(ValueError, match="no straight line"):
        objective(metrics, step, [])


def _step(share_1s: float, share_2s: float):
    """A velocity step whose yaw rate is ``share_1s`` of the command at 1 s, ``share_2s`` at
    2 s (and the speed exact)."""
    from wheelchair_gym.evaluation.servo_checks import VelocityStep

    t = np.arange(0.0, 3.01, 0.01)
    share = np.where(t < 1.5, share_1s, share_2s)
    return VelocityStep(command=(0.5, 0.75), t=t, v=np.full_like(t, 0.5), w=0.75 * share)


def test_servo_shortfalls_are_zero_on_target_and_grow_with_the_miss():
    from wheelchair_gym.evaluation.servo_checks import StraightLine

    assert _step(0.8, 1.1).shortfall() == pytest.approx(0.0)
    assert _step(0.4, 1.0).shortfall() == pytest.approx(0.5)  # half of the 80 % at 1 s
    assert _step(0.9, 0.7).shortfall() == pytest.approx(2.0)  # 30 % off at 2 s: twice the 10 %
    line = StraightLine(yaw_rate_std=0.02, torque_std=10.0, energy_wh_per_km=20, rmse_lateral=0)
    assert line.shortfall() == pytest.approx(1.0)  # torque std twice its 5 N m, the rest met


def test_gains_that_lose_the_tuning_line_score_worst_without_running_the_suite(monkeypatch):
    from wheelchair_gym.evaluation import tuning
    from wheelchair_gym.evaluation.servo_checks import LineLost

    def lost(*args, **kwargs):
        raise LineLost("the straight line ended at t = 2.00 s")

    def never(*args, **kwargs):
        raise AssertionError("the suite ran for gains that cannot hold the line")

    monkeypatch.setattr(tuning, "straight_line", lost)
    monkeypatch.setattr(tuning, "run_suite", never)
    value, metrics = tuning.score_trial(None, "pid", {}, None, workers=1)
    assert (value, metrics) == (tuning.LOST_LINE_SCORE, [])


def test_a_warm_start_begins_where_the_stored_study_began_or_else_at_its_best(monkeypatch):
    from wheelchair_gym.control import tuned
    from wheelchair_gym.evaluation.tuning import incumbent, load_spaces

    space = load_spaces()["2tsm"]
    best = {"alpha": 0.7, "t_conv": 99.0}  # t_conv beyond its range; no dead band searched
    entry = {"params": best}
    monkeypatch.setattr(
        tuned, "load_tuned", lambda r, p: {"study": {"controllers": {"2tsm": entry}}}
    )
    start = incumbent("2tsm", "power_wheelchair", "real", space)
    assert set(start) == set(space) and start["alpha"] == 0.7
    assert start["t_conv"] == space["t_conv"].high  # clipped into the space
    assert start["outer.dead_band"] == 0.0  # not searched before: the plain law
    entry["start"] = {"alpha": 0.6}  # a warm-started study: its command repeats its start
    assert incumbent("2tsm", "power_wheelchair", "real", space)["alpha"] == 0.6
    monkeypatch.setattr(tuned, "load_tuned", lambda r, p: {"study": {}})
    with pytest.raises(ValueError, match="no stored tuning"):
        incumbent("2tsm", "lab_ddmr", "real", space)


def test_a_tuning_trial_carries_its_switching_cap_and_inherits_nothing_from_the_stored_file(
    tmp_path, monkeypatch
):
    """``controller_gains`` merges over the stored tuning, so a trial's gains name every stored
    key: the cap is the study's own (:func:`switching_caps`), not the stored file's."""
    from wheelchair_gym.control.tuned import load_tuned
    from wheelchair_gym.evaluation import tuning
    from wheelchair_gym.evaluation.suites import load_suite

    seen = []

    def record(suite, controller, gains, folder, workers):
        seen.append(gains)
        return 1.0, []

    monkeypatch.setattr(tuning, "score_trial", record)
    tuning.tune("lsm-bl", 1, tmp_path, seed=0)
    (gains,) = seen
    assert gains["switching_cap"] == tuning.switching_caps("lsm-bl", load_suite("tune"))
    stored = load_tuned("power_wheelchair", "real")["controllers"]["lsm-bl"]
    assert set(stored) <= set(gains) and set(stored["outer"]) <= set(gains["outer"])
