"""The analytic model: composite body, M V C of thesis 2.16, RK4, uncertainty bounds, actuators."""

import numpy as np
import pytest

from wheelchair_gym.dynamics.actuators import DCMotorActuator, IdealTorque
from wheelchair_gym.dynamics.model import (
    AnalyticPlant,
    DDMRModel,
    SinusoidalDisturbance,
    initial_state,
)
from wheelchair_gym.dynamics.params import Payload
from wheelchair_gym.dynamics.uncertainty import Envelope, lumped_uncertainty, uncertainty_bound
from wheelchair_gym.robots import LAB_DDMR, POWER_WHEELCHAIR, get_robot, seated_user


def test_composite_body_by_hand():
    # Lab DDMR + 3.5 kg point load 5 cm left of the body centre (3 cm ahead of the axle).
    body = LAB_DDMR.params.rigid_body(Payload(3.5, offset_y=0.05))
    m = 2.5 + 3.5 + 2 * 0.15
    assert body.mass == pytest.approx(m)
    assert body.cog_x == pytest.approx((2.5 * 0.03 + 3.5 * 0.03) / m)
    assert body.cog_y == pytest.approx(3.5 * 0.05 / m)
    chassis_i = 2.5 * 0.08 / 12
    wheels = 2 * (0.15 * 0.06**2 / 4 + 0.15 * 0.1175**2)
    i_p = chassis_i + wheels + 2.5 * 0.03**2 + 3.5 * (0.03**2 + 0.05**2)
    assert body.inertia_p == pytest.approx(i_p)


def test_payload_changes_m_and_v():
    empty = DDMRModel.from_bodies(POWER_WHEELCHAIR.params.rigid_body(seated_user(50)))
    heavy = DDMRModel.from_bodies(
        POWER_WHEELCHAIR.params.rigid_body(seated_user(100, offset_x=0.15))
    )
    assert heavy.m11[0] > empty.m11[0] + 49
    assert heavy.m22[0] > empty.m22[0]
    qd = np.array([[1.0, 0.5]])
    assert heavy.coriolis(qd)[0, 0] > empty.coriolis(qd)[0, 0]


def test_matrices_match_thesis_2_16():
    body = LAB_DDMR.params.rigid_body()
    mdl = DDMRModel.from_bodies(body)
    R, L, Iw = body.wheel_radius, body.half_track, body.wheel_spin_inertia
    np.testing.assert_allclose(
        mdl.mass_matrix()[0],
        np.diag([body.mass + 2 * Iw / R**2, body.inertia_p + 2 * L**2 * Iw / R**2]),
    )
    np.testing.assert_allclose(mdl.input_matrix()[0], np.array([[1, 1], [L, -L]]) / R)
    qd = np.array([[0.3, -0.7]])
    md = body.mass * body.cog_x
    np.testing.assert_allclose(mdl.coriolis(qd)[0], [md * 0.49, md * 0.7 * 0.3])
    tau = np.array([[0.4, -0.1]])
    np.testing.assert_allclose(mdl.generalised_force(tau), tau @ mdl.input_matrix()[0].T)
    np.testing.assert_allclose(mdl.wheel_torque(mdl.generalised_force(tau)), tau)
    rhs = np.array([[1.0, 2.0]])
    np.testing.assert_allclose(mdl.solve(rhs)[0], np.linalg.solve(mdl.mass_matrix()[0], rhs[0]))


def test_lateral_offset_couples_channels():
    mdl = DDMRModel.from_bodies(LAB_DDMR.params.rigid_body(Payload(3.5, offset_y=0.05)))
    assert mdl.m12[0] < 0
    plant = AnalyticPlant(mdl, rolling_resistance=0.0)
    state = initial_state(1, (0, 0, 0))
    # Equal torques on both wheels: a centred body goes straight, an offset one also turns.
    qdd = plant.acceleration(state, np.array([[0.5, 0.5]]), 0.0)
    assert qdd[0, 1] != 0


def test_rk4_matches_closed_form_straight_line():
    mdl = DDMRModel.from_bodies(LAB_DDMR.params.rigid_body())
    plant = AnalyticPlant(mdl, rolling_resistance=0.0)
    state = initial_state(1, (0.0, 0.0, 0.3))
    tau = np.array([[0.2, 0.2]])
    dt = 1e-3
    for k in range(1000):
        state = plant.step(state, tau, k * dt, dt)
    a = 0.4 / LAB_DDMR.params.wheel_radius / mdl.m11[0]
    np.testing.assert_allclose(state[0, 3], a * 1.0, rtol=1e-10)
    np.testing.assert_allclose(state[0, 0], 0.5 * a * np.cos(0.3), rtol=1e-9)
    assert state[0, 4] == 0


def test_rk4_is_fourth_order():
    mdl = DDMRModel.from_bodies(LAB_DDMR.params.rigid_body(Payload(3.5, 0.02, 0.05)))
    plant = AnalyticPlant(mdl, SinusoidalDisturbance(0.5, 0.05, 1.0), rolling_resistance=0.0)
    tau = np.array([[0.3, -0.1]])

    def run(dt):
        s = initial_state(1, (0, 0, 0))
        for k in range(int(round(1 / dt))):
            s = plant.step(s, tau, k * dt, dt)
        return s

    ref = run(1e-4)
    e1 = np.abs(run(0.02) - ref).max()
    e2 = np.abs(run(0.01) - ref).max()
    assert 10 < e1 / e2 < 22  # 2^4 = 16


def test_batched_equals_single():
    bodies = [LAB_DDMR.params.rigid_body(Payload(m, 0.01 * m, -0.01 * m)) for m in (0.0, 1.0, 3.5)]
    batch = AnalyticPlant(DDMRModel.from_bodies(bodies), SinusoidalDisturbance(0.5, 0.05), 0.0)
    tau = np.array([[0.3, 0.1], [0.2, -0.2], [-0.1, 0.4]])
    s_batch = batch.step(initial_state(3, (0, 0, 0)), tau, 0.1, 1e-3)
    for i, body in enumerate(bodies):
        single = AnalyticPlant(DDMRModel.from_bodies(body), SinusoidalDisturbance(0.5, 0.05), 0.0)
        s = single.step(initial_state(1, (0, 0, 0)), tau[i : i + 1], 0.1, 1e-3)
        np.testing.assert_array_equal(s[0], s_batch[i])


def test_lumped_uncertainty_reproduces_true_dynamics():
    nominal = DDMRModel.from_bodies(LAB_DDMR.params.rigid_body())
    true = DDMRModel.from_bodies(LAB_DDMR.params.rigid_body(Payload(3.5, 0.04, 0.02)))
    plant = AnalyticPlant(true, rolling_resistance=0.0)
    state = initial_state(1, (0, 0, 0))
    state[0, 3:] = [0.3, 0.8]
    tau = np.array([[0.5, 0.1]])
    qdd = plant.acceleration(state, tau, 0.0)
    rho = lumped_uncertainty(nominal, true, state[:, 3:], qdd, np.zeros((1, 2)))
    # M0 q'' = V0 + C tau + rho (thesis 2.17)
    lhs = nominal.multiply(qdd)
    rhs = nominal.coriolis(state[:, 3:]) + nominal.generalised_force(tau) + rho
    np.testing.assert_allclose(lhs, rhs, rtol=1e-12)


def test_uncertainty_bound_is_an_upper_bound():
    rng = np.random.default_rng(0)
    pr = get_robot("lab_ddmr").payload_range
    env = Envelope(speed=(0.4, 1.0), accel=(0.5, 2.0), jerk=(2.0, 8.0))
    bound = uncertainty_bound(
        LAB_DDMR.params.rigid_body(),
        [LAB_DDMR.params.rigid_body(p) for p in pr.extremes()],
        env,
        (0.5, 0.05),
    )
    nominal = DDMRModel.from_bodies(LAB_DDMR.params.rigid_body())
    m0_inv = np.linalg.inv(nominal.mass_matrix()[0])
    for _ in range(200):
        r, a = rng.uniform(0, pr.max_offset), rng.uniform(0, 2 * np.pi)
        p = Payload(rng.uniform(*pr.mass), r * np.cos(a), r * np.sin(a))
        true = DDMRModel.from_bodies(LAB_DDMR.params.rigid_body(p))
        qd = rng.uniform(-1, 1, (1, 2)) * env.speed
        qdd = rng.uniform(-1, 1, (1, 2)) * env.accel
        d = rng.uniform(-1, 1, (1, 2)) * [0.5, 0.05]
        rho = lumped_uncertainty(nominal, true, qd, qdd, d)
        assert np.all(np.abs(m0_inv @ rho[0]) <= bound.rho + 1e-12)


def test_ideal_torque_saturates():
    act = IdealTorque(1.5)
    np.testing.assert_array_equal(
        act.apply(np.array([[3.0, -0.2]]), np.zeros((1, 2)), 1e-3), [[1.5, -0.2]]
    )


def test_dc_motor_tracks_torque_and_respects_voltage():
    act = DCMotorActuator(LAB_DDMR.motor)
    act.reset(1)
    for _ in range(200):
        tau = act.apply(np.array([[0.5, -0.5]]), np.zeros((1, 2)), 1e-3)
    np.testing.assert_allclose(tau, [[0.5, -0.5]], rtol=2e-2)
    # At the no-load wheel speed the back-EMF eats the supply: no torque is left.
    act.reset(1)
    no_load = LAB_DDMR.motor.supply_voltage / (LAB_DDMR.motor.ke * LAB_DDMR.motor.gear_ratio)
    for _ in range(200):
        tau = act.apply(np.array([[2.0, 2.0]]), np.full((1, 2), no_load), 1e-3)
    assert np.all(np.abs(tau) < 1e-6)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Payload(-1.0), "mass"),
        (lambda: Payload(float("nan")), "mass"),
        (lambda: LAB_DDMR.params.rigid_body(Payload(1.0, offset_x=0.2)), "payload_max_offset"),
        (lambda: get_robot("tricycle"), "lab_ddmr"),
        (
            lambda: AnalyticPlant(
                DDMRModel.from_bodies(LAB_DDMR.params.rigid_body()), rolling_resistance=-1
            ),
            "rolling_resistance",
        ),
    ],
)
def test_bad_input_is_named(make, match):
    with pytest.raises(ValueError, match=match):
        make()
