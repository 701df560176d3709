"""A real chair's localisation (docs/architecture.md §1): the external position fix, the pose
estimator that fuses it with the odometry into the pose the controllers and the agent see, and
:class:`RealSensing`, the chair's whole chain from its sensors to that estimate.

The chain of one control period, for n robots at once::

    plant wheel angles --Encoders, Odometry (plant.sensors)--> dead-reckoned pose
    true pose --PositionFix--> delayed, noisy fixes at a low rate
    odometry pose + fixes --PoseEstimator--> the pose the controllers and the agent see
        (the filter's estimate, reached smoothly)

The classes follow the row conventions of :mod:`wheelchair_gym.plant.rows` and the
determinism of :mod:`wheelchair_gym.plant.sensors`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from wheelchair_gym.arrays import columns
from wheelchair_gym.control.kinematic import _wrap, wrap_angle
from wheelchair_gym.dynamics.params import RobotParams
from wheelchair_gym.plant.rows import MAX_DELAY, SNAP, draw_or_take, periods, row_index, shaped
from wheelchair_gym.plant.sensors import Encoders, Gyro, Odometry
from wheelchair_gym.plant.stage import PlantState, Sensing
from wheelchair_gym.robots import RealPlant
from wheelchair_gym.validation import choice, number, pair, positive, positive_int

ESTIMATOR_MODES = ("true", "odometry", "odometry+fix")
"""What :class:`PoseEstimator` reports: the true pose, dead reckoning, or dead reckoning
corrected by the delayed position fixes."""
CORRECTION_RATE = (0.05, math.radians(3.0))
"""(m/s, rad/s); the fastest :class:`PoseEstimator` moves its smoothed output towards the
filter's estimate: a few per cent of walking pace and of a gentle turn, far below the chair's
own motion, so a correction never looks like a manoeuvre to the tracking loop."""


def _times(t, n: int) -> np.ndarray:
    """The times ``t`` s (a number or one per row) as a contiguous (n,) float array."""
    t = np.asarray(t, dtype=float)
    return (
        t
        if t.shape == (n,) and t.flags.c_contiguous
        else np.ascontiguousarray(np.broadcast_to(t, (n,)))
    )


class RealSensing(Sensing):
    """What a real chair knows of itself (``plant="real"``; docs/architecture.md §1): wheel
    encoders on the real, miscalibrated wheels, odometry with the nominal geometry, an optional
    gyro, a delayed position fix and the pose estimator (``localization``: ``true``,
    ``odometry`` or ``odometry+fix``). The measured velocities are the encoders'
    count-difference speeds through the nominal forward kinematics (thesis 2.15), so their
    quantisation is real.

    An episode's estimate starts at ``start_pose``, at rest, and the first encoder read after a
    reset is the counters' reference: the motion during the first control period is not counted
    (the robot starts at rest). The step info carries the estimated pose."""

    def __init__(self, n: int, robot: RobotParams, real: RealPlant, dt: float, start_pose) -> None:
        self.dt, self.start_pose = dt, np.asarray(start_pose, dtype=float)
        self.radius, self.half_track = robot.wheel_radius, robot.half_track
        self.encoders = Encoders(n, real.counts_per_rev)
        self.odometry = Odometry(n, robot, real.radius_error, real.track_error)
        self.gyro = (
            Gyro(n, (-real.gyro_bias, real.gyro_bias), real.gyro_noise) if real.gyro else None
        )
        self.heading = np.zeros(n)  # the true heading at the last read, for the gyro
        self.fusing = real.localization == "odometry+fix"
        self.fix = PositionFix(
            n, dt, real.fix_rate, real.fix_sigma, real.fix_heading_sigma, real.fix_latency
        )
        self.pose_estimator = PoseEstimator(
            n,
            dt,
            robot,
            real.localization,
            sigma=max(real.fix_sigma, 1e-6),
            heading_sigma=max(real.fix_heading_sigma, 1e-6),
            smoothing=real.fix_smoothing_resolved,  # a localisation node's smooth output
        )

    def reset(self, rows, rng) -> None:
        self.encoders.reset(rows, rng)
        self.odometry.reset(rows, rng, pose=self.start_pose)
        self.fix.reset(rows, rng)
        self.pose_estimator.reset(rows, rng)
        if self.gyro is not None:
            self.gyro.reset(rows, rng)
            self.heading[rows] = self.start_pose[2]

    def start(self, rows, truth: PlantState, rng) -> tuple[np.ndarray, np.ndarray]:
        return self.start_pose, np.zeros((len(rows), 2))

    def step(self, truth: PlantState, t, rng) -> tuple[np.ndarray, np.ndarray]:
        """The estimated pose (n, 3) and measured ``[v, w]`` (n, 2) at the control instant.
        With the gyro, ``w`` is its reading of the mean yaw rate over the period (an IMU's
        integrated delta angle) and the odometry's heading integrates it."""
        true_pose = truth.pose
        wheel_angles = self.odometry.true_wheel_angles(truth.wheel_angles)  # the real wheels'
        _, speed = self.encoders.step(wheel_angles, self.dt)
        R, L = self.radius, self.half_track
        right, left = speed[:, 0], speed[:, 1]
        v, w = R * (right + left) / 2, R * (right - left) / (2 * L)
        if self.gyro is None:
            odometry = self.odometry.step(self.encoders.delta)
        else:
            turned = wrap_angle(true_pose[:, 2] - self.heading)
            self.heading = true_pose[:, 2].copy()
            w = self.gyro.step(turned / self.dt, rng)
            odometry = self.odometry.step(self.encoders.delta, w * self.dt)
        fix = self.fix.step(true_pose, t, rng) if self.fusing else None
        pose = self.pose_estimator.step(odometry, t, fix, true_pose)
        return pose, columns(v, w)

    def step_info(self) -> dict[str, np.ndarray]:
        return {"estimated_pose": self.pose_estimator.pose.copy()}


class PositionFix:
    """An external pose fix: lidar localisation against a map (or, in the lab, motion capture).

    Every ``1 / rate`` s the device samples the true pose, adds Gaussian noise (std ``sigma`` m
    on x and on y, ``heading_sigma`` rad on the heading, which it reports wrapped to [-pi, pi))
    and delivers the fix ``latency`` s later, stamped with the time it was sampled. ``rate``,
    the noise and the latency are estimates of a localisation stack (orders assumed: 5 to
    20 Hz, centimetres, 50 to 200 ms), to be measured against ground truth.

    Timing: times are per row and relative to its first step after a reset. The fixes are
    sampled at the first control instant at or after ``phase + m / rate`` (m = 0, 1, ...;
    ``phase`` drawn per episode uniformly in [0, 1 / rate), since a localiser does not run in
    step with the control loop) and delivered at the first control instant at or after the
    sample time plus the row's ``latency`` (drawn per episode from its range): both are
    quantised up to the control period, and ``fix_time`` is the exact instant the pose was
    sampled. At most one fix is sampled and one delivered per step (``rate <= 1 / dt``); the
    fixes in flight wait in a queue of ``ceil((high + dt) rate) + 2`` slots.

    :param n: robots.
    :param dt: s, the control period.
    :param rate: Hz, fixes per second, > 0 and at most ``1 / dt``.
    :param sigma: m, std of the position noise on each axis, in [0, 10].
    :param heading_sigma: rad, std of the heading noise, in [0, pi].
    :param latency: s, a number or the (low, high) range of the per-episode delivery delay.
    """

    def __init__(
        self,
        n: int,
        dt: float,
        rate: float = 10.0,
        sigma: float = 0.02,
        heading_sigma: float = 0.01,
        latency=(0.1, 0.1),
    ) -> None:
        self.n, self.dt = positive_int("n", n), positive("dt", dt)
        self.rate = positive("rate", rate)
        if self.rate * self.dt > 1 + SNAP:
            raise ValueError(
                f"rate must be at most the control rate 1/dt = {1 / self.dt} Hz, got {rate!r}"
            )
        self.period = 1.0 / self.rate
        self.sigma = number("sigma", sigma, 0.0, 10.0)
        self.heading_sigma = number("heading_sigma", heading_sigma, 0.0, math.pi)
        self.latency_range = pair("latency", latency, 0.0, MAX_DELAY)
        self.slots = math.ceil((self.latency_range[1] + self.dt) * self.rate) + 2
        self.latency = np.full(n, self.latency_range[0])
        """s, each row's delivery delay."""
        self.phase = np.zeros(n)
        """s, each row's first sample time after its episode start."""
        self._noise = np.array([self.sigma, self.sigma, self.heading_sigma])
        self._start = np.full(n, np.nan)
        self._state = FixQueue(
            queue=np.zeros((n, self.slots, 3)),
            stamp=np.full((n, self.slots), np.nan),
            taken=np.zeros(n, dtype=np.int64),
            delivered=np.zeros(n, dtype=np.int64),
            fix=np.full((n, 3), np.nan),
            fix_time=np.full(n, np.nan),
        )

    def reset(self, rows, rng: np.random.Generator, latency=None, phase=None) -> None:
        """New episodes for ``rows``: draw their latencies and phases (or take ``latency``,
        ``phase``, s) and empty their queues."""
        idx = row_index(rows, self.n)
        high = self.latency_range[1]
        lat = draw_or_take("latency", latency, rng, self.latency_range, high, idx.size)
        ph = draw_or_take("phase", phase, rng, (0.0, self.period), self.period, idx.size)
        self.latency[idx], self.phase[idx] = lat, ph
        self._start[idx] = np.nan
        s = self._state
        s.taken[idx] = 0
        s.delivered[idx] = 0
        s.stamp[idx] = np.nan
        s.fix[idx] = np.nan
        s.fix_time[idx] = np.nan

    def step(
        self, true_pose: np.ndarray, t: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sample the true pose ``true_pose (n, 3)`` at times ``t (n,)`` s where a fix is due,
        deliver those whose latency has passed: ``(available (n,) bool, fix (n, 3),
        fix_time (n,))``, the fix and its sample time being the last delivered (valid where
        ``available`` is true for this step's new ones)."""
        true_pose = shaped("true_pose", true_pose, (self.n, 3))
        t = _times(t, self.n)
        tol = SNAP * self.dt
        s = self._state
        due = np.empty(self.n, dtype=np.bool_)
        sampled = _fixes_due(t, self._start, self.phase, s.taken, self.period, tol, due)
        noise = _NO_NOISE
        if sampled and self._noise.any():
            noise = rng.standard_normal((sampled, 3))
        available = np.empty(self.n, dtype=np.bool_)
        _queue_and_deliver(true_pose, t, due, noise, self._noise, tol, self.latency, s, available)
        return available, s.fix.copy(), s.fix_time.copy()


_NO_NOISE = np.zeros((0, 3))
"""The noise draws of a step that samples no fix, or of a noiseless device."""


class FixQueue(NamedTuple):
    """The per-row state of :class:`PositionFix` as :func:`_queue_and_deliver` advances it in
    place (a kernel's inputs as a NamedTuple, docs/architecture.md §2): the fixes in flight, a
    ring of ``slots`` per row, and the last delivered."""

    queue: np.ndarray
    """(n, slots, 3), the sampled fixes [x, y, theta] (heading wrapped)."""
    stamp: np.ndarray
    """s, (n, slots), when each was sampled."""
    taken: np.ndarray
    """(n,) int, fixes sampled since the reset (the next slot is ``taken % slots``)."""
    delivered: np.ndarray
    """(n,) int, fixes delivered since the reset (the oldest in flight is ``delivered % slots``)."""
    fix: np.ndarray
    """(n, 3), the last delivered fix (NaN before the first)."""
    fix_time: np.ndarray
    """s, (n,), when the last delivered fix was sampled (NaN before the first)."""


@numba.njit(cache=True)
def _fixes_due(t, start, phase, taken, period, tol, due):
    """:class:`PositionFix`'s sample schedule: ``due`` (n,) bool, where a fix is sampled now
    (a row's first step after a reset starts its clock); returns how many."""
    count = 0
    for row in range(t.size):
        if math.isnan(start[row]):
            start[row] = t[row]
        due[row] = t[row] - start[row] + tol >= phase[row] + taken[row] * period
        count += due[row]
    return count


@numba.njit(cache=True)
def _queue_and_deliver(true_pose, t, due, noise, scale, tol, latency, state, available):
    """:class:`PositionFix`'s queue ``state`` (:class:`FixQueue`), one pass over the rows, in
    place: a due row's true pose plus ``noise`` (standard normal, one row of draws per due row
    in row order; none for a noiseless device) times ``scale`` enters its queue, heading
    wrapped; the oldest fix whose latency has passed is delivered into ``state.fix`` and
    ``state.fix_time`` (``available`` (n,) bool)."""
    queue, stamp, taken, delivered = state.queue, state.stamp, state.taken, state.delivered
    fix, fix_time = state.fix, state.fix_time
    slots = stamp.shape[1]
    drawn = 0
    for row in range(t.size):
        if due[row]:
            slot = taken[row] % slots
            for c in range(3):
                z = true_pose[row, c]
                if noise.shape[0]:
                    z += noise[drawn, c] * scale[c]
                queue[row, slot, c] = z
            drawn += 1
            heading = queue[row, slot, 2]
            if not (heading >= -np.pi and heading < np.pi):
                queue[row, slot, 2] = _wrap(heading)
            stamp[row, slot] = t[row]
            taken[row] += 1
        head = delivered[row] % slots
        available[row] = delivered[row] < taken[row] and (
            stamp[row, head] + latency[row] <= t[row] + tol
        )
        if available[row]:
            for c in range(3):
                fix[row, c] = queue[row, head, c]
            fix_time[row] = stamp[row, head]
            delivered[row] += 1


# -------------------------------------------------------------------------------- estimator


class PoseEstimator:
    """The chair's localisation: an extended Kalman filter on ``[x, y, theta]`` that predicts
    with the odometry every period and corrects with the delayed position fixes.

    Models the localisation node of a chair's navigation computer (odometry fused with a map
    based fix), which gives the pose the controllers and the agent see (the estimator stage of
    docs/architecture.md §1). ``mode``: ``"true"`` passes the true pose through (today's
    estimator), ``"odometry"`` is dead reckoning only (the odometry pose), ``"odometry+fix"``
    the filter.

    Why an EKF and not a constant-gain complementary filter: the fix's noise and the odometry's
    error growth are stated as variances that can be measured, and the Kalman gain then weighs
    them by how far the chair has driven since the last fix (no growth, and so no trust shift,
    at standstill), which a fixed gain cannot; it costs a few 3 x 3 operations per row.

    The estimate is the odometry pose moved by a rigid correction ``T`` (n, 3):
    ``pose = T ∘ odometry``. A rigid transform commutes with the body-frame odometry
    increments, so this is exactly the EKF mean propagated with the odometry increments (the
    midpoint model of :class:`Odometry`), and a correction found at a past instant holds for
    every later instant.

    Prediction, every period, from the odometry increment (``ds`` along the midpoint heading,
    ``dtheta``), nominal half track ``L``, wheel distances ``ds_r, ds_l = ds +- L dtheta``,
    estimated midpoint heading ``m``::

        P <- F P F^T + g_r g_r^T k^2 |ds_r| + g_l g_l^T k^2 |ds_l|
        F = [[1, 0, -ds sin m], [0, 1, ds cos m], [0, 0, 1]]
        g_r, g_l = [cos m / 2 -+ ds sin m / (4 L), sin m / 2 +- ds cos m / (4 L), +-1 / (2 L)]

    (each wheel's distance error has variance ``k^2 |ds_i|``, the model of Siegwart et al.,
    Introduction to Autonomous Mobile Robots, §5.2.4; ``k = wheel_noise``, m^(1/2), is an
    estimate that must also cover the systematic calibration errors the filter does not know).

    Correction by a fix ``z`` sampled at ``t_f``, from the stored history of odometry poses
    ``o`` (``o_f`` at ``t_f``, interpolated between periods) and covariances (``P_i`` at the
    first stored instant ``i`` at or after ``t_f``)::

        x_f = T ∘ o_f,   nu = z - x_f (heading wrapped),   S = P_f + R,   K = P_f S^-1
        x_f+ = x_f + K nu,   T <- x_f+ ∘ o_f^-1,   pose = T ∘ o_now
        P <- P - Phi K P_f Phi^T,   Phi = [[1, 0, -(y - y_i)], [0, 1, x - x_i], [0, 0, 1]]

    with ``R = diag(sigma^2, sigma^2, heading_sigma^2)`` (the fix noise the filter assumes, an
    estimate) and ``Phi`` the Jacobian of the current pose with respect to the pose at ``i``
    ((x, y) and (x_i, y_i) the estimated positions before the correction). This is the delayed
    measurement applied at its own time and carried to the present by the odometry since then:
    exact for the mean. For the covariance, ``P = Phi P_i Phi^T + Q`` (Q the process noise
    since ``i``), so the update leaves ``Phi (I - K) P_i Phi^T + Q``, positive definite.
    ``P_f = P_i`` is the stored covariance when no other correction has come since ``i`` (every
    fix arrives before the next is sampled: latency at most the fix period, the default);
    otherwise ``P_f = Phi^-1 P Phi^-T``, the current covariance carried back without process
    noise, which counts the noise since ``i`` as if it came before the fix (the fix is trusted a
    little more than it should be). A fix older than ``history`` s or from before the row's
    reset is ignored.

    Smooth output (``smoothing = tau > 0``; the real plant uses five fix periods, 0.5 s at
    10 Hz): the filter keeps its estimate ``filtered = T ∘ odometry`` and ``P`` for the next
    fixes, but the pose it outputs (``step``'s return, ``pose``) is ``T_out ∘ odometry``, with
    ``T_out = 0`` at reset (the start pose is known). Every period the output ``y = T_out ∘
    o_now`` moves the fraction ``1 - exp(-dt / tau)`` of the way to ``filtered`` (heading
    wrapped), the position step at most ``correction_rate[0] dt`` long and the heading step at
    most ``correction_rate[1] dt``, and ``T_out`` becomes the rigid transform that gives it;
    between fixes the output is the odometry's motion plus a slowly varying offset, with no
    step. Why: a chair's localisation node publishes a continuous pose (a smoothed map -> odom
    transform), and the tracking loop would turn each fix's step of millimetres and
    centiradians into a yaw-rate kick. The blend is taken at the chair, not on ``T``'s
    parameters about the world origin, where a heading correction times the distance to the
    origin would move the output. A first-order blend rather than a rate limit alone: it is
    linear, so it keeps averaging the fix noise (the output is the filter's estimate low-passed
    at 1 / tau) and converges exponentially; the rate limit (:data:`CORRECTION_RATE`) caps only
    the rare large correction. tau of a few fix periods averages a few fixes' noise yet is
    slower than the tracking loop (Kanayama on a line: ``v sqrt(ky)`` = 5 rad/s at 1 m/s), so
    the loop follows the output instead of ringing. The price is a lag: while the correction
    drifts (the odometry's calibration error) the output trails the filter by about ``tau``
    times that drift, a few millimetres and milliradians at 1 m/s.

    :param n: robots.
    :param dt: s, the period between calls of ``step``.
    :param robot: the nominal geometry (its half track for the process noise).
    :param mode: one of :data:`ESTIMATOR_MODES`.
    :param sigma: m, the fix's position noise std the filter assumes, > 0.
    :param heading_sigma: rad, the fix's heading noise std the filter assumes, > 0.
    :param wheel_noise: m^(1/2), ``k`` above, >= 0.
    :param initial_sigma: (m, rad), std of the start pose's position and heading.
    :param history: s, how far back a fix may be stamped, > 0.
    :param smoothing: s, the output's time constant ``tau`` (0: the filter's estimate, which
        steps at every fix), finite and >= 0.
    :param correction_rate: (m/s, rad/s), the output's largest correction rate, each > 0.
    """

    def __init__(
        self,
        n: int,
        dt: float,
        robot: RobotParams,
        mode: str = "odometry+fix",
        sigma: float = 0.02,
        heading_sigma: float = 0.01,
        wheel_noise: float = 0.01,
        initial_sigma: tuple[float, float] = (0.01, 0.01),
        history: float = 0.5,
        smoothing: float = 0.0,
        correction_rate: tuple[float, float] = CORRECTION_RATE,
    ) -> None:
        self.n, self.dt = positive_int("n", n), positive("dt", dt)
        choice("mode", mode, ESTIMATOR_MODES)
        self.mode = mode
        self.half_track = robot.half_track
        s, hs = positive("sigma", sigma), positive("heading_sigma", heading_sigma)
        self.measurement_cov = np.diag([s * s, s * s, hs * hs])
        self.wheel_variance = number("wheel_noise", wheel_noise, 0.0, 1.0) ** 2
        self._params = FilterParams(
            _upper(self.measurement_cov), self.half_track, self.wheel_variance, self.dt
        )
        if not (isinstance(initial_sigma, (tuple, list)) and len(initial_sigma) == 2):
            raise ValueError(f"initial_sigma must be a (m, rad) pair, got {initial_sigma!r}")
        p0, h0 = (number("initial_sigma", v, 0.0, 10.0) for v in initial_sigma)
        self.initial_cov = np.diag([p0 * p0, p0 * p0, h0 * h0])
        self.history = number("history", history, 0.0, MAX_DELAY, open_low=True)
        self.slots = int(periods(self.history, self.dt)[0]) + 2
        self.smoothing = number("smoothing", smoothing, 0.0)
        self._gain = -math.expm1(-self.dt / self.smoothing) if self.smoothing else 1.0
        self._max_step = self.dt * np.array(_rates(correction_rate))
        self.pose = np.zeros((n, 3))
        """The output [x, y, theta] of the last step: the pose the controllers see."""
        self.filtered = np.zeros((n, 3))
        """The filter's own estimate [x, y, theta] of the last step (mode ``"odometry+fix"``)."""
        self._p0 = _upper(self.initial_cov)
        self._head = 0
        self._filter = FilterState(
            last=np.zeros((n, 3)),
            count=np.zeros(n, dtype=np.int64),
            cos_sin=np.stack([np.ones(n), np.zeros(n)]),
            P=np.repeat(self._p0[:, None], n, axis=1),
            hist=np.zeros((self.slots, 6, n)),
            odo_hist=np.zeros((self.slots, n, 3)),
            fixed=np.full(n, -1, dtype=np.int64),
            correction=np.zeros((n, 3)),
        )
        self._output = OutputState(
            correction=np.zeros((n, 3)), cos_sin=np.stack([np.ones(n), np.zeros(n)])
        )

    @property
    def correction(self) -> np.ndarray:
        """The filter's rigid transform T with filtered = T ∘ odometry, (n, 3)."""
        return self._filter.correction

    @property
    def cov(self) -> np.ndarray:
        """(n, 3, 3), the covariance P of the estimate (a copy; mode ``"odometry+fix"`` only,
        the initial covariance otherwise)."""
        return _full(self._filter.P.T)

    def reset(self, rows, rng: np.random.Generator) -> None:
        """New episodes for ``rows``: no correction (of the filter and of the output), the
        initial covariance, no history (the estimate starts where the odometry was reset)."""
        idx = row_index(rows, self.n)
        f, out = self._filter, self._output
        f.correction[idx] = 0.0
        out.correction[idx] = 0.0
        f.cos_sin[:, idx] = [[1.0], [0.0]]
        out.cos_sin[:, idx] = [[1.0], [0.0]]
        f.P[:, idx] = self._p0[:, None]
        f.count[idx] = 0
        f.fixed[idx] = -1

    def step(
        self,
        odometry_pose: np.ndarray | None,
        t: np.ndarray | None = None,
        fix: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
        true_pose: np.ndarray | None = None,
    ) -> np.ndarray:
        """The output pose (n, 3) at this instant from the odometry pose ``odometry_pose (n,
        3)``, the times ``t (n,)`` s and ``fix``, the output of :meth:`PositionFix.step` (only
        ``"odometry+fix"`` reads ``t`` and ``fix``, and smooths), or ``true_pose (n, 3)`` in
        mode ``"true"``."""
        if self.mode == "true":
            self.pose = shaped("true_pose", true_pose, (self.n, 3)).copy()
            return self.pose.copy()
        odo = shaped("odometry_pose", odometry_pose, (self.n, 3))
        if self.mode == "odometry":
            self.pose = odo.copy()
            return self.pose.copy()
        if fix is None:
            available, z, fix_time = _NO_FIX
        else:
            if t is None:
                raise ValueError("t is required with a fix (the times of this step, s)")
            available = np.ascontiguousarray(fix[0], dtype=np.bool_)
            if available.shape != (self.n,):
                raise ValueError(f"fix[0] must have shape ({self.n},), got {available.shape}")
            z = np.ascontiguousarray(shaped("fix[1]", fix[1], (self.n, 3)))
            fix_time = np.ascontiguousarray(shaped("fix[2]", fix[2], (self.n,)))
            t = _times(t, self.n)
        if not available.any():  # no row to correct
            (available, z, fix_time), t = _NO_FIX, _NO_FIX[2]
        self._head = (self._head + 1) % self.slots
        odo = np.ascontiguousarray(odo)
        self.filtered = np.empty((self.n, 3))
        fix = available, z, fix_time
        _filter_step(odo, t, fix, self._head, self._filter, self._params, self.filtered)
        if self.smoothing:
            self.pose = np.empty((self.n, 3))
            _smooth_rows(odo, self.filtered, self._gain, self._max_step, self._output, self.pose)
        else:
            self.pose = self.filtered.copy()
        return self.pose.copy()


def _rates(correction_rate) -> tuple[float, float]:
    """``correction_rate`` checked: a (m/s, rad/s) pair of positive numbers."""
    if not (isinstance(correction_rate, (tuple, list)) and len(correction_rate) == 2):
        raise ValueError(f"correction_rate must be a (m/s, rad/s) pair, got {correction_rate!r}")
    return tuple(positive("correction_rate", v) for v in correction_rate)


_NO_FIX = (np.zeros(0, dtype=np.bool_), np.zeros((0, 3)), np.zeros(0))
"""``available``, ``z``, ``fix_time`` of a step without a fix to correct by."""


class FilterState(NamedTuple):
    """The per-row state of :class:`PoseEstimator`'s filter as :func:`_filter_step` advances it
    in place (a kernel's inputs as a NamedTuple, docs/architecture.md §2); the history is a ring
    of ``slots`` periods."""

    last: np.ndarray
    """(n, 3), the odometry pose of the last step."""
    count: np.ndarray
    """(n,) int, steps since the reset."""
    cos_sin: np.ndarray
    """(2, n), the cosine and sine of the correction's heading."""
    P: np.ndarray
    """(6, n), the covariance's six entries (:data:`_UPPER`)."""
    hist: np.ndarray
    """(slots, 6, n), ``P`` at each stored period."""
    odo_hist: np.ndarray
    """(slots, n, 3), the odometry pose at each stored period."""
    fixed: np.ndarray
    """(n,) int, ``count`` at the last correction (-1: none since the reset)."""
    correction: np.ndarray
    """(n, 3), the rigid transform ``T`` with filtered = T ∘ odometry."""


class FilterParams(NamedTuple):
    """The constants :func:`_filter_step` reads, symbols of :class:`PoseEstimator`'s
    docstring (docs/architecture.md §2)."""

    R: np.ndarray
    """(6,), the fix noise covariance's six entries (:data:`_UPPER`)."""
    half_track: float
    """m, the nominal ``L``."""
    wheel_variance: float
    """m, ``k^2``."""
    dt: float
    """s, the period between steps."""


class OutputState(NamedTuple):
    """The state of :class:`PoseEstimator`'s smooth output as :func:`_smooth_rows` advances it
    in place (docs/architecture.md §2)."""

    correction: np.ndarray
    """(n, 3), the rigid transform ``T_out`` with pose = T_out ∘ odometry."""
    cos_sin: np.ndarray
    """(2, n), the cosine and sine of its heading."""


@numba.njit(cache=True)
def _filter_step(odo, t, fix, head, state, params, pose):
    """One step of :class:`PoseEstimator` (its docstring's equations), the ``state``
    (:class:`FilterState`) advanced in place under ``params`` (:class:`FilterParams`): the
    prediction (:func:`_predict_rows`), the history slot ``head`` stored, the correction of
    each row whose ``fix`` (``available``, ``z``, ``fix_time``) is available
    (:func:`_correct_row`), and the estimate into ``pose``."""
    available, z, fix_time = fix
    last, count, cos_sin, P = state.last, state.count, state.cos_sin, state.P
    hist, odo_hist, correction = state.hist, state.odo_hist, state.correction
    _predict_rows(odo, state, params)
    for row in range(odo.shape[0]):
        count[row] += 1
        for c in range(3):
            odo_hist[head, row, c] = odo[row, c]
        for e in range(6):
            hist[head, e, row] = P[e, row]
    for row in range(available.size):
        if available[row]:
            _correct_row(row, odo, t[row] - fix_time[row], z, head, state, params.R, params.dt)
    for row in range(odo.shape[0]):
        for c in range(3):
            last[row, c] = odo[row, c]
        ct, st = cos_sin[0, row], cos_sin[1, row]
        T = correction[row]
        pose[row, 0], pose[row, 1], pose[row, 2] = _compose_row(T, ct, st, odo[row])


@numba.njit(cache=True)
def _smooth_rows(odo, filtered, gain, max_step, state, pose):
    """:class:`PoseEstimator`'s output, in place: per row the pose ``T_out ∘ odo`` moved the
    fraction ``gain`` of the way to ``filtered`` (heading wrapped; the position step at most
    ``max_step[0]`` m long, the heading's at most ``max_step[1]`` rad) into ``pose``, and
    ``T_out`` (``state``, :class:`OutputState`) the rigid transform that gives it."""
    out_correction, out_cos_sin = state.correction, state.cos_sin
    for row in range(odo.shape[0]):
        T, o = out_correction[row], odo[row]
        y = _compose_row(T, out_cos_sin[0, row], out_cos_sin[1, row], o)
        dx, dy = gain * (filtered[row, 0] - y[0]), gain * (filtered[row, 1] - y[1])
        length = math.hypot(dx, dy)
        if length > max_step[0]:
            dx, dy = dx * (max_step[0] / length), dy * (max_step[0] / length)
        dth = min(max(gain * _wrap(filtered[row, 2] - y[2]), -max_step[1]), max_step[1])
        pose[row, 0], pose[row, 1], pose[row, 2] = y[0] + dx, y[1] + dy, y[2] + dth
        th = T[2] + dth
        c, s = math.cos(th), math.sin(th)
        T[0] = pose[row, 0] - (c * o[0] - s * o[1])
        T[1] = pose[row, 1] - (s * o[0] + c * o[1])
        T[2] = th
        out_cos_sin[0, row], out_cos_sin[1, row] = c, s


@numba.njit(cache=True)
def _compose_row(a, c, s, b):
    """The pose ``b`` (3,), given in the frame of pose ``a`` (3,) whose heading has cosine ``c``
    and sine ``s``, in the world frame (the SE(2) composition ``a ∘ b``)."""
    return a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2]


@numba.njit(cache=True)
def _correct_row(row, odo, age, z, head, state, R, dt):
    """The correction of :class:`PoseEstimator`'s docstring for ``row`` by its fix ``z[row]``
    sampled ``age`` s ago (ignored when older than the stored history), of the filter's
    ``state`` (:class:`FilterState`) in place, with ``R`` and ``dt`` of :class:`FilterParams`."""
    count, cos_sin, P, hist = state.count, state.cos_sin, state.P, state.hist
    odo_hist, fixed, correction = state.odo_hist, state.fixed, state.correction
    slots = odo_hist.shape[0]
    s = age / dt
    whole = np.rint(s)
    if abs(s - whole) < SNAP:
        s = whole
    floor = math.floor(s)
    j, f = int(floor), s - floor
    if not (j >= 0 and j + (f > 0) <= min(count[row], slots) - 1):
        return
    newer = (head - j) % slots
    older = (newer - 1) % slots
    o_new = odo_hist[newer, row]
    o_f = np.empty(3)
    for c in range(3):
        o_f[c] = o_new[c] + f * (odo_hist[older, row, c] - o_new[c])
    T, ct, st = correction[row], cos_sin[0, row], cos_sin[1, row]
    x_f = _compose_row(T, ct, st, o_f)
    x_new = _compose_row(T, ct, st, o_new)
    now = _compose_row(T, ct, st, odo[row])
    ux, uy = -(now[1] - x_new[1]), now[0] - x_new[0]
    Pf = np.empty((6, 1))
    for e in range(6):
        Pf[e, 0] = P[e, row]
    if fixed[row] > count[row] - j:  # another correction since i: carry P back
        _shear_row(Pf, 0, -ux, -uy)
    else:
        for e in range(6):
            Pf[e, 0] = hist[newer, e, row]
    S = np.empty(6)
    for e in range(6):
        S[e] = Pf[e, 0] + R[e]
    Pf_full, S_inv = _full_row(Pf[:, 0]), _full_row(_inverse_row(S))
    K = _product(Pf_full, S_inv)
    nu = (z[row, 0] - x_f[0], z[row, 1] - x_f[1], _wrap(z[row, 2] - x_f[2]))
    x_plus = np.empty(3)
    for c in range(3):
        x_plus[c] = x_f[c] + (K[c, 0] * nu[0] + K[c, 1] * nu[1] + K[c, 2] * nu[2])
    KP = _product(K, Pf_full)
    update = np.empty((6, 1))
    for e in range(6):
        i, k = _UPPER[e]
        update[e, 0] = KP[i, k]
    _shear_row(update, 0, ux, uy)
    for e in range(6):
        P[e, row] -= update[e, 0]
        hist[head, e, row] = P[e, row]
    th = x_plus[2] - o_f[2]
    c, s = math.cos(th), math.sin(th)
    correction[row, 0] = x_plus[0] - (c * o_f[0] - s * o_f[1])
    correction[row, 1] = x_plus[1] - (s * o_f[0] + c * o_f[1])
    correction[row, 2] = th
    cos_sin[0, row], cos_sin[1, row] = c, s
    fixed[row] = count[row]


@numba.njit(cache=True)
def _product(a, b):
    """``a @ b`` of two 3 x 3 matrices, entry ``a_i0 b_0j + a_i1 b_1j + a_i2 b_2j``."""
    out = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]
    return out


@numba.njit(cache=True)
def _predict_rows(odo, state, params):
    """:class:`PoseEstimator`'s prediction of ``state.P`` (:class:`FilterState`; its six
    entries along axis 0, in place) from the odometry increment ``state.last -> odo`` of each
    row (none in a row's first step), with ``params`` (:class:`FilterParams`)."""
    last, count, cos_sin, P = state.last, state.count, state.cos_sin, state.P
    L, wheel_variance = params.half_track, params.wheel_variance
    for row in range(odo.shape[0]):
        o0, o1, o2 = odo[row, 0], odo[row, 1], odo[row, 2]
        l0, l1, l2 = (o0, o1, o2) if count[row] == 0 else (last[row, 0], last[row, 1], last[row, 2])
        dth = o2 - l2
        mid = l2 + dth / 2
        c, s = math.cos(mid), math.sin(mid)
        ds = (o0 - l0) * c + (o1 - l1) * s
        # the estimate's midpoint heading is the odometry's plus the correction's rotation
        ct, st = cos_sin[0, row], cos_sin[1, row]
        c, s = c * ct - s * st, s * ct + c * st
        _shear_row(P, row, -ds * s, ds * c)
        a, b, half = ds * s / (4 * L), ds * c / (4 * L), 1 / (2 * L)
        for q, g0, g1, g2 in (
            (wheel_variance * abs(ds + L * dth), c / 2 - a, s / 2 + b, half),
            (wheel_variance * abs(ds - L * dth), c / 2 + a, s / 2 - b, -half),
        ):
            qg0, qg1 = q * g0, q * g1
            P[0, row] += qg0 * g0
            P[1, row] += qg0 * g1
            P[2, row] += qg0 * g2
            P[3, row] += qg1 * g1
            P[4, row] += qg1 * g2
            P[5, row] += q * (g2 * g2)


@numba.njit(cache=True)
def _shear_row(P, row, ux, uy):
    """Column ``row`` of ``P`` (six entries along axis 0) replaced by ``F P F^T``,
    ``F = I + [ux, uy, 0]^T e_3^T`` (a heading error turning into position error over a
    displacement)."""
    xx, xy, xt, yy, yt, tt = P[0, row], P[1, row], P[2, row], P[3, row], P[4, row], P[5, row]
    P[0, row] = xx + ux * (2 * xt + tt * ux)
    P[1, row] = xy + ux * yt + uy * xt + tt * ux * uy
    P[2, row] = xt + tt * ux
    P[3, row] = yy + uy * (2 * yt + tt * uy)
    P[4, row] = yt + tt * uy


_UPPER = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
"""The six independent entries of a symmetric 3 x 3 matrix, in the order the estimator stores
them: xx, xy, x theta, yy, y theta, theta theta."""


def _upper(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) symmetric -> (..., 6)."""
    return np.stack([m[..., i, k] for i, k in _UPPER], -1)


def _full(p: np.ndarray) -> np.ndarray:
    """(..., 6) -> (..., 3, 3) symmetric."""
    out = np.empty((*p.shape[:-1], 3, 3))
    for col, (i, k) in enumerate(_UPPER):
        out[..., i, k] = out[..., k, i] = p[..., col]
    return out


@numba.njit(cache=True)
def _full_row(p):
    """The six entries ``p`` (6,) -> the symmetric 3 x 3 matrix."""
    out = np.empty((3, 3))
    for e in range(6):
        i, k = _UPPER[e]
        out[i, k] = out[k, i] = p[e]
    return out


@numba.njit(cache=True)
def _inverse_row(p):
    """The inverse of a symmetric positive definite 3 x 3 matrix given as its six entries
    (6,), by cofactors."""
    xx, xy, xt, yy, yt, tt = p[0], p[1], p[2], p[3], p[4], p[5]
    cxx, cxy, cxt = yy * tt - yt * yt, xt * yt - xy * tt, xy * yt - xt * yy
    det = xx * cxx + xy * cxy + xt * cxt
    inv = np.array([cxx, cxy, cxt, xx * tt - xt * xt, xy * xt - xx * yt, xx * yy - xy * xy])
    return inv / det
