"""What one evaluated episode leaves behind: the recorded signals and the metrics of them.

The recorder (:func:`wheelchair_gym.evaluation.runner.run_episode`) fills an
:class:`EpisodeRecord` from the env's ``info`` at every control step; the metrics are computed
from it alone, so a saved record can be re-scored or re-plotted later.
"""

from __future__ import annotations

import json
import math
import zipfile
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from wheelchair_gym.io import save_atomic

SIGNALS = ("t", "pose", "reference_pose", "velocity", "command", "torque", "wheel_speed", "margin")


@dataclass(frozen=True, eq=False)
class EpisodeRecord:
    """Signals of one episode, one row per control step (after the step).

    :param t: (T,) time since the episode start, s.
    :param pose: (T, 3) measured ``[x, y, theta]`` of the axle midpoint.
    :param reference_pose: (T, 3) the trajectory's ``[x, y, theta]`` at the same time.
    :param velocity: (T, 2) true ``[v, w]``.
    :param command: (T, 2) the ``[v, w]`` the inner loop tracked (its reference).
    :param torque: (T, 2) applied wheel torques ``[tau_r, tau_l]``, N m.
    :param wheel_speed: (T, 2) drive-wheel speeds ``[right, left]``, rad/s.
    :param margin: (T,) force-angle stability margin, N rad.
    :param terminated: the episode ended early (tip-over or lost path).
    :param tipped: it ended because the robot tipped.
    :param torque_limit: N m, the robot's limit (for normalised metrics).
    :param max_tracking_error: m, the env's path-loss distance.
    :param wheel_radius: m, the robot's drive-wheel radius (for the wheel slip; nan in records
        written before it was stored).
    :param half_track: m, its half track (likewise).
    """

    controller: str
    scenario: str
    seed: int
    t: np.ndarray
    pose: np.ndarray
    reference_pose: np.ndarray
    velocity: np.ndarray
    command: np.ndarray
    torque: np.ndarray
    wheel_speed: np.ndarray
    margin: np.ndarray
    terminated: bool
    tipped: bool
    torque_limit: float
    max_tracking_error: float
    wheel_radius: float = math.nan
    half_track: float = math.nan

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0]) if self.t.size > 1 else float(self.t[0])

    @property
    def velocity_error(self) -> np.ndarray:
        """(T, 2) ``velocity - command``."""
        return self.velocity - self.command

    @property
    def position_error(self) -> np.ndarray:
        """(T,) distance to the reference point, m."""
        d = self.pose[:, :2] - self.reference_pose[:, :2]
        return np.hypot(d[:, 0], d[:, 1])

    def save(self, path: Path) -> Path:
        """Write to ``path`` (.npz), atomically."""
        meta = json.dumps(
            {f.name: getattr(self, f.name) for f in fields(self) if f.name not in SIGNALS},
        )
        signals = {s: getattr(self, s) for s in SIGNALS}
        return save_atomic(Path(path), lambda tmp: np.savez_compressed(tmp, meta=meta, **signals))

    @classmethod
    def load(cls, path: Path) -> EpisodeRecord:
        try:
            with np.load(path) as data:
                meta = json.loads(str(data["meta"]))
                signals = {s: data[s] for s in SIGNALS}
        except (OSError, ValueError, KeyError, zipfile.BadZipFile) as exc:
            raise ValueError(
                f"{path} is not a readable episode record ({exc}); delete it and run again"
            ) from None
        return cls(**meta, **signals)


@dataclass(frozen=True)
class EpisodeResult:
    """The scored outcome of one (controller, scenario, seed): the rows of ``report.json``."""

    controller: str
    scenario: str
    seed: int
    metrics: dict[str, float]

    def to_dict(self) -> dict:
        return {
            "controller": self.controller,
            "scenario": self.scenario,
            "seed": self.seed,
            "metrics": dict(self.metrics),
        }

    @classmethod
    def from_dict(cls, row: dict) -> EpisodeResult:
        try:
            return cls(
                str(row["controller"]),
                str(row["scenario"]),
                int(row["seed"]),
                {str(k): float(v) for k, v in row["metrics"].items()},
            )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise ValueError(
                f"a result row needs controller, scenario, seed and a metrics mapping ({exc}); "
                f"got {row!r}"
            ) from None
