"""``table --aggregate`` and ``suite-check`` on small reports (docs/architecture.md §6)."""

import json
from pathlib import Path

import pytest

from wheelchair_gym.cli import main
from wheelchair_gym.evaluation.records import EpisodeResult
from wheelchair_gym.evaluation.report import build_report, load_report
from wheelchair_gym.evaluation.statistics import aggregate

ROOT = Path(__file__).resolve().parents[1]
TWO_SCENARIOS = """\
name: tiny
seeds: [0, 1]
scenarios:
  - name: lab
    env_id: wheelchair_gym/DDMRTrack-v0
    env: {backend: analytic, episode_length: 0.5, sensor_noise: 0.01}
  - name: lab-left
    env_id: wheelchair_gym/DDMRTrack-v0
    env: {backend: analytic, episode_length: 0.5, sensor_noise: 0.01,
          payload: {mass: 3.5, offset_y: 0.05}}
"""


@pytest.fixture(scope="module")
def tiny_report(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("tiny")
    suite = folder / "tiny.yaml"
    suite.write_text(TWO_SCENARIOS)
    out = folder / "out"
    argv = ["evaluate", "--controller", "2tsm,pid", "--suite", str(suite), "--out", str(out)]
    assert main(argv) == 0
    return out / "report.json"


def test_the_evaluator_writes_the_aggregate(tiny_report):
    report = json.loads(tiny_report.read_text())
    agg = report["aggregate"]
    assert set(agg["policies"]) == {"2tsm", "pid"}
    entry = agg["policies"]["pid"]["metrics"]["rmse_pos"]
    assert entry["ci_low"] <= entry["iqm"] <= entry["ci_high"]
    assert set(entry["normalised"]) == {"iqm", "ci_low", "ci_high", "n_scenarios"}
    assert agg["policies"]["2tsm"]["metrics"]["iae_v"]["improvement"]["p"] == 0.5
    assert set(agg["scenarios"]) == {"lab", "lab-left"}
    # read back and recomputed: the same numbers, bit for bit
    assert aggregate(load_report(tiny_report)) == agg


def test_the_page_shows_the_aggregate_tables_intervals_and_profiles(tiny_report):
    page = (tiny_report.parent / "index.html").read_text()
    assert "<h2>Aggregate</h2>" in page and "probability of beating 2tsm" in page
    assert 'alt="interval_estimates.png"' in page and 'alt="performance_profiles.png"' in page
    assert "<h2>aggregate statistics</h2>" in page


def test_table_aggregate_prints_one_row_per_policy(tiny_report, capsys):
    argv = ["table", "--report", str(tiny_report), "--aggregate", "--markdown"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "IQM over all episodes" in out and "normalised by 2tsm" in out
    assert out.count("| pid | 4 | 2 |") == 3 and out.count("| 2tsm | 4 | 2 |") == 3
    assert main(["table", "--report", str(tiny_report), "--aggregate"]) == 0
    assert "probability of beating 2tsm" in capsys.readouterr().out
    argv = ["table", "--report", str(tiny_report), "--aggregate", "--baseline", "pid"]
    assert main([*argv, "--controllers", "2tsm", "--markdown"]) == 0
    assert "(no pid in the report)" in capsys.readouterr().out
    assert main(["table", "--report", str(tiny_report), "--aggregate", "--pool"]) == 2
    assert "--aggregate and --pool do not go together" in capsys.readouterr().out


def test_suite_check_prints_a_table_and_exits_0(tiny_report, capsys):
    assert main(["suite-check", "--report", str(tiny_report)]) == 0
    out = capsys.readouterr().out
    assert "lab-left" in out and "separates" in out


def test_suite_check_lists_a_scenario_that_separates_nothing(tmp_path, capsys):
    values = {
        # "same": both policies spread over the same range; "apart": far apart
        ("2tsm", "same"): [1.0, 2.0, 3.0],
        ("pid", "same"): [1.5, 2.5, 2.0],
        ("2tsm", "apart"): [1.0, 1.1, 1.2],
        ("pid", "apart"): [5.0, 5.1, 5.2],
    }
    rows = [
        EpisodeResult(p, s, seed, {"rmse_pos": v, "success": 1.0})
        for (p, s), vs in values.items()
        for seed, v in enumerate(vs)
    ]
    path = tmp_path / "report.json"
    path.write_text(json.dumps(build_report(rows, suite="x", version="0", git_revision=None)))
    assert main(["suite-check", "--report", str(path), "--metrics", "rmse_pos,success"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "1 of 2 scenarios separate nothing on rmse_pos, success: same" in out


def test_suite_check_says_when_a_report_cannot_be_checked(tmp_path, capsys):
    assert main(["suite-check", "--report", str(tmp_path / "nope.json")]) == 2
    assert "does not exist" in capsys.readouterr().out
    corrupt = tmp_path / "corrupt.json"
    corrupt.write_text('{"suite": "x", "results": [')
    assert main(["suite-check", "--report", str(corrupt)]) == 2
    assert "is not valid JSON" in capsys.readouterr().out
    one = [EpisodeResult("2tsm", "s", 0, {"rmse_pos": 1.0})]
    lone = tmp_path / "lone.json"
    lone.write_text(json.dumps(build_report(one, suite="x", version="0", git_revision=None)))
    assert main(["suite-check", "--report", str(lone)]) == 2
    assert "needs at least two" in capsys.readouterr().out
    two = [EpisodeResult(p, "s", 0, {"rmse_pos": 1.0}) for p in ("2tsm", "pid")]
    single = tmp_path / "single.json"
    single.write_text(json.dumps(build_report(two, suite="x", version="0", git_revision=None)))
    assert main(["suite-check", "--report", str(single)]) == 0
    assert "one seed per policy, so no intervals: s" in capsys.readouterr().out


def test_gate_and_tables_read_old_reports_without_an_aggregate(tiny_report, tmp_path, capsys):
    # the committed baseline as a report of before the aggregate section existed
    committed = json.loads((ROOT / "baselines" / "ci.json").read_text())
    committed.pop("aggregate", None)
    before = tmp_path / "before.json"
    before.write_text(json.dumps(committed))
    assert main(["gate", "--report", str(before), "--baseline", str(before)]) == 0
    assert main(["table", "--report", str(before), "--aggregate", "--markdown"]) == 0
    assert "IQM over all episodes" in capsys.readouterr().out
    # a new report (with its aggregate) gated against itself and against an old-style copy
    old = json.loads(tiny_report.read_text())
    del old["aggregate"]
    (tmp_path / "old.json").write_text(json.dumps(old))
    assert (
        main(["gate", "--report", str(tiny_report), "--baseline", str(tmp_path / "old.json")]) == 0
    )
    assert (
        main(["gate", "--report", str(tmp_path / "old.json"), "--baseline", str(tiny_report)]) == 0
    )


def _report_file(folder: Path, name: str, rows: list[EpisodeResult]) -> Path:
    path = folder / name / "report.json"
    path.parent.mkdir()
    path.write_text(json.dumps(build_report(rows, suite="tiny", version="0", git_revision=None)))
    return path


def test_table_merges_reports_and_pools_training_seeds_into_one_row(tmp_path, capsys):
    base = [EpisodeResult("2tsm", "lab", s, {"rmse_pos": 1.0 + s, "success": 1.0}) for s in (0, 1)]
    runs = [
        EpisodeResult(f"agent_s{k}", "lab", s, {"rmse_pos": 0.5 + k + s, "success": 1.0})
        for k in (0, 1)
        for s in (0, 1)
    ]
    first = _report_file(tmp_path, "a", base + runs[:2])
    second = _report_file(tmp_path, "b", base + runs[2:])
    reports = f"{first},{second}"
    argv = ["table", "--report", reports, "--group", "agent=agent_s*", "--aggregate"]
    assert main([*argv, "--metrics", "rmse_pos", "--markdown"]) == 0
    out = capsys.readouterr().out
    assert out.count("| agent | 4 | 1 |") == 3 and out.count("| 2tsm | 2 | 1 |") == 3  # 2tsm once
    assert "| agent | 4 | 1 | 1.5 [" in out  # IQM of 0.5, 1.5, 1.5, 2.5
    argv[2] = f"{second},{first}"
    assert main([*argv, "--metrics", "rmse_pos", "--markdown"]) == 0
    assert capsys.readouterr().out == out  # the same episodes, the same intervals

    assert main(["table", "--report", reports, "--group", "x=nothing*"]) == 2
    assert "--group x=nothing* matches no policy" in capsys.readouterr().out
    assert main(["table", "--report", reports, "--group", "agent"]) == 2
    assert "--group needs LABEL=GLOB" in capsys.readouterr().out
    clash = [EpisodeResult("2tsm", "lab", 0, {"rmse_pos": 9.0, "success": 1.0})]
    other = _report_file(tmp_path, "c", clash)
    assert main(["table", "--report", f"{first},{other}"]) == 2
    assert "seed 0 differs from the same episode" in capsys.readouterr().out
