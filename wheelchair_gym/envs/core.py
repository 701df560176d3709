"""The tracking task for n robots at once: the control loop as one pipeline of stages
(docs/architecture.md §1), what an agent sees, what its action does, its reward.

Used by the single env (n = 1, either backend) and the analytic vector env (n = num_envs), so
both compute observations, rewards and episode ends with the same code.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np

from wheelchair_gym.arrays import columns
from wheelchair_gym.control.factory import make_controller, switching_gains
from wheelchair_gym.control.kinematic import _wrap
from wheelchair_gym.control.tuned import resolve_gains, split_gains
from wheelchair_gym.dynamics.params import Payload
from wheelchair_gym.envs.assembly import PlantParts, assemble
from wheelchair_gym.envs.backends import Backend
from wheelchair_gym.envs.config import TrackingConfig
from wheelchair_gym.envs.stages import ActionMixer, OuterLoop, Pushes, Reference, Reward
from wheelchair_gym.plant.stage import PlantState, StateEstimate

PREVIEW_TIMES = (0.5, 1.0, 1.5)
"""Seconds ahead of the reference points in the observation's path preview."""
OBS_NAMES: tuple[str, ...] = (
    "e_x", "e_y", "sin_e_theta", "cos_e_theta",  # pose error in the robot frame
    "v", "w", "e_v", "e_w",  # measured velocities, error to the outer loop's command
    "v_ref", "w_ref", "dv_ref", "dw_ref",  # the trajectory's velocities and accelerations
    "preview_x1", "preview_y1", "preview_x2", "preview_y2", "preview_x3", "preview_y3",
    "last_action_r", "last_action_l",
)  # fmt: skip
OBS_LIMIT = 100.0
"""Every observation is clipped to +-OBS_LIMIT (in its scaled units it is O(1) while tracking;
the episode ends long before a component reaches the limit)."""
ENVELOPE_MARGIN = 1.5
"""The switching gains are sized for the reference's envelope times this margin."""


@dataclass(frozen=True)
class StepResult:
    obs: np.ndarray
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    info: dict[str, np.ndarray]


def checked_action(action: object, n: int) -> np.ndarray:
    """``action`` as a finite (n, 2) float array clipped to [-1, 1]."""
    action = np.asarray(action, dtype=float)
    if action.shape != (n, 2):
        raise ValueError(f"actions must have shape ({n}, 2), got shape {action.shape}")
    clipped = np.empty((n, 2))
    if not _clip_finite(np.ascontiguousarray(action), clipped):
        raise ValueError(
            f"action must be finite, got {action.tolist()}; the policy produced NaN or inf "
            "(check its inputs and for exploding weights)"
        )
    return clipped


@numba.njit(cache=True)
def _episode_ends(ref_x, ref_y, pose, tipped, step_count, max_error, episode_steps):
    """Every robot's distance to the reference point, and whether its episode ends: lost (the
    distance beyond ``max_error``) or tipped (terminated), or out of time (truncated). Returns
    ``(pos_err, path_lost, terminated, truncated)``, (n,) each."""
    n = pose.shape[0]
    pos_err, path_lost = np.empty(n), np.empty(n, dtype=np.bool_)
    terminated, truncated = np.empty(n, dtype=np.bool_), np.empty(n, dtype=np.bool_)
    for row in range(pose.shape[0]):
        pos_err[row] = math.hypot(ref_x[row] - pose[row, 0], ref_y[row] - pose[row, 1])
        path_lost[row] = pos_err[row] > max_error
        terminated[row] = tipped[row] or path_lost[row]
        truncated[row] = step_count[row] >= episode_steps and not terminated[row]
    return pos_err, path_lost, terminated, truncated


@numba.njit(cache=True)
def _clip_finite(action, out):
    """``action`` clipped to [-1, 1] into ``out``; False if an entry is not finite."""
    for row in range(action.shape[0]):
        for c in range(action.shape[1]):
            a = action[row, c]
            if not math.isfinite(a):
                return False
            out[row, c] = min(max(a, -1.0), 1.0)
    return True


class TrackingCore:
    """The control loop of n robots: reference -> outer loop -> base controller (2TSM unless
    ``base_controller`` says otherwise) -> action mixing -> actuator -> pushes -> backend
    physics -> sensing (the state estimate) -> tip test, observation and reward.

    The actuator, the sensing, the tip test and each episode's plant draw come from
    ``assembly(cfg, reference, n)`` (:func:`~wheelchair_gym.envs.assembly.assemble` unless
    given): the ideal plant's, or with ``plant="real"`` the real chair's (docs/architecture.md
    §1), whose motor drive runs inside the backend."""

    def __init__(
        self,
        cfg: TrackingConfig,
        backend: Backend,
        assembly: Callable[[TrackingConfig, Reference, int], PlantParts] = assemble,
    ) -> None:
        self.cfg, self.backend, self.n = cfg, backend, backend.n
        task, policy, plant = cfg.task, cfg.policy, cfg.plant
        spec, n = task.robot_spec, backend.n
        self.dt = task.control_dt
        self.episode_steps = int(round(task.episode_length / self.dt))
        self.preview_steps = np.rint(np.array(PREVIEW_TIMES) / self.dt).astype(np.int64)
        self.reference = Reference(
            task.make_trajectory(), self.dt, self.episode_steps + int(self.preview_steps[-1])
        )
        self.payload_range = plant.payload_range
        self.torque_limit = spec.params.torque_limit
        self.max_error = task.max_tracking_error
        self.vel_scale = np.array(spec.envelope.speed)
        self.acc_scale = np.array(spec.envelope.accel)
        self.position_scale = spec.position_scale
        self._frame_constants = FrameConstants(
            tab_x=self.reference.table.x,
            tab_y=self.reference.table.y,
            preview=self.preview_steps,
            position_scale=self.position_scale,
            vel_scale=self.vel_scale,
            acc_scale=self.acc_scale,
            preview_scale=self.vel_scale[0] * np.array(PREVIEW_TIMES),
            residual=policy.action_mode == "residual",
            limit=OBS_LIMIT,
        )

        gains = resolve_gains(
            task.robot, plant.plant, policy.base_controller, policy.controller_gains
        )
        outer_gains, inner_gains = split_gains(gains)
        self.outer = OuterLoop(n, policy.action_mode, self.vel_scale, self.dt, outer_gains)
        push = cfg.disturbances.push
        self.pushes = Pushes(n, push.rate, push.force, push.duration, self.dt)
        self.base = make_controller(
            policy.base_controller,
            spec,
            self.dt,
            gains=self._gains(),
            payload_range=self.payload_range,
            **inner_gains,
        )
        self.base.reset(n)
        self.mixer = ActionMixer(policy.action_mode, self.torque_limit, policy.residual_fraction)
        parts = assembly(cfg, self.reference, n)
        self.actuator, self.sensing, self.tip_test = parts.actuator, parts.sensing, parts.tip_test
        self.plant_draw = parts.draw
        self.estimate = StateEstimate(n)
        self.reward = Reward(
            n,
            cfg.reward.tracking_scale,
            self.torque_limit,
            cfg.reward.torque_rate_weight,
            cfg.reward.velocity_error_weight,
        )
        # the pipeline's stages in the order of a control step: their resets run in this order,
        # which fixes the order of the per-episode draws from the env's one generator
        self.stages = (
            self.reference,
            self.outer,
            self.mixer,
            self.actuator,
            self.pushes,
            self.sensing,
            self.tip_test,
            self.reward,
        )

        self.step_count = np.zeros(n, dtype=np.int64)
        self.t = self.step_count * self.dt
        """Time since each robot's episode start, s (follows ``step_count``)."""
        self.last_action = np.zeros((n, 2))
        self.base_torque = np.zeros((n, 2))
        self.payload = np.zeros((n, 3))
        self.truth: PlantState | None = None  # read at every reset and step
        self.ref_now = self.reference.at(self.step_count)  # the reference at the current instant
        frame = len(OBS_NAMES) + (2 if policy.action_mode == "residual" else 0)
        self.frames = np.zeros((n, policy.obs_history, frame), dtype=np.float32)
        self.obs_size = frame * policy.obs_history

    def _gains(self):
        """Switching gains over the payload range, the reference's envelope and the bounded
        disturbances (pushes, the sinusoidal disturbance); docs/equations.md §6."""
        spec = self.cfg.task.robot_spec
        lever = spec.params.payload_origin_x + self.payload_range.max_offset
        sinusoid = self.cfg.disturbances.disturbance
        disturbances = [d for d in (self.pushes.bound(lever), sinusoid) if d is not None]
        return switching_gains(
            spec,
            self.reference.envelope(ENVELOPE_MARGIN),
            self.payload_range,
            disturbances,
        )

    def task_info(self) -> dict[str, float]:
        """What a policy or evaluator may need of the task (constant over the env's life)."""
        peak_v, peak_w = self.reference.peak
        return {
            "torque_limit": float(self.torque_limit),
            "control_dt": float(self.dt),
            "max_tracking_error": float(self.max_error),
            "reference_peak_v": float(peak_v),
            "reference_peak_w": float(peak_w),
            "wheel_radius": float(self.cfg.task.robot_spec.params.wheel_radius),
            "half_track": float(self.cfg.task.robot_spec.params.half_track),
        }

    # ---------------------------------------------------------------------------- episodes

    def sample_payload(self, rng: np.random.Generator) -> Payload:
        """Fixed payload, or a draw from the range (absolute values, uniform mass, CoG uniform
        over the disc of radius max_offset), or the nominal one when randomize is off."""
        if self.cfg.plant.payload is not None:
            return self.cfg.plant.payload
        pr = self.payload_range
        if not self.cfg.plant.randomize:
            return pr.nominal
        mass = rng.uniform(*pr.mass)
        r = pr.max_offset * np.sqrt(rng.uniform())
        a = rng.uniform(0, 2 * np.pi)
        return pr.payload(mass, r * np.cos(a), r * np.sin(a))

    def reset_rows(self, rows: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Start new episodes for robots ``rows``; returns their observations."""
        rows = np.asarray(rows, dtype=int)
        payloads = [self.sample_payload(rng) for _ in rows]
        friction = rng.uniform(*self.cfg.floor.floor_friction, size=len(rows))
        plants = self.plant_draw.draw(rows, rng)
        self.backend.reset_rows(
            rows, payloads, friction, self.reference.trajectory.initial_pose(), plants
        )
        mask = np.zeros(self.n, dtype=bool)
        mask[rows] = True
        self.base.reset_where(mask)
        for stage in self.stages:
            stage.reset(rows, rng)
        self.step_count[rows] = 0
        self.t = self.step_count * self.dt
        self.last_action[rows] = 0.0
        self.base_torque[rows] = 0.0
        self.payload[rows] = [(p.mass, p.offset_x, p.offset_y) for p in payloads]
        self.truth = truth = self.backend.true_state()
        self.estimate.update(rows, *self.sensing.start(rows, truth, rng))
        self._track()
        self.frames[rows] = self.frame()[rows, None]  # the history starts filled with the first
        return self.observe()[rows]

    # ---------------------------------------------------------------------------- stepping

    def _track(self) -> None:
        """Run the outer loop on the estimate at the new control instant (the command for the
        next period)."""
        self.ref_now = self.reference.at(self.step_count)
        self.outer.track(self.estimate.pose, self.estimate.qd, self.ref_now)

    def step(self, action: np.ndarray, rng: np.random.Generator) -> StepResult:
        """Advance every robot by one control period under ``action`` (n, 2) in [-1, 1]."""
        action = checked_action(action, self.n)
        cmd = self.outer.command(action)
        base = self.base(self.estimate.qd, cmd.qd, cmd.qdd)
        torque = self.mixer.step(action, base)
        applied = self.actuator.step(torque)
        push = self.pushes.step(rng)
        self.backend.step(applied, push, self.t)
        self.step_count += 1
        self.t = self.step_count * self.dt
        self.truth = truth = self.backend.true_state()
        self.estimate.update(slice(None), *self.sensing.step(truth, self.t, rng))
        self._track()
        self.base_torque = base
        self.last_action = action  # the observation carries the action just taken
        self.frames[:, :-1] = self.frames[:, 1:]  # in place; nothing to shift with one frame
        self.frames[:, -1] = self.frame()
        obs = self.observe()
        ref = self.ref_now
        tipped = self.tip_test.step(truth)
        pos_err, path_lost, terminated, truncated = _episode_ends(
            ref.x, ref.y, truth.pose, tipped, self.step_count, self.max_error, self.episode_steps
        )
        vel_err = truth.qd - cmd.qd
        reward, terms = self.reward.step(pos_err, applied, vel_err)
        reason = np.full(self.n, None, dtype=object)
        reason[path_lost] = "path_lost"
        reason[tipped] = "tipped"
        info = {
            **self.state_info(),
            "pos_error": pos_err,
            "command": cmd.qd,
            "vel_error": vel_err,
            "torque": applied,
            "base_torque": base,
            "stability_margin": truth.margin,
            "tipped": tipped,
            "termination_reason": reason,
            "payload_mass": self.payload[:, 0].copy(),
            "payload_offset_x": self.payload[:, 1].copy(),
            "payload_offset_y": self.payload[:, 2].copy(),
            **terms,
            **self.plant_draw.step_info(truth),
            **self.sensing.step_info(),
        }
        return StepResult(obs, reward, terminated, truncated, info)

    def plant_info(self) -> dict[str, np.ndarray]:
        """The plant's per-episode draws (``plant_drive_backlash``, ``plant_caster_friction``,
        ...; empty on the ideal plant or without a spread)."""
        return self.plant_draw.info()

    def state_info(self) -> dict[str, np.ndarray]:
        """The true state now (what the metrics are scored against) and the reference."""
        ref, truth = self.ref_now, self.truth
        return {
            "t": self.t,
            "pose": truth.pose,
            "reference_pose": columns(ref.x, ref.y, ref.theta),
            "velocity": truth.qd,
            "wheel_speed": truth.wheel_speeds,
        }

    # ---------------------------------------------------------------------------- observing

    def observe(self) -> np.ndarray:
        """The float32 observation of every robot: its last ``obs_history`` frames, oldest
        first (docs/architecture.md §4)."""
        return self.frames.reshape(self.n, -1).copy()

    def frame(self) -> np.ndarray:
        """The float32 observation frame of every robot (names in :data:`OBS_NAMES`) from the
        state estimate at the current control instant, one compiled loop (:func:`_observe`)."""
        now, est, constants = self.ref_now, self.estimate, self._frame_constants
        ref = now.x, now.y, now.theta, now.v, now.w, now.dv, now.dw
        cmd = np.asarray(self.outer.current, dtype=float)
        base = self.base_torque / self.torque_limit if constants.residual else self.base_torque
        out = np.empty((self.n, self.frames.shape[2]), dtype=np.float32)
        _observe(
            est.pose, est.qd, cmd, ref, self.step_count, self.last_action, base, constants, out
        )
        return out


class FrameConstants(NamedTuple):
    """What :func:`_observe` reads that is constant over the env's life (a kernel's inputs as
    a NamedTuple, docs/architecture.md §2; the observation of §4)."""

    tab_x: np.ndarray
    """m, the reference's x at every control step of an episode and the preview beyond."""
    tab_y: np.ndarray
    """m, its y."""
    preview: np.ndarray
    """int, the preview points' steps ahead (:data:`PREVIEW_TIMES`)."""
    position_scale: float
    """m, the unit of the pose error."""
    vel_scale: np.ndarray
    """(m/s, rad/s), the units of the velocities."""
    acc_scale: np.ndarray
    """(m/s^2, rad/s^2), the units of the accelerations."""
    preview_scale: np.ndarray
    """m, the unit of each preview point: the distance at top speed in its time ahead."""
    residual: bool
    """Whether the frame ends with the base torque (``action_mode="residual"``)."""
    limit: float
    """Every value is clipped to +-``limit`` (:data:`OBS_LIMIT`)."""


@numba.njit(cache=True)
def _observe(pose, qd, cmd, ref, step, last_action, base, constants, out):
    """The observation of every robot into ``out`` (n, obs_size) float32, in the order of
    :data:`OBS_NAMES` (plus the scaled base torque ``base`` in residual mode): the reference
    ``ref`` (the fields of the :class:`~wheelchair_gym.trajectories.ReferenceSample` now, x, y,
    theta, v, w, dv, dw) and its preview points ``constants.preview`` steps ahead (the table's
    end past it) in the robot frame, the heading error, velocities and errors, each scaled and
    clipped to +-``constants.limit`` (:class:`FrameConstants`)."""
    rx, ry, rth, rv, rw, rdv, rdw = ref
    tab_x, tab_y, preview = constants.tab_x, constants.tab_y, constants.preview
    position_scale, vel_scale = constants.position_scale, constants.vel_scale
    acc_scale, preview_scale = constants.acc_scale, constants.preview_scale
    residual, limit = constants.residual, constants.limit
    last = tab_x.size - 1
    for row in range(out.shape[0]):
        x, y, th = pose[row, 0], pose[row, 1], pose[row, 2]
        c, s = math.cos(th), math.sin(th)
        dx, dy = rx[row] - x, ry[row] - y
        eth = _wrap(rth[row] - th)
        v, w = qd[row, 0], qd[row, 1]
        values = [
            (c * dx + s * dy) / position_scale,
            (-s * dx + c * dy) / position_scale,
            math.sin(eth),
            math.cos(eth),
            v / vel_scale[0],
            w / vel_scale[1],
            (v - cmd[row, 0]) / vel_scale[0],
            (w - cmd[row, 1]) / vel_scale[1],
            rv[row] / vel_scale[0],
            rw[row] / vel_scale[1],
            rdv[row] / acc_scale[0],
            rdw[row] / acc_scale[1],
        ]
        for k in range(preview.size):
            ahead = min(step[row] + preview[k], last)
            dx, dy = tab_x[ahead] - x, tab_y[ahead] - y
            values.append((c * dx + s * dy) / preview_scale[k])
            values.append((-s * dx + c * dy) / preview_scale[k])
        values.append(last_action[row, 0])
        values.append(last_action[row, 1])
        if residual:
            values.append(base[row, 0])
            values.append(base[row, 1])
        for col in range(len(values)):
            value = values[col]
            out[row, col] = -limit if value < -limit else (limit if value > limit else value)
