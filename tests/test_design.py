"""2TSM design rule (thesis 3.8, 3.9, 3.16, 3.17, 4.4.2) and the numerical convergence time."""

from __future__ import annotations

import dataclasses
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wheelchair_gym.control.design import (
    ConvergenceResult,
    TwoTSMDesign,
    beta_from_alpha,
    convergence_time,
    design_2tsm,
    gamma2_from_gamma1,
    initial_velocity,
    simulate_convergence,
)

# --------------------------------------------------------------------------------------------
# closed forms against the thesis check values


@pytest.mark.parametrize("alpha", [0.6, Fraction(3, 5), (3, 5)])
def test_beta_from_alpha(alpha: object) -> None:
    assert beta_from_alpha(alpha) == pytest.approx(3.0 / 7.0)  # thesis 3.17


def test_beta_from_alpha_general() -> None:
    assert beta_from_alpha(0.5) == pytest.approx(1.0 / 3.0)
    assert beta_from_alpha((9, 11)) == pytest.approx(9.0 / 13.0)  # q/(2p - q), thesis 3.8


def test_gamma2_thesis_4_4_2() -> None:
    assert gamma2_from_gamma1(4.0, (3, 5)) == pytest.approx(3.49, abs=0.01)


def test_gamma2_by_hand() -> None:
    # a = 1/2 -> b = 1/3; g1 = 8: 8^(4/3) * (1/2)^(1/3) / (4/3)^(1/3) * 3/4 = 16 * (3/8)^(1/3) * 3/4
    assert gamma2_from_gamma1(8.0, 0.5) == pytest.approx(12.0 * (3.0 / 8.0) ** (1.0 / 3.0))


def test_design_thesis_3_17() -> None:
    d = design_2tsm((3, 5), 2.0, 5.0)
    assert isinstance(d, TwoTSMDesign)
    assert d.alpha == pytest.approx(0.6)
    assert d.beta == pytest.approx(3.0 / 7.0)
    assert d.gamma1 == pytest.approx(9.92, abs=0.005)
    assert d.gamma2 == pytest.approx(12.8, abs=0.05)
    assert d.x0 == 5.0
    assert d.t_conv == pytest.approx(2.0)
    # on 3.16, x^m falls linearly (m = (1-a)/(2-a)), so dx0 = -x0/(m t_c) = -5*3.5/2
    assert d.dx0 == pytest.approx(-8.75)


@pytest.mark.parametrize("alpha", [0.6, Fraction(3, 5), (3, 5)])
def test_design_alpha_forms_agree(alpha: object) -> None:
    assert design_2tsm(alpha, 2.0, 5.0) == design_2tsm(0.6, 2.0, 5.0)


def test_initial_velocity_equals_3_16_form() -> None:
    g1, a, b = 9.92, 0.6, 3.0 / 7.0
    big_a = (g1 * a / (b + 1.0)) ** (1.0 / (2.0 - a))  # A of 3.16
    for x0 in (5.0, 0.3, -2.0):
        expected = -big_a * math.copysign(abs(x0) ** (1.0 / (2.0 - a)), x0)
        assert initial_velocity(g1, a, x0) == pytest.approx(expected)
    assert initial_velocity(g1, a, 0.0) == 0.0


def test_convergence_time_by_hand() -> None:
    # a = 1/2, b = 1/3, g1 = 8: t = 3 * (3)^(-2/3) * |x0|^(1/3); x0 = -8 -> 6 * 3^(-2/3)
    assert convergence_time(8.0, 0.5, -8.0) == pytest.approx(6.0 * 3.0 ** (-2.0 / 3.0))
    assert convergence_time(8.0, 0.5, 0.0) == 0.0


@pytest.mark.parametrize(
    ("alpha", "t_conv", "x0"),
    [((3, 5), 2.0, 5.0), (0.5, 1.0, 1.0), ((5, 7), 0.5, -2.0), (0.9, 10.0, 0.01), (0.2, 3, 100)],
)
def test_design_round_trip(alpha: object, t_conv: float, x0: float) -> None:
    d = design_2tsm(alpha, t_conv, x0)
    assert convergence_time(d.gamma1, d.alpha, x0) == pytest.approx(t_conv, rel=1e-12)
    assert d.gamma2 == pytest.approx(gamma2_from_gamma1(d.gamma1, d.alpha), rel=1e-12)
    assert d.dx0 == pytest.approx(initial_velocity(d.gamma1, d.alpha, x0), rel=1e-12)
    assert np.sign(d.dx0) == -np.sign(x0)


def test_curve_3_16_is_invariant_on_the_surface() -> None:
    # on x' = -A x^r (r = 1/(2-a)), x'' = A^2 r x^(2r-1) = A^2 r x^b; s must vanish (3.15)
    d = design_2tsm((3, 5), 2.0, 5.0)
    r = 1.0 / (2.0 - d.alpha)
    big_a = -d.dx0 / d.x0**r
    x = np.array([-3.0, -0.1, 0.0, 1e-4, 0.5, 5.0])
    dx = -big_a * np.sign(x) * np.abs(x) ** r
    ddx = big_a**2 * r * np.sign(x) * np.abs(x) ** d.beta
    np.testing.assert_allclose(d.surface(x, dx, ddx), 0.0, atol=1e-12)


def test_design_is_frozen() -> None:
    d = design_2tsm(0.6, 2.0, 5.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.gamma1 = 1.0  # type: ignore[misc]


# --------------------------------------------------------------------------------------------
# invalid arguments


@pytest.mark.parametrize(
    ("alpha", "why"),
    [
        ((2, 5), "odd"),
        ((3, 4), "odd"),
        ((5, 3), "0 < q < p"),
        ((0, 5), "0 < q < p"),
        ((-3, 5), "0 < q < p"),
        ((3.0, 5), "integers"),
        ((1, 3, 5), "integers"),
        (1.0, r"\(0, 1\)"),
        (0.0, r"\(0, 1\)"),
        (-0.5, r"\(0, 1\)"),
        (Fraction(5, 3), r"\(0, 1\)"),
        (math.nan, r"\(0, 1\)"),
        ("0.6x", r"\(0, 1\)"),
        (True, r"\(0, 1\)"),
    ],
)
def test_design_rejects_alpha(alpha: object, why: str) -> None:
    with pytest.raises(ValueError, match=rf"alpha.*{why}"):
        design_2tsm(alpha, 2.0, 5.0)  # type: ignore[arg-type]


@pytest.mark.parametrize("t_conv", [0.0, -1.0, math.inf, math.nan])
def test_design_rejects_t_conv(t_conv: float) -> None:
    with pytest.raises(ValueError, match=r"t_conv.*finite and > 0"):
        design_2tsm(0.6, t_conv, 5.0)


@pytest.mark.parametrize("x0", [0.0, math.inf, -math.inf, math.nan])
def test_design_rejects_x0(x0: float) -> None:
    with pytest.raises(ValueError, match=r"x0 must be (a )?finite"):
        design_2tsm(0.6, 2.0, x0)


@pytest.mark.parametrize(
    ("func", "args", "name"),
    [
        (gamma2_from_gamma1, (0.0, 0.6), "gamma1"),
        (gamma2_from_gamma1, (-1.0, 0.6), "gamma1"),
        (gamma2_from_gamma1, (4.0, 1.5), "alpha"),
        (initial_velocity, (4.0, 0.6, math.nan), "x0"),
        (convergence_time, (math.inf, 0.6, 1.0), "gamma1"),
        (convergence_time, (4.0, (4, 5), 1.0), "alpha"),
        (beta_from_alpha, (2.0,), "alpha"),
    ],
)
def test_closed_forms_reject(func: object, args: tuple, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        func(*args)  # type: ignore[operator]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"gamma1": 0.0}, "gamma1"),
        ({"gamma2": -1.0}, "gamma2"),
        ({"alpha": 1.0}, "alpha"),
        ({"x0": math.nan}, "x0"),
        ({"dx0": math.inf}, "dx0"),
        ({"tol": 0.0}, "tol"),
        ({"tol": 1.0}, "tol"),
        ({"t_max": 0.0}, "t_max"),
    ],
)
def test_simulate_rejects(kwargs: dict, name: str) -> None:
    args = {"gamma1": 9.92, "gamma2": 12.8, "alpha": 0.6, "x0": 5.0} | kwargs
    with pytest.raises(ValueError, match=name):
        simulate_convergence(**args)


# --------------------------------------------------------------------------------------------
# numerical convergence time


@pytest.mark.parametrize(
    ("alpha", "t_conv", "x0"),
    [
        ((3, 5), 2.0, 5.0),  # thesis 3.17
        ((1, 3), 1.0, 1.0),
        (0.5, 0.3, -0.01),
        ((5, 7), 5.0, -2.0),
        ((7, 9), 10.0, 100.0),
        (0.9, 1.0, 0.5),
    ],
)
def test_simulated_time_on_curve_matches_3_9(alpha: object, t_conv: float, x0: float) -> None:
    d = design_2tsm(alpha, t_conv, x0)
    res = simulate_convergence(d.gamma1, d.gamma2, alpha, x0)
    assert isinstance(res, ConvergenceResult)
    assert res.reached
    assert res.time == pytest.approx(d.t_conv, rel=1e-2)
    assert res.time == pytest.approx(d.t_conv, rel=1e-5)  # actually ~tol = 1e-6
    # and the state is at zero there (rho <= tol*rho0 means |x| ~ tol^r, |dx| ~ tol^(r-1), r > 2)
    assert abs(res.x[-1]) < 1e-6 * abs(x0)
    assert abs(res.dx[-1]) < 1e-6 * abs(d.dx0)


def test_simulated_trajectory_follows_the_closed_form() -> None:
    # on 3.16: x^m = x0^m - A m t, m = (1-a)/(2-a)
    d = design_2tsm((3, 5), 2.0, 5.0)
    res = simulate_convergence(d.gamma1, d.gamma2, d.alpha, d.x0)
    m = (1.0 - d.alpha) / (2.0 - d.alpha)
    x_exact = np.clip(1.0 - res.t / d.t_conv, 0.0, None) ** (1.0 / m) * d.x0
    np.testing.assert_allclose(res.x, x_exact, rtol=0, atol=1e-8)
    assert res.t[0] == 0.0 and res.x[0] == d.x0 and res.dx[0] == d.dx0
    assert np.all(np.diff(res.t) > 0)
    assert not res.x.flags.writeable


def test_thesis_rounded_gains_reach_zero_in_2_s() -> None:
    res = simulate_convergence(9.92, 12.8, (3, 5), 5.0)
    assert res.time == pytest.approx(2.0, rel=1e-2)


def test_from_rest_thesis_case_is_42_percent_slower() -> None:
    d = design_2tsm((3, 5), 2.0, 5.0)
    rest = simulate_convergence(d.gamma1, d.gamma2, d.alpha, d.x0, 0.0)
    assert rest.reached
    assert rest.dx[0] == 0.0
    assert rest.time == pytest.approx(2.848, abs=1e-3)  # the number in the docstrings
    assert rest.time > 1.4 * d.t_conv
    # no overshoot: from rest the state stays between the axis and the curve 3.16
    assert np.all(rest.x >= 0.0) and np.all(rest.dx <= 0.0)


@pytest.mark.parametrize(("alpha", "ratio"), [(0.2, 1.510), ((3, 5), 1.424), (0.9, 1.210)])
def test_from_rest_is_always_slower(alpha: object, ratio: float) -> None:
    for t_conv, x0 in ((1.0, 1.0), (4.0, -30.0)):
        d = design_2tsm(alpha, t_conv, x0)
        rest = simulate_convergence(d.gamma1, d.gamma2, alpha, x0, 0.0)
        assert rest.time / t_conv == pytest.approx(ratio, abs=1e-3)  # depends on alpha only


def test_overshoot_from_below_the_curve() -> None:
    d = design_2tsm((3, 5), 2.0, 5.0)
    res = simulate_convergence(d.gamma1, d.gamma2, d.alpha, 5.0, 4.0 * d.dx0)
    assert res.reached
    assert res.x.min() < 0.0  # crosses zero, then comes back: 3.9 does not apply
    assert res.time != pytest.approx(2.0, rel=1e-2)


def test_simulate_edge_cases() -> None:
    zero = simulate_convergence(4.0, 3.49, 0.6, 0.0, 0.0)
    assert zero.time == 0.0
    kick = simulate_convergence(4.0, 3.49, 0.6, 0.0, 1.0)
    assert 0.0 < kick.time < math.inf
    short = simulate_convergence(4.0, 3.49, 0.6, 5.0, t_max=0.5)
    assert not short.reached and short.time == math.inf
    assert short.t[-1] == pytest.approx(0.5)


# --------------------------------------------------------------------------------------------
# properties


@settings(max_examples=100, deadline=None)
@given(
    alpha=st.floats(min_value=0.05, max_value=0.95),
    t_conv=st.floats(min_value=1e-2, max_value=1e2),
    x0=st.floats(min_value=1e-3, max_value=1e3) | st.floats(min_value=-1e3, max_value=-1e-3),
)
def test_design_round_trip_property(alpha: float, t_conv: float, x0: float) -> None:
    d = design_2tsm(alpha, t_conv, x0)
    assert d.gamma1 > 0 and d.gamma2 > 0
    assert convergence_time(d.gamma1, alpha, x0) == pytest.approx(t_conv, rel=1e-9)
    # the initial state lies on the surface: s(x0, dx0, ddx0) = 0 with ddx0 on 3.16
    r = 1.0 / (2.0 - alpha)
    ddx0 = d.dx0**2 * r / x0
    assert d.surface(x0, d.dx0, ddx0) == pytest.approx(0.0, abs=1e-9 * abs(ddx0) + 1e-12)
