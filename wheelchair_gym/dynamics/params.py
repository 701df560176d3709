"""Robot parameters, payloads and the composite rigid body they form.

Conventions: body frame x forward, y left, z up, origin at the drive-axle midpoint P. A payload's
position is given relative to the robot's payload reference point (the lab DDMR's body centre,
the wheelchair's seat centre), so "5 cm to the left" is ``Payload(3.5, offset_y=0.05)``.

The values of each robot are in :mod:`wheelchair_gym.robots` (sources: docs/robots.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

GRAVITY = 9.81
MAX_PAYLOAD_RATIO = 10.0
"""A payload heavier than this many times the robot's own mass is a unit error."""
MAX_PAYLOAD_HEIGHT = 3.0
"""m; the highest payload CoG above the floor."""


@dataclass(frozen=True)
class Payload:
    """A rigid payload (a load on the lab robot, a seated user on the wheelchair).

    :param mass: kg, >= 0.
    :param offset_x: m, forward of the payload reference point.
    :param offset_y: m, left of the payload reference point.
    :param height: m, height of the payload's CoG above the floor (used for tip-over).
    :param inertia_zz: kg m^2, yaw inertia about the payload's own CoG (0 for a point mass).
    """

    mass: float = 0.0
    offset_x: float = 0.0
    offset_y: float = 0.0
    height: float = 0.0
    inertia_zz: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mass", "offset_x", "offset_y", "height", "inertia_zz"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"Payload.{name} must be finite, got {value!r}")
        if self.mass < 0:
            raise ValueError(f"Payload.mass must be >= 0 kg, got {self.mass}")
        if self.inertia_zz < 0:
            raise ValueError(f"Payload.inertia_zz must be >= 0 kg m^2, got {self.inertia_zz}")


@dataclass(frozen=True)
class RobotParams:
    """Geometry, masses and limits of a differential-drive robot without its payload.

    :param name: preset name.
    :param wheel_radius: R, m.
    :param half_track: L, half the distance between the drive wheels, m.
    :param wheel_mass: kg per drive wheel (wheel + hub), located on the axle.
    :param wheel_spin_inertia: Iw, kg m^2 per drive wheel about its axle, rotor reflected inertia
        included.
    :param chassis_mass: kg, everything except drive wheels and payload (frame, casters,
        batteries, motors).
    :param chassis_cog_x: m, chassis CoG ahead of the axle midpoint.
    :param chassis_inertia_zz: kg m^2, chassis yaw inertia about its own CoG.
    :param chassis_cog_height: m, chassis CoG height above the floor.
    :param payload_origin_x: m, payload reference point ahead of the axle midpoint.
    :param payload_max_offset: m, how far a payload CoG may sit from the reference point (the
        seat or the deck edge); beyond it a payload is rejected.
    :param caster_x: m, caster contact points ahead of the axle (negative: behind).
    :param caster_half_track: m, lateral half spacing of the casters (0 for a single caster).
    :param torque_limit: N m, continuous wheel torque limit (the controllers saturate here).
    :param caster_trail: m, each caster's contact behind its swivel axis (0: a point caster).
    """

    name: str
    wheel_radius: float
    half_track: float
    wheel_mass: float
    wheel_spin_inertia: float
    chassis_mass: float
    chassis_cog_x: float
    chassis_inertia_zz: float
    chassis_cog_height: float
    payload_origin_x: float
    payload_max_offset: float
    caster_x: float
    caster_half_track: float
    torque_limit: float
    caster_trail: float = 0.0

    def __post_init__(self) -> None:
        positive = (
            "wheel_radius",
            "half_track",
            "wheel_mass",
            "wheel_spin_inertia",
            "chassis_mass",
            "chassis_inertia_zz",
            "torque_limit",
        )
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"RobotParams.{name} must be finite and > 0, got {value!r}")

    @property
    def own_mass(self) -> float:
        """kg, the robot without payload: chassis and drive wheels."""
        return self.chassis_mass + 2 * self.wheel_mass

    def check_payload(self, payload: Payload) -> None:
        """Raise ValueError if ``payload`` does not fit on this robot: its CoG on the seat or
        deck, its mass at most :data:`MAX_PAYLOAD_RATIO` times the robot's own, its CoG height
        in [0, :data:`MAX_PAYLOAD_HEIGHT`] m (0: a point mass on the floor, as the thesis
        model has it)."""
        limit = MAX_PAYLOAD_RATIO * self.own_mass
        if payload.mass > limit:
            raise ValueError(
                f"payload mass {payload.mass:g} kg is more than {MAX_PAYLOAD_RATIO:g} times "
                f"{self.name}'s own {self.own_mass:g} kg (at most {limit:g} kg); give it in kg"
            )
        if not 0 <= payload.height <= MAX_PAYLOAD_HEIGHT:
            raise ValueError(
                f"payload height {payload.height!r} m must be in [0, {MAX_PAYLOAD_HEIGHT}] m: "
                "its CoG's height above the floor"
            )
        offset = math.hypot(payload.offset_x, payload.offset_y)
        if offset > self.payload_max_offset + 1e-12:
            raise ValueError(
                f"payload CoG offset {offset:.3f} m exceeds {self.name}'s limit of "
                f"{self.payload_max_offset} m (payload_max_offset); keep it on the seat/deck"
            )

    def rigid_body(self, payload: Payload | None = None) -> RigidBody:
        """Composite rigid body of chassis + drive wheels + ``payload`` (parallel-axis theorem)."""
        payload = payload or Payload()
        self.check_payload(payload)
        R, L = self.wheel_radius, self.half_track
        # Point masses: chassis, payload, two wheels on the axle at (0, +-L).
        px = self.payload_origin_x + payload.offset_x
        py = payload.offset_y
        masses = (self.chassis_mass, payload.mass, self.wheel_mass, self.wheel_mass)
        xs = (self.chassis_cog_x, px, 0.0, 0.0)
        ys = (0.0, py, L, -L)
        m = sum(masses)
        a = sum(mi * xi for mi, xi in zip(masses, xs, strict=True)) / m
        b = sum(mi * yi for mi, yi in zip(masses, ys, strict=True)) / m
        # Wheel yaw inertia about its own centre: solid disc about a diameter, m r^2 / 4.
        wheel_own = self.wheel_mass * R**2 / 4
        inertia_p = (
            self.chassis_inertia_zz
            + payload.inertia_zz
            + 2 * wheel_own
            + sum(mi * (xi**2 + yi**2) for mi, xi, yi in zip(masses, xs, ys, strict=True))
        )
        z = (
            self.chassis_mass * self.chassis_cog_height
            + payload.mass * payload.height
            + 2 * self.wheel_mass * R
        ) / m
        return RigidBody(
            mass=m,
            cog_x=a,
            cog_y=b,
            cog_z=z,
            inertia_p=inertia_p,
            wheel_radius=R,
            half_track=L,
            wheel_spin_inertia=self.wheel_spin_inertia,
        )


@dataclass(frozen=True)
class RigidBody:
    """The composite body the dynamics see (thesis 2.16 generalised to a lateral CoG offset).

    :param mass: m, total mass including drive wheels and payload, kg.
    :param cog_x: d, CoG ahead of the axle midpoint, m.
    :param cog_y: b, CoG left of the axle midpoint, m (0 in the thesis model).
    :param cog_z: CoG height, m.
    :param inertia_p: I, yaw inertia about the axle midpoint P (not about the CoG), kg m^2.
    """

    mass: float
    cog_x: float
    cog_y: float
    cog_z: float
    inertia_p: float
    wheel_radius: float
    half_track: float
    wheel_spin_inertia: float


@dataclass(frozen=True)
class AntiTip:
    """A pair of rear anti-tip wheels (docs/robots.md §6): rollers behind the drive axle, clear
    of the floor at rest, that catch a chair rearing backwards.

    :param distance: m, the rollers' contact behind the drive axle.
    :param half_track: m, their lateral position, ``+-half_track``.
    :param clearance: m, their gap above a level floor at rest.
    :param radius: m, the roller radius.
    """

    distance: float
    half_track: float
    clearance: float
    radius: float

    def __post_init__(self) -> None:
        for name in ("distance", "half_track", "clearance", "radius"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"AntiTip.{name} must be a positive length in m, got {value!r}")

    def rest_pitch(self, wheel_radius: float) -> float:
        """rad, the nose-up pitch at which the rollers touch a level floor: the chair rolls back
        on its drive wheels' rims (radius ``R``), the body turning by ``a`` about the axle,
        until a roller's centre, at ``(-distance, clearance + radius - R)`` from the axle, is
        ``radius`` above the floor: ``distance sin a + (R - clearance - radius) cos a
        = R - radius``. ValueError if they never reach it."""
        a, b = self.distance, wheel_radius - self.clearance - self.radius
        c = wheel_radius - self.radius
        reach = math.hypot(a, b)
        if abs(c) > reach:
            raise ValueError(
                f"anti-tip rollers {a:g} m behind the axle, {self.clearance:g} m clear of the "
                f"floor, of radius {self.radius:g} m never touch the floor on drive wheels of "
                f"radius {wheel_radius:g} m: their centres are {reach:.3g} m from the axle, and "
                f"reaching the floor as the chair rolls back takes {abs(c):.3g} m (wheel radius "
                "- roller radius); move them further back (distance) or lower (clearance)"
            )
        return math.asin(c / reach) - math.atan2(b, a)

    def floor_points(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """The rollers' floor contacts once they touch, (left, right), in the body frame of
        :func:`wheelchair_gym.dynamics.stability.support_points` (counter-clockwise order)."""
        return ((-self.distance, self.half_track, 0.0), (-self.distance, -self.half_track, 0.0))


@dataclass(frozen=True)
class PayloadRange:
    """The randomisation range of a robot's payload, as absolute values (not offsets).

    :param mass: (low, high) kg.
    :param max_offset: m, largest CoG offset from the reference point in any direction.
    :param nominal: the payload the controllers' nominal model assumes.
    :param height: m, payload CoG height above the floor.
    :param inertia_per_kg: yaw inertia per kg about the payload's CoG, m^2.
    """

    mass: tuple[float, float]
    max_offset: float
    nominal: Payload
    height: float = 0.0
    inertia_per_kg: float = 0.0

    def __post_init__(self) -> None:
        lo, hi = self.mass
        if not (0 <= lo <= hi and math.isfinite(hi)):
            raise ValueError(f"PayloadRange.mass must satisfy 0 <= low <= high, got {self.mass}")
        if not (math.isfinite(self.max_offset) and self.max_offset >= 0):
            raise ValueError(f"PayloadRange.max_offset must be >= 0 m, got {self.max_offset}")

    def payload(self, mass: float, offset_x: float = 0.0, offset_y: float = 0.0) -> Payload:
        """A payload of this kind."""
        return Payload(mass, offset_x, offset_y, self.height, mass * self.inertia_per_kg)

    def extremes(self, directions: int = 8) -> list[Payload]:
        """The range's corner cases: each mass bound, centred and at the largest offset in
        ``directions`` evenly spaced directions (the uncertainty bound's worst cases)."""
        out = []
        for m in sorted(set(self.mass)):
            out.append(self.payload(m))
            for k in range(directions):
                a = 2 * math.pi * k / directions
                out.append(
                    self.payload(m, self.max_offset * math.cos(a), self.max_offset * math.sin(a))
                )
        return out
