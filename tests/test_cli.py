"""The wheelchair-gym command: design and reproduce thesis."""

import json

import numpy as np
import pytest

from wheelchair_gym.cli import main


def test_design_json_reports_thesis_values(capsys):
    assert main(["design", "--alpha", "3/5", "--t-conv", "2", "--x0", "5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["gamma1"] == pytest.approx(9.92, abs=0.01)
    assert out["gamma2"] == pytest.approx(12.8, abs=0.01)
    assert out["beta"] == pytest.approx(3 / 7)
    assert out["t_conv_numeric_on_curve"] == pytest.approx(2.0, rel=1e-2)
    assert out["t_conv_numeric_from_rest"] > 2.5


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["design", "--alpha", "4/5", "--t-conv", "2", "--x0", "5"], "odd"),
        (["design", "--alpha", "0.6", "--t-conv", "0", "--x0", "5"], "t_conv"),
        (["design", "--alpha", "0.6", "--t-conv", "2", "--x0", "0"], "x0"),
        (["reproduce", "thesis", "--controllers", "mpc"], "unknown controllers"),
    ],
)
def test_bad_input_exits_2_with_the_reason(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().out


def test_reproduce_writes_json_rows_and_figures(tmp_path):
    report = tmp_path / "thesis.json"
    argv = [
        "reproduce",
        "thesis",
        "--out",
        str(tmp_path),
        "--json",
        str(report),
        "--controllers",
        "2tsm,ntsm",
        "--trajectories",
        "circle",
        "--duration",
        "3",
    ]
    assert main(argv) == 0
    rows = json.loads(report.read_text())["rows"]
    assert [(r["controller"], r["trajectory"]) for r in rows] == [
        ("2tsm", "circle"),
        ("ntsm", "circle"),
    ]
    for row in rows:
        assert set(row) == {
            "controller",
            "trajectory",
            "iae_v",
            "iae_w",
            "sse_v",
            "sse_w",
            "tv_torque",
        }
    for name in ("circle_path.png", "circle_torque.png", "circle_velocity_error.png"):
        assert (tmp_path / name).stat().st_size > 10_000


def _write_report(path, iae_v):
    row = {"controller": "2tsm", "scenario": "s", "seed": 0, "metrics": {"iae_v": iae_v}}
    report = {
        "suite": "s",
        "version": "0",
        "git_revision": None,
        "created": "",
        "results": [row],
        "summary": {},
    }
    path.write_text(json.dumps(report))
    return path


def test_gate_exits_1_with_the_regressed_metrics_and_0_otherwise(tmp_path, capsys):
    base = _write_report(tmp_path / "base.json", 1.0)
    good = _write_report(tmp_path / "good.json", 1.01)
    bad = _write_report(tmp_path / "bad.json", 2.0)
    assert main(["gate", "--report", str(good), "--baseline", str(base)]) == 0
    assert "gate passed" in capsys.readouterr().out
    assert main(["gate", "--report", str(bad), "--baseline", str(base)]) == 1
    out = capsys.readouterr().out
    assert "2tsm on s: iae_v = 2" in out and "baseline 1" in out
    assert main(["gate", "--report", str(bad), "--baseline", str(base), "--tolerance", "1.5"]) == 0


def test_gate_on_a_missing_report_is_a_clear_error(tmp_path, capsys):
    base = _write_report(tmp_path / "base.json", 1.0)
    assert main(["gate", "--report", str(tmp_path / "nope.json"), "--baseline", str(base)]) == 2
    assert "does not exist" in capsys.readouterr().out


def test_evaluate_writes_report_and_table(tmp_path, capsys):
    suite = tmp_path / "s.yaml"
    suite.write_text(
        "name: s\nscenarios:\n  - name: lab\n    env_id: wheelchair_gym/DDMRTrack-v0\n"
        "    env: {backend: analytic, episode_length: 0.5}\n"
    )
    out = tmp_path / "out"
    args = ["evaluate", "--controller", "2tsm,pid", "--suite", str(suite), "--out", str(out)]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "index.html" in text and "pid" in text
    assert (out / "report.json").exists() and (out / "index.html").exists()
    assert main(["table", "--report", str(out / "report.json"), "--markdown"]) == 0
    table = capsys.readouterr().out
    assert table.startswith("| scenario | controller |") and "| lab | 2tsm | 1 |" in table
    report = str(out / "report.json")
    assert main(["table", "--report", report, "--scenarios", "lab", "--markdown"]) == 0
    assert "| lab | pid |" in capsys.readouterr().out
    assert main(["table", "--report", report, "--scenarios", "l*", "--pool", "--markdown"]) == 0
    assert "| l* (1 scenarios) | 2tsm | 1 |" in capsys.readouterr().out
    assert main(["table", "--report", report, "--controllers", "pid", "--markdown"]) == 0
    assert "2tsm" not in capsys.readouterr().out
    assert main(["table", "--report", report, "--controllers", "9tsm"]) == 2
    assert "no controller(s) ['9tsm']" in capsys.readouterr().out
    assert main(["table", "--report", report, "--scenarios", "nope"]) == 2
    assert "no scenario(s) ['nope']" in capsys.readouterr().out
    assert main(["evaluate", "--controller", "9tsm", "--suite", str(suite), "--out", str(out)]) == 2
    assert "unknown policy" in capsys.readouterr().out


TINY_SUITE = (
    "name: s\nscenarios:\n  - name: lab\n    env_id: wheelchair_gym/DDMRTrack-v0\n"
    "    env: {backend: analytic, episode_length: 0.5}\n"
)


def nan_action(obs):
    """A callable policy whose actions are not finite."""
    return np.array([np.nan, 0.0], dtype=np.float32)


def test_evaluate_refuses_bad_arguments_and_an_unwritable_out_before_any_episode(tmp_path, capsys):
    suite = tmp_path / "s.yaml"
    suite.write_text(TINY_SUITE)
    out = tmp_path / "out"
    base = ["evaluate", "--controller", "2tsm", "--suite", str(suite), "--workers", "2"]
    assert main([*base, "--out", str(out), "--metrics", "iae_vv"]) == 2
    assert "unknown metric(s) ['iae_vv']" in capsys.readouterr().out
    assert not out.exists()
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    assert main([*base, "--out", str(blocker / "out")]) == 2
    text = " ".join(capsys.readouterr().out.split())
    assert f"output folder {blocker / 'out'} is not writable" in text
    assert main([*base, "--out", str(blocker)]) == 2
    assert "is not writable" in capsys.readouterr().out


def test_error_text_keeps_its_square_brackets(tmp_path, capsys):
    suite = tmp_path / "s.yaml"
    suite.write_text(TINY_SUITE)
    policy = "tests.test_cli:nan_action"
    argv = ["evaluate", "--controller", policy, "--suite", str(suite), "--out", str(tmp_path)]
    assert main(argv) == 2
    assert "action must be finite, got [[nan, 0.0]];" in " ".join(capsys.readouterr().out.split())


def test_gate_on_a_report_of_another_suite_says_suite_mismatch(tmp_path, capsys):
    base = _write_report(tmp_path / "base.json", 1.0)
    other = json.loads(_write_report(tmp_path / "other.json", 1.0).read_text())
    other["suite"] = "quick"
    (tmp_path / "other.json").write_text(json.dumps(other))
    assert main(["gate", "--report", str(tmp_path / "other.json"), "--baseline", str(base)]) == 2
    out = capsys.readouterr().out
    assert "suite mismatch" in out and "'quick'" in out and "regressed" not in out
