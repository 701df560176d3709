"""Tracking, chattering, energy and safety metrics (formulas in README, "Evaluation").
Names and SI units are public API.

Signals are sampled at times ``t`` (T,) along axis 0; any trailing axes (robots, channels) are
kept by the elementary functions, so each returns one value per trailing index.
:func:`episode_metrics` scores one :class:`~wheelchair_gym.evaluation.records.EpisodeRecord`.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from wheelchair_gym.evaluation.records import SIGNALS, EpisodeRecord

METRIC_NAMES = (
    "iae_v",
    "iae_w",
    "sse_v",
    "sse_w",
    "rmse_pos",
    "max_pos_err",
    "tv_torque",
    "hf_torque_ratio",
    "smoothness_sm",
    "energy_j",
    "peak_torque",
    "min_stability_margin",
    "slip_ratio",
    "tipped",
    "path_lost",
    "success",
)
"""Every metric :func:`episode_metrics` returns, in report order."""
HIGHER_IS_BETTER = frozenset({"min_stability_margin", "success"})
LOWER_IS_BETTER = frozenset(METRIC_NAMES) - HIGHER_IS_BETTER
RATE_METRICS = frozenset({"success", "tipped", "path_lost"})
"""0/1 per episode: summarised by their mean (a rate) besides the interquartile mean."""
SIGNED_METRICS = frozenset({"sse_v", "sse_w"})
"""Compared by magnitude (:func:`gate_value`)."""
HF_CUTOFF_HZ = 5.0
"""``hf_torque_ratio`` cutoff: the wheelchair's tracking bandwidth is below 2 Hz, so torque power
above 5 Hz is chattering, not tracking."""
SUCCESS_POS_TOL_M = 0.10
SUCCESS_WINDOW_S = 2.0


def _check(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or x.shape[:1] != t.shape or t.size < 2:
        raise ValueError(
            f"need t of shape (T,) with T >= 2 and x of shape (T, ...); got {t.shape} and {x.shape}"
        )
    return t, x


def iae(t: np.ndarray, error: np.ndarray) -> np.ndarray:
    """Integral of absolute error, ``int |e(t)| dt`` (trapezoid rule); ``iae_v`` in m, ``iae_w``
    in rad."""
    t, error = _check(t, error)
    return np.trapezoid(np.abs(error), t, axis=0)


def steady_state_error(t: np.ndarray, error: np.ndarray, window: float = 1.0) -> np.ndarray:
    """Mean signed error over the final ``window`` seconds (``sse_v`` m/s, ``sse_w`` rad/s)."""
    t, error = _check(t, error)
    return error[t >= t[-1] - window].mean(axis=0)


def torque_total_variation(t: np.ndarray, torque: np.ndarray) -> np.ndarray:
    """``tv_torque``: total variation of the wheel torques per second, N m/s,
    ``sum_k sum_wheels |tau_{k+1} - tau_k| / (t_end - t_0)``; the last axis holds the wheels."""
    t, torque = _check(t, torque)
    return np.abs(np.diff(torque, axis=0)).sum(axis=(0, -1)) / (t[-1] - t[0])


def rmse(error: np.ndarray) -> float:
    """``rmse_pos``: root mean square of the position error over the control steps, m."""
    error = np.asarray(error, dtype=float)
    return float(np.sqrt(np.mean(error**2)))


def high_frequency_ratio(dt: float, signal: np.ndarray, cutoff: float = HF_CUTOFF_HZ) -> float:
    """``hf_torque_ratio``: share of the signal's power above ``cutoff`` Hz, in [0, 1].

    Power from the one-sided periodogram of each channel with its mean removed,
    ``P_k = |X_k|^2`` with ``X = rfft(x - mean(x))``; the ratio is
    ``sum_{f_k > cutoff} P_k / sum_k P_k`` summed over channels (0 for a constant signal).
    """
    x = np.asarray(signal, dtype=float)
    x = x.reshape(x.shape[0], -1)
    power = np.abs(np.fft.rfft(x - x.mean(axis=0), axis=0)) ** 2
    freqs = np.fft.rfftfreq(x.shape[0], dt)
    total = power.sum()
    return float(power[freqs > cutoff].sum() / total) if total > 0 else 0.0


def caps_smoothness(dt: float, signal: np.ndarray, scale: float = 1.0) -> float:
    """``smoothness_sm``: the spectral smoothness of Mysore et al. (2021, CAPS), lower is smoother.

    ``Sm = 2 / (n f_s) sum_i M_i f_i`` over the ``n`` one-sided frequency bins ``f_i`` of the
    signal divided by ``scale`` (the torque limit, so Sm is dimensionless), with amplitudes
    ``M_i = 2 |X_i| / N`` (``X = rfft``, ``N`` samples); the mean over channels.
    """
    x = np.asarray(signal, dtype=float) / scale
    x = x.reshape(x.shape[0], -1)
    n_samples = x.shape[0]
    amplitude = 2.0 * np.abs(np.fft.rfft(x, axis=0)) / n_samples
    freqs = np.fft.rfftfreq(n_samples, dt)
    fs = 1.0 / dt
    return float(np.mean(2.0 / (freqs.size * fs) * (amplitude * freqs[:, None]).sum(axis=0)))


def mechanical_energy(t: np.ndarray, torque: np.ndarray, wheel_speed: np.ndarray) -> float:
    """``energy_j``: mechanical work the drive motors deliver, J,
    ``int sum_wheels |tau_i omega_i| dt`` (trapezoid rule; braking counted as spent, no
    regeneration)."""
    t, torque = _check(t, torque)
    return float(np.trapezoid(np.abs(torque * wheel_speed).sum(axis=1), t))


SLIP_THRESHOLD = 0.1
"""A drive wheel slips when its longitudinal slip exceeds 10 % (``slip_ratio``)."""
SLIP_MIN_SPEED = 0.05
"""m/s; the slip's denominator never falls below this (standstill is no slip)."""


def slip_ratio(record: EpisodeRecord) -> float:
    """``slip_ratio``: the share of control steps in which a drive wheel slips, i.e. its
    longitudinal slip ``(R phi' - u) / max(|R phi'|, |u|, 0.05 m/s)`` exceeds
    :data:`SLIP_THRESHOLD` in magnitude, ``u = v +- w L`` the ground speed of its contact along
    the heading from the true body velocities. 0 on the analytic plant (no slip in the model);
    nan for a record without the robot's geometry (recorded before it was stored)."""
    R, L = record.wheel_radius, record.half_track
    if not (math.isfinite(R) and math.isfinite(L)):
        return math.nan
    v, w = record.velocity[:, 0], record.velocity[:, 1]
    ground = np.stack([v + w * L, v - w * L], -1)
    rolled = R * record.wheel_speed
    scale = np.maximum(np.maximum(np.abs(rolled), np.abs(ground)), SLIP_MIN_SPEED)
    slipping = (np.abs(rolled - ground) / scale > SLIP_THRESHOLD).any(axis=1)
    return float(slipping.mean())


def episode_metrics(record: EpisodeRecord) -> dict[str, float]:
    """Every metric of :data:`METRIC_NAMES` for one recorded episode.

    An episode that ended at its first control step has one sample; it is scored as that
    sample held from the episode's start (so its integrals cover one control period).
    ``success`` is 1 when the episode ran to its time limit (no tip-over, path never lost) and
    the position error over its last :data:`SUCCESS_WINDOW_S` seconds stayed below
    :data:`SUCCESS_POS_TOL_M`; else 0. ``tipped`` is 1 when it ended by tipping over,
    ``path_lost`` when it ended by losing the path (the two ``termination_reason`` values).
    """
    if record.t.size == 1:  # ended at its first step: its one sample held from the start
        record = replace(
            record,
            **{s: np.concatenate([np.zeros(1), record.t]) if s == "t" else
               np.repeat(getattr(record, s), 2, axis=0) for s in SIGNALS},
        )  # fmt: skip
    t = record.t
    err = record.velocity_error
    pos = record.position_error
    final = t >= t[-1] - SUCCESS_WINDOW_S
    success = (not record.terminated) and bool(np.all(pos[final] < SUCCESS_POS_TOL_M))
    values = {
        "iae_v": float(iae(t, err[:, 0])),
        "iae_w": float(iae(t, err[:, 1])),
        "sse_v": float(steady_state_error(t, err[:, 0])),
        "sse_w": float(steady_state_error(t, err[:, 1])),
        "rmse_pos": rmse(pos),
        "max_pos_err": float(pos.max()),
        "tv_torque": float(torque_total_variation(t, record.torque)),
        "hf_torque_ratio": high_frequency_ratio(record.dt, record.torque),
        "smoothness_sm": caps_smoothness(record.dt, record.torque, record.torque_limit),
        "energy_j": mechanical_energy(t, record.torque, record.wheel_speed),
        "peak_torque": float(np.abs(record.torque).max()),
        "min_stability_margin": float(record.margin.min()),
        "slip_ratio": slip_ratio(record),
        "tipped": float(record.tipped),
        "path_lost": float(record.terminated and not record.tipped),
        "success": float(success),
    }
    return {name: values[name] for name in METRIC_NAMES}


def gate_value(metric: str, value: float) -> float:
    """The value compared across controllers and against baselines: ``|value|`` for the signed
    steady-state errors (a smaller magnitude is better), else the value itself."""
    return abs(value) if metric in SIGNED_METRICS else value
