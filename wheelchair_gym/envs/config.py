"""Validated configuration of the tracking tasks: every keyword argument of the envs
(docs/architecture.md §4).

Each wrong value raises ValueError naming the argument and the allowed values, before any physics
is created. :func:`env_config` is the one place where an env id's registered defaults and the
caller's keyword arguments are merged.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, fields, replace

from numpy import bool_ as np_bool

from wheelchair_gym.control.factory import CONTROLLER_NAMES
from wheelchair_gym.control.tuned import check_gains
from wheelchair_gym.dynamics.drive import DriveParams
from wheelchair_gym.dynamics.model import ROLLING_RESISTANCE, SinusoidalDisturbance
from wheelchair_gym.dynamics.params import AntiTip, Payload, PayloadRange
from wheelchair_gym.envs import ENV_IDS
from wheelchair_gym.robots import ROBOTS, SPREAD_KEYS, RealPlant, RobotSpec
from wheelchair_gym.terrain import check_start_clear, check_terrain, start_clearance
from wheelchair_gym.trajectories import TRAJECTORY_NAMES, Trajectory, make_trajectory
from wheelchair_gym.validation import choice, flag, integer, number, pair

BACKENDS = ("pybullet", "analytic")
ACTION_MODES = ("torque", "residual", "velocity")
PLANTS = ("ideal", "real")
LOCALIZATIONS = ("true", "odometry", "odometry+fix")
RENDER_MODES = ("rgb_array", "human")
POLICY_KEYS = (
    "action_mode", "base_controller", "controller_gains", "residual_fraction", "obs_history"
)  # fmt: skip
"""Env keywords that belong to the policy being evaluated (how it acts and what it sees), not to
the scenario."""
MAX_OBS_HISTORY = 32
TIP_MARGIN = math.radians(2.5)
"""rad; how far the real plant's ``tip_angle`` must exceed the floor's own tilt (0, or a
terrain ramp's slope): the chair rocks 2.0 deg crossing a 20 mm door threshold, and a tip test
within that counts every episode as tipped."""


@dataclass(frozen=True)
class PushConfig:
    """Random horizontal pushes at the CoG: on average ``rate`` pushes per second, each lasting
    ``duration`` s with a magnitude drawn uniformly from ``force`` (N), in a uniform direction."""

    rate: float = 0.0
    force: tuple[float, float] = (0.0, 0.0)
    duration: float = 0.2


@dataclass(frozen=True)
class TrackingConfig:
    """All settings of one tracking task; see :class:`wheelchair_gym.envs.TrackingEnv`."""

    robot: str = "lab_ddmr"
    backend: str = "pybullet"
    trajectory: str = "circle"
    trajectory_kwargs: dict = field(default_factory=dict)
    action_mode: str = "torque"
    base_controller: str = "2tsm"
    controller_gains: dict | str | None = None
    randomize: bool = True
    payload: Payload | None = None
    payload_range: PayloadRange | None = None
    floor_friction: tuple[float, float] = (0.8, 0.8)
    slope: float = 0.0
    cross_slope: float = 0.0
    terrain: tuple = ()
    rolling_resistance: float = ROLLING_RESISTANCE
    push: PushConfig = PushConfig()
    disturbance: SinusoidalDisturbance | None = None
    sensor_noise: float = 0.0
    actuation_delay: int = 0
    control_rate: float = 100.0
    physics_rate: float = 1000.0
    episode_length: float | None = None
    residual_fraction: float = 0.25
    max_tracking_error: float | None = None
    velocity_error_weight: float = 0.0
    tracking_scale: float | None = None
    torque_rate_weight: float = 10.0
    obs_history: int = 1
    render_mode: str | None = None
    plant: str = "real"
    real_plant: dict = field(default_factory=dict)
    allow_infeasible: bool = False

    @property
    def control_dt(self) -> float:
        return 1.0 / self.control_rate

    @property
    def substeps(self) -> int:
        return int(round(self.physics_rate / self.control_rate))

    @property
    def robot_spec(self) -> RobotSpec:
        return ROBOTS[self.robot]

    @property
    def payload_range_resolved(self) -> PayloadRange:
        return self.payload_range or self.robot_spec.payload_range

    @property
    def real_plant_resolved(self) -> RealPlant:
        """The robot's real-plant defaults with the ``real_plant`` overrides applied."""
        return _real_plant(self.robot_spec.real, self.real_plant)

    @property
    def tracking_scale_resolved(self) -> float:
        return self.tracking_scale or self.robot_spec.position_scale

    @property
    def max_tracking_error_resolved(self) -> float:
        return self.max_tracking_error or self.robot_spec.max_tracking_error

    def make_trajectory(self) -> Trajectory:
        return make_trajectory(self.trajectory, **self.trajectory_kwargs)

    @property
    def duration(self) -> float:
        return (
            self.make_trajectory().duration if self.episode_length is None else self.episode_length
        )


def _payload_from_dict(values: dict, robot: str) -> Payload:
    """A payload of the robot's kind (its CoG height and yaw inertia per kg, e.g. a seated user)
    with the given mass and offsets; ``height`` and ``inertia_zz`` may be given to override."""
    choice("robot", robot, tuple(ROBOTS))
    for key, value in values.items():
        number(f"payload.{key}", value, -math.inf)
    kind = ROBOTS[robot].payload_range
    base = kind.payload(
        float(values.get("mass", kind.nominal.mass)),
        float(values.get("offset_x", 0.0)),
        float(values.get("offset_y", 0.0)),
    )
    return Payload(
        base.mass,
        base.offset_x,
        base.offset_y,
        float(values.get("height", base.height)),
        float(values.get("inertia_zz", base.inertia_zz)),
    )


_REAL_LIMITS = {
    "radius_error": (0.0, 0.2),
    "track_error": (0.0, 0.2),
    "fix_sigma": (0.0, 1.0),
    "fix_heading_sigma": (0.0, 1.0),
    "fix_smoothing": (0.0, 10.0),
    "tip_hold": (0.0, 1.0),
    "caster_friction": (0.0, 100.0),
    "caster_damping": (0.0, 100.0),
    "caster_scrub": (0.0, 0.1),
    "tyre_stiffness": (0.0, 1e8),
    "tyre_damping": (0.0, 1e6),
    "tip_angle": (0.0, math.pi / 2),
    "gyro_bias": (0.0, 1.0),
    "gyro_noise": (0.0, 10.0),
}
"""Bounds of the real plant's scalar parameters (a value outside is a unit error)."""


def _payload(value: object, robot: str) -> Payload:
    """``payload``: a Payload, a dict of its fields, or a mass in kg (the robot's kind of
    payload, centred: a seated user on the wheelchair)."""
    if isinstance(value, Payload):
        return value
    if isinstance(value, dict):
        return _payload_from_dict(value, robot)
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return _payload_from_dict({"mass": value}, robot)
    keys = [f.name for f in fields(Payload)]
    raise ValueError(
        f"payload must be a mass in kg, a dict with keys from {keys} or a Payload, got {value!r}"
    )


def _payload_range(value: object, robot: str) -> PayloadRange:
    """``payload_range``: a PayloadRange, a (low, high) mass range in kg, or a dict with
    ``mass`` and optionally ``max_offset`` (m); the rest is the robot's kind of payload."""
    if isinstance(value, PayloadRange):
        return value
    choice("robot", robot, tuple(ROBOTS))
    kind = ROBOTS[robot].payload_range
    if isinstance(value, (tuple, list)):
        value = {"mass": value}
    if not isinstance(value, dict) or not set(value) <= {"mass", "max_offset"} or not value:
        raise ValueError(
            "payload_range must be a (low, high) mass range in kg, a dict with mass and "
            f"max_offset, or a PayloadRange, got {value!r}"
        )
    mass = pair("payload_range.mass (kg)", value.get("mass", kind.mass), 0.0, math.inf)
    offset = number("payload_range.max_offset (m)", value.get("max_offset", kind.max_offset), 0.0)
    return replace(kind, mass=mass, max_offset=offset)


def _real_plant(base: RealPlant, overrides: object) -> RealPlant:
    """``base`` with ``overrides`` (a dict of RealPlant fields; ``drive`` a dict of DriveParams
    fields; ``anti_tip`` False, True or a dict of AntiTip fields; ``brakes`` a bool, False
    removing the parking brakes; ``spread`` a dict of ranges, None removing one), each checked
    (docs/robots.md §6). A parameter given a value is fixed: its per-episode range is dropped
    unless ``spread`` gives one too."""
    if not isinstance(overrides, dict):
        raise ValueError(f"real_plant must be a dict of RealPlant fields, got {overrides!r}")
    allowed = {f.name for f in fields(RealPlant)}
    bad = sorted(set(overrides) - allowed)
    if bad:
        raise ValueError(f"unknown real_plant key(s) {bad}; accepted: {sorted(allowed)}")
    values = dict(overrides)
    spread = dict(base.spread)
    if "drive" in values:
        drive = values["drive"]
        drive_keys = {f.name for f in fields(DriveParams)} - {"motor", "brake"}
        if not isinstance(drive, dict) or set(drive) - drive_keys:
            raise ValueError(
                f"real_plant.drive must be a dict with keys from {sorted(drive_keys)}, "
                f"got {drive!r}"
            )
        for key, value in drive.items():
            number(f"real_plant.drive.{key}", value, 0.0, 1e3)
            spread.pop(f"drive.{key}", None)
        values["drive"] = replace(base.drive, **{k: float(v) for k, v in drive.items()})
    for key in ("latency", "fix_latency"):
        if key in values:
            values[key] = pair(f"real_plant.{key}", values[key], 0.0, 1.0)
    if "counts_per_rev" in values:
        values["counts_per_rev"] = integer(
            "real_plant.counts_per_rev", values["counts_per_rev"], 16
        )
    for key, (low, high) in _REAL_LIMITS.items():
        if key in values:
            values[key] = number(f"real_plant.{key}", values[key], low, high)
            spread.pop(key, None)
    if "fix_rate" in values:
        values["fix_rate"] = number(
            "real_plant.fix_rate", values["fix_rate"], 0.0, 1e3, open_low=True
        )
    if "localization" in values:
        choice("real_plant.localization", values["localization"], LOCALIZATIONS)
    if "gyro" in values:
        values["gyro"] = flag("real_plant.gyro", values["gyro"])
    if "brakes" in values:
        values["brakes"] = flag(
            "real_plant.brakes (True: the robot's parking brakes; False: none, a zero command "
            "freewheels)",
            values["brakes"],
        )
    if "anti_tip" in values:
        values["anti_tip"] = _anti_tip(base.anti_tip, values["anti_tip"])
    if "spread" in values:
        spread = _spread(spread, values["spread"], values.get("drive", base.drive))
    values["spread"] = spread
    return replace(base, **values)


def _anti_tip(base: AntiTip | None, value: object) -> AntiTip | None:
    """``real_plant.anti_tip``: False/None removes the rollers, True keeps the robot's, a dict
    changes some of their fields."""
    if isinstance(value, np_bool):
        value = bool(value)
    if value is None or value is False:
        return None
    if base is None and (value is True or isinstance(value, dict)):
        raise ValueError(
            "real_plant.anti_tip: this robot has no anti-tip rollers to keep or change; "
            "give none, or use the power wheelchair"
        )
    if value is True:
        return base
    keys = {f.name for f in fields(AntiTip)}
    if not isinstance(value, dict) or set(value) - keys:
        raise ValueError(
            f"real_plant.anti_tip must be true, false or a dict with keys from {sorted(keys)}, "
            f"got {value!r}"
        )
    return replace(
        base,
        **{
            k: number(f"real_plant.anti_tip.{k}", v, 0.0, 1.0, open_low=True)
            for k, v in value.items()
        },
    )


def _spread(spread: dict, value: object, drive: DriveParams) -> dict:
    """``real_plant.spread`` merged into ``spread``: each key a (low, high) range (a number
    fixes it), None drops the key; ``value`` None drops them all."""
    if value is None:
        return {}
    if not isinstance(value, dict) or set(value) - set(SPREAD_KEYS):
        raise ValueError(
            f"real_plant.spread must be a dict with keys from {list(SPREAD_KEYS)}, got {value!r}"
        )
    out = dict(spread)
    for key, rng in value.items():
        if rng is None:
            out.pop(key, None)
            continue
        name = f"real_plant.spread[{key!r}]"
        if key.startswith("drive."):
            low, high = pair(name, rng, 0.0, 1e3)
            field_name = key[len("drive.") :]
            for v in (low, high):  # DriveParams checks each end (e.g. the backlash's bound)
                replace(drive, **{field_name: v})
        else:
            low, high = pair(name, rng, *_REAL_LIMITS[key])
        out[key] = (low, high)
    return out


def _check_real_plant(real: RealPlant, robot: RobotSpec, terrain: tuple) -> None:
    """ValueError if the resolved real plant cannot run a task on ``robot`` over ``terrain``:
    its drivetrain, its anti-tip rollers or its tip test."""
    _check_drive_friction(real, robot)
    if real.anti_tip is not None:
        try:
            real.anti_tip.rest_pitch(robot.params.wheel_radius)
        except ValueError as exc:
            raise ValueError(f"real_plant.anti_tip: {exc}") from None
    _check_tip_angle(real.tip_angle, terrain, robot.real.tip_angle)


def _check_drive_friction(real: RealPlant, robot: RobotSpec) -> None:
    """ValueError if the drivetrain's friction at the robot's top speed (the spread's highest
    draw included) reaches the controllers' torque limit: no command could drive the wheels."""
    drive, spread = real.drive, real.spread
    coulomb = spread.get("drive.coulomb_friction", (drive.coulomb_friction,) * 2)[1]
    viscous = spread.get("drive.viscous_friction", (drive.viscous_friction,) * 2)[1]
    top_speed = robot.envelope.speed[0]
    wheel_speed = top_speed / robot.params.wheel_radius
    friction = coulomb + viscous * wheel_speed
    limit = robot.params.torque_limit
    if friction >= limit:
        default = robot.real.drive
        raise ValueError(
            f"real_plant.drive: coulomb_friction {coulomb:g} N m + viscous_friction {viscous:g} "
            f"N m s/rad (the highest the plant draws) x {wheel_speed:.3g} rad/s (the wheels at "
            f"{robot.name}'s top speed, {top_speed:g} m/s) = {friction:.4g} N m of drivetrain "
            "friction, at or beyond the "
            f"controllers' torque limit of {limit:g} N m: no command could drive the wheels; "
            f"lower them ({robot.name}'s are {default.coulomb_friction:g} N m and "
            f"{default.viscous_friction:g} N m s/rad)"
        )


def _check_tip_angle(angle: float, terrain: tuple, default: float) -> None:
    """ValueError unless the tip test's ``angle`` exceeds the floor's own tilt (its steepest
    terrain ramp, 0 without) by :data:`TIP_MARGIN`; ``default`` is the robot's."""
    ramps = [
        (math.atan(f["rise"] / f["length"]), k)
        for k, f in enumerate(terrain)
        if f["type"] == "ramp"
    ]
    floor, where = max(ramps, default=(0.0, None))
    need = floor + TIP_MARGIN
    if angle > need:
        return
    tilt = "a level floor" if where is None else f"terrain[{where}]'s ramp ({floor:.4g} rad)"
    raise ValueError(
        f"real_plant.tip_angle {angle:g} rad would count the chair's own tilt as a tip: on "
        f"{tilt} it rocks about 2 deg more crossing a door threshold, so episodes would end as "
        f"tipped; give it above {need:.4g} rad (a margin of {TIP_MARGIN:.4g} rad above the "
        f"floor's tilt), in radians (the robot's is {default:.4g}, {math.degrees(default):.3g} "
        "deg)"
    )


def registered_kwargs(env_id: str, **overrides) -> dict:
    """The keyword arguments of ``env_id``: its registered defaults, then ``overrides``."""
    if env_id not in ENV_IDS:
        raise ValueError(
            f"env_id={env_id!r} is not a wheelchair_gym env; choose one of {list(ENV_IDS)}"
        )
    return {**ENV_IDS[env_id], **overrides}


def env_config(env_id: str, **overrides) -> TrackingConfig:
    """The validated config of ``env_id`` with ``overrides`` (what ``gym.make`` builds)."""
    return make_config(**registered_kwargs(env_id, **overrides))


def make_config(**kwargs) -> TrackingConfig:
    """Validate keyword arguments into a :class:`TrackingConfig`."""
    known = {f.name for f in fields(TrackingConfig)}
    unknown = sorted(set(kwargs) - known)
    if unknown:
        raise ValueError(f"unknown keyword argument(s) {unknown}; accepted: {sorted(known)}")
    dict_kwargs = (
        ("push", PushConfig),
        ("payload", Payload),
        ("disturbance", SinusoidalDisturbance),
    )
    for name, cls in dict_kwargs:
        if isinstance(kwargs.get(name), dict):
            allowed = {f.name for f in fields(cls)}
            bad = sorted(set(kwargs[name]) - allowed)
            if bad:
                raise ValueError(f"unknown {name} key(s) {bad}; accepted: {sorted(allowed)}")
    robot_name = kwargs.get("robot", "lab_ddmr")
    if kwargs.get("payload") is not None:
        kwargs["payload"] = _payload(kwargs["payload"], robot_name)
    if kwargs.get("payload_range") is not None:
        kwargs["payload_range"] = _payload_range(kwargs["payload_range"], robot_name)
    if isinstance(kwargs.get("push"), dict):
        kwargs["push"] = PushConfig(**kwargs["push"])
    if isinstance(kwargs.get("disturbance"), dict):
        d = kwargs["disturbance"]
        for key, value in d.items():
            number(f"disturbance.{key}", value, -1e4, 1e4)
        kwargs["disturbance"] = SinusoidalDisturbance(**{k: float(v) for k, v in d.items()})
    cfg = TrackingConfig(**kwargs)
    object.__setattr__(cfg, "randomize", flag("randomize", cfg.randomize))
    choice("robot", cfg.robot, tuple(ROBOTS))
    choice("backend", cfg.backend, BACKENDS)
    choice("trajectory", cfg.trajectory, TRAJECTORY_NAMES)
    choice("action_mode", cfg.action_mode, ACTION_MODES)
    choice("base_controller", cfg.base_controller, CONTROLLER_NAMES)
    if cfg.controller_gains is not None:
        check_gains(cfg.robot, cfg.base_controller, cfg.controller_gains)
    choice("render_mode", cfg.render_mode, (None, *RENDER_MODES))
    if cfg.render_mode == "human" and cfg.backend == "analytic":
        raise ValueError(
            "render_mode='human' opens PyBullet's GUI window; the analytic backend has none: "
            "use render_mode='rgb_array' for its plan view, or backend='pybullet'"
        )
    if not isinstance(cfg.trajectory_kwargs, dict):
        raise ValueError(f"trajectory_kwargs must be a dict, got {cfg.trajectory_kwargs!r}")
    cfg.make_trajectory()  # raises ValueError naming a bad trajectory kwarg
    rate = number("control_rate", cfg.control_rate, 0, 10_000, open_low=True)
    physics = number("physics_rate", cfg.physics_rate, 0, 100_000, open_low=True)
    ratio = physics / rate
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ValueError(
            f"physics_rate ({physics} Hz) must be a whole multiple of control_rate ({rate} Hz); "
            f"e.g. control_rate=100 with physics_rate=1000"
        )
    robot = cfg.robot_spec.params
    prange = cfg.payload_range_resolved
    if prange.max_offset > robot.payload_max_offset:
        raise ValueError(
            f"payload_range.max_offset {prange.max_offset} m is beyond {cfg.robot}'s "
            f"payload_max_offset of {robot.payload_max_offset} m"
        )
    if cfg.payload is not None:
        robot.check_payload(cfg.payload)
    for mass in prange.mass:
        robot.check_payload(prange.payload(mass))
    object.__setattr__(cfg, "floor_friction", pair("floor_friction", cfg.floor_friction, 0.05, 2))
    limit = math.atan(1 / 12)
    for name in ("slope", "cross_slope"):  # radians: a 1:12 ramp is atan(1/12) = 0.0831 rad
        number(f"{name} (rad; 1:12 is atan(1/12) = 0.0831)", getattr(cfg, name), -limit, limit)
    number("rolling_resistance", cfg.rolling_resistance, 0.0, 0.1)
    number("sensor_noise", cfg.sensor_noise, 0.0, 10.0)
    delay = cfg.actuation_delay
    if integer("actuation_delay (control steps)", delay, 0) > 100:
        raise ValueError(f"actuation_delay must be at most 100 control steps, got {delay!r}")
    object.__setattr__(cfg, "actuation_delay", int(delay))
    if cfg.episode_length is not None:
        number("episode_length", cfg.episode_length, 0, 3600, open_low=True)
    if cfg.duration * rate < 2 - 1e-9:
        raise ValueError(
            f"episode_length {cfg.duration!r} s is shorter than two control periods "
            f"({2 / rate:g} s at control_rate {rate:g} Hz); an episode needs at least two steps"
        )
    if cfg.duration * rate > 2_000_000:
        raise ValueError(
            f"episode_length x control_rate = {cfg.duration * rate:.0f} control steps; at most "
            "2,000,000 per episode (lower episode_length or control_rate)"
        )
    number("residual_fraction", cfg.residual_fraction, 0, 1, open_low=True)
    number("velocity_error_weight", cfg.velocity_error_weight, 0.0, 100.0)
    number("torque_rate_weight", cfg.torque_rate_weight, 0.0, 1000.0)
    if cfg.tracking_scale is not None:
        number("tracking_scale (m)", cfg.tracking_scale, 0, 100, open_low=True)
    history = cfg.obs_history
    if integer("obs_history (observations stacked)", history, 1) > MAX_OBS_HISTORY:
        raise ValueError(
            f"obs_history must be at most {MAX_OBS_HISTORY} stacked observations, got "
            f"{history!r}; the latency is at most a few control steps"
        )
    object.__setattr__(cfg, "obs_history", int(history))
    if cfg.max_tracking_error is not None:
        number("max_tracking_error", cfg.max_tracking_error, 0, 100, open_low=True)
    if not isinstance(cfg.push, PushConfig):
        raise ValueError(f"push must be a PushConfig, got {cfg.push!r}")
    number("push.rate", cfg.push.rate, 0.0, 10.0)
    pair("push.force", cfg.push.force, 0.0, 1000.0)
    number("push.duration", cfg.push.duration, 0.0, 5.0, open_low=True)
    if cfg.disturbance is not None:
        if not isinstance(cfg.disturbance, SinusoidalDisturbance):
            raise ValueError(
                f"disturbance must be a dict (force, moment, frequency, phase) or a "
                f"SinusoidalDisturbance, got {cfg.disturbance!r}"
            )
        number("disturbance.frequency", cfg.disturbance.frequency, 0.0, 100.0, open_low=True)
        if cfg.backend != "analytic":
            raise ValueError(
                "disturbance (a generalised force on the model's [v, w] channels) needs "
                "backend='analytic'; on PyBullet use push"
            )
    choice("plant", cfg.plant, PLANTS)
    object.__setattr__(cfg, "allow_infeasible", flag("allow_infeasible", cfg.allow_infeasible))
    if cfg.real_plant and cfg.plant != "real":
        raise ValueError("real_plant overrides need plant='real'")
    real = cfg.real_plant_resolved  # raises ValueError naming a bad override
    if cfg.plant == "real" and real.fix_rate > rate:
        raise ValueError(
            f"real_plant.fix_rate {real.fix_rate} Hz exceeds control_rate {rate} Hz; lower it"
        )
    terrain = check_terrain(cfg.terrain)  # raises ValueError naming the feature and field
    object.__setattr__(cfg, "terrain", terrain)
    if terrain and cfg.backend == "analytic":
        raise ValueError(
            "terrain (bumps, steps, ramps, rough patches) needs backend='pybullet': the "
            "analytic model is a flat floor; use backend='pybullet' or drop terrain"
        )
    check_start_clear(terrain, cfg.make_trajectory().initial_pose(), start_clearance(robot))
    if cfg.plant == "real":
        _check_real_plant(real, cfg.robot_spec, terrain)
    if cfg.backend == "analytic" and (cfg.slope or cfg.cross_slope):
        raise ValueError(
            "slope and cross_slope need backend='pybullet' (the analytic model is flat)"
        )
    return cfg
