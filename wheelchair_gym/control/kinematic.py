"""Kinematic (outer-loop) controllers: pose error -> velocity command [v, w] and its derivative.

The dynamic controllers need the command's time derivative ``q''_r``. It is computed here in
closed form from the error kinematics, using the measured velocities (no numerical
differentiation), so that a C2 reference gives a continuous ``q''_r``.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass

import numpy as np

from wheelchair_gym.trajectories import ReferenceSample
from wheelchair_gym.validation import positive


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Wrap to [-pi, pi)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class VelocityCommand:
    """Outer-loop output for n robots: ``qd_ref = [v, w]`` and ``qdd_ref`` (n, 2) each."""

    qd: np.ndarray
    qdd: np.ndarray


class KinematicController(abc.ABC):
    """``pose`` (n, 3), measured ``qd`` (n, 2) and the reference -> :class:`VelocityCommand`."""

    name: str = ""

    @abc.abstractmethod
    def __call__(
        self, pose: np.ndarray, qd: np.ndarray, ref: ReferenceSample
    ) -> VelocityCommand: ...


class ThesisPLaw(KinematicController):
    """Thesis (4.1)-(4.2): ``v_ref = Kv d_e``, ``w_ref = Kw wrap(atan2(y_e, x_e) - theta)``.

    The thesis writes the bearing ``atan2(y_e, x_e)`` itself as the heading error; relative to
    the heading theta is what makes it a controller (docs/equations.md §7). Within
    ``capture_radius`` of the reference point the bearing is undefined; there the law steers to
    the reference heading instead (blended smoothly), so the robot stops at the path's end
    without spinning.
    """

    name = "thesis-p"

    def __init__(self, kv: float = 2.0, kw: float = 4.0, capture_radius: float = 0.02) -> None:
        self.kv = positive("kv", kv)
        self.kw = positive("kw", kw)
        self.capture_radius = positive("capture_radius", capture_radius)

    def __call__(self, pose, qd, ref):
        x, y, th = pose[:, 0], pose[:, 1], pose[:, 2]
        v, w = qd[:, 0], qd[:, 1]
        xe, ye = ref.x - x, ref.y - y
        dxe = ref.v * np.cos(ref.theta) - v * np.cos(th)
        dye = ref.v * np.sin(ref.theta) - v * np.sin(th)
        d2 = xe * xe + ye * ye
        de = np.sqrt(d2)
        safe = np.maximum(de, 1e-12)
        dde = (xe * dxe + ye * dye) / safe
        # Blend weight c = de^2/(de^2 + r^2): bearing far away, reference heading up close.
        r2 = self.capture_radius**2
        c = d2 / (d2 + r2)
        dc = 2 * r2 * de * dde / (d2 + r2) ** 2
        bearing_err = wrap_angle(np.arctan2(ye, xe) - th)
        dbearing = (xe * dye - ye * dxe) / np.maximum(d2, 1e-24) - w
        heading_err = wrap_angle(ref.theta - th)
        dheading = ref.w - w
        err = c * bearing_err + (1 - c) * heading_err
        derr = dc * (bearing_err - heading_err) + c * dbearing + (1 - c) * dheading
        v_cmd = self.kv * de
        w_cmd = self.kw * err
        return VelocityCommand(
            qd=np.stack([v_cmd, w_cmd], -1), qdd=np.stack([self.kv * dde, self.kw * derr], -1)
        )


class KanayamaLaw(KinematicController):
    """Kanayama et al. (1990) tracking law with feedforward, errors in the robot frame:

    ``e_x = cos th (x_r - x) + sin th (y_r - y)``, ``e_y = -sin th (x_r - x) + cos th (y_r - y)``,
    ``e_th = wrap(th_r - th)``;
    ``v = v_r cos e_th + kx e_x``, ``w = w_r + v_r (ky e_y + kth sin e_th)``.
    Derivatives from ``e_x' = w e_y - v + v_r cos e_th``, ``e_y' = -w e_x + v_r sin e_th``,
    ``e_th' = w_r - w``.

    :param kx: 1/s.  :param ky: 1/m^2.  :param kth: 1/m.
    """

    name = "kanayama"

    def __init__(self, kx: float = 3.0, ky: float = 25.0, kth: float = 8.0) -> None:
        self.kx = positive("kx", kx)
        self.ky = positive("ky", ky)
        self.kth = positive("kth", kth)

    def __call__(self, pose, qd, ref):
        x, y, th = pose[:, 0], pose[:, 1], pose[:, 2]
        v, w = qd[:, 0], qd[:, 1]
        c, s = np.cos(th), np.sin(th)
        dx, dy = ref.x - x, ref.y - y
        ex = c * dx + s * dy
        ey = -s * dx + c * dy
        eth = wrap_angle(ref.theta - th)
        dex = w * ey - v + ref.v * np.cos(eth)
        dey = -w * ex + ref.v * np.sin(eth)
        deth = ref.w - w
        lateral = self.ky * ey + self.kth * np.sin(eth)
        v_cmd = ref.v * np.cos(eth) + self.kx * ex
        w_cmd = ref.w + ref.v * lateral
        dv_cmd = ref.dv * np.cos(eth) - ref.v * np.sin(eth) * deth + self.kx * dex
        dw_cmd = ref.dw + ref.dv * lateral + ref.v * (self.ky * dey + self.kth * np.cos(eth) * deth)
        return VelocityCommand(qd=np.stack([v_cmd, w_cmd], -1), qdd=np.stack([dv_cmd, dw_cmd], -1))
