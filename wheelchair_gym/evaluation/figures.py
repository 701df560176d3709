"""PNG figures of a suite run, like the thesis figures, from :class:`EpisodeRecord` s.

Per scenario: every controller's path over the reference, wheel torques per controller, and
v / w errors per controller; plus one overview chart of metrics (grouped bars, controllers x
scenarios) and the aggregate statistics (interval estimates and performance profiles of the
scores normalised against the baseline, docs/architecture.md §6). Headless: figures are built
with :class:`matplotlib.figure.Figure` (Agg canvas, no pyplot state, no window) and written
atomically.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from wheelchair_gym.evaluation import statistics
from wheelchair_gym.evaluation.records import EpisodeRecord
from wheelchair_gym.evaluation.report import direction, pairs_of
from wheelchair_gym.io import save_atomic

OVERVIEW = "all scenarios"
"""Key of the metric-overview figures in :func:`write_figures`' result (scenarios use theirs)."""
OVERVIEW_METRICS = ("rmse_pos", "tv_torque")
AGGREGATE = "aggregate statistics"
"""Key of the interval-estimate and performance-profile figures in :func:`write_figures`."""
AGGREGATE_METRICS = ("iae_v", "iae_w", "rmse_pos", "tv_torque")
PROFILE_POINTS = 101
DPI = 110


def slug(name: str) -> str:
    """A file-name-safe form of a scenario or controller name."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("._") or "unnamed"


def _save(fig: Figure, path: Path) -> Path:
    """Render ``fig`` as PNG and move it over ``path`` in one rename."""
    return save_atomic(Path(path), lambda tmp: fig.savefig(tmp, format="png", dpi=DPI))


def _fixed_margins(
    fig: Figure, rows: int, cols: int, *, left: float, right: float, top: float, bottom: float,
    hgap: float = 0.12, wgap: float = 0.0,
) -> None:  # fmt: skip
    """Place a ``rows`` x ``cols`` grid of axes with margins and gaps in inches: a fixed layout
    for the figures with one row per controller, where matplotlib's constrained layout (which
    measures every axis' ticks and labels) took half of a suite's figure time."""
    width, height = fig.get_size_inches()
    cell_h = (height - top - bottom - (rows - 1) * hgap) / rows
    cell_w = (width - left - right - (cols - 1) * wgap) / cols
    fig.subplots_adjust(
        left=left / width,
        right=1 - right / width,
        top=1 - top / height,
        bottom=bottom / height,
        hspace=hgap / cell_h,
        wspace=wgap / cell_w,
    )


def _colors(names: Iterable[str]) -> dict[str, str]:
    """A fixed colour per controller (tab10 in sorted-name order), shared by all figures."""
    return {n: f"C{i % 10}" for i, n in enumerate(sorted(set(names)))}


def plot_paths(
    records: Mapping[str, EpisodeRecord], path: Path, title: str, colors: dict | None = None
) -> Path:
    """Every controller's path over the reference path (thesis figs 4.13, 4.14); a cross marks
    an episode that ended early (tip-over or lost path)."""
    colors = colors or _colors(records)
    fig = Figure(figsize=(6, 6))
    _fixed_margins(fig, 1, 1, left=0.7, right=0.15, top=0.35, bottom=0.55)
    ax = fig.add_subplot()
    longest = max(records.values(), key=lambda r: r.t.size)  # early-terminated ones are shorter
    ax.plot(
        longest.reference_pose[:, 0], longest.reference_pose[:, 1], "k--", lw=2, label="reference"
    )
    for name, rec in records.items():
        ax.plot(rec.pose[:, 0], rec.pose[:, 1], lw=1, color=colors[name], label=name)
        if rec.terminated:
            ax.plot(rec.pose[-1, 0], rec.pose[-1, 1], "x", ms=9, mew=2, color=colors[name])
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_torques(records: Mapping[str, EpisodeRecord], path: Path, title: str) -> Path:
    """Wheel torques per controller (thesis figs 4.3, 4.5, ...); the torque limit dotted where
    the torques exceed half of it."""
    n = len(records)
    fig = Figure(figsize=(8, 0.6 + 1.8 * n))
    _fixed_margins(fig, n, 1, left=1.15, right=0.15, top=0.35, bottom=0.5)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for ax, (name, rec) in zip(axes, records.items(), strict=True):
        ax.plot(rec.t, rec.torque[:, 0], lw=0.6, label="tau_r")
        ax.plot(rec.t, rec.torque[:, 1], lw=0.6, label="tau_l")
        # the limit only where the torques come near it, so that small torques stay readable
        if math.isfinite(rec.torque_limit) and np.abs(rec.torque).max() > 0.5 * rec.torque_limit:
            for s in (1, -1):
                ax.axhline(s * rec.torque_limit, color="0.5", lw=0.6, ls=":")
        ax.set_ylabel(f"{name}\n[N m]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    return _save(fig, path)


def plot_velocity_errors(records: Mapping[str, EpisodeRecord], path: Path, title: str) -> Path:
    """Velocity errors e_v, e_w (true minus commanded) per controller (thesis figs 4.4, 4.6)."""
    n = len(records)
    fig = Figure(figsize=(10, 0.6 + 1.8 * n))
    _fixed_margins(fig, n, 2, left=1.15, right=0.15, top=0.35, bottom=0.5, wgap=1.05)
    axes = fig.subplots(n, 2, sharex=True, squeeze=False)
    for row, (name, rec) in zip(axes, records.items(), strict=True):
        err = rec.velocity_error
        row[0].plot(rec.t, err[:, 0], lw=0.6)
        row[1].plot(rec.t, err[:, 1], lw=0.6, color="tab:orange")
        row[0].set_ylabel(f"{name}\ne_v [m/s]", fontsize=8)
        row[1].set_ylabel("e_w [rad/s]", fontsize=8)
        for ax in row:
            ax.grid(alpha=0.3)
    axes[0][0].set_title(f"{title}: v error")
    axes[0][1].set_title(f"{title}: w error")
    axes[-1][0].set_xlabel("t [s]")
    axes[-1][1].set_xlabel("t [s]")
    return _save(fig, path)


def pick_records(records: Iterable[EpisodeRecord]) -> dict[str, dict[str, EpisodeRecord]]:
    """``{scenario: {controller: record}}``, one record per pair: the lowest seed."""
    chosen: dict[tuple[str, str], EpisodeRecord] = {}
    for rec in records:
        key = (rec.scenario, rec.controller)
        if key not in chosen or rec.seed < chosen[key].seed:
            chosen[key] = rec
    out: dict[str, dict[str, EpisodeRecord]] = {}
    for (scenario, controller), rec in sorted(chosen.items()):
        out.setdefault(scenario, {})[controller] = rec
    return out


def scenario_figures(records: Iterable[EpisodeRecord], out_dir: Path) -> dict[str, list[Path]]:
    """Path, torque and velocity-error PNGs per scenario under ``out_dir``;
    ``{scenario: [paths]}``."""
    by_scenario = pick_records(records)
    if not by_scenario:
        raise ValueError("no episode records to plot")
    colors = _colors(c for recs in by_scenario.values() for c in recs)
    stems = [slug(s) for s in by_scenario]
    if len(set(stems)) < len(stems):
        raise ValueError(f"scenario names {sorted(by_scenario)} clash as file names {stems}")
    out_dir = Path(out_dir)
    figures: dict[str, list[Path]] = {}
    for scenario, recs in by_scenario.items():
        stem = slug(scenario)
        seeds = sorted({r.seed for r in recs.values()})
        title = f"{scenario} (seed {', '.join(map(str, seeds))})"
        figures[scenario] = [
            plot_paths(recs, out_dir / f"{stem}_paths.png", title, colors),
            plot_torques(recs, out_dir / f"{stem}_torques.png", title),
            plot_velocity_errors(recs, out_dir / f"{stem}_velocity_errors.png", title),
        ]
    return figures


def plot_metric_bars(
    report: dict, path: Path, metrics: Sequence[str] = OVERVIEW_METRICS, *, log: bool = True
) -> Path:
    """Grouped bars, one panel per metric: scenarios on x, a bar per controller, mean over seeds
    with a std error bar. Log scale when ``log`` and every mean is positive."""
    pairs = pairs_of(report)
    controllers = sorted({c for c, _ in pairs})
    scenarios = sorted({s for _, s in pairs})
    present = [m for m in metrics if any(m in p["mean"] for p in pairs.values())]
    if not present:
        raise ValueError(f"none of the metrics {', '.join(metrics)} is in the report")
    colors = _colors(controllers)
    width = 0.8 / max(len(controllers), 1)
    x = np.arange(len(scenarios))
    fig = Figure(
        figsize=(max(6.0, 1.2 * len(scenarios) + 3), 3.2 * len(present)), layout="constrained"
    )
    axes = fig.subplots(len(present), 1, squeeze=False)[:, 0]
    for ax, metric in zip(axes, present, strict=True):
        means = []
        for i, c in enumerate(controllers):
            m = [pairs.get((c, s), {}).get("mean", {}).get(metric, np.nan) for s in scenarios]
            e = [pairs.get((c, s), {}).get("std", {}).get(metric, np.nan) for s in scenarios]
            means += m
            ax.bar(
                x + (i - (len(controllers) - 1) / 2) * width,
                m,
                width,
                yerr=e,
                capsize=2,
                color=colors[c],
                label=c,
            )
        finite = [v for v in means if math.isfinite(v)]
        if log and finite and min(finite) > 0:
            ax.set_yscale("log")
        arrow = {-1: " (lower is better)", 1: " (higher is better)"}.get(direction(metric), "")
        ax.set_title(f"{metric}{arrow}")
        ax.set_xticks(x, scenarios, rotation=20 if len(scenarios) > 4 else 0, fontsize=8)
        ax.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=8, ncols=min(len(controllers), 4))
    return _save(fig, path)


def _panels(n: int, width: float, height: float) -> tuple[Figure, list]:
    cols = min(n, 2)
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(width * cols, height * rows), layout="constrained")
    axes = list(fig.subplots(rows, cols, squeeze=False).ravel())
    for ax in axes[n:]:
        ax.set_visible(False)
    return fig, axes[:n]


def _wide_range(values: Sequence[float]) -> bool:
    """Positive values spanning more than a factor of 20: drawn on a log scale."""
    finite = [v for v in values if v is not None and math.isfinite(v)]
    return bool(finite) and min(finite) > 0 and max(finite) / min(finite) > 20


def plot_interval_estimates(
    report: dict, path: Path, metrics: Sequence[str] = AGGREGATE_METRICS
) -> Path:
    """One panel per metric: each policy's IQM of the normalised score (a dot) and its 95 %
    stratified-bootstrap interval (a bar); the baseline at 1 (dashed)."""
    agg = statistics.aggregate_of(report)
    baseline = agg["method"]["baseline"]
    policies = sorted(agg["policies"])
    colors = _colors(policies)
    fig, axes = _panels(len(metrics), 5.0, 0.9 + 0.35 * len(policies))
    for ax, metric in zip(axes, metrics, strict=True):
        shown = []
        for y, policy in enumerate(policies):
            entry = agg["policies"][policy]["metrics"].get(metric) or {}
            est = entry.get("normalised")
            if est is None:
                continue
            low = est["ci_low"] if est["ci_low"] is not None else est["iqm"]
            high = est["ci_high"] if est["ci_high"] is not None else est["iqm"]
            ax.plot(
                [low, high], [y, y], lw=5, color=colors[policy], alpha=0.6, solid_capstyle="butt"
            )
            ax.plot(est["iqm"], y, "o", color="k", ms=3)
            shown += [low, high]
        ax.axvline(1.0, color="0.4", lw=0.8, ls="--")
        if _wide_range(shown):
            ax.set_xscale("log")
        ax.set_yticks(range(len(policies)), policies, fontsize=8)
        ax.set_ylim(-0.7, len(policies) - 0.3)
        better = {-1: "lower is better", 1: "higher is better"}.get(direction(metric), "")
        ax.set_title(f"{metric} / {baseline}'s mean ({better})", fontsize=9)
        ax.set_xlabel("IQM of the normalised score, 95 % CI", fontsize=8)
        ax.grid(alpha=0.3, axis="x")
    return _save(fig, path)


def plot_performance_profiles(
    report: dict, path: Path, metrics: Sequence[str] = AGGREGATE_METRICS
) -> Path:
    """One panel per metric: for each policy, the share of its episodes whose normalised score
    is at least as good as tau (at most tau where lower is better), with its pointwise 95 %
    stratified-bootstrap band; the higher curve is the better policy."""
    agg = statistics.aggregate_of(report)
    baseline = agg["method"]["baseline"]
    values = statistics.episode_values(report)
    base = values.get(baseline, {})
    colors = _colors(values)
    fig, axes = _panels(len(metrics), 5.0, 3.4)
    for ax, metric in zip(axes, metrics, strict=True):
        norm = {
            p: statistics.normalised(by_m.get(metric, {}), base.get(metric, {}))
            for p, by_m in values.items()
        }
        norm = {p: n for p, n in norm.items() if n}
        pooled = np.concatenate([v for n in norm.values() for v in n.values()] or [np.ones(1)])
        wide = _wide_range([pooled.min(), pooled.max()])
        lo, hi = pooled.min(), pooled.max()
        taus = np.geomspace(lo, hi, PROFILE_POINTS) if wide else np.linspace(lo, hi, PROFILE_POINTS)
        up = direction(metric) > 0
        for policy, strata in norm.items():
            share, low, high = statistics.performance_profile(strata, taus, up, (policy, metric))
            ax.plot(taus, share, lw=1.2, color=colors[policy], label=policy)
            if low is not None:
                ax.fill_between(taus, low, high, color=colors[policy], alpha=0.2, lw=0)
        ax.axvline(1.0, color="0.4", lw=0.8, ls="--")
        if wide:
            ax.set_xscale("log")
        sign = ">=" if up else "<="
        ax.set_title(f"{metric} / {baseline}'s mean", fontsize=9)
        ax.set_xlabel("tau (normalised score)", fontsize=8)
        ax.set_ylabel(f"share of episodes with score {sign} tau", fontsize=8)
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    return _save(fig, path)


def aggregate_figures(
    report: dict, out_dir: Path, metrics: Sequence[str] = AGGREGATE_METRICS
) -> list[Path]:
    """The interval estimates and the performance profiles of ``metrics``; none when the
    report has no baseline to normalise against or none of the metrics."""
    agg = statistics.aggregate_of(report)
    present = [
        m
        for m in metrics
        if any((e["metrics"].get(m) or {}).get("normalised") for e in agg["policies"].values())
    ]
    if not present:
        return []
    out_dir = Path(out_dir)
    return [
        plot_interval_estimates(report, out_dir / "interval_estimates.png", present),
        plot_performance_profiles(report, out_dir / "performance_profiles.png", present),
    ]


def write_figures(
    records: Iterable[EpisodeRecord],
    report: dict | None,
    out_dir: Path,
    overview_metrics: Sequence[str] = OVERVIEW_METRICS,
) -> dict[str, list[Path]]:
    """All figures: per scenario from ``records``, plus (given a report) the aggregate
    statistics under the key :data:`AGGREGATE` and the metric overview under :data:`OVERVIEW`,
    first. Ready for :func:`wheelchair_gym.evaluation.html.write_html`."""
    out_dir = Path(out_dir)
    figures: dict[str, list[Path]] = {}
    if report is not None and report["results"]:
        summary = aggregate_figures(report, out_dir)
        if summary:
            figures[AGGREGATE] = summary
        figures[OVERVIEW] = [
            plot_metric_bars(report, out_dir / "overview_metrics.png", overview_metrics)
        ]
    per_scenario = scenario_figures(records, out_dir)
    for key in (OVERVIEW, AGGREGATE):
        if key in per_scenario:
            raise ValueError(f"a scenario may not be called {key!r}: that key holds a summary")
    figures.update(per_scenario)
    return figures
