"""The CI gate: a report against a committed baseline report; regressions beyond a tolerance fail.

For every (controller, scenario) of the baseline and every metric with a direction
(:data:`~wheelchair_gym.evaluation.metrics.LOWER_IS_BETTER` or ``HIGHER_IS_BETTER``), the mean over
seeds of the new report (``new``) is compared with the baseline's (``base``), both through
:func:`~wheelchair_gym.evaluation.metrics.gate_value`. A lower-is-better metric regresses when
``new > base + tolerance |base| + floor``, a higher-is-better one when
``new < base - tolerance |base| - floor``; ``floor`` (:data:`ABSOLUTE_FLOOR`) keeps differences far
below what matters physically (floating-point noise between machines) from failing the gate.
A pair or metric missing from the new report, or a non-finite value, is a regression too; a
report of another suite than the baseline's is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelchair_gym.evaluation.metrics import HIGHER_IS_BETTER, LOWER_IS_BETTER, gate_value
from wheelchair_gym.evaluation.report import pairs_of

DEFAULT_TOLERANCE = 0.05
ABSOLUTE_FLOOR: dict[str, float] = {
    "iae_v": 1e-4,  # m
    "iae_w": 1e-4,  # rad
    "sse_v": 1e-4,  # m/s
    "sse_w": 1e-4,  # rad/s
    "rmse_pos": 1e-4,  # m
    "max_pos_err": 1e-4,  # m
    "tv_torque": 1e-3,  # N m/s
    "hf_torque_ratio": 1e-3,
    "smoothness_sm": 1e-6,
    "energy_j": 1e-3,  # J
    "peak_torque": 1e-3,  # N m
    "min_stability_margin": 1e-3,  # N rad
    "tipped": 0.0,
    "success": 0.0,
}


@dataclass(frozen=True)
class Regression:
    controller: str
    scenario: str
    metric: str
    baseline: float
    value: float | None
    limit: float

    def describe(self) -> str:
        where = f"{self.controller} on {self.scenario}: {self.metric}"
        if self.value is None:
            return f"{where} is missing from the report (baseline {self.baseline:.4g})"
        worse = "above" if self.metric in LOWER_IS_BETTER else "below"
        return (
            f"{where} = {self.value:.4g}, {worse} the allowed {self.limit:.4g} "
            f"(baseline {self.baseline:.4g})"
        )


def _limit(metric: str, base: float, tolerance: float) -> float:
    slack = tolerance * abs(base) + ABSOLUTE_FLOOR.get(metric, 0.0)
    return base + slack if metric in LOWER_IS_BETTER else base - slack


def regressions(
    report: dict, baseline: dict, tolerance: float = DEFAULT_TOLERANCE
) -> list[Regression]:
    """Every metric of ``report`` that is worse than ``baseline`` beyond ``tolerance``."""
    if not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance) and tolerance >= 0):
        raise ValueError(f"tolerance must be a finite number >= 0 (0.05 = 5 %), got {tolerance!r}")
    if report["suite"] != baseline["suite"]:
        raise ValueError(
            f"suite mismatch: the report is of suite {report['suite']!r}, the baseline of suite "
            f"{baseline['suite']!r}; gate a report of the baseline's suite"
        )
    new_pairs = pairs_of(report)
    found: list[Regression] = []
    for key, base_pair in sorted(pairs_of(baseline).items()):
        new_means = new_pairs.get(key, {}).get("mean", {})
        for metric, base_value in base_pair["mean"].items():
            if metric not in LOWER_IS_BETTER | HIGHER_IS_BETTER:
                continue
            base = gate_value(metric, base_value)
            limit = _limit(metric, base, tolerance)
            if metric not in new_means:
                found.append(Regression(*key, metric, base, None, limit))
                continue
            value = gate_value(metric, new_means[metric])
            worse = value > limit if metric in LOWER_IS_BETTER else value < limit
            if worse or not math.isfinite(value):
                found.append(Regression(*key, metric, base, value, limit))
    return found
