"""Two checks a wheelchair engineer runs on a controller before any benchmark table
(docs/baselines.md §1): holding a straight line without a limit cycle, and following a speed
step in velocity mode.

- **Straight line**: the power chair, 75 kg centred user, on a 14 m line at 1 m/s (the real
  plant, nominal draws, dry floor 0.8), the controller as the env's base controller with a zero
  residual. Over the cruise (``t > 4 s`` while the reference holds its cruise speed, so neither
  the stop ramp's braking nor the standstill after it): the true yaw rate's std (rad/s) and the
  delivered wheel torques' std (N m, mean of the two wheels); over the whole run, the
  mechanical energy per km (Wh/km: the wheel power ``|tau phi'|`` integrated, over the distance
  driven; docs/baselines.md §1).
- **Velocity step**: ``action_mode="velocity"``, the action ``[0.3, 0.5]`` from rest (about
  0.5 m/s and 0.75 rad/s after the command filter); the true yaw rate at 1 s and 2 s as a share of
  the commanded one.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from wheelchair_gym.evaluation.rollout import rollout, zero_action

STRAIGHT_LINE = {
    "plant": "real",
    "randomize": False,
    "payload": 75.0,
    "floor_friction": (0.8, 0.8),
    "trajectory": "line",
    "trajectory_kwargs": {"length": 14.0, "speed": 1.0, "ramp_time": 2.0},
    "action_mode": "residual",
}
"""The straight-line scenario (the env id is the power chair's)."""
CRUISE_FROM = 4.0
"""s; the straight line's statistics are taken after the start ramp and its transient."""
CRUISE_SHARE = 0.99
"""The cruise ends where the reference's speed falls below this share of its peak (the stop
ramp begins)."""
STEP_ACTION = (0.3, 0.5)
"""The velocity step's action: a fraction of the chair's envelope speeds."""
WHEELCHAIR = "wheelchair_gym/WheelchairTrack-v0"
LINE_TARGETS = {"yaw_rate_std": 0.02, "torque_std": 5.0, "energy_wh_per_km": 25.0}
"""A chair that holds a line without a limit cycle stays at or below these (docs/baselines.md
§1): rad/s, N m, Wh/km."""
STEP_AT_1S = 0.8
"""A joystick servo reaches this share of the commanded yaw rate at 1 s ..."""
STEP_AT_2S = 0.1
"""... and is within this share of it at 2 s (docs/baselines.md §1)."""


class LineLost(ValueError):
    """The straight line ended (path lost or tipped) before its cruise window: the gains
    cannot hold the line."""


@dataclass(frozen=True)
class StraightLine:
    """The straight line's statistics (module docstring)."""

    yaw_rate_std: float
    torque_std: float
    energy_wh_per_km: float
    rmse_lateral: float

    def shortfall(self) -> float:
        """How far the line misses :data:`LINE_TARGETS`: the sum over the three statistics of
        ``max(value / target - 1, 0)`` (0 when every target is met)."""
        return float(
            sum(max(getattr(self, name) / limit - 1.0, 0.0) for name, limit in LINE_TARGETS.items())
        )


@dataclass(frozen=True)
class VelocityStep:
    """The velocity step's response: the commanded ``[v, w]`` and the true ``v``, ``w`` at every
    control instant ``t``."""

    command: tuple[float, float]
    t: np.ndarray
    v: np.ndarray
    w: np.ndarray

    def _at(self, signal: np.ndarray, time: float) -> float:
        return float(signal[np.argmin(np.abs(self.t - time))])

    @property
    def share_1s(self) -> float:
        """The yaw rate at 1 s over the commanded one."""
        return self._at(self.w, 1.0) / self.command[1]

    @property
    def share_2s(self) -> float:
        """The yaw rate at 2 s over the commanded one."""
        return self._at(self.w, 2.0) / self.command[1]

    def shortfall(self) -> float:
        """How far the step misses its targets: ``max(1 - share_1s / 0.8, 0)`` plus
        ``max(|share_2s - 1| / 0.1 - 1, 0)`` (:data:`STEP_AT_1S`, :data:`STEP_AT_2S`; 0 when
        both are met)."""
        late = abs(self.share_2s - 1.0) / STEP_AT_2S - 1.0
        return float(max(1.0 - self.share_1s / STEP_AT_1S, 0.0) + max(late, 0.0))

    @property
    def settled_error(self) -> float:
        """Mean over ``t >= 1 s`` of ``|v / v_c - 1| + |w / w_c - 1|``: slow, overshooting or
        oscillating responses all score high."""
        late = self.t >= 1.0
        return float(
            np.mean(np.abs(self.v[late] / self.command[0] - 1.0))
            + np.mean(np.abs(self.w[late] / self.command[1] - 1.0))
        )


def straight_line(
    controller: str,
    backend: str = "pybullet",
    real_plant: dict | None = None,
    controller_gains: dict | str | None = None,
    seed: int = 0,
    **scenario,
) -> StraightLine:
    """Run the straight line with ``controller`` (a registered name) and return its statistics;
    ``real_plant`` changes parts of the plant, ``controller_gains`` the controller's gains
    (``"defaults"``: the untuned ones), ``scenario`` env keywords of another line (the user,
    ``trajectory_kwargs``)."""
    env = gym.make(
        WHEELCHAIR,
        backend=backend,
        base_controller=controller,
        real_plant=real_plant or {},
        controller_gains=controller_gains,
        **{**STRAIGHT_LINE, **scenario},
    )
    try:
        keys = ("t", "velocity", "pose", "reference_pose", "wheel_torque", "wheel_speed")
        episode = rollout(env, zero_action(env), seed, keys=keys)
    finally:
        env.close()
    steps = episode.steps
    cruise = (steps["t"] > CRUISE_FROM) & _at_cruise_speed(steps["reference_pose"])
    if not cruise.any():
        raise LineLost(
            f"{controller}: the straight line ended at t = {steps['t'][-1]:.2f} s (the chair "
            f"lost the path or tipped), before its cruise window t > {CRUISE_FROM} s: these "
            "gains cannot hold the line"
        )
    torque = steps["wheel_torque"]
    power = np.abs(torque * steps["wheel_speed"]).sum(axis=1)
    energy_wh = float(np.sum(power) * episode.reset_info["control_dt"] / 3600.0)
    distance = float(np.hypot(*episode.last["pose"][:2]))
    lateral = (steps["pose"][:, 1] - steps["reference_pose"][:, 1])[cruise]
    return StraightLine(
        yaw_rate_std=float(np.std(steps["velocity"][cruise, 1])),
        torque_std=float(np.mean(np.std(torque[cruise], axis=0))),
        energy_wh_per_km=energy_wh / max(distance, 1e-9) * 1000.0,
        rmse_lateral=float(np.sqrt(np.mean(np.square(lateral)))),
    )


def _at_cruise_speed(reference_pose: np.ndarray) -> np.ndarray:
    """Per step: whether the reference moves at :data:`CRUISE_SHARE` of its peak speed or more
    (its distance per step against the largest)."""
    travel = np.hypot(*np.diff(reference_pose[:, :2], axis=0, prepend=reference_pose[:1, :2]).T)
    return travel >= CRUISE_SHARE * travel.max()


def velocity_step(
    controller: str,
    backend: str = "pybullet",
    real_plant: dict | None = None,
    controller_gains: dict | str | None = None,
    seed: int = 0,
    action: tuple[float, float] = STEP_ACTION,
    payload: float | dict = 75.0,
    duration: float = 2.5,
) -> VelocityStep:
    """The velocity step (module docstring) with ``controller`` as the servo: ``action`` held
    from rest for ``duration`` s with ``payload`` seated."""
    env = gym.make(
        WHEELCHAIR,
        backend=backend,
        plant="real",
        randomize=False,
        payload=payload,
        floor_friction=(0.8, 0.8),
        action_mode="velocity",
        base_controller=controller,
        real_plant=real_plant or {},
        controller_gains=controller_gains,
        episode_length=duration,
        allow_infeasible=True,
    )
    held = np.asarray(action, dtype=np.float32)
    try:
        episode = rollout(env, lambda obs: held, seed, keys=("t", "velocity"))
        scale = env.unwrapped.core.vel_scale
    finally:
        env.close()
    command = tuple(float(a * s) for a, s in zip(action, scale, strict=True))
    t, qd = episode.steps["t"], episode.steps["velocity"]
    return VelocityStep(command, t, qd[:, 0], qd[:, 1])
