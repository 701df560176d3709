"""Dynamic (inner-loop) controllers: measured velocities + reference -> wheel torques.

All controllers share one interface: ``reset(n)`` for n robots, then ``ctrl(qd, qd_ref, qdd_ref)``
with arrays shaped (n, 2) (``qd = [v, w]``) returns wheel torques ``[tau_r, tau_l]`` (n, 2), clipped
to the torque limit. They see only the nominal model (no payload), never the true one.

With ``e' = q' - q'_r`` (velocity error), ``e = integral of e'`` and the nominal ``M, V, C``
(thesis 2.16), every sliding-mode law here has the form (thesis 4.5, 4.7, 4.9)
``u = u_eq + u_n``, ``u_eq = C^-1 M (-M^-1 V + q''_r - psi)``, and differs only in its surface s,
its ``psi`` and how ``u_n`` follows ``-C^-1 M K phi(s)``: statically (LSM, NTSM), or as the
integral of it (2TSM: ``du_n/dt = -C^-1 M K sign(s)``; the thesis prints ``+``, its Lyapunov
proof 4.10 needs ``-``). ``phi`` is ``sign`` or, with a boundary layer of width ``Phi``,
``sat(s / Phi)``. ``K = k + eta`` per channel [v, w]. Any controller may add the casters'
friction feedforward ``C^-1 [0, M_c sat(w_r / w_b)]`` (docs/baselines.md §3); the sliding-mode
laws put it into ``u_eq``.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass

import numba
import numpy as np

from wheelchair_gym.control.differentiator import LevantDifferentiator
from wheelchair_gym.control.surfaces import spow
from wheelchair_gym.dynamics.model import DDMRModel, _coriolis, _multiply, _wheel_torque
from wheelchair_gym.dynamics.params import RigidBody


class AccelerationEstimator:
    """q'' from measured velocities: backward difference ``(q'_k - q'_{k-1}) / dt``, optionally
    through a first-order low-pass of time constant ``tau`` (exact discretisation).

    Batched over n robots; the first call after a (row) reset returns zeros for that robot (it
    starts at rest).
    """

    def __init__(self, dt: float, tau: float = 0.0) -> None:
        if tau < 0 or not np.isfinite(tau):
            raise ValueError(f"tau must be a finite time constant >= 0 s, got {tau}")
        self.dt = dt
        self._alpha = 1.0 if tau == 0 else 1.0 - np.exp(-dt / tau)
        self.reset(1)

    def reset(self, n: int) -> None:
        self._prev = np.zeros((n, 2))
        self._estimate = np.zeros((n, 2))
        self._fresh = np.ones(n, dtype=bool)

    def reset_where(self, mask: np.ndarray) -> None:
        self._estimate[mask] = 0.0
        self._fresh[mask] = True

    def __call__(self, qd: np.ndarray) -> np.ndarray:
        qd = np.ascontiguousarray(qd, dtype=float)
        if qd.shape != self._prev.shape:
            raise ValueError(f"qd must have shape {self._prev.shape}, got {qd.shape}")
        estimate = np.empty_like(qd)
        _estimate_acceleration(
            qd, self._prev, self._estimate, self._fresh, self.dt, self._alpha, estimate
        )
        self._estimate = estimate
        return estimate


@numba.njit(cache=True)
def _estimate_acceleration(qd, prev, last, fresh, dt, alpha, estimate):
    """:class:`AccelerationEstimator`'s step for every row: ``raw = (q' - q'_prev) / dt`` (0 in
    a row's first step), ``estimate = last + alpha (raw - last)``; ``prev`` becomes ``q'``."""
    for row in range(qd.shape[0]):
        for c in range(2):
            raw = 0.0 if fresh[row] else (qd[row, c] - prev[row, c]) / dt
            estimate[row, c] = last[row, c] + alpha * (raw - last[row, c])
            prev[row, c] = qd[row, c]
        fresh[row] = False


class DynamicController(abc.ABC):
    """Base: nominal model, torque limit, the control period and the C^-1 M algebra.

    :param nominal: the nominal rigid body (no payload) the controller believes in.
    :param torque_limit: N m per wheel; outputs are clipped to +-limit.
    :param dt: control period, s.
    :param yaw_friction: N m, the Coulomb yaw moment of the casters' swivel friction that
        :meth:`friction_feedforward` compensates (0: none; docs/baselines.md §3).
    :param friction_band: rad/s, the commanded yaw rate over which that feedforward ramps from
        zero to its full moment.
    """

    name: str = ""
    memory: tuple[str, ...] = ()
    """Names of the (n, 2) arrays the controller carries from one call to the next."""

    def __init__(
        self,
        nominal: RigidBody,
        torque_limit: float,
        dt: float,
        yaw_friction: float = 0.0,
        friction_band: float = 0.05,
    ) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a finite control period > 0 s, got {dt}")
        if not (np.isfinite(torque_limit) and torque_limit > 0):
            raise ValueError(f"torque_limit must be finite and > 0 N m, got {torque_limit}")
        if not (np.isfinite(yaw_friction) and yaw_friction >= 0):
            raise ValueError(
                f"yaw_friction must be a finite moment >= 0 N m (0: no feedforward), got "
                f"{yaw_friction!r}"
            )
        if not (np.isfinite(friction_band) and friction_band > 0):
            raise ValueError(f"friction_band must be finite and > 0 rad/s, got {friction_band!r}")
        self.model = DDMRModel.from_bodies(nominal)
        self.torque_limit = float(torque_limit)
        self.dt = float(dt)
        self.yaw_friction, self.friction_band = float(yaw_friction), float(friction_band)
        self.reset(1)

    def friction_force(self, qd_ref: np.ndarray) -> np.ndarray:
        """The generalised force ``[0, M_c sat(w_r / w_b)]`` (n, 2) that meets the casters'
        Coulomb yaw moment ``M_c`` (``yaw_friction``) in the direction of the commanded yaw rate
        ``w_r``, ramped over ``w_b`` (``friction_band``) so that it never chatters
        (docs/baselines.md §3)."""
        w_ref = np.asarray(qd_ref, dtype=float)[:, 1]
        moment = self.yaw_friction * np.clip(w_ref / self.friction_band, -1.0, 1.0)
        return np.stack([np.zeros_like(moment), moment], -1)

    def reset(self, n: int = 1) -> None:
        """Clear the controller's memory for ``n`` robots."""
        for name in self.memory:
            setattr(self, name, np.zeros((n, 2)))

    def reset_where(self, mask: np.ndarray) -> None:
        """Clear the memory of the robots where ``mask`` (n,) is True (vector-env autoreset)."""
        for name in self.memory:
            getattr(self, name)[mask] = 0.0

    @abc.abstractmethod
    def __call__(self, qd: np.ndarray, qd_ref: np.ndarray, qdd_ref: np.ndarray) -> np.ndarray:
        """Wheel torques (n, 2) for measured ``qd`` and the reference ``qd_ref``, ``qdd_ref``."""

    def clip(self, torque: np.ndarray) -> np.ndarray:
        return np.clip(torque, -self.torque_limit, self.torque_limit)


def _as_gain(value: float | tuple[float, float] | np.ndarray, name: str) -> np.ndarray:
    gain = np.broadcast_to(np.asarray(value, dtype=float), (2,)).copy()
    if not np.all(np.isfinite(gain)) or np.any(gain < 0):
        raise ValueError(f"{name} must be finite and >= 0 per channel [v, w], got {value!r}")
    return gain


class SlidingModeController(DynamicController):
    """Shared machinery of LSM, NTSM and 2TSM (see the module docstring).

    :param switching_gain: K = k + eta per channel [v, w]; k from
        :func:`wheelchair_gym.dynamics.uncertainty.uncertainty_bound`.
    :param boundary_layer: Phi; None means ``sign(s)``.
    """

    integral_switching = False
    needs_differentiator = False
    """Whether the law needs ``q''`` from :class:`LevantDifferentiator` (its ``lipschitz``)."""
    memory = ("error_integral", "switching_torque", "surface")

    def __init__(
        self,
        nominal: RigidBody,
        torque_limit: float,
        dt: float,
        switching_gain: float | tuple[float, float],
        boundary_layer: float | None = None,
        anti_windup: bool = True,
        lipschitz: float | tuple[float, float] | None = None,
        feedforward: float | None = None,
        yaw_friction: float = 0.0,
        friction_band: float = 0.05,
    ) -> None:
        self.switching_gain = _as_gain(switching_gain, "switching_gain")
        if boundary_layer is not None and not (np.isfinite(boundary_layer) and boundary_layer > 0):
            raise ValueError(f"boundary_layer must be None or > 0, got {boundary_layer}")
        if not isinstance(anti_windup, bool):
            raise ValueError(f"anti_windup must be True or False, got {anti_windup!r}")
        if feedforward is not None and not (np.isfinite(feedforward) and 0 < feedforward <= 1):
            raise ValueError(
                "feedforward must be None or the share (0, 1] of the torque limit that the "
                f"command rate may take, got {feedforward!r}"
            )
        if self.needs_differentiator and lipschitz is None:
            raise ValueError(f"{self.name} needs lipschitz, the bound on the jerk per channel")
        self.boundary_layer = boundary_layer
        self.anti_windup = anti_windup
        self.feedforward = feedforward
        self.differentiator = None if lipschitz is None else LevantDifferentiator(dt, lipschitz)
        super().__init__(nominal, torque_limit, dt, yaw_friction, friction_band)

    def reset(self, n: int = 1) -> None:
        super().reset(n)
        if self.differentiator is not None:
            self.differentiator.reset(n)

    def reset_where(self, mask: np.ndarray) -> None:
        super().reset_where(mask)
        if self.differentiator is not None:
            self.differentiator.reset_where(mask)

    def feasible(self, qdd_ref: np.ndarray) -> np.ndarray:
        """``q''_r`` scaled down, direction kept, until its computed torque ``C^-1 M q''_r``
        takes at most ``feedforward`` of the torque limit on either wheel (docs/baselines.md
        §3); unchanged without ``feedforward``."""
        if self.feedforward is None:
            return qdd_ref
        torque = self.model.wheel_torque(self.model.multiply(qdd_ref))
        peak = np.abs(torque).max(axis=1, keepdims=True)
        room = self.feedforward * self.torque_limit
        return qdd_ref * np.minimum(1.0, room / np.maximum(peak, 1e-12))

    @abc.abstractmethod
    def law(
        self, error: np.ndarray, derror: np.ndarray, qd: np.ndarray, qdd_ref: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return (psi, s) for ``e``, ``e'``."""

    def __call__(self, qd: np.ndarray, qd_ref: np.ndarray, qdd_ref: np.ndarray) -> np.ndarray:
        n = len(self.error_integral)
        for name, value in (("qd", qd), ("qd_ref", qd_ref), ("qdd_ref", qdd_ref)):
            if np.ndim(value) != 2 or np.shape(value)[1] != 2 or len(value) not in (1, n):
                raise ValueError(
                    f"{name} must have shape ({n}, 2) or (1, 2) after reset({n}), got "
                    f"{np.shape(value)}"
                )
        if self.differentiator is not None:
            self.differentiator(qd)  # q'' for the law; e' stays on the measured q' (no lag)
        qdd_ref = self.feasible(qdd_ref)
        derror = qd - qd_ref
        psi, s = self.law(self.error_integral, derror, qd, qdd_ref)
        self.surface = s
        if self.yaw_friction > 0:  # u_eq meets the casters' moment: M^-1 of it joins q''_r
            qdd_ref = qdd_ref + self.model.solve(self.friction_force(qd_ref))
        torque, u_n, integral = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
        mdl = self.model
        _sliding_mode_torque(
            *(np.ascontiguousarray(a, dtype=float) for a in (qd, qdd_ref, psi, s, derror)),
            self.switching_gain, 0.0 if self.boundary_layer is None else self.boundary_layer,
            self.integral_switching, self.anti_windup, self.switching_torque,
            self.error_integral, self.dt,
            self.torque_limit, mdl.m11, mdl.m12, mdl.m22, mdl.first_moment, mdl.wheel_radius,
            mdl.half_track, torque, u_n, integral,
        )  # fmt: skip
        self.switching_torque, self.error_integral = u_n, integral
        return torque


@numba.njit(cache=True)
def _sliding_mode_torque(
    qd, qdd_ref, psi, s, derror, gain, boundary, integral_switching, conditional, switching,
    integral, dt, limit, m11, m12, m22, first_moment, radius, half_track, torque, u_n,
    new_integral,
):  # fmt: skip
    """The module docstring's ``u = u_eq + u_n`` for every row, given ``psi`` and ``s``:
    ``u_eq = C^-1 (M (q''_r - psi) - V(q'))``, the push ``-C^-1 M K phi(s)`` (``phi = sign``, or
    ``sat(s / boundary)`` for ``boundary > 0``), ``u_n`` the push or, with
    ``integral_switching``, ``switching + dt push`` clamped so that ``u_eq + u_n`` stays within
    the limit; the clipped ``torque``, ``u_n`` and the error integral ``integral + dt e'``.
    With ``conditional`` (docs/baselines.md §3): ``u_eq`` is held within the limit, ``u_n``
    integrates only while that does not drive the torque deeper into saturation, and the error
    integral stands still in a row with a saturated wheel."""
    n = torque.shape[0]
    accel, force, coriolis = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
    u_eq, phi, push = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
    for row in range(n):
        i = min(row, qdd_ref.shape[0] - 1)
        for c in range(2):
            accel[row, c] = qdd_ref[i, c] - psi[min(row, psi.shape[0] - 1), c]
    _multiply(accel, m11, m12, m22, force)
    _coriolis(qd, first_moment, coriolis)
    for row in range(n):
        for c in range(2):
            force[row, c] = force[row, c] - coriolis[row, c]
    _wheel_torque(force, radius, half_track, u_eq)
    for row in range(n):
        for c in range(2):
            x = s[min(row, s.shape[0] - 1), c]
            x = np.sign(x) if boundary == 0.0 else min(max(x / boundary, -1.0), 1.0)
            phi[row, c] = gain[c] * x
    _multiply(phi, m11, m12, m22, force)
    _wheel_torque(force, radius, half_track, push)
    for row in range(n):
        saturated = False
        for c in range(2):
            p = -push[row, c]
            if conditional:
                u_eq[row, c] = min(max(u_eq[row, c], -limit), limit)
            if integral_switching:
                held = switching[min(row, switching.shape[0] - 1), c]
                p = held + dt * p
                total = u_eq[row, c] + p
                if conditional and abs(total) > limit and (p - held) * total > 0.0:
                    p = held  # conditional integration: no deeper into saturation
                p = min(max(p, -limit - u_eq[row, c]), limit - u_eq[row, c])
            u_n[row, c] = p
            saturated = saturated or abs(u_eq[row, c] + p) >= limit
            torque[row, c] = min(max(u_eq[row, c] + p, -limit), limit)
        for c in range(2):
            e = integral[min(row, integral.shape[0] - 1), c]
            if not (conditional and saturated):
                e = e + dt * derror[min(row, derror.shape[0] - 1), c]
            new_integral[row, c] = e


class LSMController(SlidingModeController):
    """LSM (thesis 4.5): ``s = e' + g e``, ``psi = g e'``."""

    name = "lsm"

    def __init__(self, *args, gamma: float = 5.0, **kwargs) -> None:
        if not (np.isfinite(gamma) and gamma > 0):
            raise ValueError(f"gamma must be finite and > 0, got {gamma}")
        self.gamma = gamma
        super().__init__(*args, **kwargs)

    def law(self, error, derror, qd, qdd_ref):
        return self.gamma * derror, derror + self.gamma * error


class NTSMController(SlidingModeController):
    """NTSM (thesis 4.6-4.8): ``s = e + (1/g) e'^(q/p)``, ``psi = g (p/q) e'^(2 - q/p)``,
    with ``1 < q/p < 2``."""

    name = "ntsm"

    def __init__(self, *args, gamma: float = 5.0, ratio: float = 5 / 3, **kwargs) -> None:
        if not (np.isfinite(gamma) and gamma > 0):
            raise ValueError(f"gamma must be finite and > 0, got {gamma}")
        if not 1 < ratio < 2:
            raise ValueError(f"ratio q/p must lie in (1, 2), got {ratio}")
        self.gamma = gamma
        self.ratio = ratio
        super().__init__(*args, **kwargs)

    def law(self, error, derror, qd, qdd_ref):
        psi = self.gamma / self.ratio * spow(derror, 2 - self.ratio)
        return psi, error + spow(derror, self.ratio) / self.gamma


class ThesisTwoTSMController(SlidingModeController):
    """2TSM as the thesis states it (thesis 4.9, sign corrected; registered ``2tsm-thesis``):
    ``s = e'' + g1 e'^a + g2 e^b``, ``psi = g1 e'^a + g2 e^b``, ``du_n/dt = -C^-1 M K sign(s)``.

    ``e'' = q'' - q''_r`` needs the measured acceleration; it is estimated by
    :class:`AccelerationEstimator` (backward difference of the measured velocities, optional
    low-pass ``accel_filter_tau``). No anti-windup beyond the clamp of ``u_n``. Thesis 4.4.2
    gains are the defaults: g1 = 4, a = 3/5, g2 = 3.49, b = 3/7.
    """

    name = "2tsm-thesis"
    integral_switching = True

    def __init__(
        self,
        *args,
        gamma1: float = 4.0,
        gamma2: float = 3.49,
        alpha: float = 3 / 5,
        beta: float | None = None,
        accel_filter_tau: float = 0.0,
        **kwargs,
    ) -> None:
        if not 0 < alpha < 1:
            raise ValueError(f"alpha must lie in (0, 1), got {alpha}")
        for name, value in (("gamma1", gamma1), ("gamma2", gamma2)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be finite and > 0, got {value}")
        self.gamma1, self.gamma2, self.alpha = gamma1, gamma2, alpha
        self.beta = alpha / (2 - alpha) if beta is None else beta
        self._accel_filter_tau = accel_filter_tau
        super().__init__(*args, **kwargs)

    def reset(self, n: int = 1) -> None:
        super().reset(n)
        self.estimator = AccelerationEstimator(self.dt, self._accel_filter_tau)
        self.estimator.reset(n)

    def reset_where(self, mask: np.ndarray) -> None:
        super().reset_where(mask)
        self.estimator.reset_where(mask)

    def acceleration(self, qd: np.ndarray) -> np.ndarray:
        """The estimate of ``q''`` in this period, from the measured ``qd``."""
        return self.estimator(qd)

    def law(self, error, derror, qd, qdd_ref):
        psi = self.gamma1 * spow(derror, self.alpha) + self.gamma2 * spow(error, self.beta)
        return psi, (self.acceleration(qd) - qdd_ref) + psi


class TwoTSMController(ThesisTwoTSMController):
    """2TSM as an engineer runs it on a real chair (registered ``2tsm``; docs/baselines.md §3):
    the thesis law with ``q'`` and ``q''`` from :class:`LevantDifferentiator` on the encoder
    counts (``lipschitz``, its bound on the jerk), conditional-integration anti-windup of the
    switching integral and of the error integral, and the feedforward ``q''_r`` held to the
    share ``feedforward`` of the torque limit.
    """

    name = "2tsm"
    needs_differentiator = True

    def __init__(self, *args, feedforward: float | None = 0.8, **kwargs) -> None:
        super().__init__(*args, feedforward=feedforward, **kwargs)

    def acceleration(self, qd: np.ndarray) -> np.ndarray:
        return self.differentiator.acceleration


class PIDController(DynamicController):
    """PID on the wheel angular velocities (the classical row of the comparison).

    Per wheel ``tau = Kp e + Ki int e + Kd de_f/dt`` with ``e = phi'_ref - phi'`` from the inverse
    kinematics (2.15) and ``e_f`` the error through a first-order low-pass of time constant
    ``derivative_tau`` (the filtered derivative, exact discretisation). Default gains place the
    PI poles of each wheel, modelled as an inertia ``J = R^2 (M11 + M22 / L^2) / 4`` (the mean of
    its forward and turning effective inertia), at a double pole ``-bandwidth``:
    ``Kp = 2 J bw``, ``Ki = J bw^2``, ``Kd = 0``. Anti-windup by conditional integration
    (docs/baselines.md §3): the integral stands still while the output is saturated and the
    error would drive it deeper, and it is clamped so that the output stays within the limit.
    The casters' friction feedforward (:meth:`DynamicController.friction_force`) joins the
    proportional part.
    """

    name = "pid"
    memory = ("integral", "filtered_error")

    def __init__(
        self,
        nominal: RigidBody,
        torque_limit: float,
        dt: float,
        bandwidth: float = 15.0,
        kp: float | None = None,
        ki: float | None = None,
        kd: float = 0.0,
        derivative_tau: float = 0.02,
        yaw_friction: float = 0.0,
        friction_band: float = 0.05,
    ) -> None:
        if not (np.isfinite(bandwidth) and bandwidth > 0):
            raise ValueError(f"bandwidth must be finite and > 0 rad/s, got {bandwidth}")
        if not (np.isfinite(derivative_tau) and derivative_tau > 0):
            raise ValueError(f"derivative_tau must be finite and > 0 s, got {derivative_tau}")
        model = DDMRModel.from_bodies(nominal)
        R, L = model.wheel_radius[0], model.half_track[0]
        inertia = R**2 * (model.m11[0] + model.m22[0] / L**2) / 4
        self.kp = 2 * inertia * bandwidth if kp is None else kp
        self.ki = inertia * bandwidth**2 if ki is None else ki
        self.kd = kd
        for name in ("kp", "ki", "kd"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be finite and >= 0, got {value}")
        self.derivative_tau = derivative_tau
        self._blend = 1.0 - np.exp(-dt / derivative_tau)
        super().__init__(nominal, torque_limit, dt, yaw_friction, friction_band)

    def reset(self, n: int = 1) -> None:
        super().reset(n)
        self._fresh = np.ones(n, dtype=bool)

    def reset_where(self, mask: np.ndarray) -> None:
        super().reset_where(mask)
        self._fresh[mask] = True

    def __call__(self, qd: np.ndarray, qd_ref: np.ndarray, qdd_ref: np.ndarray) -> np.ndarray:
        error = self.model.wheel_speeds(qd_ref) - self.model.wheel_speeds(qd)
        previous = np.where(self._fresh[:, None], error, self.filtered_error)
        filtered = previous + self._blend * (error - previous)
        derivative = (filtered - previous) / self.dt
        self._fresh[:] = False
        self.filtered_error = filtered
        pd = self.kp * error + self.kd * derivative
        if self.yaw_friction > 0:
            pd = pd + self.model.wheel_torque(self.friction_force(qd_ref))
        lim = self.torque_limit
        output = pd + self.ki * self.integral
        winding = (np.abs(output) >= lim) & (np.sign(error) == np.sign(output))
        integral = np.where(winding, self.integral, self.integral + self.dt * error)
        if self.ki > 0:
            integral = np.clip(integral, (-lim - pd) / self.ki, (lim - pd) / self.ki)
        self.integral = integral
        return self.clip(pd + self.ki * integral)


@dataclass(frozen=True)
class ControllerSpec:
    """A registered controller name: its class and the keyword arguments it fixes."""

    cls: type[DynamicController]
    fixed: dict


CONTROLLERS: dict[str, ControllerSpec] = {
    "pid": ControllerSpec(PIDController, {}),
    "lsm": ControllerSpec(LSMController, {"boundary_layer": None}),
    "lsm-bl": ControllerSpec(LSMController, {"boundary_layer": 0.05}),
    "ntsm": ControllerSpec(NTSMController, {"boundary_layer": None}),
    "ntsm-bl": ControllerSpec(NTSMController, {"boundary_layer": 0.05}),
    "2tsm": ControllerSpec(TwoTSMController, {}),
    "2tsm-thesis": ControllerSpec(ThesisTwoTSMController, {"anti_windup": False}),
}
