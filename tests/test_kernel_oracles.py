"""Each compiled kernel against a plain numpy expression of the formula its docstring states, on
seeded random inputs: equal to 1e-12 of each element, or of the output's largest magnitude where
its terms cancel (the kernels use libm's functions and their own order of operations, numpy its
SIMD kernels and BLAS: they agree to rounding, not bit for bit)."""

import numpy as np
import pytest

from wheelchair_gym.control.kinematic import wrap_angle
from wheelchair_gym.dynamics.model import AnalyticPlant, DDMRModel, SinusoidalDisturbance
from wheelchair_gym.dynamics.stability import FloorPolygonMargin, force_angles, support_points
from wheelchair_gym.envs.stages import VELOCITY_ERROR_SCALE, Reward
from wheelchair_gym.plant.localisation import FilterState, _correct_row, _product, _upper
from wheelchair_gym.robots import POWER_WHEELCHAIR

RELATIVE = 1e-12
N = 64


def assert_close(actual, expected) -> None:
    expected = np.asarray(expected, dtype=float)
    scale = RELATIVE * np.abs(expected).max()
    np.testing.assert_allclose(actual, expected, rtol=RELATIVE, atol=scale)


def rotate(theta: np.ndarray, xy: np.ndarray) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([c * xy[..., 0] - s * xy[..., 1], s * xy[..., 0] + c * xy[..., 1]], -1)


# ---------------------------------------------------------------- the analytic plant


def random_model(rng: np.random.Generator, n: int) -> DDMRModel:
    m11 = rng.uniform(50, 200, n)
    m22 = rng.uniform(5, 40, n)
    return DDMRModel(
        m11=m11,
        m12=rng.uniform(-0.2, 0.2, n) * np.sqrt(m11 * m22),
        m22=m22,
        first_moment=rng.uniform(-20, 20, n),
        wheel_radius=rng.uniform(0.1, 0.2, n),
        half_track=rng.uniform(0.2, 0.35, n),
        normal_load=rng.uniform(500, 2000, n),
    )


def rates_oracle(plant: AnalyticPlant, state, torque, t, held, times) -> np.ndarray:
    """``d/dt [x, y, theta, v, w]``: ``q'' = M^-1 (V + C tau + held + d(t) - C_r F_r)``,
    ``F_(r,l) = Crr (m g / 2) tanh(phi'_(r,l) / 0.05)`` (thesis 2.16, docs/equations.md §4,
    §10)."""
    mdl, d = plant.model, plant.disturbance
    v, w, R, L = state[:, 3], state[:, 4], mdl.wheel_radius, mdl.half_track
    coriolis = mdl.first_moment[:, None] * np.stack([w * w, -w * v], -1)
    force = np.einsum("nij,nj->ni", mdl.input_matrix(), torque) + coriolis
    if held is not None:
        force = force + held
    if d is not None:
        arg = 2 * np.pi * d.frequency * (times + t)
        force = force + np.stack([d.force * np.sin(arg), d.moment * np.sin(arg + d.phase)], -1)
    wheel = plant.rolling_resistance * mdl.normal_load[:, None] / 2
    wheel = wheel * np.tanh(np.stack([v + w * L, v - w * L], -1) / (0.05 * R[:, None]))
    force = force - np.stack([wheel[:, 0] + wheel[:, 1], L * (wheel[:, 0] - wheel[:, 1])], -1)
    qdd = np.linalg.solve(mdl.mass_matrix(), force[..., None])[..., 0]
    theta = state[:, 2]
    return np.concatenate([np.stack([v * np.cos(theta), v * np.sin(theta), w], -1), qdd], -1)


def random_plant(rng: np.random.Generator, disturbed: bool, rolling: float):
    disturbance = SinusoidalDisturbance(40.0, 15.0, 0.7, 0.3) if disturbed else None
    plant = AnalyticPlant(random_model(rng, N), disturbance, rolling)
    state = np.concatenate(
        [rng.normal(0, 1, (N, 3)), rng.normal(0, 0.005, (N, 2)) * rng.choice([1, 200], (N, 1))], -1
    )  # slow wheels (tanh unsaturated) and fast ones
    torque = rng.normal(0, 30, (N, 2))
    held = rng.normal(0, 20, (N, 2)) if disturbed else None
    return plant, state, torque, held, rng.uniform(0, 5, N)


@pytest.mark.parametrize("disturbed", [False, True], ids=["plain", "disturbed"])
@pytest.mark.parametrize("rolling", [0.0, 0.015])
def test_rates_equal_thesis_2_16(disturbed, rolling):
    plant, state, torque, held, times = random_plant(np.random.default_rng(1), disturbed, rolling)
    expected = rates_oracle(plant, state, torque, 0.4, held, times)[:, 3:]
    assert_close(plant.acceleration(state, torque, 0.4, held, times), expected)


@pytest.mark.parametrize("disturbed", [False, True], ids=["plain", "disturbed"])
def test_rk4_equals_the_textbook_formula(disturbed):
    plant, state, torque, held, times = random_plant(np.random.default_rng(2), disturbed, 0.015)
    t, dt, x = 0.3, 0.01, state.copy()
    for j in range(3):
        tj = t + j * dt
        k1 = rates_oracle(plant, x, torque, tj, held, times)
        k2 = rates_oracle(plant, x + dt / 2 * k1, torque, tj + dt / 2, held, times)
        k3 = rates_oracle(plant, x + dt / 2 * k2, torque, tj + dt / 2, held, times)
        k4 = rates_oracle(plant, x + dt * k3, torque, tj + dt, held, times)
        x = x + dt / 6 * (k1 + 2 * (k2 + k3) + k4)
    assert_close(plant.step(state, torque, t, dt, 3, held, times), x)


# ---------------------------------------------------------------- the pose estimator


def random_spd(rng: np.random.Generator, scale: float) -> np.ndarray:
    a = rng.normal(0, 1, (3, 3))
    return scale * (a @ a.T + 3 * np.eye(3))


def test_product_equals_matmul():
    rng = np.random.default_rng(3)
    for _ in range(N):
        a, b = rng.normal(0, 1, (3, 3)), rng.normal(0, 1, (3, 3))
        assert_close(_product(a, b), a @ b)


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The SE(2) composition ``a ∘ b`` of poses (3,)."""
    return np.concatenate([a[:2] + rotate(a[2], b[:2]), [a[2] + b[2]]])


def test_correction_equals_the_estimator_docstring():
    """A fix sampled one period ago, no correction since: ``x_f = T ∘ o_f``, ``K = P_f (P_f +
    R)^-1``, ``x_f+ = x_f + K nu``, ``T <- x_f+ ∘ o_f^-1``, ``P <- P - Phi K P_f Phi^T``
    (:class:`~wheelchair_gym.plant.localisation.PoseEstimator`)."""
    rng = np.random.default_rng(4)
    slots, dt, head = 4, 0.01, 2
    R = np.diag([4e-4, 4e-4, 1e-4])
    for _ in range(N):
        odo_hist = rng.normal(0, 1, (slots, 1, 3))
        odo = odo_hist[head] + rng.normal(0, 0.01, (1, 3))
        P_f, P = random_spd(rng, 1e-4), random_spd(rng, 1e-3)
        hist = np.zeros((slots, 6, 1))
        hist[head - 1, :, 0] = _upper(P_f)
        correction = rng.normal(0, 0.1, (1, 3))
        T = correction[0].copy()
        cos_sin = np.array([[np.cos(T[2])], [np.sin(T[2])]])
        z = compose(T, odo_hist[head - 1, 0]) + rng.normal(0, 0.03, 3)
        P_rows = _upper(P)[:, None].copy()
        state = FilterState(
            last=odo_hist[head - 1],
            count=np.array([5]),
            cos_sin=cos_sin,
            P=P_rows,
            hist=hist,
            odo_hist=odo_hist,
            fixed=np.array([-1]),
            correction=correction,
        )
        _correct_row(0, odo, dt, z[None], head, state, _upper(R), dt)

        o_f = odo_hist[head - 1, 0]
        x_f = compose(T, o_f)
        nu = z - x_f
        nu[2] = wrap_angle(nu[2])
        K = P_f @ np.linalg.inv(P_f + R)
        x_plus = x_f + K @ nu
        th = x_plus[2] - o_f[2]
        T_new = np.concatenate([x_plus[:2] - rotate(th, o_f[:2]), [th]])
        now, x_i = compose(T, odo[0]), compose(T, o_f)
        Phi = np.array([[1, 0, -(now[1] - x_i[1])], [0, 1, now[0] - x_i[0]], [0, 0, 1]])
        assert_close(correction[0], T_new)
        assert_close(cos_sin[:, 0], [np.cos(th), np.sin(th)])
        assert_close(P_rows[:, 0], _upper(P - Phi @ K @ P_f @ Phi.T))


# ---------------------------------------------------------------- stability


def force_angles_oracle(cog, pts, force, moment) -> np.ndarray:
    """The module docstring of :mod:`wheelchair_gym.dynamics.stability`, over a batch (N, 3),
    (n, 3): ``a_i`` the unit edges walked counter-clockwise as seen from the CoG, ``l_i = (I - a_i
    a_i^T)(p_{i+1} - p_c)``, ``f_i = (I - a_i a_i^T) f_r + (l_i x a_i) (a_i . n_r) / |l_i|^2``,
    ``theta_i = sigma_i angle(f_i, l_i)``, ``sigma_i = +1`` where ``(f_i x l_i) . a_i < 0``."""
    theta = np.empty((len(cog), len(pts)))
    for row, (c, f, m) in enumerate(zip(cog, force, moment, strict=True)):
        normal = np.cross(pts, np.roll(pts, -1, axis=0)).sum(axis=0)  # Newell
        flip = normal @ (c - pts.mean(axis=0)) < 0
        p = pts[::-1] if flip else pts
        q = np.roll(p, -1, axis=0)
        a = (q - p) / np.linalg.norm(q - p, axis=1, keepdims=True)
        d = q - c
        l_vec = d - np.einsum("ij,ij->i", d, a)[:, None] * a
        ll = np.linalg.norm(l_vec, axis=1)
        g = f - (a @ f)[:, None] * a + ((a @ m) / ll**2)[:, None] * np.cross(l_vec, a)
        cos = np.einsum("ij,ij->i", g, l_vec) / (ll * np.linalg.norm(g, axis=1))
        angle = np.arccos(np.clip(cos, -1, 1))
        signed = np.where(np.einsum("ij,ij->i", np.cross(g, l_vec), a) < 0, angle, -angle)
        n = len(pts)
        theta[row] = signed[(n - 2 - np.arange(n)) % n] if flip else signed
    return theta


@pytest.mark.parametrize("order", [1, -1], ids=["ccw", "cw"])
def test_force_angles_equal_papadopoulos_rey(order):
    rng = np.random.default_rng(5)
    pts = support_points(POWER_WHEELCHAIR.params)[::order]
    cog = rng.normal(size=(N, 3)) * [0.3, 0.3, 0.1] + [0.2, 0.0, 0.5]
    force = rng.normal(size=(N, 3)) * 100 + [0, 0, -700]
    moment = rng.normal(size=(N, 3)) * 20
    assert_close(
        force_angles(cog, pts, force, moment), force_angles_oracle(cog, pts, force, moment)
    )
    one = force_angles(cog[7], pts, force[7], moment[7])
    assert_close(one, force_angles_oracle(cog[7:8], pts, force[7:8], moment[7:8])[0])


def test_floor_margin_equals_its_docstring():
    """``min_i (atan2(delta_i, h) - atan2(-f . n_i, -f_z)) |f|``, ``n_i`` the edges' inward
    normals, ``delta_i = (p_c - p_i) . n_i`` (:class:`FloorPolygonMargin`)."""
    rng = np.random.default_rng(6)
    pts = support_points(POWER_WHEELCHAIR.params)[:, :2]
    cog = np.stack(
        [rng.uniform(0, 0.3, N), rng.uniform(-0.1, 0.1, N), rng.uniform(0.1, 0.8, N)], -1
    )
    force = np.stack([rng.normal(0, 300, N), rng.normal(0, 300, N), -rng.uniform(200, 2e3, N)], -1)
    margin = FloorPolygonMargin(pts)
    margin.prepare(cog)
    edge = np.roll(pts, -1, axis=0) - pts
    inward = np.stack([-edge[:, 1], edge[:, 0]], -1) / np.linalg.norm(edge, axis=1)[:, None]
    delta = np.einsum("nkj,kj->nk", cog[:, None, :2] - pts, inward)
    tilt = np.arctan2(-force[:, :2] @ inward.T, -force[:, 2:])
    expected = (np.arctan2(delta, cog[:, 2:]) - tilt).min(axis=1) * np.linalg.norm(force, axis=1)
    assert_close(margin(force), expected)


# ---------------------------------------------------------------- the reward


@pytest.mark.parametrize("velocity_weight", [0.0, 0.02])
def test_reward_equals_its_docstring(velocity_weight):
    """``r = exp(-(d_e / sigma)^2) - k sum(((tau_k - tau_{k-1}) / limit)^2) - w (|e_v| / 0.01 +
    |e_w| / 0.01)`` (:class:`Reward`)."""
    rng = np.random.default_rng(7)
    sigma, limit, k = 0.4, 40.0, 10.0
    reward = Reward(N, sigma, limit, k, velocity_weight)
    prev = rng.normal(0, 20, (N, 2))
    reward.step(np.zeros(N), prev, np.zeros((N, 2)))
    pos_error, applied = rng.uniform(0, 1, N), rng.normal(0, 20, (N, 2))
    velocity_error = rng.normal(0, 0.05, (N, 2))
    total, terms = reward.step(pos_error, applied, velocity_error)
    tracking = np.exp(-((pos_error / sigma) ** 2))
    rate = -k * (((applied - prev) / limit) ** 2).sum(axis=1)
    velocity = -velocity_weight * (np.abs(velocity_error) / VELOCITY_ERROR_SCALE).sum(axis=1)
    assert_close(terms["reward_tracking"], tracking)
    assert_close(terms["reward_torque_rate"], rate)
    assert_close(terms["reward_velocity"], velocity)
    assert_close(total, tracking + rate + velocity)
