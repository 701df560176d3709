"""Reference trajectories with C2 time laws for differential-drive robots (docs/equations.md §11).

Every trajectory returns the reference pose ``(x, y, theta)``, body velocities ``(v, w)`` and their
time derivatives ``(dv, dw)``, all continuous in ``t``, starting from rest (``v = w = dv = dw = 0``
at ``t = 0``) and resting at the final pose after ``duration``. The 2TSM surface
``s = e'' + g1 e'^a + g2 e^b`` contains the reference acceleration ``q''_r`` directly, so a step
in ``dv`` or ``dw`` would show up as tracking error (docs/equations.md §11).

Two constructions are shared by all classes:

* a regular parametric curve ``p(u)`` with analytic ``p', p'', p'''`` and a C2 cruise time law
  ``u(t)`` (:class:`_ParametricTrajectory`): ``v = |p'| u'``, ``theta = atan2(p'_y, p'_x)``,
  ``w = (p' x p'') / |p'|^2 u'``, and ``dv``, ``dw`` by the chain rule;
* a chain of rest-to-rest minimum-jerk primitives (:class:`_PrimitiveChain`, used by the square):
  each moves a distance ``D`` and turns an angle ``Phi`` along ``S(t/T)``, with ``S`` the quintic
  of Flash & Hogan (1985), so ``v, w, dv, dw`` vanish at every junction.
"""

from __future__ import annotations

import abc
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import BSpline, make_interp_spline

from wheelchair_gym.validation import finite, positive, positive_int

MAX_SPEED = 10.0
"""m/s; a reference cruise speed above this is a unit error."""

__all__ = [
    "TRAJECTORY_NAMES",
    "Circle",
    "FigureEight",
    "Lemniscate",
    "Line",
    "Moves",
    "ReferenceSample",
    "Square",
    "Trajectory",
    "Waypoints",
    "make_trajectory",
]

TRAJECTORY_NAMES: tuple[str, ...] = (
    "circle",
    "square",
    "figure_eight",
    "lemniscate",
    "line",
    "waypoints",
    "moves",
)

FloatArray = NDArray[np.float64]
_Derivatives = tuple[FloatArray, FloatArray, FloatArray, FloatArray]

#: Peak of the minimum-jerk quintic's first and second derivatives, S'(1/2) and S''((3-√3)/6).
_S5_PEAK_D1 = 1.875
_S5_PEAK_D2 = 10.0 / math.sqrt(3.0)


@dataclass(frozen=True)
class ReferenceSample:
    """Reference state at the sampled times; every field is an array with the shape of ``t``."""

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    w: np.ndarray
    dv: np.ndarray
    dw: np.ndarray


class Trajectory(abc.ABC):
    """A reference path with its time law: pose, velocities and accelerations, all continuous.

    :ivar name: registry name (one of :data:`TRAJECTORY_NAMES`).
    :ivar duration: seconds from rest to rest; outside ``[0, duration]`` the reference rests
        (at the initial pose before 0, at the final pose after ``duration``).
    """

    name: ClassVar[str]
    duration: float

    @abc.abstractmethod
    def sample(self, t: ArrayLike) -> ReferenceSample:
        """Reference at times ``t`` (any shape, vectorised)."""

    def initial_pose(self) -> tuple[float, float, float]:
        """Pose ``(x, y, theta)`` at ``t = 0``, where the robot should start."""
        s = self.sample(0.0)
        return float(s.x), float(s.y), float(s.theta)


# --------------------------------------------------------------------------------------------
# validation helpers


def _direction(value: object) -> int:
    """``value`` as +1 (counter-clockwise) or -1 (clockwise), or ValueError."""
    if isinstance(value, (bool, np.bool_)) or value not in (1, -1):
        raise ValueError(
            f"direction must be +1 (counter-clockwise) or -1 (clockwise), got {value!r}"
        )
    return int(value)  # type: ignore[call-overload]


def _pairs(name: str, value: object, pair: str, least: int) -> FloatArray:
    """``value`` as an (n, 2) float array, at least ``least`` rows, each entry a number (not a
    string or a bool, which NumPy would read as numbers); ValueError naming the entry."""
    rows = np.array(value, dtype=object)
    if rows.ndim != 2 or rows.shape[1] != 2 or rows.shape[0] < least:
        count = "one" if least == 1 else least
        raise ValueError(
            f"{name} must be a sequence of at least {count} {pair} pair(s), got {value!r:.80} "
            f"(shape {rows.shape})"
        )
    for (i, j), entry in np.ndenumerate(rows):
        if not isinstance(entry, numbers.Real) or isinstance(entry, (bool, np.bool_)):
            raise ValueError(
                f"{name}[{i}][{j}] must be a number, got {entry!r}; give {name} as {pair} pairs "
                "of numbers"
            )
    return rows.astype(np.float64)


def _set(obj: object, name: str, value: object) -> None:
    """Assign a field of a frozen dataclass during ``__post_init__``."""
    object.__setattr__(obj, name, value)


def _readonly(a: ArrayLike) -> FloatArray:
    """A float64 copy of ``a`` that cannot be written to (keeps trajectories immutable)."""
    out = np.array(a, dtype=np.float64)
    out.flags.writeable = False
    return out


def _result(shape: tuple[int, ...], **values: ArrayLike) -> ReferenceSample:
    """Pack values into a :class:`ReferenceSample` of float64 ndarrays of ``shape``."""
    packed = {k: np.array(np.broadcast_to(v, shape), dtype=np.float64) for k, v in values.items()}
    return ReferenceSample(**packed)


# --------------------------------------------------------------------------------------------
# minimum-jerk quintic S(x) = 10x^3 - 15x^4 + 6x^5 (Flash & Hogan 1985), clamped to [0, 1]


def _s5(x: FloatArray) -> FloatArray:
    x = np.clip(x, 0.0, 1.0)
    return x**3 * (10.0 + x * (-15.0 + 6.0 * x))


def _s5_d1(x: FloatArray) -> FloatArray:
    x = np.clip(x, 0.0, 1.0)
    return 30.0 * x**2 * (1.0 - x) ** 2


def _s5_d2(x: FloatArray) -> FloatArray:
    x = np.clip(x, 0.0, 1.0)
    return 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x)


def _s5_cumulative(x: FloatArray) -> FloatArray:
    """``J(x) = ∫_0^x S(clip(z)) dz`` for ``x >= 0``: ``x^4 (5/2 - 3x + x^2)``, then ``x - 1/2``."""
    xc = np.clip(x, 0.0, 1.0)
    return np.where(x <= 1.0, xc**4 * (2.5 + xc * (-3.0 + xc)), x - 0.5)


@dataclass(frozen=True)
class _CruiseTimeLaw:
    """C2 rest-cruise-rest law: ``u' = rate (S(t/Tu) + S((T - t)/Td) - 1)`` on ``[0, T]``.

    Quintic ramps of length ``Tu`` up and ``Td`` down (``stop_time``; ``None``: ``Td = Tu``),
    ``u' = rate`` in between, ``u = u' = u'' = 0`` at ``t <= 0`` and rest at ``u_total = rate
    (T - (Tu + Td)/2)`` for ``t >= T``. Needs ``T >= Tu + Td``. Peak ``u'' = 1.875 rate / Tu``
    speeding up, ``1.875 rate / Td`` stopping. Written so that ``Td = Tu`` multiplies by exactly 1.
    """

    rate: float
    ramp_time: float
    duration: float
    stop_time: float | None = None

    @property
    def _down(self) -> float:
        return self.ramp_time if self.stop_time is None else self.stop_time

    @property
    def u_total(self) -> float:
        return self.rate * (self.duration - 0.5 * (self.ramp_time + self._down))

    def __call__(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        tr, td, big_t = self.ramp_time, self._down, self.duration
        tc = np.clip(t, 0.0, big_t)
        r_up, r_down = tc / tr, (big_t - tc) / td
        u = self.rate * (
            tr * (_s5_cumulative(r_up) + td / tr * _s5_cumulative(np.asarray(big_t / td)))
            - td * _s5_cumulative(r_down)
            - tc
        )
        ud = self.rate * (_s5(r_up) + _s5(r_down) - 1.0)
        udd = self.rate / tr * (_s5_d1(r_up) - tr / td * _s5_d1(r_down))
        return u, ud, udd


@dataclass(frozen=True, eq=False)
class _HeadingTable:
    """Continuous (unwrapped) tangent angle of a curve, tabulated on a grid of ``u``.

    A query adds to ``atan2(p'_y, p'_x)`` the multiple of 2π that brings it nearest the
    interpolated table value, so the result is exact wherever the table is within π of it.
    Closed curves (``period`` set) repeat the table, adding ``turn`` per period.
    """

    u_grid: FloatArray
    theta_grid: FloatArray
    period: float | None
    turn: float

    def __call__(self, u: FloatArray, raw: FloatArray) -> FloatArray:
        if self.period is None:
            approx = np.interp(u, self.u_grid, self.theta_grid)
        else:
            lap = np.floor(u / self.period)
            approx = np.interp(u - lap * self.period, self.u_grid, self.theta_grid)
            approx = approx + lap * self.turn
        return raw + 2.0 * np.pi * np.round((approx - raw) / (2.0 * np.pi))


def _quotient_derivatives(
    num: Sequence[FloatArray], den: Sequence[FloatArray]
) -> tuple[FloatArray, ...]:
    """``q = N/D`` and its first three derivatives from those of ``N`` and ``D`` (Leibniz rule)."""
    n0, n1, n2, n3 = num
    d0, d1, d2, d3 = den
    q0 = n0 / d0
    q1 = (n1 - q0 * d1) / d0
    q2 = (n2 - 2.0 * q1 * d1 - q0 * d2) / d0
    q3 = (n3 - 3.0 * q2 * d1 - 3.0 * q1 * d2 - q0 * d3) / d0
    return q0, q1, q2, q3


# --------------------------------------------------------------------------------------------
# parametric curves with a cruise time law


@dataclass(frozen=True)
class _ParametricTrajectory(Trajectory):
    """Regular curve ``p(u)`` driven by :class:`_CruiseTimeLaw`, shared by the smooth paths.

    ``v = |p'| u'``, ``w = k u'`` with ``k = (p' x p'')/|p'|^2``, ``dv = (p'.p''/|p'|) u'^2 +
    |p'| u''``, ``dw = k' u'^2 + k u''`` with ``k' = (p' x p''')/|p'|^2 - 2 (p' x p'')(p'.p'')/
    |p'|^4``. The cruise rate is ``speed / max|p'|``, so the peak ``v`` is ``speed``.
    """

    _law: _CruiseTimeLaw = field(init=False, repr=False, compare=False)
    _heading: _HeadingTable = field(init=False, repr=False, compare=False)

    _GRID: ClassVar[int] = 4097  # heading-table points over the span

    @abc.abstractmethod
    def _curve(self, u: FloatArray) -> _Derivatives:
        """``p, p', p'', p'''`` at ``u``, each of shape ``u.shape + (2,)``."""

    @abc.abstractmethod
    def _span(self) -> tuple[float, float | None]:
        """``(u_end, period)``: parameter range of one lap (closed) or of the path (open)."""

    def _setup(
        self,
        speed: float,
        ramp_time: float,
        duration: float | None,
        laps: int,
        stop_time: float | None = None,
    ) -> None:
        """Tabulate the heading, then fix the time law; ``duration=None`` means ``laps`` laps;
        ``stop_time`` is the final ramp's length (``None``: ``ramp_time``)."""
        if speed > MAX_SPEED:
            raise ValueError(
                f"speed {speed!r} m/s is beyond {MAX_SPEED} m/s, faster than any robot here "
                "(a wheelchair tops out near 3 m/s); give it in m/s"
            )
        u_end, period = self._span()
        n = self._GRID
        while True:
            u_grid = np.linspace(0.0, u_end, n)
            d1 = self._curve(u_grid)[1]
            theta = np.unwrap(np.arctan2(d1[:, 1], d1[:, 0]))
            if np.max(np.abs(np.diff(theta)), initial=0.0) < 0.05 or n > 2**20:
                break
            n = 2 * n - 1
        speeds = np.hypot(d1[:, 0], d1[:, 1])
        if speeds.min() <= 1e-3 * speeds.max():
            where = float(u_grid[np.argmin(speeds)])
            raise ValueError(
                f"{self.name}: the path has a cusp (|dp/du| ~ 0 at u = {where:.3g}); "
                "spread the points out or remove sharp reversals"
            )
        turn = 0.0 if period is None else 2.0 * np.pi * round((theta[-1] - theta[0]) / (2 * np.pi))
        _set(self, "_heading", _HeadingTable(_readonly(u_grid), _readonly(theta), period, turn))
        rate = speed / float(speeds.max())
        ramps = ramp_time + (ramp_time if stop_time is None else stop_time)
        if duration is None:
            duration = laps * u_end / rate + 0.5 * ramps
        elif duration < ramps:
            raise ValueError(
                f"duration must be >= {ramps:g} s (the start and stop ramps) so that both smooth "
                f"ramps fit, got {duration!r}"
            )
        if period is None and u_end / rate < 0.5 * ramps:
            raise ValueError(
                f"{self.name}: path too short for speed and its ramps (needs the mean ramp time "
                f"<= {u_end / rate:.4g} s at speed {speed:g}); lower ramp_time or speed"
            )
        _set(self, "_law", _CruiseTimeLaw(rate, ramp_time, float(duration), stop_time))
        _set(self, "duration", float(duration))

    def sample(self, t: ArrayLike) -> ReferenceSample:
        """Reference at times ``t`` by the chain rule on ``p(u(t))`` (see class docstring)."""
        t = np.asarray(t, dtype=np.float64)
        u, ud, udd = self._law(t)
        p, d1, d2, d3 = self._curve(u)
        x1, y1 = d1[..., 0], d1[..., 1]
        x2, y2 = d2[..., 0], d2[..., 1]
        sp2 = x1 * x1 + y1 * y1
        sp = np.sqrt(sp2)
        cross = x1 * y2 - y1 * x2
        dot = x1 * x2 + y1 * y2
        k = cross / sp2
        dk = (x1 * d3[..., 1] - y1 * d3[..., 0]) / sp2 - 2.0 * cross * dot / (sp2 * sp2)
        return _result(
            t.shape,
            x=p[..., 0],
            y=p[..., 1],
            theta=self._heading(u, np.arctan2(y1, x1)),
            v=sp * ud,
            w=k * ud,
            dv=dot / sp * ud * ud + sp * udd,
            dw=dk * ud * ud + k * udd,
        )


def _stack(*pairs: tuple[FloatArray | float, FloatArray | float]) -> _Derivatives:
    """Stack ``(x, y)`` component pairs into arrays of shape ``u.shape + (2,)``."""
    out = []
    for px, py in pairs:
        px, py = np.broadcast_arrays(np.asarray(px, dtype=np.float64), py)
        out.append(np.stack([px, py], axis=-1))
    return out[0], out[1], out[2], out[3]


@dataclass(frozen=True)
class Circle(_ParametricTrajectory):
    """Thesis trajectory 1: circle of ``radius`` through the origin, tangent to +x there.

    Centre ``(0, direction * radius)``, parameter = arc length, quintic speed ramps of
    ``ramp_time`` at both ends. Default ``duration = 4 pi radius / speed + ramp_time``: exactly two
    laps, ending at rest where it started; rests there afterwards. Peak ``v = speed``, peak
    ``|w| = speed / radius``, peak ``|dv| = 1.875 speed / ramp_time``, ``|dw| = |dv| / radius``.
    Defaults: ``v = 0.2 m/s``, ``|w| = 0.2 rad/s``, ``|dv| = 0.1875 m/s^2``, ``duration = 64.83 s``.

    :param radius: m, > 0.
    :param speed: cruise linear speed in m/s, > 0.
    :param ramp_time: length in s of each smooth speed ramp (start and stop), > 0.
    :param duration: s from rest to rest, >= 2 ramp_time; ``None`` for two laps.
    :param direction: +1 counter-clockwise, -1 clockwise.
    """

    name: ClassVar[str] = "circle"
    radius: float = 1.0
    speed: float = 0.2
    ramp_time: float = 2.0
    duration: float | None = None  # type: ignore[assignment]
    direction: int = 1

    def __post_init__(self) -> None:
        _set(self, "radius", positive("radius", self.radius))
        _set(self, "speed", positive("speed", self.speed))
        _set(self, "ramp_time", positive("ramp_time", self.ramp_time))
        duration = None if self.duration is None else positive("duration", self.duration)
        _set(self, "direction", _direction(self.direction))
        self._setup(self.speed, self.ramp_time, duration, laps=2)

    def _span(self) -> tuple[float, float | None]:
        return 2.0 * np.pi * self.radius, 2.0 * np.pi * self.radius

    def _curve(self, u: FloatArray) -> _Derivatives:
        r, sgn = self.radius, float(self.direction)
        c, s = np.cos(u / r), np.sin(u / r)
        return _stack((r * s, sgn * r * (1.0 - c)), (c, sgn * s), (-s / r, sgn * c / r),
                      (-c / r**2, -sgn * s / r**2))  # fmt: skip


@dataclass(frozen=True)
class FigureEight(_ParametricTrajectory):
    """Figure eight: lemniscate of Gerono ``p(u) = size (sin u, sin u cos u)``, ``2 size`` wide.

    Starts at the crossing point (origin) heading 45°, first lobe to +x. Cruise ``u' = speed /
    (sqrt 2 size)`` (peak ``|p'|`` is at the crossing), quintic ramps of ``ramp_time``; default
    ``duration`` = two laps + ``ramp_time``, then rests at the origin. Peak ``v = speed``, peak
    ``|w| = 2.2424 speed / size`` (``max|dtheta/du| = 3.1712`` near ``(0.78, ±0.49) size``, where
    the curvature is ``4.79 / size``). Defaults (size 1 m, speed 0.2 m/s): peak ``|w| = 0.4485
    rad/s``, ``duration = 90.86 s``.

    :param size: half-width in m, > 0.
    :param speed: peak linear speed in m/s, > 0.
    :param ramp_time: s, > 0.
    :param duration: s from rest to rest, >= 2 ramp_time; ``None`` for two laps.
    """

    name: ClassVar[str] = "figure_eight"
    size: float = 1.0
    speed: float = 0.2
    ramp_time: float = 2.0
    duration: float | None = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        _set(self, "size", positive("size", self.size))
        _set(self, "speed", positive("speed", self.speed))
        _set(self, "ramp_time", positive("ramp_time", self.ramp_time))
        duration = None if self.duration is None else positive("duration", self.duration)
        self._setup(self.speed, self.ramp_time, duration, laps=2)

    def _span(self) -> tuple[float, float | None]:
        return 2.0 * np.pi, 2.0 * np.pi

    def _curve(self, u: FloatArray) -> _Derivatives:
        a = self.size
        s1, c1, s2, c2 = np.sin(u), np.cos(u), np.sin(2.0 * u), np.cos(2.0 * u)
        return _stack((a * s1, 0.5 * a * s2), (a * c1, a * c2), (-a * s1, -2.0 * a * s2),
                      (-a * c1, -4.0 * a * c2))  # fmt: skip


@dataclass(frozen=True)
class Lemniscate(_ParametricTrajectory):
    """Lemniscate of Bernoulli ``p(u) = size (sin u, sin u cos u) / (1 + cos^2 u)``.

    ``(x^2 + y^2)^2 = size^2 (x^2 - y^2)``, ``2 size`` wide; starts at the crossing (origin)
    heading 45°. Cruise ``u' = speed / max|p'|`` with ``max|p'| = size`` (at the
    lobe tips), quintic ramps of ``ramp_time``; default ``duration`` = two laps + ``ramp_time``,
    then rests at the origin. Peak ``v = speed``; peak ``|w| = 3 speed / size`` at the tips, where
    the curvature is ``3/size``. Defaults (size 1 m, speed 0.2 m/s): peak ``|w| = 0.6 rad/s``,
    ``duration = 64.83 s``.

    :param size: half-width in m, > 0.
    :param speed: peak linear speed in m/s, > 0.
    :param ramp_time: s, > 0.
    :param duration: s from rest to rest, >= 2 ramp_time; ``None`` for two laps.
    """

    name: ClassVar[str] = "lemniscate"
    size: float = 1.0
    speed: float = 0.2
    ramp_time: float = 2.0
    duration: float | None = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        _set(self, "size", positive("size", self.size))
        _set(self, "speed", positive("speed", self.speed))
        _set(self, "ramp_time", positive("ramp_time", self.ramp_time))
        duration = None if self.duration is None else positive("duration", self.duration)
        self._setup(self.speed, self.ramp_time, duration, laps=2)

    def _span(self) -> tuple[float, float | None]:
        return 2.0 * np.pi, 2.0 * np.pi

    def _curve(self, u: FloatArray) -> _Derivatives:
        a = self.size
        s1, c1, s2, c2 = np.sin(u), np.cos(u), np.sin(2.0 * u), np.cos(2.0 * u)
        den = (1.5 + 0.5 * c2, -s2, -2.0 * c2, 4.0 * s2)  # 1 + cos^2 u and derivatives
        qx = _quotient_derivatives((a * s1, a * c1, -a * s1, -a * c1), den)
        qy = _quotient_derivatives((0.5 * a * s2, a * c2, -2.0 * a * s2, -4.0 * a * c2), den)
        return _stack(*zip(qx, qy, strict=True))


@dataclass(frozen=True)
class Line(_ParametricTrajectory):
    """Straight line of ``length`` from the origin along ``heading``, rest to rest.

    Cruise at ``speed`` with a quintic ramp of ``ramp_time`` up and one of ``stop_time`` down
    (default ``ramp_time``; a short one is an emergency stop); ``duration = length / speed +
    (ramp_time + stop_time) / 2`` (needs ``length >= speed (ramp_time + stop_time) / 2``), then
    rests at the end. Peak ``v = speed``, ``w = 0``, peak ``|dv| = 1.875 speed / ramp_time``
    starting and ``1.875 speed / stop_time`` stopping. Defaults (2 m, 0.2 m/s, 2 s): 12 s.

    :param length: m, > 0.
    :param speed: cruise speed in m/s, > 0.
    :param ramp_time: s, > 0.
    :param heading: direction of travel in rad.
    :param stop_time: s, > 0, or ``None`` for ``ramp_time``.
    """

    name: ClassVar[str] = "line"
    length: float = 2.0
    speed: float = 0.2
    ramp_time: float = 2.0
    heading: float = 0.0
    stop_time: float | None = None
    duration: float = field(init=False)

    def __post_init__(self) -> None:
        _set(self, "length", positive("length", self.length))
        _set(self, "speed", positive("speed", self.speed))
        _set(self, "ramp_time", positive("ramp_time", self.ramp_time))
        _set(self, "heading", finite("heading", self.heading))
        if self.stop_time is not None:
            _set(self, "stop_time", positive("stop_time", self.stop_time))
        self._setup(self.speed, self.ramp_time, None, laps=1, stop_time=self.stop_time)

    def _span(self) -> tuple[float, float | None]:
        return self.length, None

    def _curve(self, u: FloatArray) -> _Derivatives:
        c, s = math.cos(self.heading), math.sin(self.heading)
        zero = np.zeros_like(u)
        return _stack((u * c, u * s), (zero + c, zero + s), (zero, zero), (zero, zero))


_DEFAULT_POINTS: tuple[tuple[float, float], ...] = ((0.0, 0.0), (1.0, 0.0), (2.0, 1.0), (3.0, 1.0))


@dataclass(frozen=True)
class Waypoints(_ParametricTrajectory):
    """Smooth path through ``points``: quintic (C4) interpolating spline, rest to rest.

    ``scipy.interpolate.make_interp_spline(k=5)`` over chord-length parameter ``u``, with the
    end tangents set to the unit direction of the first/last chord and zero second derivative
    there, so it works from 2 points (2 points give a straight line) and ``dw`` is continuous.
    Starts at ``points[0]`` heading along the first chord. Cruise ``u' = speed / max|p'|`` with
    quintic ramps of ``ramp_time``; ``duration = u_end / u' + ramp_time``, then rests at the last
    point. Peak ``v = speed``; peak ``|w|`` depends on the points: for the default points
    ``((0,0), (1,0), (2,1), (3,1))`` it is 0.2812 rad/s at 0.2 m/s (duration 21.15 s).

    :param points: sequence of ``(x, y)`` in m, at least 2, no two consecutive ones equal.
    :param speed: peak linear speed in m/s, > 0.
    :param ramp_time: s, > 0.
    """

    name: ClassVar[str] = "waypoints"
    points: Sequence[Sequence[float]] = _DEFAULT_POINTS
    speed: float = 0.2
    ramp_time: float = 2.0
    duration: float = field(init=False)
    _spline: BSpline = field(init=False, repr=False, compare=False)

    _GRID: ClassVar[int] = 8193

    def __post_init__(self) -> None:
        pts = self._validated_points(self.points)
        _set(self, "points", tuple((float(px), float(py)) for px, py in pts))
        _set(self, "speed", positive("speed", self.speed))
        _set(self, "ramp_time", positive("ramp_time", self.ramp_time))
        chords = np.diff(pts, axis=0)
        lengths = np.hypot(chords[:, 0], chords[:, 1])
        knots = np.concatenate([[0.0], np.cumsum(lengths)])
        t0, t1 = chords[0] / lengths[0], chords[-1] / lengths[-1]
        zero = np.zeros(2)
        spline = make_interp_spline(
            knots, pts, k=5, bc_type=([(1, t0), (2, zero)], [(1, t1), (2, zero)])
        )
        spline.t.flags.writeable = False
        spline.c.flags.writeable = False
        _set(self, "_spline", spline)
        self._setup(self.speed, self.ramp_time, None, laps=1)

    @staticmethod
    def _validated_points(points: object) -> FloatArray:
        pts = _pairs("points", points, "(x, y)", 2)
        if not np.all(np.isfinite(pts)):
            raise ValueError("points must be finite numbers")
        gaps = np.hypot(*np.diff(pts, axis=0).T)
        if np.any(gaps <= 1e-6):
            i = int(np.argmax(gaps <= 1e-6))
            raise ValueError(
                f"points {i} and {i + 1} coincide ({pts[i].tolist()}); consecutive points must "
                "be more than 1e-6 m apart"
            )
        return pts

    def _span(self) -> tuple[float, float | None]:
        return float(self._spline.t[-1]), None

    def _curve(self, u: FloatArray) -> _Derivatives:
        uc = np.clip(u, 0.0, self._spline.t[-1])
        s = self._spline
        return s(uc), s(uc, 1), s(uc, 2), s(uc, 3)


# --------------------------------------------------------------------------------------------
# chains of minimum-jerk motion primitives


@dataclass(frozen=True, eq=False)
class _PrimitiveChain:
    """Consecutive rest-to-rest primitives: distance ``D_i`` and turn ``Phi_i`` along ``S(s)``.

    Within primitive ``i``, ``s = (t - t0_i)/T_i``: ``theta = th0 + Phi S``, ``v = D S'/T``,
    ``w = Phi S'/T``, ``dv = D S''/T^2``, ``dw = Phi S''/T^2``, and exactly
    ``x = x0 + D S cos(th0 + Phi S/2) sinc(Phi S/2)`` (constant curvature ``Phi/D``), same for y.
    """

    t0: FloatArray
    period: FloatArray
    dist: FloatArray
    turn: FloatArray
    x0: FloatArray
    y0: FloatArray
    th0: FloatArray

    @classmethod
    def build(cls, moves: Sequence[tuple[float, float, float]]) -> _PrimitiveChain:
        """Chain from ``(D, Phi, T)`` triples, starting at pose (0, 0, 0)."""
        dist, turn, period = (np.array(c, dtype=np.float64) for c in zip(*moves, strict=True))
        t0 = np.concatenate([[0.0], np.cumsum(period)[:-1]])
        th0 = np.concatenate([[0.0], np.cumsum(turn)[:-1]])
        chord = dist * np.sinc(turn / (2.0 * np.pi))
        x0 = np.concatenate([[0.0], np.cumsum(chord * np.cos(th0 + turn / 2.0))[:-1]])
        y0 = np.concatenate([[0.0], np.cumsum(chord * np.sin(th0 + turn / 2.0))[:-1]])
        return cls(*(_readonly(a) for a in (t0, period, dist, turn, x0, y0, th0)))

    @property
    def duration(self) -> float:
        return float(self.t0[-1] + self.period[-1])

    def sample(self, t: ArrayLike) -> ReferenceSample:
        t = np.asarray(t, dtype=np.float64)
        tc = np.clip(t, 0.0, self.duration)
        i = np.clip(np.searchsorted(self.t0, tc, side="right") - 1, 0, len(self.t0) - 1)
        per, dist, turn, th0 = self.period[i], self.dist[i], self.turn[i], self.th0[i]
        s = (tc - self.t0[i]) / per
        big_s, s1, s2 = _s5(s), _s5_d1(s), _s5_d2(s)
        half = 0.5 * turn * big_s
        chord = dist * big_s * np.sinc(half / np.pi)
        return _result(
            t.shape,
            x=self.x0[i] + chord * np.cos(th0 + half),
            y=self.y0[i] + chord * np.sin(th0 + half),
            theta=th0 + turn * big_s,
            v=dist * s1 / per,
            w=turn * s1 / per,
            dv=dist * s2 / per**2,
            dw=turn * s2 / per**2,
        )


@dataclass(frozen=True)
class Square(Trajectory):
    """Thesis trajectory 2: square of ``side``, straight sides joined by 90° turns in place.

    Each side is a minimum-jerk (quintic, Flash & Hogan 1985) rest-to-rest move of
    ``T_side = 1.875 side / speed``; each corner a minimum-jerk turn in place of ``direction *
    pi/2`` in ``T_turn = 1.875 (pi/2) / turn_rate``. So ``v, w, dv, dw`` are continuous and zero
    at every corner (jerk is not), peak ``v = speed`` mid-side, peak ``|w| = turn_rate``
    mid-turn, peak ``|dv| = 5.774 side / T_side^2``, peak ``|dw| = 5.774 (pi/2) / T_turn^2``.
    Starts at the origin heading +x; a lap is 4 sides and 4 turns (heading + 2 pi); after
    ``duration = 4 laps (T_side + T_turn)`` it rests at the start, heading ``2 pi laps``.
    Defaults: peak ``v = 0.2 m/s``, ``|w| = 0.5 rad/s``, ``|dv| = 0.0657 m/s^2``,
    ``|dw| = 0.2613 rad/s^2``, ``T_side = 9.375 s``, ``T_turn = 5.890 s``, ``duration = 61.06 s``.

    :param side: m, > 0.
    :param speed: peak linear speed in m/s, > 0.
    :param turn_rate: peak angular speed in rad/s, > 0.
    :param laps: integer >= 1.
    :param direction: +1 counter-clockwise (left turns), -1 clockwise.
    """

    name: ClassVar[str] = "square"
    side: float = 1.0
    speed: float = 0.2
    turn_rate: float = 0.5
    laps: int = 1
    direction: int = 1
    duration: float = field(init=False)
    _chain: _PrimitiveChain = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _set(self, "side", positive("side", self.side))
        _set(self, "speed", positive("speed", self.speed))
        _set(self, "turn_rate", positive("turn_rate", self.turn_rate))
        _set(self, "laps", positive_int("laps", self.laps))
        _set(self, "direction", _direction(self.direction))
        quarter = self.direction * np.pi / 2.0
        side_move = (self.side, 0.0, _S5_PEAK_D1 * self.side / self.speed)
        turn_move = (0.0, quarter, _S5_PEAK_D1 * abs(quarter) / self.turn_rate)
        chain = _PrimitiveChain.build([side_move, turn_move] * (4 * self.laps))
        _set(self, "_chain", chain)
        _set(self, "duration", chain.duration)

    def sample(self, t: ArrayLike) -> ReferenceSample:
        """Reference at times ``t`` (see :class:`_PrimitiveChain`)."""
        return self._chain.sample(t)


@dataclass(frozen=True)
class Moves(Trajectory):
    """A manoeuvre: rest-to-rest minimum-jerk moves, each a signed ``distance`` and ``turn``.

    Each move ``(D, Phi)`` (m, rad) is one primitive of :class:`_PrimitiveChain`: ``D < 0``
    reverses, ``D = 0`` pivots in place, both non-zero drive an arc of radius ``D / Phi``. Its
    time is ``T = 1.875 max(|D| / speed, |Phi| / turn_rate)``, so the peak ``v`` is ``speed``
    on a distance-bound move and the peak ``|w|`` is ``turn_rate`` on a turn-bound one; peak
    ``|dv| = 5.774 |D| / T^2``. Starts at the origin heading +x and rests at the end. Defaults:
    into a doorway (1.5 m), pivot 90° left, through it (1.5 m), at 0.5 m/s and 0.8 rad/s:
    ``duration = 14.93 s``.

    :param moves: sequence of ``(distance, turn)`` pairs, at least one, none ``(0, 0)``.
    :param speed: peak linear speed in m/s, > 0.
    :param turn_rate: peak angular speed in rad/s, > 0.
    """

    name: ClassVar[str] = "moves"
    moves: Sequence[Sequence[float]] = ((1.5, 0.0), (0.0, math.pi / 2.0), (1.5, 0.0))
    speed: float = 0.5
    turn_rate: float = 0.8
    duration: float = field(init=False)
    _chain: _PrimitiveChain = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _set(self, "speed", positive("speed", self.speed))
        _set(self, "turn_rate", positive("turn_rate", self.turn_rate))
        pairs = self._validated_moves(self.moves)
        _set(self, "moves", pairs)
        timed = [
            (d, phi, _S5_PEAK_D1 * max(abs(d) / self.speed, abs(phi) / self.turn_rate))
            for d, phi in pairs
        ]
        chain = _PrimitiveChain.build(timed)
        _set(self, "_chain", chain)
        _set(self, "duration", chain.duration)

    @staticmethod
    def _validated_moves(moves: object) -> tuple[tuple[float, float], ...]:
        arr = _pairs("moves", moves, "(distance m, turn rad)", 1)
        if not np.all(np.isfinite(arr)):
            raise ValueError("moves must be finite numbers")
        still = np.flatnonzero((arr[:, 0] == 0.0) & (arr[:, 1] == 0.0))
        if still.size:
            raise ValueError(f"move {int(still[0])} is (0, 0): it neither drives nor turns")
        return tuple((float(d), float(phi)) for d, phi in arr)

    def sample(self, t: ArrayLike) -> ReferenceSample:
        """Reference at times ``t`` (see :class:`_PrimitiveChain`)."""
        return self._chain.sample(t)


_REGISTRY: MappingProxyType[str, type[Trajectory]] = MappingProxyType(
    {cls.name: cls for cls in (Circle, Square, FigureEight, Lemniscate, Line, Waypoints, Moves)}
)


def make_trajectory(name: str, **kwargs: object) -> Trajectory:
    """Build the trajectory registered as ``name`` (one of :data:`TRAJECTORY_NAMES`).

    :param name: registry name.
    :param kwargs: the class's parameters (see each class); unknown ones raise ValueError.
    """
    if not isinstance(name, str) or name not in _REGISTRY:
        raise ValueError(f"unknown trajectory {name!r}; choose one of {TRAJECTORY_NAMES}")
    cls = _REGISTRY[name]
    accepted = tuple(f.name for f in fields(cls) if f.init)  # type: ignore[arg-type]
    unknown = sorted(set(kwargs) - set(accepted))
    if unknown:
        raise ValueError(
            f"unknown argument(s) {unknown} for trajectory {name!r}; accepted: {accepted}"
        )
    return cls(**kwargs)
