"""The CLI under faults and odd input: two runs into one folder, a missing rl extra, a full
disk, odd flag values and empty lists, output that is not a terminal, durable writes, and a
report made outside a git checkout."""

from __future__ import annotations

import builtins
import errno
import io
import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from wheelchair_gym import __version__
from wheelchair_gym.cli import main
from wheelchair_gym.evaluation import pipeline, runner
from wheelchair_gym.evaluation.policies import resolve_policies
from wheelchair_gym.evaluation.suites import load_suite
from wheelchair_gym.io import LOCK_NAME, NoSpaceError, folder_lock, save_atomic, write_json_atomic

ROOT = Path(__file__).resolve().parents[1]


def _suite(tmp_path: Path, seeds: int = 1, seconds: float = 0.5, file: str = "s.yaml") -> Path:
    """A suite ``s`` of one scenario on the analytic backend."""
    path = tmp_path / file
    path.write_text(
        f"name: s\nseeds: {list(range(seeds))}\nscenarios:\n  - name: lab\n"
        "    env_id: wheelchair_gym/DDMRTrack-v0\n"
        f"    env: {{backend: analytic, episode_length: {seconds}}}\n"
    )
    return path


def _evaluate(suite: Path, out: Path, controllers: str = "2tsm", *extra: str) -> list[str]:
    return ["evaluate", "--controller", controllers, "--suite", str(suite), "--out", str(out),
            *extra]  # fmt: skip


def _printed(capsys) -> str:
    """What the command printed, its line wrapping undone."""
    captured = capsys.readouterr()
    return " ".join((captured.out + captured.err).split())


# ------------------------------------------------------------------ one run per output folder


def test_a_second_evaluate_into_a_busy_out_is_refused_and_a_killed_runs_lock_is_taken_over(
    cli,
    tmp_path,
):
    suite = _suite(tmp_path, seeds=40, seconds=4.0)  # busy for longer than the test needs
    out = tmp_path / "out"
    first = cli.start(_evaluate(suite, out), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    second = resolve_policies(["pid"])
    try:
        cli.wait_for(first, lambda: bool(list(out.glob("episodes/2tsm/lab/seed*.json"))), 60)
        recorded = {p: p.read_bytes() for p in out.glob("episodes/**/*.*")}
        with pytest.raises(ValueError) as refused:
            pipeline.evaluate(load_suite(suite), second, out, progress=False)
        text = str(refused.value)
        assert f"{out} is in use by another run (pid {first.pid} on {socket.gethostname()}" in text
        assert f"holds its lock {out / LOCK_NAME}" in text and "give another --out" in text
        assert "evaluate --controller 2tsm" in text  # the command of the run that holds it
        assert not (out / "episodes" / "pid").exists()  # the refused run wrote nothing
        assert all(p.read_bytes() == data for p, data in recorded.items())
    finally:
        first.kill()
        first.wait()
    assert (out / LOCK_NAME).exists()  # left behind by the killed run
    one_seed = load_suite(_suite(tmp_path, seeds=1, seconds=4.0, file="one.yaml"))
    done = pipeline.evaluate(one_seed, second, out, progress=False, figures=False)
    assert done.report["summary"]["n_episodes"] == 1 and not (out / LOCK_NAME).exists()


def test_a_lock_file_naming_a_dead_process_is_taken_over(tmp_path, capsys):
    suite = _suite(tmp_path)
    out = tmp_path / "out"
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    out.mkdir()
    stale = {"pid": gone.pid, "host": socket.gethostname(), "started": "then", "command": "x"}
    (out / LOCK_NAME).write_text(json.dumps(stale))
    assert main(_evaluate(suite, out)) == 0
    assert (out / "report.json").exists() and not (out / LOCK_NAME).exists()


def test_a_held_lock_refuses_evaluate_with_exit_2_and_is_released_after(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    with folder_lock(out) as lock:
        assert json.loads(lock.read_text())["pid"] == os.getpid()
        assert main(_evaluate(_suite(tmp_path), out)) == 2
        text = _printed(capsys)
        assert f"error: {out} is in use by another run (pid {os.getpid()} on " in text
        assert not (out / "report.json").exists()
    assert not lock.exists()
    assert main(_evaluate(_suite(tmp_path), out)) == 0


# ------------------------------------------------------------------------ without the rl extra

BLOCK_RL = """
import sys


class _NoRL:
    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in {"stable_baselines3", "sb3_contrib", "torch"}:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None


sys.meta_path.insert(0, _NoRL())
"""
RL_EXTRA = 'pip install "wheelchair-gym[rl]"'


@pytest.fixture
def no_rl(tmp_path):
    """Environment variables for a subprocess in which the rl extra cannot be imported."""
    hook = tmp_path / "hook"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(BLOCK_RL)
    env = {"PYTHONPATH": f"{hook}{os.pathsep}{ROOT}"}
    blocked = subprocess.run(
        [sys.executable, "-c", "import torch"],
        env={**os.environ, **env},
        capture_output=True,
        text=True,
    )
    assert "No module named 'torch'" in blocked.stderr
    return env


def test_without_the_rl_extra_help_and_evaluate_work(cli, no_rl, tmp_path):
    done = cli.run("--help", env=no_rl)
    assert done.returncode == 0, done.stderr
    assert "evaluate" in done.stdout and RL_EXTRA in " ".join(done.stdout.split())
    out = tmp_path / "out"
    done = cli.run(*_evaluate(_suite(tmp_path), out, "2tsm,pid"), env=no_rl)
    assert done.returncode == 0, done.stdout + done.stderr
    assert json.loads((out / "report.json").read_text())["summary"]["n_episodes"] == 2


def test_without_the_rl_extra_compare_scores_the_controllers_and_names_the_extra(
    cli, no_rl, tmp_path
):
    out = tmp_path / "out"
    done = cli.run("compare", "--suite", str(_suite(tmp_path, seconds=0.2)), "--out", str(out),
                env=no_rl)  # fmt: skip
    text = " ".join(done.stdout.split())
    assert done.returncode == 0, done.stdout + done.stderr
    assert "warning: scoring the shipped agents" in text and RL_EXTRA in text
    assert "scoring the built-in controllers only" in text
    assert "2tsm-thesis" in json.loads((out / "report.json").read_text())["summary"]["controllers"]


@pytest.mark.parametrize("command", ["train", "sweep", "agent"])
def test_without_the_rl_extra_what_needs_it_names_the_extra(cli, no_rl, tmp_path, command):
    agent = tmp_path / "agent.zip"
    agent.write_bytes(b"not read")
    argv = {
        "train": ["train", "--config", "residual_ppo", "--out", str(tmp_path / "run")],
        "sweep": ["sweep", "--config", "residual_ppo", "--out", str(tmp_path / "sweep")],
        "agent": _evaluate(_suite(tmp_path), tmp_path / "out", str(agent)),
    }[command]
    done = cli.run(*argv, env=no_rl)
    text = " ".join((done.stdout + done.stderr).split())
    assert done.returncode == 2, text
    assert "needs stable-baselines3 and torch, the rl extra" in text and RL_EXTRA in text
    missing = ("No module named 'stable_baselines3'", "No module named 'torch'")
    assert any(m in text for m in missing) and "Traceback" not in text


# ------------------------------------------------------------------------------- a full disk


class _FullFile:
    """A file opened for writing on a disk with ``room`` bytes left."""

    def __init__(self, file, room: int) -> None:
        self._file, self._room = file, room

    def write(self, data) -> int:
        if len(data) > self._room:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        self._room -= len(data)
        return self._file.write(data)

    def __getattr__(self, name):
        return getattr(self._file, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self._file.close()


def _fill_disk(monkeypatch, full: str, room: int = 1000) -> None:
    """Make every file opened for writing whose path contains ``full`` fail with ENOSPC once
    ``room`` bytes are written (``open`` is what numpy's zip, matplotlib and pathlib write
    through)."""
    real = builtins.open

    def opener(file, mode="r", *args, **kwargs):
        opened = real(file, mode, *args, **kwargs)
        writing = isinstance(file, (str, os.PathLike)) and any(m in mode for m in "wax+")
        return _FullFile(opened, room) if writing and full in str(file) else opened

    monkeypatch.setattr(builtins, "open", opener)
    monkeypatch.setattr(io, "open", opener)


def test_save_atomic_on_a_full_disk_names_the_file_and_changes_nothing(tmp_path, monkeypatch):
    path = write_json_atomic(tmp_path / "a.json", {"old": True})
    _fill_disk(monkeypatch, str(tmp_path), room=10)
    with pytest.raises(NoSpaceError) as caught:
        write_json_atomic(path, {"new": list(range(100))})
    assert caught.value.errno == errno.ENOSPC and isinstance(caught.value, ValueError)
    assert str(caught.value).startswith(f"no space left on the device for {path} (")
    assert f"MB free in {tmp_path}" in str(caught.value) and f"{path} is unchanged" in str(
        caught.value
    )
    monkeypatch.undo()
    assert json.loads(path.read_text()) == {"old": True}
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]  # no temporary file left


@pytest.mark.parametrize("full", ["episodes", "figures", ".report."])
def test_evaluate_on_a_full_disk_says_which_file_keeps_the_report_and_resumes(
    tmp_path, monkeypatch, capsys, full
):
    suite = _suite(tmp_path, seconds=0.3)
    out = tmp_path / "out"
    assert main(_evaluate(suite, out, "2tsm")) == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    capsys.readouterr()
    _fill_disk(monkeypatch, full)
    assert main(_evaluate(suite, out, "2tsm,pid")) == 2
    monkeypatch.undo()
    text = _printed(capsys)
    written = {"episodes": out / "episodes" / "pid", "figures": out / "figures",
               ".report.": out / "report.json"}[full]  # fmt: skip
    assert f"error: no space left on the device for {written}" in text, text
    assert "free some space or choose another folder" in text and "Traceback" not in text
    report = json.loads((out / "report.json").read_text())
    if full == "figures":  # the report was complete before the figures: it is the new one
        assert report["summary"]["controllers"] == ["2tsm", "pid"]
    for path, data in before.items():
        if full != "figures" or path.stem != "report":
            assert path.read_bytes() == data, path  # nothing was overwritten, nothing corrupted
    assert not [p for p in out.rglob(".*")]  # no temporary file, no lock
    assert main(_evaluate(suite, out, "2tsm,pid")) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["summary"]["controllers"] == ["2tsm", "pid"]


# --------------------------------------------------------------------------- odd flag values


def test_a_huge_sweep_seed_range_is_refused_at_once(cli, tmp_path):
    argv = ["sweep", "--config", "residual_ppo", "--seeds", "0-100000000000"]
    argv += ["--out", str(tmp_path)]
    done = cli.run(*argv, timeout=60)  # the bound on a hang: expanding the range would not end
    text = " ".join((done.stdout + done.stderr).split())
    assert done.returncode == 2, text
    assert "argument --seeds: '0-100000000000' is 100000000001 seeds" in text
    assert "a sweep takes at most 1000: give a smaller range, such as 0-4" in text


def test_an_unreachable_ray_address_is_refused_within_seconds(cli, tmp_path):
    pytest.importorskip("ray")
    with socket.socket() as free:  # a port nothing listens on once closed
        free.bind(("127.0.0.1", 0))
        port = free.getsockname()[1]
    address = f"127.0.0.1:{port}"
    argv = _evaluate(_suite(tmp_path), tmp_path / "out", "2tsm", "--executor", "ray")
    done = cli.run(*argv, "--ray-address", address, timeout=60)  # before: minutes without a word
    text = " ".join(done.stdout.split())
    assert done.returncode == 2, text + done.stderr
    assert f"--ray-address {address}: no Ray cluster answers at 127.0.0.1 port {port}" in text
    assert "start the cluster there (ray start --head on that machine)" in text


@pytest.mark.parametrize(
    ("policy", "message"),
    [
        ("os:sep", "policy 'os:sep' is a str, not callable: give package.module:function"),
        ("os:getcwd", "policy 'os:getcwd' cannot be called with an observation"),
        (":x", "cannot import policy callable ':x'"),
    ],
)
def test_a_policy_that_is_not_a_function_of_the_observation_is_refused(
    tmp_path, capsys, policy, message
):
    assert main(_evaluate(_suite(tmp_path), tmp_path / "out", policy)) == 2
    text = _printed(capsys)
    assert message in text and "TypeError" not in text


def test_render_refuses_a_negative_seed(tmp_path, capsys):
    assert main(["render", "--seed", "-1", "--out", str(tmp_path / "a.gif")]) == 2
    assert "error: seed must be an integer >= 0 (the episode's random seed), got -1" in _printed(
        capsys
    )
    assert not (tmp_path / "a.gif").exists()


# ------------------------------------------------------------------------------- empty lists


@pytest.mark.parametrize(
    "argv",
    [
        ["evaluate", "--controller", ",", "--suite", "quick", "--out", "OUT"],
        ["evaluate", "--controller", "2tsm", "--suite", "quick", "--out", "OUT", "--metrics", ","],
        ["table", "--report", "r.json", "--controllers", " , "],
    ],
)
def test_an_empty_list_is_refused(tmp_path, capsys, argv):
    argv = [str(tmp_path / "out") if a == "OUT" else a for a in argv]
    with pytest.raises(SystemExit) as caught:
        main(argv)
    assert caught.value.code == 2
    assert "expected a comma-separated list of one or more names (e.g. a,b), got" in _printed(
        capsys
    )
    assert not (tmp_path / "out").exists()


def test_evaluating_no_policy_is_refused_before_any_file(tmp_path):
    with pytest.raises(ValueError, match="no policies to evaluate on suite 's': give at least one"):
        pipeline.evaluate(load_suite(_suite(tmp_path)), [], tmp_path / "out", progress=False)
    assert not list((tmp_path / "out").iterdir())


# ------------------------------------------------------------------ output that is no terminal


def test_progress_lines_every_tenth_of_the_episodes_when_output_is_no_terminal(tmp_path, capsys):
    suite = _suite(tmp_path, seeds=20, seconds=0.1)
    assert main(_evaluate(suite, tmp_path / "out")) == 0
    lines = capsys.readouterr().out.splitlines()
    progress = [line for line in lines if line.startswith("s: ")]
    assert progress[0] == "s: 20 of 20 episodes to run"
    shares = [line.split("episodes (")[1].split(" %")[0] for line in progress[1:-1]]
    assert shares == [str(10 * k) for k in range(1, 11)]
    assert progress[-1].startswith("s: writing the report, figures and page in")


def test_progress_lines_at_least_every_interval(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(runner, "LINE_EVERY_S", 0.0)
    suite = _suite(tmp_path, seeds=5, seconds=0.1)
    assert main(_evaluate(suite, tmp_path / "out")) == 0
    out = capsys.readouterr().out
    assert [f"s: {k}/5 episodes" in out for k in range(1, 6)] == [True] * 5


# ---------------------------------------------------------------------------- durable writes


def test_save_atomic_flushes_the_file_before_the_rename_and_the_folder_after(tmp_path, monkeypatch):
    events = []
    fsync, replace = os.fsync, os.replace

    def record_fsync(fd):
        st = os.fstat(fd)
        events.append(("fsync", (st.st_dev, st.st_ino)))
        fsync(fd)

    def record_replace(src, dst):
        events.append(("replace", Path(dst)))
        replace(src, dst)

    monkeypatch.setattr(os, "fsync", record_fsync)
    monkeypatch.setattr(os, "replace", record_replace)
    path = save_atomic(tmp_path / "a.txt", lambda tmp: tmp.write_text("x"))
    monkeypatch.undo()
    inode = {p: (os.stat(p).st_dev, os.stat(p).st_ino) for p in (path, tmp_path)}
    assert events == [("fsync", inode[path]), ("replace", path), ("fsync", inode[tmp_path])]


# --------------------------------------------------------------------- outside a git checkout


def test_the_html_page_outside_a_git_checkout_names_the_package_version(tmp_path, monkeypatch):
    suite = load_suite(_suite(tmp_path, seconds=0.2))
    policies = resolve_policies(["2tsm"])
    monkeypatch.setattr(pipeline, "git_revision", lambda: None)
    page = pipeline.evaluate(suite, policies, tmp_path / "a", progress=False, figures=False).html
    text = page.read_text()
    assert "git revision None" not in text
    assert f"package version {__version__} (not run from a git checkout, so no revision)" in text
    monkeypatch.setattr(pipeline, "git_revision", lambda: "abc1234")
    page = pipeline.evaluate(suite, policies, tmp_path / "b", progress=False, figures=False).html
    assert "git revision abc1234," in page.read_text()


def test_the_cli_parser_imports_neither_torch_nor_sb3():
    code = (
        "import sys\n"
        "from wheelchair_gym.cli import build_parser\n"
        "build_parser()\n"
        "print(sorted(m for m in ('torch', 'stable_baselines3') if m in sys.modules))\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "[]"


def test_tune_refuses_a_negative_seed(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["tune", "--controller", "pid", "--seed", "-1"])
    assert stop.value.code == 2
    assert "--seed must be an integer >= 0" in capsys.readouterr().err
