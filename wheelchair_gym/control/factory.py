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
    4.8), ``second_order`` bounds |M0^-1 rho'| (2TSM, thesis 4.9)."""

    first_order: np.ndarray
    second_order: np.ndarray
    bound: UncertaintyBound
    eta: float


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
    bound = uncertainty_bound(params.rigid_body(payload_range.nominal), truths, envelope, amp, rate)
    return SwitchingGains(bound.rho + eta, bound.rho_rate + eta, bound, eta)


def make_controller(
    name: str,
    robot: RobotSpec,
    dt: float,
    *,
    gains: SwitchingGains | None = None,
    payload_range: PayloadRange | None = None,
    switching_scale: float | tuple[float, float] = 1.0,
    **kwargs,
) -> DynamicController:
    """A dynamic controller by registered name (``pid``, ``lsm``, ``lsm-bl``, ``ntsm``,
    ``ntsm-bl``, ``2tsm``) with the robot's nominal model and torque limit.

    Sliding-mode controllers get ``switching_gain`` from ``gains`` (computed with
    :func:`switching_gains` when not given) unless ``switching_gain`` is passed explicitly.
    ``switching_scale`` (per channel [v, w], >= 1 keeps the bound's guarantee) multiplies that
    computed gain: a tuned margin over the uncertainty bound (docs/baselines.md §4). Other keyword
    arguments go to the controller class (e.g. ``gamma1``, ``boundary_layer``).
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
        scale = np.broadcast_to(np.asarray(switching_scale, dtype=float), (2,))
        if not np.all(np.isfinite(scale)) or np.any(scale <= 0):
            raise ValueError(
                f"switching_scale must be > 0 per channel [v, w], got {switching_scale!r}"
            )
        options["switching_gain"] = scale * (
            gains.second_order if spec.cls.integral_switching else gains.first_order
        )
    if getattr(spec.cls, "needs_differentiator", False):
        options.setdefault("lipschitz", DIFFERENTIATOR_MARGIN * np.asarray(robot.envelope.jerk))
    nominal = robot.params.rigid_body(payload_range.nominal)
    try:
        return spec.cls(nominal, robot.params.torque_limit, dt, **options)
    except TypeError as exc:
        raise ValueError(f"bad keyword argument for controller {name!r}: {exc}") from None
