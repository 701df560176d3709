"""Sim-to-sim agreement: the same closed loop on the PyBullet and the analytic backend.

Each built-in controller drives the registered env as its base controller (``residual`` mode,
zero action), with randomisation off (nominal payload, mid friction), on both backends. The gap
between the two velocity responses comes from what the analytic model leaves out: tyre contact
(the wheels can creep and the contact patch moves), the casters' swivel and rolling inertia,
rolling resistance from the actual normal forces, and PyBullet's constraint solver; on the real
plant also the casters' swivel friction and scrub, which the analytic model carries as a lumped
equivalent.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from wheelchair_gym.control.factory import CONTROLLER_NAMES
from wheelchair_gym.evaluation.metrics import iae
from wheelchair_gym.evaluation.rollout import rollout, zero_action

AGREEMENT_TOLERANCE = {"v": 0.01, "w": 0.02}
"""Stated tolerance on the ideal plant: over a whole episode, the two backends' velocities under
the thesis' 2TSM (``2tsm-thesis``) differ by at most 1 % of the peak reference speed in v and
2 % of the peak reference yaw rate in w."""
REAL_PLANT_IAE_RATIO = (0.75, 1.35)
"""Stated tolerance on ``plant="real"`` (every stage on, the casters lumped into the analytic
model, docs/equations.md §12): over a whole episode, each channel's IAE of the thesis' 2TSM
(``2tsm-thesis``, whose gains no re-tune moves) on PyBullet is within this factor of the
analytic backend's (measured 0.87 / 0.84 on the chair with the nominal plant; README, "Results:
PyBullet against the analytic model"). A tuned controller's ratio depends on its gains (the
tuned 2TSM's v ratio is 0.71: the two backends meet the drive's latency differently in its
speed loop). Instantaneous gaps are not bounded: encoder quantisation makes them a count of yaw
rate wide while the integrals agree."""


def record_velocities(env_id: str, backend: str, controller: str, **kwargs) -> dict:
    """One seeded episode with ``controller`` as the base controller and a zero residual."""
    env = gym.make(
        env_id,
        backend=backend,
        action_mode="residual",
        base_controller=controller,
        randomize=False,
        **kwargs,
    )
    try:
        episode = rollout(env, zero_action(env), seed=0, keys=("t", "velocity", "vel_error"))
    finally:
        env.close()
    info = episode.reset_info
    return {
        "t": episode.steps["t"],
        "velocity": episode.steps["velocity"],
        "error": episode.steps["vel_error"],
        "peak": np.array([info["reference_peak_v"], info["reference_peak_w"]]),
    }


def compare_backends(
    env_id: str = "wheelchair_gym/DDMRTrack-v0",
    controllers: tuple[str, ...] = CONTROLLER_NAMES,
    **kwargs,
) -> list[dict]:
    """Per controller: IAE of v and w on each backend, their ratio (PyBullet / analytic), and
    the largest velocity difference between the backends relative to the reference's peak."""
    rows = []
    for name in controllers:
        a = record_velocities(env_id, "analytic", name, **kwargs)
        p = record_velocities(env_id, "pybullet", name, **kwargs)
        iae_a, iae_p = iae(a["t"], a["error"]), iae(p["t"], p["error"])
        gap = np.abs(a["velocity"] - p["velocity"]).max(axis=0) / a["peak"]
        rows.append({
            "controller": name,
            "iae_v_analytic": float(iae_a[0]), "iae_w_analytic": float(iae_a[1]),
            "iae_v_pybullet": float(iae_p[0]), "iae_w_pybullet": float(iae_p[1]),
            "iae_ratio_v": float(iae_p[0] / iae_a[0]), "iae_ratio_w": float(iae_p[1] / iae_a[1]),
            "max_gap_v": float(gap[0]), "max_gap_w": float(gap[1]),
        })  # fmt: skip
    return rows
