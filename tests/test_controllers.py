"""Dynamic and kinematic controllers: limits, anti-windup, factory, closed-form command rates."""

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wheelchair_gym.control.dynamic import AccelerationEstimator, TwoTSMController
from wheelchair_gym.control.factory import CONTROLLER_NAMES, make_controller, switching_gains
from wheelchair_gym.control.kinematic import KanayamaLaw, ThesisPLaw
from wheelchair_gym.dynamics.model import SinusoidalDisturbance
from wheelchair_gym.dynamics.params import Payload
from wheelchair_gym.evaluation.metrics import torque_total_variation
from wheelchair_gym.evaluation.rollout import rollout, zero_action
from wheelchair_gym.robots import LAB_DDMR, POWER_WHEELCHAIR
from wheelchair_gym.studies.reproduce import ThesisRun, ThesisScenario
from wheelchair_gym.trajectories import ReferenceSample


def closed_loop(controller, payload, duration, swap=None) -> ThesisRun:
    """The lab DDMR on the thesis circle at 1 kHz, no disturbance; ``swap(core)`` may replace a
    stage of the env's pipeline before the episode."""
    scenario = ThesisScenario(payload=payload, disturbance=SinusoidalDisturbance())
    env = gym.make(
        "wheelchair_gym/DDMRTrack-v0", **scenario.env_kwargs(controller, "circle", duration)
    )
    if swap is not None:
        swap(env.unwrapped.core)
    return ThesisRun.from_episode(rollout(env, zero_action(env), seed=0))


finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
pair = st.tuples(finite, finite)


@settings(max_examples=40, deadline=None)
@given(
    name=st.sampled_from(CONTROLLER_NAMES),
    robot=st.sampled_from([LAB_DDMR, POWER_WHEELCHAIR]),
    inputs=st.lists(st.tuples(pair, pair, pair), min_size=1, max_size=5),
)
def test_any_finite_input_gives_finite_torque_within_limits(name, robot, inputs):
    ctrl = make_controller(name, robot, 1e-3)
    for qd, qd_ref, qdd_ref in inputs:
        tau = ctrl(np.array([qd]), np.array([qd_ref]), np.array([qdd_ref]))
        assert tau.shape == (1, 2)
        assert np.all(np.isfinite(tau))
        assert np.all(np.abs(tau) <= robot.params.torque_limit)


def test_2tsm_switching_integral_does_not_wind_up():
    ctrl = make_controller("2tsm", LAB_DDMR, 1e-3)
    ctrl.reset(1)
    zero = np.zeros((1, 2))
    # A robot stuck at rest while asked to drive: the error grows, the torque saturates.
    for _ in range(5000):
        tau = ctrl(zero, np.array([[0.5, 0.0]]), zero)
    assert np.allclose(tau, LAB_DDMR.params.torque_limit)
    # The switching integral was clamped to what the limit leaves, not integrated for 5 s.
    model = ctrl.model  # the bounded part of the law at rest: C^-1 (M 0 - V(0))
    u_eq = model.wheel_torque(model.multiply(zero) - model.coriolis(zero))
    assert np.all(
        np.abs(ctrl.switching_torque) <= 2 * LAB_DDMR.params.torque_limit + np.abs(u_eq) + 1e-9
    )


def test_pid_integral_does_not_wind_up():
    ctrl = make_controller("pid", LAB_DDMR, 1e-3)
    zero = np.zeros((1, 2))
    for _ in range(5000):
        ctrl(zero, np.array([[0.5, 0.0]]), zero)
    # Once the robot reaches the reference the torque unsaturates within a few steps.
    at_ref = np.array([[0.5, 0.0]])
    taus = [ctrl(at_ref, at_ref, zero) for _ in range(3)]
    assert np.all(np.abs(taus[-1]) < LAB_DDMR.params.torque_limit)


def test_2tsm_torque_is_continuous_and_sign_is_corrected():
    payload = Payload(3.5, offset_y=0.05)
    ro = closed_loop("2tsm", payload, 8)
    ntsm = closed_loop("ntsm", payload, 8)
    # u_n is the integral of a bounded signal: no torque jumps, unlike first-order NTSM.
    assert (
        torque_total_variation(ro.t, ro.torque) < torque_total_variation(ntsm.t, ntsm.torque) / 20
    )
    assert np.abs(ro.velocity_error[4000:]).max() < 1e-4

    # With the thesis' printed '+' sign the same loop runs away (thesis 4.10 needs '-').
    def flip(core):
        core.base.switching_gain = -core.base.switching_gain

    bad = closed_loop("2tsm", payload, 8, swap=flip)
    assert np.abs(bad.velocity_error[4000:]).max() > 100 * np.abs(ro.velocity_error[4000:]).max()


def test_switching_gain_covers_the_w_channel_more():
    g = switching_gains(LAB_DDMR)
    assert np.all(g.second_order > g.eta) and np.all(g.first_order > g.eta)
    assert g.second_order[1] > g.second_order[0]


def test_acceleration_estimator_backward_difference():
    est = AccelerationEstimator(0.01)
    np.testing.assert_array_equal(est(np.array([[1.0, 2.0]])), [[0, 0]])
    np.testing.assert_allclose(est(np.array([[1.1, 1.9]])), [[10.0, -10.0]])


@pytest.mark.parametrize("law", [KanayamaLaw(), ThesisPLaw()])
def test_command_rate_matches_finite_difference(law):
    commands = []

    def recording(pose, qd, ref):
        commands.append(law(pose, qd, ref))
        return commands[-1]

    def swap(core):
        core.outer.law = recording

    ro = closed_loop("2tsm", Payload(2.0, offset_x=0.03), 6, swap=swap)
    qd = np.array([c.qd[0] for c in commands[: ro.t.size]])
    qdd = np.array([c.qdd[0] for c in commands[: ro.t.size]])
    fd = np.gradient(qd, ro.t, axis=0)
    scale = np.abs(qdd).max(axis=0)
    np.testing.assert_allclose(qdd[100:-100], fd[100:-100], atol=2e-2 * scale.max())


def test_kanayama_dead_band_leaves_gentle_corrections_alone():
    zero = np.zeros(1)
    ref = ReferenceSample(x=zero, y=zero, theta=zero, v=np.ones(1), w=zero, dv=zero, dw=zero)
    qd = np.array([[1.0, 0.02]])

    def steering(law, lateral):  # the commanded yaw rate and its rate, robot `lateral` m off
        cmd = law(np.array([[0.0, -lateral, 0.0]]), qd, ref)
        return cmd.qd[0, 1], cmd.qdd[0, 1]

    plain, banded = KanayamaLaw(ky=10.0), KanayamaLaw(ky=10.0, dead_band=0.1)
    assert steering(plain, 0.0)[1] != 0.0  # on the path but turning off it: a correction rate
    assert steering(banded, 0.0) == (0.0, 0.0)  # ... that the band holds at zero
    assert steering(banded, 0.009) == (0.0, 0.0)  # 0.09 1/m of correction: inside the band
    w_plain, dw_plain = steering(plain, 0.03)
    w_band, dw_band = steering(banded, 0.03)
    assert w_band == pytest.approx(w_plain - 0.1)  # shifted by the band, continuous at its edge
    assert dw_band == pytest.approx(dw_plain)
    assert KanayamaLaw(dead_band=0.0).dead_band == 0.0


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: make_controller("smc", LAB_DDMR, 1e-3), "2tsm"),
        (lambda: make_controller("2tsm", LAB_DDMR, 1e-3, gamma3=1.0), "gamma3"),
        (lambda: make_controller("2tsm", LAB_DDMR, 1e-3, alpha=1.5), "alpha"),
        (lambda: make_controller("ntsm", LAB_DDMR, 1e-3, ratio=2.5), "ratio"),
        (lambda: make_controller("lsm", LAB_DDMR, 0.0), "dt"),
        (lambda: make_controller("2tsm", LAB_DDMR, 1e-3, switching_gain=-1.0), "switching_gain"),
        (lambda: KanayamaLaw(kx=-1), "kx"),
        (lambda: KanayamaLaw(dead_band=-0.1), "dead_band"),
    ],
)
def test_bad_arguments_are_named(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_controllers_use_the_nominal_model_only():
    ctrl = make_controller("2tsm", POWER_WHEELCHAIR, 1e-3)
    assert isinstance(ctrl, TwoTSMController)
    nominal = POWER_WHEELCHAIR.params.rigid_body(Payload(75.0, height=0.75))
    assert ctrl.model.m11[0] == pytest.approx(nominal.mass + 2 * 0.16 / 0.17**2)


def test_sliding_mode_inputs_must_have_a_row_per_robot_or_one():
    ctrl = make_controller("2tsm", LAB_DDMR, 1e-3)
    ctrl.reset(3)
    zero = np.zeros((3, 2))
    assert ctrl(zero, np.zeros((1, 2)), zero).shape == (3, 2)  # one reference for all
    with pytest.raises(ValueError, match=r"qd must have shape \(3, 2\) or \(1, 2\)"):
        ctrl(np.zeros((2, 2)), zero, zero)
    with pytest.raises(ValueError, match="qdd_ref must have shape"):
        ctrl(zero, zero, np.zeros((3, 3)))
