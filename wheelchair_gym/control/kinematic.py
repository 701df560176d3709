"""Kinematic (outer-loop) controllers: pose error -> velocity command [v, w] and its derivative.

The dynamic controllers need the command's time derivative ``q''_r``. It is computed here in
closed form from the error kinematics, using the measured velocities (no numerical
differentiation), so that a C2 reference gives a continuous ``q''_r``.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass

import numba
import numpy as np

from wheelchair_gym.arrays import columns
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
        return VelocityCommand(qd=columns(v_cmd, w_cmd), qdd=columns(self.kv * dde, self.kw * derr))


class KanayamaLaw(KinematicController):
    """Kanayama et al. (1990) tracking law with feedforward, errors in the robot frame:

    ``e_x = cos th (x_r - x) + sin th (y_r - y)``, ``e_y = -sin th (x_r - x) + cos th (y_r - y)``,
    ``e_th = wrap(th_r - th)``;
    ``v = v_r cos e_th + kx e_x``, ``w = w_r + v_r dz(ky e_y + kth sin e_th)``.
    Derivatives from ``e_x' = w e_y - v + v_r cos e_th``, ``e_y' = -w e_x + v_r sin e_th``,
    ``e_th' = w_r - w``. ``dz`` is the dead band on the steering correction (a curvature,
    1/m; docs/equations.md §7): ``dz(k) = sign(k) max(|k| - dead_band, 0)``, so that errors
    that would steer the robot on a gentler curve than ``1 / dead_band`` are left alone instead
    of hunting across the casters' break-away (docs/baselines.md §3); 0 (the default) is the
    plain law.

    :param kx: 1/s.  :param ky: 1/m^2.  :param kth: 1/m.  :param dead_band: 1/m.
    """

    name = "kanayama"

    def __init__(
        self, kx: float = 3.0, ky: float = 25.0, kth: float = 8.0, dead_band: float = 0.0
    ) -> None:
        self.kx = positive("kx", kx)
        self.ky = positive("ky", ky)
        self.kth = positive("kth", kth)
        if not (np.isfinite(dead_band) and dead_band >= 0):
            raise ValueError(
                f"dead_band must be a finite curvature >= 0 1/m (0: none), got {dead_band!r}"
            )
        self.dead_band = float(dead_band)

    def __call__(self, pose, qd, ref):
        """The command of every robot, one compiled loop (:func:`_kanayama`)."""
        pose, qd = np.asarray(pose, dtype=float), np.asarray(qd, dtype=float)
        fields = [
            np.asarray(getattr(ref, k), dtype=float).reshape(-1)
            for k in ("x", "y", "theta", "v", "w", "dv", "dw")
        ]
        sizes = [pose.shape[0], qd.shape[0], *(f.size for f in fields)]
        rows = max(sizes)
        if any(k not in (1, rows) for k in sizes):
            raise ValueError("pose, qd and the reference must have one row or the same rows")
        out = np.empty((2, rows, 2))
        _kanayama(pose, qd, *fields, self.kx, self.ky, self.kth, self.dead_band, out[0], out[1])
        return VelocityCommand(qd=out[0], qdd=out[1])


_wrap = numba.njit(cache=True)(wrap_angle)


@numba.njit(cache=True)
def _kanayama(pose, qd, rx, ry, rth, rv, rw, rdv, rdw, kx, ky, kth, dead_band, cmd, dcmd):
    """:class:`KanayamaLaw` for every row (a one-row input broadcast over the others)."""
    for row in range(cmd.shape[0]):
        i, j = min(row, pose.shape[0] - 1), min(row, qd.shape[0] - 1)
        r = min(row, rx.size - 1)
        x, y, th = pose[i, 0], pose[i, 1], pose[i, 2]
        v, w = qd[j, 0], qd[j, 1]
        ref_v, ref_w = rv[min(row, rv.size - 1)], rw[min(row, rw.size - 1)]
        ref_dv, ref_dw = rdv[min(row, rdv.size - 1)], rdw[min(row, rdw.size - 1)]
        c, s = math.cos(th), math.sin(th)
        dx, dy = rx[r] - x, ry[min(row, ry.size - 1)] - y
        ex = c * dx + s * dy
        ey = -s * dx + c * dy
        eth = _wrap(rth[min(row, rth.size - 1)] - th)
        cos_e, sin_e = math.cos(eth), math.sin(eth)
        dex = w * ey - v + ref_v * cos_e
        dey = -w * ex + ref_v * sin_e
        deth = ref_w - w
        lateral = ky * ey + kth * sin_e
        dlateral = ky * dey + kth * cos_e * deth
        if dead_band > 0.0:
            if abs(lateral) <= dead_band:
                lateral, dlateral = 0.0, 0.0
            else:
                lateral -= math.copysign(dead_band, lateral)
        cmd[row, 0] = ref_v * cos_e + kx * ex
        cmd[row, 1] = ref_w + ref_v * lateral
        dcmd[row, 0] = ref_dv * cos_e - ref_v * sin_e * deth + kx * dex
        dcmd[row, 1] = ref_dw + ref_dv * lateral + ref_v * dlateral
