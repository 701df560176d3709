"""Sliding surfaces of the thesis, numpy in / numpy out.

Every function takes the sliding variable (an error) and its derivatives as floats or arrays of
any broadcastable shape, and returns ``s`` with the broadcast shape (a numpy scalar for scalar
input). Gains may be arrays too (one gain per channel, e.g. the ``[v, w]`` channels); exponents
are scalars and their ranges are checked.

Powers are sign-preserving everywhere (:func:`spow`): the thesis writes ``x^(q/p)`` with odd
``p, q``, which is real for negative ``x``; ``sign(x)*|x|**(q/p)`` is the same function and
works for any real exponent.

Equation numbers refer to the thesis (sections 2.1.3, 3.1 and 3.2); see docs/equations.md §2-3.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "fotsm_surface",
    "holsm_surface",
    "lsm_surface",
    "ntsm_surface",
    "sat",
    "spow",
    "tsm2_surface",
    "tsm_surface",
]


def _exponent(value: float, name: str, low: float, high: float) -> float:
    """Return ``value`` as a float after checking ``low < value < high`` (open interval)."""
    try:
        exponent = float(value)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a real number in ({low:g}, {high:g}), got {value!r}"
        ) from None
    if not low < exponent < high:
        raise ValueError(f"{name} must be in the open interval ({low:g}, {high:g}), got {value!r}")
    return exponent


def spow(x: ArrayLike, a: float) -> np.ndarray:
    """Sign-preserving power ``sign(x) * |x|**a`` (the thesis' ``x^(q/p)`` with odd p, q).

    For ``a > 0`` the result is finite everywhere and ``spow(0, a) == 0``. For ``a < 0`` the
    function has a pole at 0 and returns ``nan`` there (no warning), so a singular term such as
    the TSM equivalent control (2.11) cannot silently turn into a number.

    :param x: float or array.
    :param a: real exponent.
    :return: array (numpy scalar for scalar ``x``) of the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    if a > 0:  # no pole: nothing to silence (np.errstate costs more than the arithmetic)
        out = np.sign(x) * np.abs(x) ** a
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            out = np.sign(x) * np.abs(x) ** a
    return out[()] if out.ndim == 0 else out


def sat(x: ArrayLike) -> np.ndarray:
    """Boundary-layer saturation ``clip(x, -1, 1)`` (thesis 3.1.1.1); use as ``sat(s / phi)``."""
    out = np.clip(np.asarray(x, dtype=float), -1.0, 1.0)
    return out[()] if out.ndim == 0 else out


def lsm_surface(x: ArrayLike, dx: ArrayLike, gamma: ArrayLike) -> np.ndarray:
    """Linear sliding surface ``s = dx + gamma*x`` (thesis 2.6), ``gamma > 0``.

    On ``s = 0`` the error decays exponentially, ``x' = -gamma*x``: asymptotically, never exactly.
    """
    return np.asarray(dx, dtype=float) + np.asarray(gamma, dtype=float) * np.asarray(x, dtype=float)


def tsm_surface(x: ArrayLike, dx: ArrayLike, gamma: ArrayLike, ratio: float) -> np.ndarray:
    """Terminal sliding surface ``s = dx + gamma*x^(p/q)`` (thesis 2.10), ``0 < ratio = p/q < 1``.

    On ``s = 0`` the error reaches 0 in finite time; its equivalent control (2.11) is singular at
    ``x = 0, dx != 0``, which is why the thesis moves on to NTSM.
    """
    r = _exponent(ratio, "ratio", 0.0, 1.0)
    return np.asarray(dx, dtype=float) + np.asarray(gamma, dtype=float) * spow(x, r)


def ntsm_surface(x: ArrayLike, dx: ArrayLike, gamma: ArrayLike, ratio: float) -> np.ndarray:
    """Nonsingular terminal sliding surface ``s = x + (1/gamma)*dx^(q/p)`` (thesis 2.12).

    ``1 < ratio = q/p < 2``; on ``s = 0`` the motion is that of the TSM surface (2.10) with
    exponent ``1/ratio``, and the equivalent control (2.13) has no singularity.
    """
    r = _exponent(ratio, "ratio", 1.0, 2.0)
    return np.asarray(x, dtype=float) + spow(dx, r) / np.asarray(gamma, dtype=float)


def holsm_surface(
    x: ArrayLike, dx: ArrayLike, ddx: ArrayLike, a: ArrayLike, b: ArrayLike
) -> np.ndarray:
    """Higher-order linear sliding surface ``s = ddx + a*dx + b*x`` (thesis 3.1).

    ``a, b > 0`` (``p^2 + a p + b`` Hurwitz). The control is the integral of a switching signal
    (3.2), so it is continuous, but on ``s = 0`` the error only decays asymptotically.
    """
    return (
        np.asarray(ddx, dtype=float)
        + np.asarray(a, dtype=float) * np.asarray(dx, dtype=float)
        + np.asarray(b, dtype=float) * np.asarray(x, dtype=float)
    )


def fotsm_surface(
    x: ArrayLike, dx: ArrayLike, ddx: ArrayLike, c1: ArrayLike, c2: ArrayLike, alpha2: float
) -> np.ndarray:
    """Full-order terminal sliding surface of Feng et al. for n = 2 (thesis 3.3-3.5).

    ``s = ddx + c2*dx^alpha2 + c1*x^alpha1`` with ``alpha1 = alpha2/(2 - alpha2)`` (3.4 with
    ``alpha3 = 1``) and ``0 < alpha2 < 1``; ``p^2 + c2 p + c1`` Hurwitz (``c1, c2 > 0``). The
    thesis example is ``alpha2 = 9/16``, hence ``alpha1 = 9/23``.
    """
    a2 = _exponent(alpha2, "alpha2", 0.0, 1.0)
    a1 = a2 / (2.0 - a2)
    return (
        np.asarray(ddx, dtype=float)
        + np.asarray(c2, dtype=float) * spow(dx, a2)
        + np.asarray(c1, dtype=float) * spow(x, a1)
    )


def tsm2_surface(
    x: ArrayLike,
    dx: ArrayLike,
    ddx: ArrayLike,
    gamma1: ArrayLike,
    gamma2: ArrayLike,
    alpha: float,
    beta: float | None = None,
) -> np.ndarray:
    """Second-order terminal sliding surface ``s = ddx + gamma1*dx^alpha + gamma2*x^beta`` (3.7).

    ``0 < alpha < 1`` and ``0 < beta < 1``. Theorem 1 (3.8, 3.9) needs ``beta = alpha/(2-alpha)``,
    which is what ``beta=None`` uses, and ``gamma2`` tied to ``gamma1`` by 3.8: compute the gains
    with :func:`wheelchair_gym.control.design.design_2tsm`. Other ``beta`` are accepted for
    experiments but void the convergence-time formula.
    """
    a = _exponent(alpha, "alpha", 0.0, 1.0)
    b = a / (2.0 - a) if beta is None else _exponent(beta, "beta", 0.0, 1.0)
    return (
        np.asarray(ddx, dtype=float)
        + np.asarray(gamma1, dtype=float) * spow(dx, a)
        + np.asarray(gamma2, dtype=float) * spow(x, b)
    )
