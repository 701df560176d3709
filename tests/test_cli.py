"""The wheelchair-gym command: design and reproduce thesis."""

import json
import signal
import time
from pathlib import Path

import numpy as np
import pytest

from wheelchair_gym.cli import main
from wheelchair_gym.evaluation import runner
from wheelchair_gym.evaluation.policies import resolve_policy
from wheelchair_gym.evaluation.suites import load_suite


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
        "2tsm-thesis,ntsm",
        "--trajectories",
        "circle",
        "--duration",
        "3",
    ]
    assert main(argv) == 0
    rows = json.loads(report.read_text())["rows"]
    assert [(r["controller"], r["trajectory"]) for r in rows] == [
        ("2tsm-thesis", "circle"),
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


@pytest.mark.parametrize("plant", ["ideal", "real"])
def test_sim2sim_runs_the_plant_asked_for(tmp_path, plant, capsys):
    out = tmp_path / "s2s.json"
    argv = ["sim2sim", "--controllers", "2tsm", "--seconds", "2", "--plant", plant]
    assert main([*argv, "--json", str(out)]) == 0
    written = json.loads(out.read_text())
    assert written["plant"] == plant
    (row,) = written["rows"]
    assert row["controller"] == "2tsm" and row["iae_v_pybullet"] > 0
    printed = " ".join(capsys.readouterr().out.split())  # the console wraps long lines
    assert f"{plant} plant" in printed
    stated = "iae_ratio v and w within" if plant == "real" else "max_gap v 0.01"
    assert f"tolerance for the thesis 2TSM (2tsm-thesis): {stated}" in printed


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


SEEDS = 24
"""Episodes of the interrupted evaluation: many more than the two in flight when the signal lands,
so a run that drained its queue before exiting is told from one that stopped at once by the
episodes recorded, whatever the machine's load."""


@pytest.fixture
def evaluation(cli, tmp_path):
    """Start ``evaluate --workers 2`` in a process of its own and return it once its first
    episode is recorded; the process is killed at teardown if it still runs."""
    suite = tmp_path / "s.yaml"
    suite.write_text(
        f"name: s\nseeds: {list(range(SEEDS))}\nscenarios:\n  - name: lab\n"
        "    env_id: wheelchair_gym/DDMRTrack-v0\n"
        "    env: {backend: analytic, episode_length: 10.0}\n"
    )
    argv = ["evaluate", "--controller", "2tsm", "--suite", str(suite), "--workers", "2"]
    proc = cli.start([*argv, "--out", str(tmp_path / "out")])
    try:  # the workers compile their kernels before the first episode
        cli.wait_for(
            proc, lambda: bool(list(tmp_path.glob("out/episodes/2tsm/lab/seed*.json"))), 300
        )
        yield proc
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()


def _workers_of(pid):
    """The pool workers of process ``pid`` (Linux /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            ppid = (entry / "stat").read_text().rsplit(")", 1)[1].split()[1]
            cmdline = (entry / "cmdline").read_bytes()
        except (OSError, IndexError):
            continue
        if ppid == str(pid) and b"spawn_main" in cmdline:
            found.append(int(entry.name))
    return found


def _running(pid):
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_ctrl_c_stops_the_pool_at_once_keeps_what_finished_and_says_how_to_resume(
    evaluation, tmp_path
):
    workers = _workers_of(evaluation.pid)
    evaluation.send_signal(signal.SIGINT)
    output = evaluation.communicate(timeout=120)[0]  # a hang fails here
    assert evaluation.returncode == 130, output
    assert "interrupted after" in output and "run the same command again to resume" in output
    recorded = sorted(tmp_path.glob("out/episodes/2tsm/lab/seed*.json"))
    # before: every queued episode ran first
    assert 1 <= len(recorded) < SEEDS // 2 and not (tmp_path / "out/report.json").exists()
    assert len(workers) == 2 and not any(_running(w) for w in workers)
    suite = load_suite(tmp_path / "s.yaml")
    for path in recorded:
        task = runner.Task(suite.scenarios[0], resolve_policy("2tsm"), int(path.stem[4:]))
        assert runner._load_done(task, tmp_path / "out", task.fingerprint()) is not None


def test_a_second_ctrl_c_does_not_hang(evaluation):
    evaluation.send_signal(signal.SIGINT)
    time.sleep(0.05)
    evaluation.send_signal(signal.SIGINT)
    output = evaluation.communicate(timeout=120)[0]  # a hang fails here
    assert evaluation.returncode in (130, -signal.SIGINT), output  # 130 or dead by SIGINT


def test_workers_die_with_a_killed_parent(evaluation):
    workers = _workers_of(evaluation.pid)
    assert len(workers) == 2
    evaluation.kill()
    evaluation.wait()
    deadline = time.monotonic() + 5  # before: they ran on through the queue for a minute
    while any(_running(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_running(w) for w in workers)


def test_reused_episodes_of_another_revision_are_flagged(tmp_path, capsys, monkeypatch):
    """A resumed run whose episodes were recorded by another git revision says so: their
    settings match, so they are reused, but a change of the code is not in them."""
    suite = tmp_path / "s.yaml"
    suite.write_text(TINY_SUITE)
    argv = ["evaluate", "--controller", "2tsm", "--suite", str(suite), "--out", str(tmp_path)]
    monkeypatch.setattr(runner, "git_revision", lambda: "0ld0ld0")
    assert main(argv) == 0
    monkeypatch.undo()
    capsys.readouterr()
    assert main(argv) == 0
    text = " ".join(capsys.readouterr().out.split())
    from wheelchair_gym.evaluation.report import git_revision

    if git_revision() is None:  # outside a checkout there is nothing to compare
        assert "recorded by git revision" not in text
    else:
        assert "recorded by git revision(s) ['0ld0ld0']" in text and "to run them again" in text
        assert main(argv) == 0  # the same episodes, still flagged until they are run again


def test_servo_reports_a_lost_line_as_its_row_and_runs_the_rest(tmp_path, monkeypatch, capsys):
    from wheelchair_gym.evaluation import servo_checks

    def line(name, *args):
        if name == "lsm":
            raise servo_checks.LineLost("lsm: the straight line ended at t = 2.00 s")
        return servo_checks.StraightLine(0.01, 3.0, 12.0, 0.004)

    def step(name, *args):
        t = np.array([1.0, 2.0])
        return servo_checks.VelocityStep((0.5, 0.75), t, np.full(2, 0.5), np.full(2, 0.75))

    monkeypatch.setattr(servo_checks, "straight_line", line)
    monkeypatch.setattr(servo_checks, "velocity_step", step)
    out = tmp_path / "servo.json"
    argv = ["servo", "--controller", "lsm,pid", "--backend", "analytic", "--json", str(out)]
    assert main(argv) == 0
    lost, held = json.loads(out.read_text())
    assert lost["yaw_rate_std"] is None and "t = 2.00 s" in lost["line_lost"]
    assert lost["step_w_2s"] == 1.0  # its step still ran
    assert held["controller"] == "pid" and held["torque_std"] == 3.0
    assert held["line_met"] and held["step_met"] and not lost["line_met"] and lost["step_met"]
    assert "lost" in capsys.readouterr().out
