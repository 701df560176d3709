"""Aggregate statistics of a suite report (docs/architecture.md §6): interquartile means with
stratified-bootstrap confidence intervals, scores normalised against a baseline policy,
performance profiles and the probability of improvement (Agarwal et al. 2021, "Deep RL at the
edge of the statistical precipice", the methods of their ``rliable`` library).

The statistics are scipy's: :func:`scipy.stats.trim_mean` for the IQM,
:func:`scipy.stats.bootstrap` (one sample per scenario, resampled independently: a stratified
bootstrap) for the intervals and :func:`scipy.stats.mannwhitneyu` for the probability of
improvement. ``rliable`` itself needs every policy to have the same number of episodes on every
scenario; suites may give scenarios their own seeds, so it does not fit (the tests check these
functions against it where it does). Every bootstrap draws from a generator seeded by what it
estimates, so the same report gives the same intervals, bit for bit.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable, Mapping, Sequence

import numpy as np
from scipy import stats

from wheelchair_gym.evaluation.metrics import RATE_METRICS, gate_value
from wheelchair_gym.evaluation.report import direction, metric_order, results_of

BASELINE = "2tsm"
"""The policy scores are normalised against (the thesis' controller)."""
CONFIDENCE = 0.95
N_RESAMPLES = 2000
SEED = 0
TRIM = 0.25
"""Share cut from each end for the interquartile mean."""

Strata = Mapping[str, np.ndarray]
"""``{scenario: values}``: one stratum per scenario."""


def iqm(values: np.ndarray, axis: int | None = None) -> np.ndarray:
    """The interquartile mean: the mean of the middle half (25 % trimmed from each end)."""
    return stats.trim_mean(values, TRIM, axis=axis)


def _rng(*key: object) -> np.random.Generator:
    """A generator seeded by ``key`` (a stable CRC-32 of its text, unlike ``hash``), so that an
    estimate does not depend on which other estimates were made before it."""
    text = "|".join(map(str, (SEED, *key)))
    return np.random.default_rng(zlib.crc32(text.encode("utf-8")))


def _bootstrap(
    strata: Sequence[np.ndarray], statistic: Callable, key: tuple
) -> tuple[np.ndarray, np.ndarray] | None:
    """Percentile interval of ``statistic(*strata, axis=-1)`` from a stratified bootstrap; None
    when no stratum has two values. A stratum of one value resamples to itself, so it is held
    fixed (scipy refuses one-value samples)."""
    strata = [np.asarray(s, dtype=float) for s in strata]
    free = [i for i, s in enumerate(strata) if s.size > 1]
    if not free:
        return None

    def resampled(*samples, axis=-1):
        batch = samples[0].shape[:-1]
        full = list(strata)
        for i, s in zip(free, samples, strict=True):
            full[i] = s
        full = [np.broadcast_to(s, (*batch, s.shape[-1])) for s in full]
        return statistic(*full, axis=-1)

    result = stats.bootstrap(
        [strata[i] for i in free],
        resampled,
        n_resamples=N_RESAMPLES,
        confidence_level=CONFIDENCE,
        method="percentile",
        vectorized=True,
        rng=_rng(*key),
    )
    return result.confidence_interval.low, result.confidence_interval.high


def _pooled_iqm(*strata, axis=-1):
    return iqm(np.concatenate(strata, axis=axis), axis=axis)


def _pooled_mean(*strata, axis=-1):
    return np.concatenate(strata, axis=axis).mean(axis=axis)


def _estimate(strata: Strata, statistic: Callable, key: tuple) -> dict:
    values = list(strata.values())
    point = float(statistic(*values, axis=-1))
    interval = _bootstrap(values, statistic, key)
    low, high = (None, None) if interval is None else (float(interval[0]), float(interval[1]))
    return {"ci_low": low, "ci_high": high, "point": point}


def iqm_interval(strata: Strata, key: tuple = ()) -> dict:
    """``{"iqm", "ci_low", "ci_high"}``: the IQM over all values of ``strata`` and its
    stratified-bootstrap interval (None without a stratum of two values)."""
    est = _estimate(strata, _pooled_iqm, ("iqm", *key))
    return {"iqm": est["point"], "ci_low": est["ci_low"], "ci_high": est["ci_high"]}


def mean_interval(strata: Strata, key: tuple = ()) -> dict:
    """``{"value", "ci_low", "ci_high"}``: the mean over all values (for rates) and its
    stratified-bootstrap interval."""
    est = _estimate(strata, _pooled_mean, ("mean", *key))
    return {"value": est["point"], "ci_low": est["ci_low"], "ci_high": est["ci_high"]}


def probability_of_improvement(
    x: Strata, y: Strata, higher_is_better: bool, key: tuple = ()
) -> dict | None:
    """``{"p", "ci_low", "ci_high", "n_scenarios"}``: the probability that an episode of ``x`` is
    better than one of ``y`` on the same scenario, averaged over the scenarios both have
    (ties count one half: the Mann-Whitney U over the number of pairs); None without a common
    scenario. The interval resamples both sides within each scenario."""
    common = sorted(set(x) & set(y))
    if not common:
        return None
    sign = 1.0 if higher_is_better else -1.0
    xs = [sign * np.asarray(x[s], dtype=float) for s in common]
    ys = [sign * np.asarray(y[s], dtype=float) for s in common]
    k = len(common)

    def statistic(*samples, axis=-1):
        probs = [
            stats.mannwhitneyu(a, b, axis=axis).statistic / (a.shape[axis] * b.shape[axis])
            for a, b in zip(samples[:k], samples[k:], strict=True)
        ]
        return np.mean(probs, axis=0)

    est = _estimate(dict(enumerate(xs + ys)), statistic, ("poi", *key))
    return {"p": est["point"], "ci_low": est["ci_low"], "ci_high": est["ci_high"], "n_scenarios": k}


def performance_profile(
    strata: Strata, taus: np.ndarray, higher_is_better: bool, key: tuple = ()
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """The share of all episodes at least as good as each threshold of ``taus`` (``>= tau`` when
    higher is better, ``<= tau`` when lower is), with its pointwise stratified-bootstrap interval
    (None without a stratum of two values)."""
    taus = np.asarray(taus, dtype=float)

    def statistic(*samples, axis=-1):
        pooled = np.concatenate(samples, axis=axis)[..., None, :]
        good = pooled >= taus[:, None] if higher_is_better else pooled <= taus[:, None]
        return np.moveaxis(good.mean(axis=-1), -1, 0)  # the resamples last, as scipy wants

    values = list(strata.values())
    share = statistic(*[v[None, :] for v in values])[:, 0]
    interval = _bootstrap(values, statistic, ("profile", *key))
    if interval is None:
        return share, None, None
    return share, interval[0], interval[1]


def episode_values(report: dict) -> dict[str, dict[str, dict[str, np.ndarray]]]:
    """``{policy: {metric: {scenario: values}}}`` of every metric with a direction, compared as
    the gate compares them (the signed steady-state errors by magnitude), finite values only,
    ordered by seed."""
    out: dict[str, dict[str, dict[str, list[float]]]] = {}
    for r in sorted(results_of(report), key=lambda r: (r.controller, r.scenario, r.seed)):
        for metric, value in r.metrics.items():
            v = gate_value(metric, value)
            if direction(metric) and math.isfinite(v):
                out.setdefault(r.controller, {}).setdefault(metric, {}).setdefault(
                    r.scenario, []
                ).append(v)
    return {
        p: {m: {s: np.array(v) for s, v in sorted(by_s.items())} for m, by_s in by_m.items()}
        for p, by_m in sorted(out.items())
    }


def normalised(values: Strata, baseline: Strata) -> dict[str, np.ndarray]:
    """Each episode's value divided by the baseline's mean on the same scenario; scenarios
    where the baseline has no episodes or a mean that is not > 0 are left out (a ratio to zero
    or to a negative mean does not order policies)."""
    out = {}
    for scenario, v in values.items():
        ref = float(np.mean(baseline[scenario])) if scenario in baseline else math.nan
        if math.isfinite(ref) and ref > 0:
            out[scenario] = np.asarray(v, dtype=float) / ref
    return out


def aggregate(report: dict, baseline: str = BASELINE) -> dict:
    """The report's ``aggregate`` section (docs/architecture.md §6)::

        {"method": {...},
         "policies": {policy: {"n_episodes", "n_scenarios", "metrics": {metric: {
             "iqm", "ci_low", "ci_high",
             "normalised": {"iqm", "ci_low", "ci_high", "n_scenarios"} | None,
             "improvement": {"p", "ci_low", "ci_high", "n_scenarios"} | None,
             "rate": {"value", "ci_low", "ci_high"}   # success and tipped only
         }}}},
         "scenarios": {scenario: {policy: {metric: {"iqm", "ci_low", "ci_high"}}}}}

    ``improvement`` is the probability that the policy beats ``baseline``; ``normalised`` and
    ``improvement`` are None where the baseline has no usable episodes.
    """
    values = episode_values(report)
    base = values.get(baseline, {})
    policies: dict[str, dict] = {}
    for policy, by_metric in values.items():
        entries = {}
        for metric in metric_order(by_metric):
            strata = by_metric[metric]
            key = (policy, metric)
            entry = iqm_interval(strata, key)
            norm = normalised(strata, base.get(metric, {}))
            entry["normalised"] = (
                {**iqm_interval(norm, ("normalised", *key)), "n_scenarios": len(norm)}
                if norm
                else None
            )
            entry["improvement"] = probability_of_improvement(
                strata, base.get(metric, {}), direction(metric) > 0, (*key, baseline)
            )
            if metric in RATE_METRICS:
                entry["rate"] = mean_interval(strata, key)
            entries[metric] = entry
        rows = [r for r in report["results"] if r["controller"] == policy]
        policies[policy] = {
            "n_episodes": len(rows),
            "n_scenarios": len({r["scenario"] for r in rows}),
            "metrics": entries,
        }
    return {
        "method": {
            "statistic": "interquartile mean (25 % trimmed from each end) over all episodes",
            "interval": "percentile, stratified bootstrap (strata: scenarios)",
            "confidence": CONFIDENCE,
            "n_resamples": N_RESAMPLES,
            "seed": SEED,
            "baseline": baseline,
            "baseline_in_report": baseline in values,
            "normalised": "value / baseline's mean on the same scenario",
            "docs": "docs/architecture.md §6",
        },
        "policies": policies,
        "scenarios": scenario_intervals(values),
    }


def scenario_intervals(
    values: dict[str, dict[str, Strata]], metrics: Sequence[str] | None = None
) -> dict[str, dict[str, dict[str, dict]]]:
    """``{scenario: {policy: {metric: {"iqm", "ci_low", "ci_high"}}}}`` over each scenario's
    seeds, from :func:`episode_values`; every metric, or only ``metrics``."""
    out: dict[str, dict[str, dict[str, dict]]] = {}
    for policy, by_metric in values.items():
        for metric in metric_order(by_metric):
            if metrics is not None and metric not in metrics:
                continue
            for scenario, v in by_metric[metric].items():
                out.setdefault(scenario, {}).setdefault(policy, {})[metric] = iqm_interval(
                    {scenario: v}, (policy, metric, scenario)
                )
    return {s: out[s] for s in sorted(out)}


def aggregate_of(report: dict) -> dict:
    """The report's stored ``aggregate`` section, or (for a report written before there was one)
    :func:`aggregate` computed from its results."""
    stored = report.get("aggregate")
    return stored if isinstance(stored, dict) and "policies" in stored else aggregate(report)
