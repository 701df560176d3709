"""Build controllers by name, with switching gains computed from the uncertainty bounds."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from wheelchair_gym.control.dynamic import CONTROLLERS, DynamicController, SlidingModeController
from wheelchair_gym.dynamics.model import BoundedDisturbance
from wheelchair_gym.dynamics.params import PayloadRange
from wheelchair_gym.dynamics.uncertainty import Envelope, UncertaintyBound, uncertainty_bound
from wheelchair_gym.robots import RobotSpec

CONTROLLER_NAMES: tuple[str, ...] = tuple(CONTROLLERS)
DIFFERENTIATOR_MARGIN = 3.0
"""The differentiator's default bound on the jerk: the robot's design jerk times this
(docs/baselines.md §2)."""


@dataclass(frozen=True)
class SwitchingGains:
    """K = k + eta per channel [v, w]: ``first_order`` bounds |M0^-1 rho| (LSM, NTSM, thesis
    4.8), ``second_order`` bounds |M0^-1 rho'| (2TSM, thesis 4.9); ``*_disturbance`` is the
    part of each that the bounded disturbances (pushes, the sinusoid) contribute."""

    first_order: np.ndarray
    second_order: np.ndarray
    bound: UncertaintyBound
    eta: float
    first_order_disturbance: np.ndarray
    second_order_disturbance: np.ndarray

    def scaled(
        self, second_order: bool, scale: np.ndarray, cap: np.ndarray | None = None
    ) -> np.ndarray:
        """The gain of one order: its model part ``m`` (payload and envelope, and eta) times
        ``scale`` while ``m <= cap`` (the largest model part a tuning saw), beyond it ``m`` plus
        the margin ``(scale - 1) cap`` the tuning validated; the disturbances' part added as it
        is (docs/baselines.md §4)."""
        total = self.second_order if second_order else self.first_order
        disturbance = (
            self.second_order_disturbance if second_order else self.first_order_disturbance
        )
        model = total - disturbance
        if cap is not None:  # beyond the cap the margin stays (scale - 1) cap
            model = np.where(model <= cap, scale * model, model + (scale - 1.0) * cap)
        else:
            model = scale * model
        return model + disturbance


def switching_gains(
    robot: RobotSpec,
    envelope: Envelope | None = None,
    payload_range: PayloadRange | None = None,
    disturbances: Sequence[BoundedDisturbance] = (),
    eta: float = 0.2,
) -> SwitchingGains:
    """Switching gains from the payload range's extremes, the envelope and the disturbance's
    bounds (thesis 4.8, 4.9; docs/equations.md §6); ``envelope`` and ``payload_range`` default
    to the robot spec's."""
    payload_range = payload_range or robot.payload_range
    envelope = envelope or robot.envelope
    params = robot.params
    if not (np.isfinite(eta) and eta > 0):
        raise ValueError(f"eta must be finite and > 0, got {eta}")
    truths = [params.rigid_body(p) for p in payload_range.extremes()]
    amp = sum((d.amplitude() for d in disturbances), np.zeros(2))
    rate = sum((d.rate_amplitude() for d in disturbances), np.zeros(2))
    nominal = params.rigid_body(payload_range.nominal)
    bound = uncertainty_bound(nominal, truths, envelope, amp, rate)
    model = uncertainty_bound(nominal, truths, envelope, np.zeros(2), np.zeros(2))
    return SwitchingGains(
        bound.rho + eta, bound.rho_rate + eta, bound, eta,
        bound.rho - model.rho, bound.rho_rate - model.rho_rate,
    )  # fmt: skip


def _as_pair(value: object, name: str) -> np.ndarray:
    """``value`` as a finite, positive pair per channel [v, w]."""
    pair = np.broadcast_to(np.asarray(value, dtype=float), (2,))
    if not np.all(np.isfinite(pair)) or np.any(pair <= 0):
        raise ValueError(f"{name} must be > 0 per channel [v, w], got {value!r}")
    return pair


def make_controller(
    name: str,
    robot: RobotSpec,
    dt: float,
    *,
    gains: SwitchingGains | None = None,
    payload_range: PayloadRange | None = None,
    switching_scale: float | tuple[float, float] = 1.0,
    switching_cap: tuple[float, float] | None = None,
    **kwargs,
) -> DynamicController:
    """A dynamic controller by registered name (``pid``, ``lsm``, ``lsm-bl``, ``ntsm``,
    ``ntsm-bl``, ``2tsm``) with the robot's nominal model and torque limit.

    Sliding-mode controllers get ``switching_gain`` from ``gains`` (computed with
    :func:`switching_gains` when not given) unless ``switching_gain`` is passed explicitly.
    ``switching_scale`` (per channel [v, w], >= 1 keeps the bound's guarantee) multiplies that
    computed gain's model part (payload and envelope): a tuned margin over the uncertainty
    bound, applied up to ``switching_cap`` (the largest model part the tuning saw); the
    disturbances' part (pushes) is added unscaled, since the tuning saw none
    (docs/baselines.md §4). Other keyword arguments go to the controller class (e.g.
    ``gamma1``, ``boundary_layer``).
    """
    try:
        spec = CONTROLLERS[name]
    except KeyError:
        raise ValueError(
            f"unknown controller {name!r}; choose one of {list(CONTROLLER_NAMES)}"
        ) from None
    payload_range = payload_range or robot.payload_range
    options = {**spec.fixed, **kwargs}
    if issubclass(spec.cls, SlidingModeController) and "switching_gain" not in options:
        gains = gains or switching_gains(robot, payload_range=payload_range)
        scale = _as_pair(switching_scale, "switching_scale")
        cap = None if switching_cap is None else _as_pair(switching_cap, "switching_cap")
        options["switching_gain"] = gains.scaled(spec.cls.integral_switching, scale, cap)
    if getattr(spec.cls, "needs_differentiator", False):
        options.setdefault("lipschitz", DIFFERENTIATOR_MARGIN * np.asarray(robot.envelope.jerk))
    nominal = robot.params.rigid_body(payload_range.nominal)
    try:
        return spec.cls(nominal, robot.params.torque_limit, dt, **options)
    except TypeError as exc:
        raise ValueError(f"bad keyword argument for controller {name!r}: {exc}") from None
