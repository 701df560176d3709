"""Can the real chair follow the reference at all? (``plant="real"``; docs/equations.md §4, §8)

Before an episode the reference's wheel torques are computed by inverse dynamics on the true
body at each extreme of the payload range (thesis 2.16 with the lateral CoG term, plus rolling
resistance and, on a ramp, the grade force) and compared with what the drive can deliver at the
reference's wheel speeds (the motor's torque-speed limit), with the controllers' torque limit,
and with traction (the drive wheels' load, with the load moved on and off them by accelerating,
braking and the grade, times the lowest floor friction). An infeasible
reference is an error naming the limit, unless the scenario sets ``allow_infeasible``.
"""

from __future__ import annotations

import numpy as np

from wheelchair_gym.dynamics.model import DDMRModel
from wheelchair_gym.dynamics.params import GRAVITY


def check_reference(cfg, table, dt: float) -> None:
    """Raise ValueError when the sampled reference ``table`` (a ReferenceSample at ``k dt``)
    asks more of some payload in ``cfg``'s range than the real drive or the floor gives."""
    params, real = cfg.robot_spec.params, cfg.real_plant_resolved
    qd = np.stack([table.v, table.w], -1)
    qdd = np.stack([table.dv, table.dw], -1)
    mu = cfg.floor_friction[0]
    grade = abs(np.sin(cfg.slope))
    payloads = [cfg.payload] if cfg.payload is not None else cfg.payload_range_resolved.extremes()
    hint = (
        "; slow the reference down (its speed or ramp_time), or set allow_infeasible=True for a "
        "deliberate stress test"
    )
    for payload in payloads:
        body = params.rigid_body(payload)
        model = DDMRModel.from_bodies(body)
        resist = (cfg.rolling_resistance + grade) * body.mass * GRAVITY
        force = model.multiply(qdd) - model.coriolis(qd)
        force[:, 0] += resist * np.sign(np.where(table.v == 0, 1.0, table.v))
        torque = model.wheel_torque(force)
        speed = model.wheel_speeds(qd)
        lowest, highest = real.drive.torque_speed_limit(speed)
        k, wheel = np.unravel_index(
            np.argmax(np.maximum(torque - highest, lowest - torque)), torque.shape
        )
        where = (
            f"at t = {k * dt:.2f} s ({payload.mass:g} kg user, wheel {('right', 'left')[wheel]})"
        )
        if torque[k, wheel] > highest[k, wheel] or torque[k, wheel] < lowest[k, wheel]:
            raise ValueError(
                f"infeasible reference: it needs {torque[k, wheel]:.2f} N m at "
                f"{speed[k, wheel]:.2f} rad/s {where}, beyond the drive's torque-speed limit "
                f"[{lowest[k, wheel]:.2f}, {highest[k, wheel]:.2f}] N m there" + hint
            )
        peak = np.abs(torque).max()
        if peak > params.torque_limit:
            raise ValueError(
                f"infeasible reference: it needs {peak:.2f} N m per wheel, beyond the "
                f"controllers' torque limit of {params.torque_limit} N m" + hint
            )
        load = drive_wheel_load(body, params, table, cfg.slope, cfg.cross_slope)
        traction = mu * load / 2 * params.wheel_radius
        k = int(np.argmax(np.abs(torque).max(axis=1) - traction))
        need = float(np.abs(torque[k]).max())
        if need > traction[k]:
            raise ValueError(
                f"infeasible reference: it needs {need:.2f} N m per wheel at t = {k * dt:.2f} s "
                f"({payload.mass:g} kg user), beyond traction ({mu:g} friction x "
                f"{load[k] / GRAVITY:.0f} kg on the drive wheels, braking and the grade "
                f"included = {traction[k]:.2f} N m)" + hint
            )


def drive_wheel_load(body, params, table, slope: float, cross_slope: float) -> np.ndarray:
    """Normal force on the two drive wheels at each sample of ``table``, N (docs/equations.md
    §8): the static share ``(c - d)/c`` of ``m g`` plus the longitudinal load transfer
    ``m (v' + g_x) h / c`` onto the drive axle (``c`` the casters' distance ahead of it, ``d``
    and ``h`` the CoG's, ``g_x`` gravity's pull backwards along the chassis on the slopes),
    clipped to ``[0, m g]``. Braking moves load onto the casters; a robot without casters keeps
    all of it."""
    weight = body.mass * GRAVITY
    c = params.caster_x
    if not c:
        return np.full(table.v.shape, weight)
    along = np.sin(slope) * np.cos(table.theta) + np.sin(cross_slope) * np.sin(table.theta)
    transfer = body.mass * (table.dv + GRAVITY * along) * body.cog_z / c
    return np.clip(weight * (1.0 - body.cog_x / c) + transfer, 0.0, weight)
