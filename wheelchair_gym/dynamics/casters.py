"""Trailing casters in the planar model: the lumped equivalent of the swivel's Coulomb friction,
its damping and the contact patch's scrub (docs/equations.md §12), for n robots.

Each caster swivels about a vertical axis at ``s = (caster_x + trail, y_c)`` in the body frame;
its wheel touches the floor ``trail`` (``d``) behind the axis along the caster's heading ``phi``
(relative to the body). The wheel does not slip sideways, so ``phi`` follows the swivel point's
velocity ``u = (v - w y_c, w x_s)`` (body frame):

    phi' = (-u_x sin phi + u_y cos phi) / d - w.

The swivel resists turning with ``R = T tanh(phi' / SWIVEL_EPS) + c phi'``, ``T`` the Coulomb
friction plus the scrub torque ``(2/3) mu a N`` (``N`` the caster's static load), ``c`` the
viscous damping: the torques the PyBullet world applies on the swivel joint. The massless fork's
moment balance about the axis gives the floor's side force on the wheel, ``F = -R / d`` along
``n = (-sin phi, cos phi)``; the body receives ``F n`` at the axis and the reaction ``+R``, so the
generalised force on the body (along the heading, moment about the axle midpoint) is

    [R sin(phi) / d,  R (1 - (x_s cos phi + y_c sin phi) / d)].

``phi`` is integrated by explicit Euler with the body velocities held over a substep (1 ms in the
envs; the caster's relaxation length ``d`` makes it a few tens of ms at walking pace).
"""

from __future__ import annotations

import numpy as np

from wheelchair_gym.dynamics.params import GRAVITY, RigidBody, RobotParams

SWIVEL_EPS = 0.05
"""rad/s; the swivel's Coulomb friction is ``T tanh(phi' / SWIVEL_EPS)`` (explicit integration
at 1 ms stays stable for the chair's casters down to about 0.012 rad/s)."""


class CasterDrag:
    """The casters of ``n`` robots (module docstring). ``reset`` sets a robot's resistance for
    an episode and starts its casters trailing for forward motion (``phi = 0``)."""

    def __init__(self, robot: RobotParams, n: int) -> None:
        if robot.caster_trail <= 0:
            raise ValueError(
                f"{robot.name}: the lumped caster model needs caster_trail > 0, got "
                f"{robot.caster_trail!r}"
            )
        c = robot.caster_half_track
        self.y = np.array([0.0]) if c == 0 else np.array([-c, c])
        self.x = robot.caster_x + robot.caster_trail
        self.d = robot.caster_trail
        self.caster_x = robot.caster_x
        self.phi = np.zeros((n, len(self.y)))
        self.torque = np.zeros((n, 1))
        self.damping = np.zeros((n, 1))

    def reset(
        self,
        rows: np.ndarray,
        bodies: list[RigidBody],
        friction: np.ndarray,
        swivel_friction: np.ndarray,
        damping: np.ndarray,
        scrub_radius: np.ndarray,
    ) -> None:
        """Start episodes for ``rows``: their bodies' static caster load sets the scrub torque
        ``(2/3) friction scrub_radius N`` added to ``swivel_friction`` (N m)."""
        load = np.array([b.mass * GRAVITY * b.cog_x / self.caster_x for b in bodies]) / len(self.y)
        scrub = 2.0 / 3.0 * np.asarray(friction) * np.asarray(scrub_radius) * load
        self.torque[rows, 0] = np.asarray(swivel_friction) + scrub
        self.damping[rows, 0] = damping
        self.phi[rows] = 0.0

    def _rate(self, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        ux = v[:, None] - w[:, None] * self.y
        uy = w[:, None] * self.x
        return (uy * np.cos(self.phi) - ux * np.sin(self.phi)) / self.d - w[:, None]

    def step(self, v: np.ndarray, w: np.ndarray, h: float) -> np.ndarray:
        """The generalised force (n, 2) the casters put on the bodies at velocities ``v, w``
        (n,), held over the next ``h`` s, and the casters advanced over it."""
        rate = self._rate(v, w)
        resist = self.torque * np.tanh(rate * (1.0 / SWIVEL_EPS)) + self.damping * rate
        phi = self.phi
        force = resist * np.sin(phi) / self.d
        moment = resist * (1.0 - (self.x * np.cos(phi) + self.y * np.sin(phi)) / self.d)
        self.phi = np.angle(np.exp(1j * (phi + h * rate)))
        return np.stack([force.sum(axis=1), moment.sum(axis=1)], -1)
