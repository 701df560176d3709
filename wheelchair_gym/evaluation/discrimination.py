"""Which scenarios of a suite tell policies apart (docs/architecture.md §6).

On one scenario and one metric, two policies are *separated* when the 95 % intervals of their
interquartile means over the scenario's seeds
(:func:`~wheelchair_gym.evaluation.statistics.scenario_intervals`) do not overlap. A scenario
*separates nothing* when no pair of its policies is separated on any of the metrics checked: it
costs run time and ranks nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import combinations

from wheelchair_gym.evaluation.statistics import episode_values, scenario_intervals


@dataclass(frozen=True)
class ScenarioCheck:
    scenario: str
    policies: tuple[str, ...]
    separated: dict[str, tuple[int, int] | None]
    """Per metric: (pairs separated, pairs with intervals); None where no policy has two seeds
    (no interval) or the metric is missing."""

    @property
    def checked(self) -> bool:
        """Whether any metric had intervals to compare."""
        return any(v is not None and v[1] > 0 for v in self.separated.values())

    @property
    def separates_nothing(self) -> bool:
        return self.checked and all(v is None or v[0] == 0 for v in self.separated.values())


def _overlap(a: dict, b: dict) -> bool:
    return a["ci_low"] <= b["ci_high"] and b["ci_low"] <= a["ci_high"]


def check_scenarios(report: dict, metrics: Sequence[str]) -> list[ScenarioCheck]:
    """One :class:`ScenarioCheck` per scenario of ``report`` (sorted by name), on ``metrics``."""
    policies = sorted({r["controller"] for r in report["results"]})
    if len(policies) < 2:
        raise ValueError(
            f"the report has {len(policies)} policy ({', '.join(policies) or 'none'}); telling "
            "policies apart needs at least two: run the suite with more controllers"
        )
    intervals = scenario_intervals(episode_values(report), metrics)
    checks = []
    for scenario in sorted({r["scenario"] for r in report["results"]}):
        by_policy = intervals.get(scenario, {})
        separated: dict[str, tuple[int, int] | None] = {}
        for metric in metrics:
            found = {
                p: by_policy[p][metric]
                for p in sorted(by_policy)
                if metric in by_policy[p] and by_policy[p][metric]["ci_low"] is not None
            }
            pairs = list(combinations(found.values(), 2))
            separated[metric] = (
                (sum(not _overlap(a, b) for a, b in pairs), len(pairs)) if pairs else None
            )
        checks.append(ScenarioCheck(scenario, tuple(sorted(by_policy)), separated))
    return checks
