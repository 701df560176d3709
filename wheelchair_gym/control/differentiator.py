"""Levant's robust exact differentiator on the encoder counts (docs/baselines.md §2).

The inner-loop controllers are given the measured body velocities ``q'`` of each control period:
count-difference speeds, quantised to one count per period (on the power chair 0.026 m/s and
0.097 rad/s at 100 Hz). Their running sum times ``dt`` is the encoder position itself
(distance driven and heading turned, quantised to one count: 0.26 mm and 0.97 mrad), so the
differentiator works on that position: a second-order differentiator gives ``q'`` and ``q''``
with errors of order ``L^(1/3) eps^(2/3)`` and ``L^(2/3) eps^(1/3)`` for a position error
``eps`` and a jerk bound ``L`` (Levant 2003), far below the backward difference's
``eps / dt^2``.

The discrete form with Taylor terms (Livne & Levant 2014), one step ``h = dt`` per sample,
``sigma = z0 - f``::

    z0 <- z0 + h z1 + h^2/2 z2 - k1 h L^(1/3) |sigma|^(2/3) sign(sigma)
    z1 <- z1 + h z2            - k2 h L^(2/3) |sigma|^(1/3) sign(sigma)
    z2 <- z2                   - k3 h L sign(sigma)

with Levant's coefficients ``(k1, k2, k3) = (2, 2.12, 1.1)``: the state after a sample is the
estimate for the next sample instant (a one-period prediction). Sub-stepping between samples with
the input held was tried and dropped: it lags a ramp of the acceleration (0.26 rad/s^2 behind
after 3 s at ``L = 2``, against 0.01 with one step per sample).
"""

from __future__ import annotations

import math

import numba
import numpy as np

LEVANT_GAINS = (2.0, 2.12, 1.1)
"""Levant (2003)'s coefficients of the second-order differentiator."""


class LevantDifferentiator:
    """The velocity and acceleration of n robots from their measured velocities (module
    docstring).

    :param dt: s, the period between calls.
    :param lipschitz: per channel [v, w], the jerk bound ``L`` (m/s^3, rad/s^3).
    """

    def __init__(self, dt: float, lipschitz) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a finite period > 0 s, got {dt}")
        bound = np.broadcast_to(np.asarray(lipschitz, dtype=float), (2,)).copy()
        if not np.all(np.isfinite(bound)) or np.any(bound <= 0):
            raise ValueError(
                f"lipschitz must be finite and > 0 per channel [v, w] (a bound on the jerk), "
                f"got {lipschitz!r}"
            )
        self.dt, self.lipschitz = float(dt), bound
        self.reset(1)

    def reset(self, n: int) -> None:
        """``n`` robots at rest at the origin of their counts."""
        self.position = np.zeros((n, 2))
        self.state = np.zeros((3, n, 2))

    def reset_where(self, mask: np.ndarray) -> None:
        self.position[mask] = 0.0
        self.state[:, mask] = 0.0

    @property
    def acceleration(self) -> np.ndarray:
        """The acceleration estimate (n, 2) after the last call."""
        return self.state[2]

    def __call__(self, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Take the measured ``qd`` (n, 2) of this period; return the velocity and
        acceleration estimates (copies) at its end."""
        qd = np.ascontiguousarray(qd, dtype=float)
        if qd.shape != self.position.shape:
            raise ValueError(f"qd must have shape {self.position.shape}, got {qd.shape}")
        k1, k2, k3 = LEVANT_GAINS
        _levant_step(qd, self.position, self.state, self.dt, self.lipschitz, k1, k2, k3)
        return self.state[1].copy(), self.state[2].copy()


@numba.njit(cache=True)
def _levant_step(qd, position, state, h, lipschitz, k1, k2, k3):
    """One period ``h`` of :class:`LevantDifferentiator` for every row and channel: the position
    advanced by ``qd h``, then one step of the module docstring's recursion."""
    for row in range(qd.shape[0]):
        for c in range(2):
            position[row, c] += qd[row, c] * h
            bound = lipschitz[c]
            z0, z1, z2 = state[0, row, c], state[1, row, c], state[2, row, c]
            sigma = z0 - position[row, c]
            mag = abs(sigma)
            sgn = math.copysign(1.0, sigma) if sigma != 0.0 else 0.0
            step0 = k1 * h * bound ** (1.0 / 3.0) * mag ** (2.0 / 3.0) * sgn
            state[0, row, c] = z0 + h * z1 + 0.5 * h * h * z2 - step0
            step1 = k2 * h * bound ** (2.0 / 3.0) * mag ** (1.0 / 3.0) * sgn
            state[1, row, c] = z1 + h * z2 - step1
            state[2, row, c] = z2 - k3 * h * bound * sgn
