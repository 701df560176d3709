"""Top-down picture of a robot and its reference path (the analytic backend's ``rgb_array``)."""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from wheelchair_gym.trajectories import Trajectory


def plan_view(
    trajectory: Trajectory, pose: np.ndarray, t: float, size: tuple[int, int] = (320, 240)
) -> np.ndarray:
    """RGB image (H, W, 3) uint8: the reference path, the reference point at ``t`` and the
    robot at ``pose = (x, y, theta)`` as an arrow."""
    width, height = size
    # An Agg canvas of its own: no pyplot, so the user's matplotlib backend is left alone.
    fig = Figure(figsize=(width / 80, height / 80), dpi=80)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    ref = trajectory.sample(np.linspace(0.0, trajectory.duration, 400))
    ax.plot(ref.x, ref.y, "k--", lw=1)
    now = trajectory.sample(t)
    ax.plot(now.x, now.y, "o", color="tab:green", ms=5)
    x, y, th = pose
    span = max(np.ptp(ref.x), np.ptp(ref.y), 0.5)
    ax.arrow(
        x,
        y,
        0.08 * span * np.cos(th),
        0.08 * span * np.sin(th),
        width=0.015 * span,
        color="tab:red",
    )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_axis_off()
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
