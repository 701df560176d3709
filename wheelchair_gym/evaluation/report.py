"""Suite reports: per-episode results plus their per-(controller, scenario) summary.

A report is a JSON object::

    {"suite", "version", "git_revision", "created", "extra",
     "results": [{"controller", "scenario", "seed", "metrics": {name: value}}, ...],
     "summary": {"n_episodes", "controllers", "scenarios",
                 "pairs": [{"controller", "scenario", "n", "seeds", "mean": {...}, "std": {...}}]}}

``results`` are sorted by (controller, scenario, seed). ``std`` is the sample standard deviation
over seeds (``ddof=1``), 0.0 for a single seed. The evaluator adds an ``aggregate`` section, the
statistics of :mod:`wheelchair_gym.evaluation.statistics` (docs/architecture.md §6); reports
without it load as well. Everything that reads a report back (tables, gate, suite check)
recomputes the summary and the aggregate from ``results``, so a hand-edited summary cannot
disagree with them.
"""

from __future__ import annotations

import csv
import fnmatch
import io
import json
import math
import subprocess
from collections.abc import Iterable, Sequence
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
from rich.table import Table

from wheelchair_gym.evaluation.records import EpisodeResult
from wheelchair_gym.io import write_json_atomic, write_text_atomic

DEFAULT_TABLE_METRICS = ("iae_v", "iae_w", "rmse_pos", "tv_torque", "success")
REPORT_KEYS = ("suite", "version", "git_revision", "created", "results", "summary")


def metric_order(names: Iterable[str]) -> list[str]:
    """``names`` in the public order of ``METRIC_NAMES``, unknown names after them, sorted."""
    from wheelchair_gym.evaluation.metrics import METRIC_NAMES

    names = set(names)
    return [m for m in METRIC_NAMES if m in names] + sorted(names - set(METRIC_NAMES))


def direction(metric: str) -> int:
    """-1 lower is better, +1 higher is better, 0 unknown."""
    from wheelchair_gym.evaluation.metrics import HIGHER_IS_BETTER, LOWER_IS_BETTER

    return -1 if metric in LOWER_IS_BETTER else 1 if metric in HIGHER_IS_BETTER else 0


def summarize(results: Sequence[EpisodeResult]) -> dict:
    """Mean and std over seeds of every metric, per (controller, scenario), with counts.

    A metric missing from some episodes of a pair is averaged over those that have it.
    """
    groups: dict[tuple[str, str], list[EpisodeResult]] = {}
    for r in results:
        groups.setdefault((r.controller, r.scenario), []).append(r)
    pairs = []
    for (controller, scenario), rows in sorted(groups.items()):
        rows.sort(key=lambda r: r.seed)
        mean: dict[str, float] = {}
        std: dict[str, float] = {}
        for name in metric_order({k for r in rows for k in r.metrics}):
            values = np.array([r.metrics[name] for r in rows if name in r.metrics], dtype=float)
            mean[name] = float(values.mean())
            std[name] = float(values.std(ddof=1)) if values.size > 1 else 0.0
        pairs.append(
            {
                "controller": controller,
                "scenario": scenario,
                "n": len(rows),
                "seeds": [r.seed for r in rows],
                "mean": mean,
                "std": std,
            }
        )
    return {
        "n_episodes": len(results),
        "controllers": sorted({r.controller for r in results}),
        "scenarios": sorted({r.scenario for r in results}),
        "pairs": pairs,
    }


def git_revision() -> str | None:
    """Short commit hash of the checkout this package runs from; None outside a git checkout."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    rev = out.stdout.strip()
    return rev if out.returncode == 0 and rev else None


def build_report(
    results: Iterable[EpisodeResult],
    *,
    suite: str,
    version: str,
    git_revision: str | None,
    extra: dict | None = None,
) -> dict:
    """The report object for ``results`` (see the module docstring for its shape)."""
    rows = sorted(results, key=lambda r: (r.controller, r.scenario, r.seed))
    _check_unique(rows)
    ordered = [EpisodeResult(r.controller, r.scenario, r.seed, _ordered(r.metrics)) for r in rows]
    return {
        "suite": suite,
        "version": version,
        "git_revision": git_revision,
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "extra": dict(extra or {}),
        "results": [r.to_dict() for r in ordered],
        "summary": summarize(ordered),
    }


def _ordered(metrics: dict[str, float]) -> dict[str, float]:
    return {k: float(metrics[k]) for k in metric_order(metrics)}


def _check_unique(rows: Sequence[EpisodeResult]) -> None:
    seen: set[tuple[str, str, int]] = set()
    for r in rows:
        key = (r.controller, r.scenario, r.seed)
        if key in seen:
            raise ValueError(
                f"duplicate result for controller {key[0]!r}, scenario {key[1]!r}, seed {key[2]}"
            )
        seen.add(key)


def merge_reports(reports: Sequence[dict], names: Sequence[str]) -> dict:
    """One report holding the episodes of several of the same suite (``names`` label them in
    errors): an episode found in more than one (the baseline scored in each run) is kept once
    when its metrics agree; a ValueError names it when they differ."""
    suites = sorted({r["suite"] for r in reports})
    if len(suites) > 1:
        raise ValueError(f"reports {list(names)} are of different suites {suites}; merge one suite")
    merged = dict(reports[0])
    rows: dict[tuple, dict] = {}
    for report, name in zip(reports, names, strict=True):
        for row in report["results"]:
            key = (row["controller"], row["scenario"], row["seed"])
            if key in rows and rows[key]["metrics"] != row["metrics"]:
                raise ValueError(
                    f"{name}: controller {key[0]!r}, scenario {key[1]!r}, seed {key[2]} differs "
                    "from the same episode in an earlier report (another revision or model?)"
                )
            rows.setdefault(key, row)
    merged["results"] = list(rows.values())
    return merged


def group_policies(report: dict, groups: dict[str, str]) -> dict:
    """The report with every policy matching a glob of ``groups`` (``{label: glob}``) renamed
    to its label, so that one row pools the runs of one recipe (e.g. its training seeds), in an
    order that does not depend on the reports' (so the same episodes give the same intervals);
    a ValueError names a glob that matches no policy."""
    known = sorted({r["controller"] for r in report["results"]})
    rename = {}
    for label, pattern in groups.items():
        matched = fnmatch.filter(known, pattern)
        if not matched:
            raise ValueError(f"--group {label}={pattern} matches no policy; the report has {known}")
        rename.update(dict.fromkeys(matched, label))
    ordered = sorted(report["results"], key=lambda r: (r["scenario"], r["seed"], r["controller"]))
    results = [{**r, "controller": rename.get(r["controller"], r["controller"])} for r in ordered]
    return {**report, "results": results}  # a pooled row's order (and so its bootstrap): fixed


def results_of(report: dict) -> list[EpisodeResult]:
    """The report's per-episode rows as :class:`EpisodeResult`."""
    return [EpisodeResult.from_dict(row) for row in report["results"]]


def pairs_of(report: dict) -> dict[tuple[str, str], dict]:
    """``{(controller, scenario): summary pair}``, recomputed from the report's results."""
    return {(p["controller"], p["scenario"]): p for p in summarize(results_of(report))["pairs"]}


def csv_text(report: dict) -> str:
    """One row per episode: controller, scenario, seed, then a column per metric."""
    results = results_of(report)
    names = metric_order({k for r in results for k in r.metrics})
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["controller", "scenario", "seed", *names])
    for r in results:
        writer.writerow(
            [
                r.controller,
                r.scenario,
                r.seed,
                *(repr(r.metrics[n]) if n in r.metrics else "" for n in names),
            ]
        )
    return buf.getvalue()


def write_report(report: dict, out_dir: Path) -> dict[str, Path]:
    """Write ``report.json`` and ``report.csv`` under ``out_dir``, atomically."""
    out_dir = Path(out_dir)
    return {
        "json": write_json_atomic(out_dir / "report.json", report),
        "csv": write_text_atomic(out_dir / "report.csv", csv_text(report)),
    }


def load_report(path: Path) -> dict:
    """Read and check a ``report.json``; a ValueError names the file and what is wrong with it."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ValueError(f"report {path} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"report {path} cannot be read ({exc})") from None
    try:
        report = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"report {path} is not valid JSON ({exc}); is it truncated?") from None
    if not isinstance(report, dict):
        raise ValueError(f"report {path} must hold a JSON object, not {type(report).__name__}")
    missing = [k for k in REPORT_KEYS if k not in report]
    if missing:
        raise ValueError(f"report {path} lacks the key(s) {', '.join(missing)}")
    if not isinstance(report["results"], list):
        raise ValueError(f"report {path}: 'results' must be a list of episode rows")
    if not isinstance(report["summary"], dict):
        raise ValueError(f"report {path}: 'summary' must be an object")
    rows = []
    for i, row in enumerate(report["results"]):
        try:
            rows.append(EpisodeResult.from_dict(row))
        except ValueError as exc:
            raise ValueError(f"report {path}: results[{i}]: {exc}") from None
    try:
        _check_unique(rows)
    except ValueError as exc:
        raise ValueError(f"report {path}: {exc}") from None
    report["results"] = [r.to_dict() for r in rows]
    return report


def format_cell(mean: float | None, std: float | None) -> str:
    """``"mean ± std"`` to 3 significant digits; an em dash where the metric is missing."""
    if mean is None:
        return "—"
    return f"{mean:.3g} ± {std:.2g}" if std is not None else f"{mean:.3g}"


def header(metric: str) -> str:
    """Metric name with an arrow: down when lower is better, up when higher is."""
    arrow = {-1: " ↓", 1: " ↑"}.get(direction(metric), "")
    return f"{metric}{arrow}"


def _best(rows: list[dict], metric: str) -> set[str]:
    """Controllers with the best mean of ``metric`` among ``rows`` (one scenario); ties share."""
    from wheelchair_gym.evaluation.metrics import gate_value

    sign = direction(metric)
    scores = {
        p["controller"]: gate_value(metric, p["mean"][metric])
        for p in rows
        if metric in p["mean"] and math.isfinite(p["mean"][metric])
    }
    if sign == 0 or len(scores) < 2:
        return set()
    best = min(scores.values()) if sign < 0 else max(scores.values())
    return {c for c, s in scores.items() if s == best}


def table_rows(report: dict, metrics: Sequence[str], highlight_best: bool):
    """(scenario, controller, n, [(cell, is_best)]) ordered by scenario then controller."""
    pairs = pairs_of(report)
    by_scenario: dict[str, list[dict]] = {}
    for (_, scenario), p in sorted(pairs.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        by_scenario.setdefault(scenario, []).append(p)
    out = []
    for scenario, rows in by_scenario.items():
        best = {m: _best(rows, m) if highlight_best else set() for m in metrics}
        for p in rows:
            cells = [
                (format_cell(p["mean"].get(m), p["std"].get(m)), p["controller"] in best[m])
                for m in metrics
            ]
            out.append((scenario, p["controller"], p["n"], cells))
    return out


def results_table(
    report: dict,
    metrics: Sequence[str] = DEFAULT_TABLE_METRICS,
    *,
    highlight_best: bool = True,
) -> Table:
    """Rich table, one row per (scenario, controller), "mean ± std" over seeds per metric;
    the best controller of each scenario in bold."""
    rev = report.get("git_revision") or "no git revision"
    table = Table(title=f"{report['suite']} (wheelchair-gym {report['version']}, {rev})")
    table.add_column("scenario")
    table.add_column("controller")
    table.add_column("n", justify="right")
    for m in metrics:
        table.add_column(header(m), justify="right")
    rows = table_rows(report, metrics, highlight_best)
    for i, (scenario, controller, n, cells) in enumerate(rows):
        last = i + 1 == len(rows) or rows[i + 1][0] != scenario
        table.add_row(
            scenario,
            controller,
            str(n),
            *(f"[bold]{c}[/bold]" if best else c for c, best in cells),
            end_section=last,
        )
    return table


def _md_escape(text: str) -> str:
    return str(text).replace("|", "\\|")


def markdown_table(
    report: dict,
    metrics: Sequence[str] = DEFAULT_TABLE_METRICS,
    *,
    highlight_best: bool = True,
) -> str:
    """The :func:`results_table` as a GitHub Markdown table (best per scenario in bold)."""
    head = ["scenario", "controller", "n", *(header(m) for m in metrics)]
    lines = [
        "| " + " | ".join(head) + " |",
        "|" + "|".join([":--", ":--", "--:", *(["--:"] * len(metrics))]) + "|",
    ]
    for scenario, controller, n, cells in table_rows(report, metrics, highlight_best):
        shown = [f"**{c}**" if best else c for c, best in cells]
        lines.append(
            "| " + " | ".join([_md_escape(scenario), _md_escape(controller), str(n), *shown]) + " |"
        )
    return "\n".join(lines) + "\n"


def _interval_cell(est: dict | None, key: str = "iqm") -> str:
    """``"value [low, high]"`` to 3 significant digits; the value alone without an interval."""
    if est is None:
        return "—"
    if est["ci_low"] is None:
        return f"{est[key]:.3g}"
    return f"{est[key]:.3g} [{est['ci_low']:.3g}, {est['ci_high']:.3g}]"


def aggregate_sections(
    report: dict,
    metrics: Sequence[str] = DEFAULT_TABLE_METRICS,
    baseline: str | None = None,
    computed: dict | None = None,
) -> list[tuple[str, list[str], list[list[str]]]]:
    """The aggregate tables (docs/architecture.md §6), recomputed from the report's results:
    ``[(title, header, rows)]`` for the IQM over all episodes, the IQM of the score normalised
    against ``baseline`` and the probability of beating it; one row per policy, cells
    ``"value [95 % interval]"`` (the mean, a rate, for success and tipped). ``computed``: an
    aggregate section already computed for this report (its baseline is used)."""
    from wheelchair_gym.evaluation.metrics import RATE_METRICS
    from wheelchair_gym.evaluation.statistics import BASELINE, aggregate

    agg = computed if computed is not None else aggregate(report, baseline or BASELINE)
    baseline = agg["method"]["baseline"]
    policies = agg["policies"]
    lead = ["policy", "episodes", "scenarios"]

    def rows(cell) -> list[list[str]]:
        out = []
        for policy, e in policies.items():
            cells = [cell(e["metrics"].get(m), m, e["n_scenarios"]) for m in metrics]
            out.append([policy, str(e["n_episodes"]), str(e["n_scenarios"]), *cells])
        return out

    def raw(entry, metric, _):
        if entry is None:
            return "—"
        if metric in RATE_METRICS:
            return _interval_cell(entry["rate"], "value")
        return _interval_cell(entry)

    def against_baseline(key):
        def cell(entry, metric, n_scenarios):
            est = None if entry is None else entry[key]
            if est is None:
                return "—"
            text = _interval_cell(est, "p" if key == "improvement" else "iqm")
            fewer = est["n_scenarios"] != n_scenarios  # the baseline lacks some scenarios
            return f"{text} ({est['n_scenarios']} scenarios)" if fewer else text

        return cell

    heads = [header(m) for m in metrics]
    missing = "" if baseline in policies else f" (no {baseline} in the report)"
    return [
        (
            "IQM over all episodes [95 % stratified-bootstrap CI]; success, tipped: the rate",
            lead + heads,
            rows(raw),
        ),
        (
            f"score normalised by {baseline}'s mean on each scenario: IQM [95 % CI]" + missing,
            lead + heads,
            rows(against_baseline("normalised")),
        ),
        (
            f"probability of beating {baseline} on the same scenario [95 % CI]" + missing,
            lead + heads,
            rows(against_baseline("improvement")),
        ),
    ]


def scenario_matrix(report: dict, metric: str) -> tuple[list[str], list[list[str]]]:
    """``(header, rows)``: one row per scenario, one column per policy, each cell the IQM over
    the scenario's seeds with its 95 % bootstrap interval (docs/architecture.md §6), or for a
    rate (success, tipped, path_lost) the count ``k/n``; the best value of a row in bold where
    its interval clears every other policy's."""
    from wheelchair_gym.evaluation.metrics import RATE_METRICS
    from wheelchair_gym.evaluation.statistics import episode_values, scenario_intervals

    values = episode_values(report)
    policies = [p for p in values if metric in values[p]]
    if not policies:
        raise ValueError(f"the report has no metric {metric!r}")
    scenarios = sorted({s for p in policies for s in values[p][metric]})
    intervals = scenario_intervals({p: {metric: values[p][metric]} for p in policies}, [metric])
    rows = []
    for scenario in scenarios:
        cells = []
        for p in policies:
            v = values[p][metric].get(scenario)
            if v is None:
                cells.append("—")
            elif metric in RATE_METRICS:
                cells.append(f"{int(round(float(np.sum(v))))}/{v.size}")
            else:
                cells.append(_interval_cell(intervals[scenario][p][metric]))
        if metric not in RATE_METRICS:
            cells = _bold_separated_best(cells, intervals[scenario], policies, metric)
        rows.append([scenario, *cells])
    return ["scenario", *policies], rows


def _bold_separated_best(cells, by_policy, policies, metric):
    """Bold the best IQM when its interval clears every other policy's (not for a signed metric
    or one without a direction)."""
    from wheelchair_gym.evaluation.metrics import SIGNED_METRICS

    sign = direction(metric)
    est = [by_policy.get(p, {}).get(metric) for p in policies]
    ranked = sorted(
        (i for i, e in enumerate(est) if e is not None and e["ci_low"] is not None),
        key=lambda i: -sign * est[i]["iqm"],
    )
    if sign == 0 or metric in SIGNED_METRICS or len(ranked) < 2:
        return cells
    best = est[ranked[0]]
    if sign < 0:
        clear = all(best["ci_high"] < est[i]["ci_low"] for i in ranked[1:])
    else:
        clear = all(best["ci_low"] > est[i]["ci_high"] for i in ranked[1:])
    if not clear:
        return cells
    cells = list(cells)
    cells[ranked[0]] = f"**{cells[ranked[0]]}**"
    return cells


def titled_table(title: str, head: Sequence[str], rows: Sequence[Sequence[str]]) -> Table:
    """A Rich table of text cells, the first column left-aligned; Markdown bold marks dropped."""
    table = Table(title=title)
    for i, h in enumerate(head):
        table.add_column(h, justify="left" if i == 0 else "right")
    for row in rows:
        table.add_row(*(c.replace("**", "") for c in row))
    return table


def titled_markdown(title: str, head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A GitHub Markdown table of text cells under its bold title."""
    lines = [
        f"**{_md_escape(title)}**",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "|".join([":--", *(["--:"] * (len(head) - 1))]) + "|",
    ]
    lines += ["| " + " | ".join(_md_escape(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def aggregate_tables(
    report: dict, metrics: Sequence[str] = DEFAULT_TABLE_METRICS, baseline: str | None = None
) -> list[Table]:
    """:func:`aggregate_sections` as Rich tables."""
    rev = report.get("git_revision") or "no git revision"
    return [
        titled_table(f"{report['suite']} ({rev}): {title}", head, rows)
        for title, head, rows in aggregate_sections(report, metrics, baseline)
    ]


def aggregate_markdown(
    report: dict, metrics: Sequence[str] = DEFAULT_TABLE_METRICS, baseline: str | None = None
) -> str:
    """:func:`aggregate_sections` as GitHub Markdown tables, each under its title."""
    return "\n".join(
        titled_markdown(title, head, rows)
        for title, head, rows in aggregate_sections(report, metrics, baseline)
    )
