"""Gain design for the second-order terminal sliding surface (2TSM), thesis 3.7-3.17.

On the 2TSM surface ``s = x'' + g1*x'^a + g2*x^b = 0`` (3.7) the error obeys the ideal sliding
motion ``x'' = -g1*x'^a - g2*x^b``. Theorem 1 (3.8, 3.9) states that with ``0 < a = q/p < 1``,
``b = a/(2-a)`` and ``g2 = g1^(b+1) * a^b/(b+1)^b * (1 - a/2)`` the curve

    x' = -A * x^(1/(2-a)),   A = (g1*a/(b+1))^(1/(2-a))                  (3.16)

is invariant, and a state starting on it reaches ``x = x' = 0`` at

    t_c = a/(a-b) * (g1*a/(b+1))^(-b/a) * |x0|^((a-b)/a).                 (3.9)

Inverting 3.9 gives the design rule of :func:`design_2tsm`: from a wanted ``t_c``, ``x0`` and
``a``, compute ``g1``, then ``g2``.

**The analytic time 3.9 holds ONLY for initial states on the curve 3.16**, i.e. with the initial
velocity ``x'(0) = initial_velocity(g1, a, x0)``. From any other initial state the true time
differs. In particular from rest (``x'(0) = 0``) the state is slower: between the axis
``x' = 0`` and the invariant curve the speed ``|x'|`` is smaller at every ``x`` than on the curve
(trajectories cannot cross the curve), so the time is strictly longer. For the thesis case
``a = 3/5, t_c = 2 s, x0 = 5`` (``g1 = 9.92, g2 = 12.8``, 3.17) :func:`simulate_convergence`
measures **2.848 s from rest, 42 % longer** than the 2 s of 3.9, and 2.000 s on the curve
(obtained with ``simulate_convergence(g1, g2, 3/5, 5.0, dx0=0.0)`` and ``dx0=None``, tol 1e-6,
gains from :func:`design_2tsm`; the thesis' rounded gains 9.92, 12.8 give 2.848 s and 2.001 s;
cross-checked with a plain Radau run at rtol 1e-12). The ratio rest/curve depends only on
``a``, not on ``t_c`` or ``x0`` (homogeneity): 1.510 at a = 0.2, 1.457 at 1/2, 1.424 at 3/5,
1.369 at 5/7, 1.328 at 7/9, 1.210 at 0.9, 1.041 at 0.99.
Use :func:`simulate_convergence` for any initial state.

The ideal sliding motion is homogeneous: if ``x(t)`` solves it, so does ``l^r * x(t/l)`` with
``r = (2-a)/(1-a)``, for the same gains. It is globally finite-time stable for all ``g1, g2 > 0``
(Bhat and Bernstein 2005), and the convergence time from ``(x0, v0)`` is a degree-one homogeneous
function of the state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from numbers import Integral

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp

from wheelchair_gym.control.surfaces import tsm2_surface
from wheelchair_gym.validation import finite, positive

__all__ = [
    "AlphaLike",
    "ConvergenceResult",
    "TwoTSMDesign",
    "beta_from_alpha",
    "convergence_time",
    "design_2tsm",
    "gamma2_from_gamma1",
    "initial_velocity",
    "simulate_convergence",
]

AlphaLike = float | Fraction | tuple[int, int]
"""An exponent ``0 < alpha < 1``: a float, a Fraction, or a tuple ``(q, p)`` of odd integers."""


# --------------------------------------------------------------------------------------------
# argument checks


def _alpha(alpha: AlphaLike) -> float:
    """``alpha`` as a float in (0, 1); a tuple ``(q, p)`` must hold odd integers with 0 < q < p."""
    if isinstance(alpha, tuple):
        if len(alpha) != 2 or not all(
            isinstance(n, Integral) and not isinstance(n, bool) for n in alpha
        ):
            raise ValueError(f"alpha given as a tuple must be (q, p) with integers, got {alpha!r}")
        q, p = int(alpha[0]), int(alpha[1])
        if not 0 < q < p:
            raise ValueError(f"alpha = (q, p) needs 0 < q < p so that 0 < q/p < 1, got {alpha!r}")
        if q % 2 == 0 or p % 2 == 0:
            raise ValueError(
                f"alpha = (q, p) needs odd q and p (thesis 3.8: x^(q/p) real for x < 0), "
                f"got {alpha!r}"
            )
        return q / p
    if isinstance(alpha, bool):
        raise ValueError(f"alpha must be a number in (0, 1), got {alpha!r}")
    try:
        value = float(alpha)
    except (TypeError, ValueError):
        raise ValueError(
            f"alpha must be a float, Fraction or (q, p) tuple in (0, 1), got {alpha!r}"
        ) from None
    if not 0.0 < value < 1.0:
        raise ValueError(f"alpha must be in the open interval (0, 1), got {alpha!r}")
    return value


def _spow(x: float, a: float) -> float:
    """Scalar sign-preserving power, fast path for the ODE right-hand side."""
    return math.copysign(abs(x) ** a, x) if x != 0.0 else 0.0


# --------------------------------------------------------------------------------------------
# closed-form relations of Theorem 1


def beta_from_alpha(alpha: AlphaLike) -> float:
    """``beta = alpha/(2 - alpha)`` (thesis 3.8); e.g. ``alpha = 3/5`` gives ``beta = 3/7``."""
    a = _alpha(alpha)
    return a / (2.0 - a)


def gamma2_from_gamma1(gamma1: float, alpha: AlphaLike) -> float:
    """``gamma2 = gamma1^(b+1) * a^b/(b+1)^b * (1 - a/2)`` (thesis 3.8), ``b = a/(2-a)``.

    Thesis 4.4.2: ``gamma1 = 4, alpha = 3/5`` gives ``gamma2 = 3.49``.
    """
    g1 = positive("gamma1", gamma1)
    a = _alpha(alpha)
    b = a / (2.0 - a)
    return g1 ** (b + 1.0) * a**b / (b + 1.0) ** b * (1.0 - a / 2.0)


def initial_velocity(gamma1: float, alpha: AlphaLike, x0: float) -> float:
    """Initial velocity on the invariant curve: ``-(g1*a/(b+1))^(b/a) * x0^(1/(2-a))`` (3.8).

    Equal to ``-A*x0^(1/(2-a))`` with ``A = (g1*a/(b+1))^(1/(2-a))`` of 3.16, since
    ``b/a = 1/(2-a)``. Only from ``(x0, initial_velocity(...))`` does 3.9 give the time.
    """
    g1 = positive("gamma1", gamma1)
    a = _alpha(alpha)
    x = finite("x0", x0)
    b = a / (2.0 - a)
    return -((g1 * a / (b + 1.0)) ** (b / a)) * _spow(x, 1.0 / (2.0 - a))


def convergence_time(gamma1: float, alpha: AlphaLike, x0: float) -> float:
    """``t_c = a/(a-b) * (g1*a/(b+1))^(-b/a) * |x0|^((a-b)/a)`` (thesis 3.9).

    Valid only for the initial state ``(x0, initial_velocity(gamma1, alpha, x0))`` on the curve
    3.16 and ``gamma2 = gamma2_from_gamma1(gamma1, alpha)``; see :func:`simulate_convergence`
    for any other initial state.
    """
    g1 = positive("gamma1", gamma1)
    a = _alpha(alpha)
    x = finite("x0", x0)
    b = a / (2.0 - a)
    return a / (a - b) * (g1 * a / (b + 1.0)) ** (-b / a) * abs(x) ** ((a - b) / a)


# --------------------------------------------------------------------------------------------
# design rule


@dataclass(frozen=True)
class TwoTSMDesign:
    """Gains of a 2TSM surface designed for a convergence time (thesis 3.8, 3.9).

    :param alpha: exponent ``a`` of ``x'``, ``0 < a < 1``.
    :param beta: exponent ``b = a/(2-a)`` of ``x``.
    :param gamma1: gain of ``x'^a``.
    :param gamma2: gain of ``x^b``, tied to ``gamma1`` by 3.8.
    :param x0: initial error the design was made for.
    :param dx0: initial velocity on the invariant curve 3.16, ``initial_velocity(gamma1, a, x0)``.
    :param t_conv: analytic convergence time 3.9 from ``(x0, dx0)``; from other initial states
        (e.g. at rest) the true time differs, see :func:`simulate_convergence`.
    """

    alpha: float
    beta: float
    gamma1: float
    gamma2: float
    x0: float
    dx0: float
    t_conv: float

    def surface(self, x: ArrayLike, dx: ArrayLike, ddx: ArrayLike) -> np.ndarray:
        """``s = ddx + gamma1*dx^alpha + gamma2*x^beta`` (3.7) with these gains."""
        return tsm2_surface(x, dx, ddx, self.gamma1, self.gamma2, self.alpha, self.beta)


def design_2tsm(alpha: AlphaLike, t_conv: float, x0: float) -> TwoTSMDesign:
    """Design the 2TSM surface 3.7 whose state, started on 3.16 at ``x0``, reaches 0 at ``t_conv``.

    Inverts 3.9 for ``gamma1``: with ``K = gamma1*a/(b+1)``,
    ``K = (t_conv*(a-b)/a * |x0|^(-(a-b)/a))^(-a/b)``, then ``gamma2`` from 3.8. Thesis 3.17:
    ``alpha = 3/5, t_conv = 2, x0 = 5`` gives ``gamma1 = 9.92, gamma2 = 12.8, beta = 3/7``.

    **The time ``t_conv`` is exact only from the initial velocity ``dx0`` of the result** (the
    curve 3.16). From rest the state arrives later: for the thesis case
    ``simulate_convergence(d.gamma1, d.gamma2, 3/5, 5.0, dx0=0.0)`` measures 2.848 s instead of
    2 s (+42 %; the ratio depends only on ``alpha``, see the module docstring). When the error
    starts at rest, design for ``t_conv / ratio`` (e.g. 2 s / 1.424 at ``alpha = 3/5``), or check
    the time with :func:`simulate_convergence`.

    :param alpha: ``0 < alpha < 1``: float, Fraction, or ``(q, p)`` with odd ``0 < q < p``.
    :param t_conv: wanted convergence time in s, finite and > 0.
    :param x0: initial error, finite and nonzero (its sign sets the sign of ``dx0``).
    :raises ValueError: naming the argument that is out of range.
    """
    a = _alpha(alpha)
    tc = positive("t_conv", t_conv)
    x = finite("x0", x0, nonzero=True)
    b = a / (2.0 - a)
    k = (tc * (a - b) / a * abs(x) ** (-(a - b) / a)) ** (-a / b)
    gamma1 = k * (b + 1.0) / a
    if not (math.isfinite(gamma1) and gamma1 > 0.0):
        raise ValueError(
            f"t_conv={t_conv!r} and x0={x0!r} give gamma1={gamma1!r}, which is not a finite "
            "positive number; choose a t_conv closer to the natural time scale of x0"
        )
    return TwoTSMDesign(
        alpha=a,
        beta=b,
        gamma1=gamma1,
        gamma2=gamma2_from_gamma1(gamma1, a),
        x0=x,
        dx0=initial_velocity(gamma1, a, x),
        t_conv=convergence_time(gamma1, a, x),
    )


# --------------------------------------------------------------------------------------------
# numerical convergence time from any initial state


@dataclass(frozen=True, eq=False)
class ConvergenceResult:
    """Outcome of :func:`simulate_convergence`.

    :param time: first time the state is at zero (criterion in :func:`simulate_convergence`),
        ``math.inf`` if that did not happen before ``t_max``.
    :param t: sample times in s, increasing, from 0 (read-only array).
    :param x: error ``x(t)`` (read-only array).
    :param dx: velocity ``x'(t)`` (read-only array).
    """

    time: float
    t: np.ndarray
    x: np.ndarray
    dx: np.ndarray

    @property
    def reached(self) -> bool:
        """Whether the state reached zero before ``t_max``."""
        return math.isfinite(self.time)


def simulate_convergence(
    gamma1: float,
    gamma2: float,
    alpha: AlphaLike,
    x0: float,
    dx0: float | None = None,
    *,
    tol: float = 1e-6,
    t_max: float = 60.0,
) -> ConvergenceResult:
    """Integrate the ideal sliding motion ``x'' = -g1*x'^a - g2*x^b`` (3.7 with s = 0, b from 3.8)
    from ``(x0, dx0)`` and return when the state reaches zero.

    Works for any initial state and any ``g1, g2 > 0`` (not only the design curve 3.16 or the
    ``g2`` of 3.8); on the curve the time matches 3.9 to about ``tol`` relative.

    **Criterion.** A plain ``|x| < tol*|x0|`` stops far too early, because the state creeps in
    like ``x ~ (t_c - t)^r`` with ``r = (2-a)/(1-a)`` (``r = 3.5`` for ``a = 3/5``:
    ``|x| < 1e-6*|x0|`` is reached 1.9 % before ``t_c``; 28 % before for ``a = 0.9``). The motion
    is homogeneous under ``x -> l^r x, x' -> l^(r-1) x', t -> l t``, so the state is measured by
    the homogeneous norm ``rho(x, x') = max(|x|^(1/r), |x'|^(1/(r-1)))``, which scales like time:
    the state counts as zero once ``rho <= tol * rho(x0, dx0)``, i.e. once both
    ``|x| <= tol^r * rho0^r`` and ``|x'| <= tol^(r-1) * rho0^(r-1)``. The time still to go from
    there is proportional to ``rho``, so the reported time is accurate to about ``tol``
    (relative).

    **Integration.** ``solve_ivp`` (DOP853, rtol 1e-11) runs in segments: each starts from the
    state rescaled by the dilation above to ``rho = 1`` and stops at an event ``rho = w``
    (``1e-2 <= w < 1``, chosen so that ``x`` shrinks by at most 1e-8 per segment). The solver thus
    always sees an O(1) state and never gets near the non-Lipschitz point at the origin; times
    and states are mapped back with the dilation, in logarithms (no over- or underflow, also for
    ``alpha`` close to 1, where ``r`` is large). The one remaining non-Lipschitz point, ``x' = 0``
    with ``x != 0`` (e.g. from rest), is crossed transversally and handled by step control.

    :param gamma1: gain of ``x'^a``, > 0.
    :param gamma2: gain of ``x^b``, > 0.
    :param alpha: ``0 < alpha < 1`` (float, Fraction or odd ``(q, p)``); ``beta = a/(2-a)``.
    :param x0: initial error, finite.
    :param dx0: initial velocity, finite; ``None`` puts the state on the design curve 3.16
        (``initial_velocity(gamma1, alpha, x0)``), ``0.0`` starts from rest.
    :param tol: relative tolerance of the zero criterion above, in (0, 1).
    :param t_max: give up after this time in s (``time = inf``), finite and > 0.
    """
    g1 = positive("gamma1", gamma1)
    g2 = positive("gamma2", gamma2)
    a = _alpha(alpha)
    x_init = finite("x0", x0)
    v_init = initial_velocity(g1, a, x_init) if dx0 is None else finite("dx0", dx0)
    tol = float(tol)
    if not 0.0 < tol < 1.0:
        raise ValueError(f"tol must be in the open interval (0, 1), got {tol!r}")
    t_max = positive("t_max", t_max)

    b = a / (2.0 - a)
    r = (2.0 - a) / (1.0 - a)  # weight of x; x' has weight r - 1 = 1/(1 - a)
    if x_init == 0.0 and v_init == 0.0:
        zero = np.zeros(1)
        return ConvergenceResult(0.0, _frozen(zero), _frozen(zero), _frozen(zero))

    def log_rho(x: float, v: float) -> float:
        """log of the homogeneous norm, computed in logarithms (-inf at the origin)."""
        lx = math.log(abs(x)) / r if x != 0.0 else -math.inf
        lv = math.log(abs(v)) * (1.0 - a) if v != 0.0 else -math.inf
        return max(lx, lv)

    def dilate(y: float, weight: float, log_l: float) -> float:
        """``l**weight * y`` via logarithms; underflows gracefully to 0."""
        if y == 0.0:
            return 0.0
        return math.copysign(math.exp(math.log(abs(y)) + weight * log_l), y)

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        x, v = float(y[0]), float(y[1])
        return [v, -g1 * _spow(v, a) - g2 * _spow(x, b)]

    # per-segment shrink factor w >= w_min of rho: rho shrinks by at most 1e-2 and x by at most
    # w^r >= 1e-8; n segments of exactly w = tol^(1/n) end at rho = tol * rho0
    w_min = max(1e-2, 10.0 ** (-8.0 / r))
    n_seg = max(1, math.ceil(math.log(tol) / math.log(w_min)))
    w = tol ** (1.0 / n_seg)

    def event(_t: float, y: np.ndarray) -> float:
        x, v = abs(float(y[0])), abs(float(y[1]))
        return max(x ** (1.0 / r), v ** (1.0 - a)) - w

    event.terminal = True  # type: ignore[attr-defined]
    event.direction = -1.0  # type: ignore[attr-defined]

    log_l = log_rho(x_init, v_init)  # current dilation: original = l^r * normalised, t = l * tau
    log_stop = log_l + math.log(tol)
    t_now = 0.0
    ts, xs, vs = [np.zeros(1)], [np.array([x_init])], [np.array([v_init])]
    y = [dilate(x_init, r, -log_l), dilate(v_init, r - 1.0, -log_l)]
    # floating-point slack on the stopping test: the event root is found to ~1e-12
    while log_l > log_stop + 1e-9:
        scale = math.exp(log_l)
        tau_end = (t_max - t_now) / scale
        if tau_end <= 0.0:
            break
        sol = solve_ivp(
            rhs,
            (0.0, tau_end),
            y,
            method="DOP853",
            rtol=1e-11,
            atol=1e-11 * w**r,
            events=event,
        )
        if sol.status == -1:
            raise RuntimeError(f"integration of the sliding motion failed: {sol.message}")
        tau, xn, vn = sol.t, sol.y[0], sol.y[1]
        if sol.status == 1:  # event: append the event state, drop any step past it
            keep = tau < sol.t_events[0][0]
            tau = np.append(tau[keep], sol.t_events[0][0])
            xn = np.append(xn[keep], sol.y_events[0][0][0])
            vn = np.append(vn[keep], sol.y_events[0][0][1])
        ts.append(t_now + scale * tau[1:])
        xs.append(np.array([dilate(z, r, log_l) for z in xn[1:]]))
        vs.append(np.array([dilate(z, r - 1.0, log_l) for z in vn[1:]]))
        if sol.status != 1:  # reached t_max without the event
            break
        t_now += scale * float(tau[-1])
        x_end, v_end = float(xn[-1]), float(vn[-1])
        d = log_rho(x_end, v_end)  # ~ log(w); renormalise to rho = 1 exactly
        log_l += d
        y = [dilate(x_end, r, -d), dilate(v_end, r - 1.0, -d)]
    else:  # the loop ran out: rho <= tol * rho0
        return ConvergenceResult(t_now, *(_frozen(np.concatenate(z)) for z in (ts, xs, vs)))
    return ConvergenceResult(math.inf, *(_frozen(np.concatenate(z)) for z in (ts, xs, vs)))


def _frozen(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array
