"""Tip-over stability: the force-angle stability measure (Papadopoulos & Rey 1996).

E. G. Papadopoulos and D. A. Rey, "A new measure of tipover stability margin for mobile
manipulators", Proc. IEEE ICRA 1996, pp. 3111-3116. With the ground contact points ``p_1..p_n``
ordered around the support polygon, the CoG ``p_c`` and the net force ``f_r`` the CoG transmits to
the ground (gravity, minus inertia, plus external forces: ``f_r = m (g - a) + f_ext``):

* tipover axes ``a_i = p_{i+1} - p_i`` (unit ``â_i``), one per polygon edge;
* axis normals from the CoG to each axis, ``l_i = (I - â_i â_iᵀ)(p_{i+1} - p_c)``;
* the part of the force that can tip about axis i, ``f_i = (I - â_i â_iᵀ) f_r``, plus the force
  couple of the net moment's component along the axis, ``f_i += (l̂_i × (â_i â_iᵀ n_r)) / |l_i|``;
* the angle ``θ_i = σ_i ∠(f_i, l_i)``, with ``σ_i = +1`` when ``f_i`` points inside axis i
  (``(f̂_i × l̂_i) · â_i < 0`` with the edges counter-clockwise seen from the CoG's side);
* the measure ``β = min_i θ_i |f_r|``.

``β > 0`` is stable, ``β = 0`` is the onset of tipover about the critical axis, ``β < 0`` is
tipping. (Papadopoulos & Rey 2000, Vehicle System Dynamics 33, later also weight each axis by
``|l_i|`` to penalise a high CoG; this module keeps the 1996 form.)

:func:`support_points` gives the support polygon of a :class:`RobotParams` (drive-wheel
and caster contacts, casters trailing), and :func:`body_margin` the measure of a
:meth:`RobotParams.rigid_body` under a given acceleration, so that the analytic backend reports
the same number as the PyBullet one.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from wheelchair_gym.dynamics.params import GRAVITY, AntiTip, Payload, RobotParams


def _as_points(support_points: np.ndarray, batch: int) -> np.ndarray:
    pts = np.asarray(support_points, dtype=float)
    if pts.shape[-1] == 2:  # (x, y) on the floor: z = 0
        pts = np.concatenate([pts, np.zeros(pts.shape[:-1] + (1,))], axis=-1)
    if pts.ndim == 2:
        pts = pts[None]
    if pts.ndim != 3 or pts.shape[-1] != 3 or pts.shape[-2] < 3:
        raise ValueError(
            f"support_points must be (n >= 3, 2 or 3) or (N, n, 3), got {np.shape(support_points)}"
        )
    return pts if len(pts) == batch else np.broadcast_to(pts, (batch,) + pts.shape[1:])


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Dot product over a last axis of length 3 (5x faster than ``(u * v).sum(-1)`` there)."""
    return u[..., 0] * v[..., 0] + u[..., 1] * v[..., 1] + u[..., 2] * v[..., 2]


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """np.cross over the last axis without its per-call overhead."""
    u0, u1, u2 = u[..., 0], u[..., 1], u[..., 2]
    v0, v1, v2 = v[..., 0], v[..., 1], v[..., 2]
    return np.stack([u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0], axis=-1)


def _force_angles_one(cog, pts, force, moment) -> np.ndarray:
    """:func:`force_angles` of one robot: a compiled pass over the 3-6 edges of a wheeled robot
    (:func:`_edge_cosines`), numpy's ``arccos`` of the angles' cosines (the batched path's, so
    both agree bit for bit) and their signs and order (:func:`_signed_angles`)."""
    n = len(pts)
    cos, side, flip = np.empty(n), np.empty(n), np.zeros(1, dtype=np.bool_)
    with_moment = moment is not None
    if not _edge_cosines(
        cog, pts, force, moment if with_moment else cog, with_moment, 0.5, cos, side, flip
    ):
        raise ValueError("two consecutive support points coincide")
    out = np.empty(n)
    _signed_angles(np.arccos(cos), side, flip[0], out)
    return out


@numba.njit(cache=True)
def _edge_cosines(cog, pts, force, moment, with_moment, half, cos, side, flip):
    """For every edge ``i`` of the support polygon ``pts`` (n, 3), ordered counter-clockwise as
    seen from ``cog`` (``flip[0]``: the given order was reversed), the cosine of the angle
    between ``f_i`` and ``l_i`` clipped to [-1, 1] (NaN where either vanishes: angle 0) and
    ``side``, ``(f_i x l_i) . a_i``, whose sign is ``-sigma_i``. False if two consecutive points
    coincide. ``half`` is 0.5, an argument so that ``x ** half`` is libm's ``pow`` as in the
    plain-float form this replaced (a literal 0.5 compiles to ``sqrt``, which rounds apart from
    it for ~0.1 % of arguments)."""
    cx, cy, cz = cog[0], cog[1], cog[2]
    fx, fy, fz = force[0], force[1], force[2]
    mx, my, mz = moment[0], moment[1], moment[2]
    n = pts.shape[0]
    nx = ny = nz = 0.0
    for i in range(n):
        j = (i + 1) % n
        px, py, pz, qx, qy, qz = pts[i, 0], pts[i, 1], pts[i, 2], pts[j, 0], pts[j, 1], pts[j, 2]
        nx += py * qz - pz * qy
        ny += pz * qx - px * qz
        nz += px * qy - py * qx
    mean = np.zeros(3)
    for k in range(3):
        for i in range(n):
            mean[k] += pts[i, k]
        mean[k] /= n
    flip[0] = nx * (cx - mean[0]) + ny * (cy - mean[1]) + nz * (cz - mean[2]) < 0
    for i in range(n):
        i0, i1 = (n - 1 - i, (2 * n - 2 - i) % n) if flip[0] else (i, (i + 1) % n)
        px, py, pz, qx, qy, qz = (
            pts[i0, 0], pts[i0, 1], pts[i0, 2], pts[i1, 0], pts[i1, 1], pts[i1, 2]
        )  # fmt: skip
        ax, ay, az = qx - px, qy - py, qz - pz
        norm = (ax * ax + ay * ay + az * az) ** half
        if norm < 1e-12:
            return False
        ax, ay, az = ax / norm, ay / norm, az / norm
        dx, dy, dz = qx - cx, qy - cy, qz - cz
        t = dx * ax + dy * ay + dz * az
        lx, ly, lz = dx - t * ax, dy - t * ay, dz - t * az
        t = fx * ax + fy * ay + fz * az
        gx, gy, gz = fx - t * ax, fy - t * ay, fz - t * az
        ll = (lx * lx + ly * ly + lz * lz) ** half
        if with_moment and ll > 1e-12:
            t = (mx * ax + my * ay + mz * az) / (ll * ll)
            gx += t * (ly * az - lz * ay)
            gy += t * (lz * ax - lx * az)
            gz += t * (lx * ay - ly * ax)
        gg = (gx * gx + gy * gy + gz * gz) ** half
        if ll <= 1e-12 or gg <= 1e-12:
            cos[i] = np.nan
            continue
        c = (gx * lx + gy * ly + gz * lz) / (ll * gg)
        cos[i] = max(-1.0, min(1.0, c))
        side[i] = (gy * lz - gz * ly) * ax + (gz * lx - gx * lz) * ay + (gx * ly - gy * lx) * az
    return True


@numba.njit(cache=True)
def _signed_angles(angle, side, flip, out):
    """``theta_i = sigma_i angle_i`` (0 where ``angle`` is NaN) into ``out``, in the caller's
    edge order (reversed edge ``k`` is the caller's ``n - 2 - k``)."""
    n = angle.size
    for i in range(n):
        theta = 0.0 if np.isnan(angle[i]) else (angle[i] if side[i] < 0 else -angle[i])
        out[(n - 2 - i) % n if flip else i] = theta


def force_angles(
    cog: np.ndarray,
    support_points: np.ndarray,
    net_force: np.ndarray,
    net_moment: np.ndarray | None = None,
) -> np.ndarray:
    """Signed force angles θ_i (rad), one per support-polygon edge ``p_i -> p_{i+1}``.

    :param cog: (3,) centre of gravity, or (N, 3) for N robots.
    :param support_points: (n, 3) ground contact points ordered around the polygon (either
        direction: the order is made counter-clockwise as seen from the CoG's side), n >= 3;
        (n, 2) means points on the z = 0 floor; (N, n, 3) gives each robot its own polygon.
    :param net_force: (3,) or (N, 3), ``f_r = m (g - a) + f_ext``, N.
    :param net_moment: (3,) or (N, 3), net moment about the CoG, N m (None: zero).
    :returns: (n,) angles, or (N, n); angle i belongs to the edge from point i to point i+1
        (mod n) of the order given. An edge through the CoG, or a zero force, gives angle 0.
    """
    c = np.asarray(cog, dtype=float)
    single = c.ndim == 1
    c = c.reshape(-1, 3)
    batch = len(c)
    f = np.asarray(net_force, dtype=float)
    pts = _as_points(support_points, batch)
    if single and f.shape == (3,):
        moment = None if net_moment is None else np.asarray(net_moment, dtype=float)
        return _force_angles_one(c[0], np.ascontiguousarray(pts[0]), f, moment)
    f = np.broadcast_to(f, (batch, 3))
    ring = (np.arange(pts.shape[1]) + 1) % pts.shape[1]
    nxt = pts[:, ring]
    # polygon normal (sum of p_i x p_{i+1}, Newell); reverse the order where the CoG is below
    normal = _cross(pts, nxt).sum(axis=1)
    flip = _dot(normal, c - pts.mean(axis=1)) < 0
    if flip.any():
        pts = np.where(flip[:, None, None], pts[:, ::-1], pts)
        nxt = pts[:, ring]
    a = nxt - pts
    a_norm = np.sqrt(_dot(a, a))[..., None]
    if np.any(a_norm < 1e-12):
        raise ValueError("two consecutive support points coincide")
    a = a / a_norm
    d = nxt - c[:, None]
    l_vec = d - _dot(d, a)[..., None] * a  # l_i = (I - a a^T)(p_{i+1} - p_c)
    g = f[:, None] - _dot(f[:, None], a)[..., None] * a  # f_i = (I - a a^T) f_r
    ll = np.sqrt(_dot(l_vec, l_vec))
    if net_moment is not None:
        m = np.broadcast_to(np.asarray(net_moment, dtype=float), (batch, 3))
        # the moment's axis component as a force couple: (l_hat x (a a^T n_r)) / |l|
        scale = np.divide(_dot(m[:, None], a), ll * ll, out=np.zeros_like(ll), where=ll > 1e-12)
        g = g + scale[..., None] * _cross(l_vec, a)
    gg = np.sqrt(_dot(g, g))
    ok = (ll > 1e-12) & (gg > 1e-12)
    cos = np.divide(_dot(g, l_vec), ll * gg, out=np.ones_like(ll), where=ok)
    angle = np.arccos(np.clip(cos, -1.0, 1.0))
    # sigma = +1 where (f x l) . a < 0: the force points inside that edge
    theta = np.where(_dot(_cross(g, l_vec), a) < 0, angle, -angle)
    theta = np.where(ok, theta, 0.0)
    if flip.any():  # back to the caller's edge order: reversed edge k is the caller's n-2-k
        n = theta.shape[1]
        theta = np.where(flip[:, None], theta[:, (n - 2 - np.arange(n)) % n], theta)
    return theta[0] if single else theta


def force_angle_margin(
    cog: np.ndarray,
    support_points: np.ndarray,
    net_force: np.ndarray,
    net_moment: np.ndarray | None = None,
) -> float | np.ndarray:
    """Force-angle stability measure ``β = min_i θ_i |f_r|`` (Papadopoulos & Rey 1996), N rad.

    Positive: stable; zero: tipover about the critical edge begins; negative: tipping. See the
    module docstring for the formula and :func:`force_angles` for the arguments; a float for
    one robot, an (N,) array for N.
    """
    theta = force_angles(cog, support_points, net_force, net_moment)
    force = np.asarray(net_force, dtype=float)
    if theta.ndim == 1 and force.shape == (3,):  # one robot: plain floats, the same arithmetic
        fx, fy, fz = force.tolist()
        return float(theta.min()) * math.sqrt(fx * fx + fy * fy + fz * fz)
    margin = theta.min(axis=-1) * np.sqrt(_dot(force, force))
    return float(margin) if np.ndim(margin) == 0 else margin


def support_points(robot: RobotParams, anti_tip: AntiTip | None = None) -> np.ndarray:
    """Nominal ground contact points of ``robot``, (n, 3), counter-clockwise seen from above.

    Body frame with its origin on the floor under the drive-axle midpoint (x forward, y left,
    z up): the drive-wheel contacts ``(0, -+L, 0)`` and the caster contacts
    ``(caster_x, +-caster_half_track, 0)`` (one caster at ``y = 0`` when the half track is 0),
    casters trailing for forward motion. Heights are above the floor, as ``RigidBody.cog_z``.
    With ``anti_tip`` its rollers' floor contacts close the polygon behind the axle: a planar
    model's view of a chair that has rocked back onto them (docs/robots.md §6).
    """
    L = robot.half_track
    right, left = [0.0, -L, 0.0], [0.0, L, 0.0]
    if robot.caster_half_track == 0:
        casters = [[robot.caster_x, 0.0, 0.0]]
    else:
        c = robot.caster_half_track
        casters = [[robot.caster_x, -c, 0.0], [robot.caster_x, c, 0.0]]
    if robot.caster_x < 0:  # casters behind the axle: walk the polygon the other way round
        if anti_tip is not None:
            raise ValueError("anti-tip wheels behind the axle need casters in front of it")
        return np.array([left, *casters[::-1], right])
    rear = [] if anti_tip is None else [list(p) for p in anti_tip.floor_points()]
    return np.array([right, *casters, left, *rear])


def body_margin(
    robot: RobotParams,
    payload: Payload | None = None,
    acceleration: np.ndarray | None = None,
    gravity: np.ndarray | None = None,
    external_force: np.ndarray | None = None,
) -> float:
    """Force-angle measure of ``robot.rigid_body(payload)`` on its nominal support polygon.

    All vectors in the body frame of :func:`support_points`:

    :param acceleration: (3,) CoG acceleration, m/s^2 (None: at rest). For planar motion at
        speed v and yaw rate w this is about ``(v', v w, 0)``.
    :param gravity: (3,) gravity, m/s^2 (None: ``(0, 0, -9.81)``; on a slope, the gravity
        vector rotated into the body frame).
    :param external_force: (3,) external force at the CoG, N.
    """
    body = robot.rigid_body(payload)
    g = np.array([0.0, 0.0, -GRAVITY]) if gravity is None else np.asarray(gravity, float)
    acc = np.zeros(3) if acceleration is None else np.asarray(acceleration, float)
    force = body.mass * (g - acc)
    if external_force is not None:
        force = force + np.asarray(external_force, float)
    cog = np.array([body.cog_x, body.cog_y, body.cog_z])
    return force_angle_margin(cog, support_points(robot), force)


class FloorPolygonMargin:
    """The force-angle measure for many robots on one fixed, flat support polygon, fast.

    With every contact on the floor (z = 0) each tipover axis is horizontal, so the 1996 measure
    (without a net moment) reduces to the plane normal to edge i: with ``n_i`` the edge's inward
    horizontal normal, ``delta_i = (p_c - p_i) . n_i`` the CoG's distance inside the edge and
    ``h`` its height, ``theta_i = atan2(delta_i, h) - atan2(-f . n_i, -f_z)``. The first term
    depends only on the CoG and is computed once by :meth:`prepare`; a step then costs one
    ``arctan2`` per edge. Equals :func:`force_angle_margin` (a test checks it).

    :param support_xy: (k, 2) floor contact points ordered counter-clockwise seen from above.
    """

    def __init__(self, support_xy: np.ndarray) -> None:
        pts = np.asarray(support_xy, dtype=float)[:, :2]
        edge = np.roll(pts, -1, axis=0) - pts
        edge /= np.linalg.norm(edge, axis=1, keepdims=True)
        self._points = pts
        self._normals = np.stack([-edge[:, 1], edge[:, 0]], axis=1)  # left of a ccw edge
        self._static = np.zeros((0, len(pts)))

    def prepare(self, cog: np.ndarray) -> None:
        """Set the CoGs (n, 3) of the n robots, in the polygon's frame."""
        cog = np.asarray(cog, dtype=float)
        inside = np.einsum("nkj,kj->nk", cog[:, None, :2] - self._points[None], self._normals)
        self._static = np.arctan2(inside, cog[:, 2:3])

    def __call__(self, force: np.ndarray) -> np.ndarray:
        """Margins (n,) for net forces ``force`` (n, 3) in the polygon's frame, N rad."""
        force = np.ascontiguousarray(force, dtype=float)
        n, k = len(self._static), len(self._points)
        if force.shape != (n, 3):
            raise ValueError(f"force must have shape ({n}, 3), a row per robot, got {force.shape}")
        across, down = np.empty((n, k)), np.empty((n, k))
        _force_components(force, self._normals, across, down)
        margin = np.empty(n)
        _floor_margins(self._static, np.arctan2(across, down), force, margin)
        return margin


@numba.njit(cache=True)
def _force_components(force, normals, across, down):
    """:class:`FloorPolygonMargin`'s ``-f . n_i`` into ``across`` and ``-f_z`` into ``down``
    (n, k), the arguments of its ``arctan2`` (numpy's, evaluated by the caller)."""
    for row in range(force.shape[0]):
        for i in range(normals.shape[0]):
            across[row, i] = -(force[row, 0] * normals[i, 0] + force[row, 1] * normals[i, 1])
            down[row, i] = -force[row, 2]


@numba.njit(cache=True)
def _floor_margins(static, tilt, force, out):
    """``min_i (static_i - tilt_i) |f|`` of every row into ``out``."""
    for row in range(force.shape[0]):
        f0, f1, f2 = force[row, 0], force[row, 1], force[row, 2]
        low = static[row, 0] - tilt[row, 0]
        for i in range(1, static.shape[1]):
            low = min(low, static[row, i] - tilt[row, i])
        out[row] = low * np.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
