"""Suite run to finished report: episodes (resumable), ``report.json`` / ``.csv``, figures and the
HTML page, all under one output folder, which one run at a time holds."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from wheelchair_gym import __version__
from wheelchair_gym.evaluation.executors import Executor
from wheelchair_gym.evaluation.figures import write_figures
from wheelchair_gym.evaluation.html import write_html
from wheelchair_gym.evaluation.policies import PolicySpec
from wheelchair_gym.evaluation.records import EpisodeRecord, EpisodeResult
from wheelchair_gym.evaluation.report import build_report, git_revision, write_report
from wheelchair_gym.evaluation.runner import (
    Task,
    episode_revisions,
    run_suite,
    tasks_for,
    terminal_output,
)
from wheelchair_gym.evaluation.statistics import aggregate
from wheelchair_gym.evaluation.suites import Suite
from wheelchair_gym.io import check_writable, folder_lock


@dataclass(frozen=True)
class Evaluation:
    report: dict
    report_json: Path
    report_csv: Path
    html: Path
    figures: dict[str, list[Path]]


def _lowest_seed_records(tasks: list[Task], out_dir: Path) -> list[EpisodeRecord]:
    lowest: dict[tuple[str, str], Task] = {}
    for task in tasks:
        key = (task.policy.label, task.scenario.name)
        if key not in lowest or task.seed < lowest[key].seed:
            lowest[key] = task
    return [EpisodeRecord.load(t.stem(out_dir).with_suffix(".npz")) for t in lowest.values()]


def evaluate(
    suite: Suite,
    policies: list[PolicySpec],
    out_dir: Path,
    *,
    workers: int = 1,
    executor: Executor | None = None,
    progress: bool = True,
    figures: bool = True,
) -> Evaluation:
    """Run (or resume) ``policies`` on ``suite`` and write the report, figures and HTML page;
    the episodes run on ``executor`` (default: a local pool of ``workers``). The run holds the
    lock of ``out_dir`` throughout (:func:`wheelchair_gym.io.folder_lock`): a second run into
    it is refused."""
    out_dir = check_writable(Path(out_dir))
    with folder_lock(out_dir):
        results = run_suite(
            suite, policies, out_dir, workers=workers, executor=executor, progress=progress
        )
        if progress and not terminal_output():
            print(f"{suite.name}: writing the report, figures and page in {out_dir}", flush=True)
        return _write_outputs(suite, policies, out_dir, results, figures)


def _write_outputs(
    suite: Suite,
    policies: list[PolicySpec],
    out_dir: Path,
    results: list[EpisodeResult],
    figures: bool,
) -> Evaluation:
    """The report of ``results`` and, if ``figures``, the figures; then the HTML page."""
    tasks = tasks_for(suite, policies)
    report = build_report(
        results,
        suite=suite.name,
        version=__version__,
        git_revision=git_revision(),
        extra={
            "suite_source": suite.source,
            "policies": [p.label for p in policies],
            "episode_git_revisions": episode_revisions(tasks, out_dir),
        },
    )
    report["aggregate"] = aggregate(report)
    paths = write_report(report, out_dir)
    figs = {}
    if figures:
        records = _lowest_seed_records(tasks, out_dir)
        figs = write_figures(records, report, out_dir / "figures")
    page = write_html(report, figs, out_dir / "index.html")
    return Evaluation(report, paths["json"], paths["csv"], page, figs)
