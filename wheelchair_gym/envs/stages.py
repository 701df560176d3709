"""The task's stages of the control loop, in the order
:class:`~wheelchair_gym.envs.core.TrackingCore` runs them (docs/architecture.md §1): reference
-> outer loop -> (base controller) -> action mixing -> (the plant's actuator) -> pushes ->
(backend physics, the plant's sensing and tip test) -> reward. The plant's stages are in
:mod:`wheelchair_gym.plant`.

Each stage follows the stage protocol (:class:`~wheelchair_gym.plant.stage.Stage`): it works on
n robots at once (arrays with the robot along axis 0) and has ``reset(rows, rng)``, which starts
new episodes for the robots ``rows`` and makes any per-episode draw from the env's generator
``rng``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from wheelchair_gym.control.kinematic import KanayamaLaw, VelocityCommand
from wheelchair_gym.dynamics.uncertainty import Envelope
from wheelchair_gym.plant.stage import Stage
from wheelchair_gym.trajectories import ReferenceSample, Trajectory

COMMAND_FILTER_TAU = 0.1
"""s; velocity mode low-passes the agent's command so that the 2TSM sees a continuous q''_r."""
VELOCITY_ERROR_SCALE = np.array([0.01, 0.01])
"""m/s, rad/s; the unit of the optional velocity-error reward term (``velocity_error_weight``)."""


def _check_rows(name: str, value: np.ndarray, shape: tuple) -> None:
    """ValueError unless ``value`` has ``shape`` (what a compiled stage loop reads)."""
    if np.shape(value) != shape:
        raise ValueError(f"{name} must have shape {shape}, got {np.shape(value)}")


class Reference(Stage):
    """The reference at every control instant ``k dt`` of an episode and ``preview_steps``
    beyond, sampled once (C2 time laws, docs/equations.md §11): stepping looks it up."""

    def __init__(self, trajectory: Trajectory, dt: float, steps: int) -> None:
        self.trajectory = trajectory
        self.table = trajectory.sample(np.arange(steps + 1) * dt)
        self.dt = dt
        tab = self.table  # the seven fields stacked, looked up in one indexing
        self._fields = np.stack([tab.x, tab.y, tab.theta, tab.v, tab.w, tab.dv, tab.dw])

    def at(self, k: np.ndarray) -> ReferenceSample:
        """The reference at control steps ``k`` (any shape); past the table's end, its end (a
        finished robot awaiting its autoreset)."""
        return ReferenceSample(*self._fields.take(np.minimum(k, self._fields.shape[1] - 1), axis=1))

    def envelope(self, margin: float) -> Envelope:
        """The motion envelope of the sampled reference, times ``margin``."""
        tab, t = self.table, np.arange(self.table.v.size) * self.dt
        return Envelope.from_reference(t, tab.v, tab.w, tab.dv, tab.dw, margin=margin)

    @property
    def peak(self) -> np.ndarray:
        """max |v|, max |w| of the reference, [m/s, rad/s]."""
        return np.abs(np.stack([self.table.v, self.table.w], -1)).max(axis=0)


class OuterLoop(Stage):
    """The velocity command the inner loop tracks (docs/equations.md §7).

    ``track`` runs the kinematic law (Kanayama et al. 1990) on the estimated pose and velocities
    at a control instant; ``command`` gives the command for the control period that follows:
    that kinematic command, or in ``velocity`` action mode the agent's command ``a [v_max,
    w_max]`` low-passed with time constant :data:`COMMAND_FILTER_TAU`. ``gains``: the law's
    ``kx, ky, kth, dead_band`` (its defaults where missing).
    """

    def __init__(
        self, n: int, action_mode: str, speed_scale: np.ndarray, dt: float, gains: dict
    ) -> None:
        self.law = KanayamaLaw(**gains)
        self.agent_commands = action_mode == "velocity"
        self.speed_scale, self.dt = speed_scale, dt
        self.tracking = VelocityCommand(np.zeros((n, 2)), np.zeros((n, 2)))
        self.filtered = np.zeros((n, 2))

    def reset(self, rows, rng) -> None:
        self.filtered[rows] = 0.0

    def track(self, pose: np.ndarray, qd: np.ndarray, ref: ReferenceSample) -> None:
        self.tracking = self.law(pose, qd, ref)

    def command(self, action: np.ndarray) -> VelocityCommand:
        if not self.agent_commands:
            return self.tracking
        target = action * self.speed_scale
        decay = np.exp(-self.dt / COMMAND_FILTER_TAU)
        self.filtered = target + (self.filtered - target) * decay
        return VelocityCommand(self.filtered, (target - self.filtered) / COMMAND_FILTER_TAU)

    @property
    def current(self) -> np.ndarray:
        """The command the observation's velocity error refers to, (n, 2)."""
        return self.filtered if self.agent_commands else self.tracking.qd


@dataclass(frozen=True)
class ActionMixer(Stage):
    """Action in [-1, 1] and the base controller's torque -> commanded wheel torque.

    ``torque``: ``a * limit``; ``residual``: ``clip(base + a * fraction * limit, +-limit)``;
    ``velocity``: the base torque (the action already set the command).
    """

    action_mode: str
    torque_limit: float
    residual_fraction: float

    def step(self, action: np.ndarray, base: np.ndarray) -> np.ndarray:
        lim = self.torque_limit
        if self.action_mode == "torque":
            return action * lim
        if self.action_mode == "residual":
            return np.clip(base + action * (self.residual_fraction * lim), -lim, lim)
        return base


@dataclass(frozen=True)
class PushBound:
    """Amplitude and rate bounds of the half-sine pushes, as generalised force [N, N m]."""

    force: float
    lever: float
    duration: float

    def amplitude(self) -> np.ndarray:
        return np.array([self.force, self.force * self.lever])

    def rate_amplitude(self) -> np.ndarray:
        return np.pi / self.duration * self.amplitude()


class Pushes(Stage):
    """Random horizontal pushes at the CoG (docs/equations.md §10): a push starts with
    probability ``rate dt`` per idle control step, in a uniform direction with a magnitude
    uniform in ``force``, and follows a half sine over ``duration``."""

    def __init__(self, n: int, rate: float, force: tuple[float, float], duration: float, dt):
        self.rate, self.force_range, self.duration, self.dt = rate, force, duration, dt
        self.force = np.zeros((n, 2))
        self.direction = np.zeros((n, 2))
        self.age = np.full(n, np.inf)

    def reset(self, rows, rng) -> None:
        self.force[rows] = 0.0
        self.age[rows] = np.inf

    def bound(self, lever: float) -> PushBound | None:
        """The pushes' bound for the switching gains, with the CoG ``lever`` m from the axle."""
        return PushBound(self.force_range[1], lever, self.duration) if self.rate > 0 else None

    def step(self, rng: np.random.Generator) -> np.ndarray:
        """The world-frame push force (n, 2) over the coming control step, N."""
        if self.rate <= 0:
            return self.force
        n = self.age.size
        self.age += self.dt
        idle = self.age >= self.duration
        start = idle & (rng.uniform(size=n) < self.rate * self.dt)
        k = int(start.sum())
        if k:
            angle = rng.uniform(0, 2 * np.pi, k)
            magnitude = rng.uniform(*self.force_range, k)
            self.direction[start] = magnitude[:, None] * np.stack(
                [np.cos(angle), np.sin(angle)], -1
            )
            self.age[start] = 0.0
        active = self.age < self.duration
        profile = np.where(
            active, np.sin(np.pi * np.minimum(self.age, self.duration) / self.duration), 0.0
        )
        self.force = profile[:, None] * self.direction
        return self.force


class Reward(Stage):
    """``r = exp(-(d_e / sigma)^2) - k sum(((tau_k - tau_{k-1}) / limit)^2)
    - w (|e_v| / 0.01 + |e_w| / 0.01)``, returned with its three terms (docs/architecture.md §4)."""

    def __init__(
        self, n: int, sigma: float, torque_limit: float, torque_rate_weight: float, velocity_weight
    ):
        self.sigma, self.torque_limit = sigma, torque_limit
        self.torque_rate_weight, self.velocity_weight = torque_rate_weight, velocity_weight
        self.prev_torque = np.zeros((n, 2))

    def reset(self, rows, rng) -> None:
        self.prev_torque[rows] = 0.0

    def step(
        self, pos_error: np.ndarray, applied: np.ndarray, velocity_error: np.ndarray
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        n = len(self.prev_torque)
        _check_rows("pos_error", pos_error, (n,))
        _check_rows("applied", applied, (n, 2))
        _check_rows("velocity_error", velocity_error, (n, 2))
        total, tracking, rate, velocity = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
        _reward(
            *(np.ascontiguousarray(a, dtype=float) for a in (pos_error, applied, velocity_error)),
            self.prev_torque, self.sigma, self.torque_limit, self.torque_rate_weight,
            self.velocity_weight, VELOCITY_ERROR_SCALE, total, tracking, rate, velocity,
        )  # fmt: skip
        self.prev_torque = applied
        terms = {
            "reward_tracking": tracking,
            "reward_torque_rate": rate,
            "reward_velocity": velocity,
        }
        return total, terms


@numba.njit(cache=True)
def _reward(
    pos_error, applied, velocity_error, prev, sigma, limit, rate_weight, velocity_weight, scale,
    total, tracking, rate, velocity,
):  # fmt: skip
    """:class:`Reward`'s ``r`` of every row into ``total`` and its terms into ``tracking``
    ``exp(-(d_e / sigma)^2)``, ``rate`` (the torque-rate term) and ``velocity`` (the velocity
    term, 0 unless ``velocity_weight > 0``)."""
    for row in range(pos_error.size):
        x = pos_error[row] / sigma
        tracking[row] = math.exp(-(x * x))
        r0 = (applied[row, 0] - prev[row, 0]) / limit
        r1 = (applied[row, 1] - prev[row, 1]) / limit
        rate[row] = -rate_weight * (r0 * r0 + r1 * r1)
        velocity[row] = 0.0
        if velocity_weight > 0:
            e0 = abs(velocity_error[row, 0]) / scale[0]
            e1 = abs(velocity_error[row, 1]) / scale[1]
            velocity[row] = -velocity_weight * (e0 + e1)
        total[row] = tracking[row] + rate[row] + velocity[row]
