"""The evaluator end to end: runner (serial == parallel, resume), policies, reports, HTML, gate."""

import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from wheelchair_gym.evaluation import runner
from wheelchair_gym.evaluation.gate import regressions
from wheelchair_gym.evaluation.metrics import METRIC_NAMES
from wheelchair_gym.evaluation.pipeline import evaluate
from wheelchair_gym.evaluation.policies import resolve_policies, resolve_policy
from wheelchair_gym.evaluation.records import EpisodeRecord
from wheelchair_gym.evaluation.report import load_report
from wheelchair_gym.evaluation.suites import Scenario, Suite, parse_suite

TINY = """
name: tiny
seeds: [0, 1]
scenarios:
  - name: lab-left
    env_id: wheelchair_gym/DDMRTrack-v0
    env: {backend: analytic, payload: {mass: 3.5, offset_y: 0.05}, episode_length: 1.0,
          sensor_noise: 0.02}
  - name: chair-pybullet
    env_id: wheelchair_gym/WheelchairTrack-v0
    seeds: [0]
    env: {payload: {mass: 90.0, offset_x: 0.1}, episode_length: 1.0}
"""


@pytest.fixture(scope="module")
def suite():
    return parse_suite(TINY, "tiny")


def zero_torque(obs):
    """A callable policy: no torque at all."""
    return np.zeros(2, dtype=np.float32)


def test_serial_and_parallel_runs_give_identical_results(suite, tmp_path):
    policies = [resolve_policy("2tsm"), resolve_policy("pid")]
    serial = runner.run_suite(suite, policies, tmp_path / "a", workers=1, progress=False)
    parallel = runner.run_suite(suite, policies, tmp_path / "b", workers=2, progress=False)
    assert len(serial) == 2 * 3
    assert [r.to_dict() for r in serial] == [r.to_dict() for r in parallel]
    assert set(serial[0].metrics) == set(METRIC_NAMES)
    a = np.load(tmp_path / "a/episodes/2tsm/lab-left/seed1.npz")
    b = np.load(tmp_path / "b/episodes/2tsm/lab-left/seed1.npz")
    assert np.array_equal(a["torque"], b["torque"])


def test_interrupted_run_resumes_and_skips_recorded_episodes(suite, tmp_path, monkeypatch):
    policies = [resolve_policy("2tsm")]
    calls = []
    original = runner.run_episode

    def interrupted(scenario, policy, seed):
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append((scenario.name, seed))
        return original(scenario, policy, seed)

    monkeypatch.setattr(runner, "run_episode", interrupted)
    with pytest.raises(KeyboardInterrupt):
        runner.run_suite(suite, policies, tmp_path, progress=False)
    assert len(list(tmp_path.glob("episodes/**/*.json"))) == 2
    assert not list(tmp_path.glob("episodes/**/.*tmp*"))  # no half-written files
    first = list(calls)
    calls.clear()
    monkeypatch.setattr(
        runner, "run_episode", lambda sc, p, s: (calls.append((sc.name, s)), original(sc, p, s))[1]
    )
    results = runner.run_suite(suite, policies, tmp_path, progress=False)
    assert len(results) == 3 and len(calls) == 1 and calls[0] not in first
    fresh = runner.run_suite(suite, policies, tmp_path / "fresh", progress=False)
    assert [r.to_dict() for r in results] == [r.to_dict() for r in fresh]


def test_callable_policy_and_recorded_signals(suite):
    policy = resolve_policy("tests.test_evaluation:zero_torque")
    result, record = runner.run_episode(suite.scenarios[0], policy, 0)
    assert record.t.shape == (100,) and record.pose.shape == (100, 3)
    assert np.all(record.torque == 0.0)
    assert result.metrics["peak_torque"] == 0.0 and result.metrics["iae_v"] > 0


def test_unknown_policy_names_the_accepted_forms():
    with pytest.raises(ValueError, match="controller name"):
        resolve_policy("3tsm")
    with pytest.raises(ValueError, match="does not exist"):
        resolve_policy("missing_model.zip")
    with pytest.raises(ValueError, match="cannot import"):
        resolve_policy("tests.test_evaluation:nothing_here")


def test_sb3_model_with_vecnormalize_is_loaded_and_a_mismatch_fails_first(suite, tmp_path):
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    env = gym.make("wheelchair_gym/DDMRTrack-v0", backend="analytic", episode_length=1.0)
    venv = VecNormalize(DummyVecEnv([lambda: env]))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, seed=0, device="cpu")
    model.learn(64)
    model.save(tmp_path / "agent.zip")
    venv.save(tmp_path / "agent_vecnormalize.pkl")
    policy = resolve_policy(str(tmp_path / "agent.zip"))
    result, _ = runner.run_episode(suite.scenarios[0], policy, 0)
    assert np.isfinite(result.metrics["iae_v"])

    other = PPO("MlpPolicy", "Pendulum-v1", n_steps=64, batch_size=64, device="cpu")
    other.save(tmp_path / "pendulum.zip")
    with pytest.raises(ValueError, match=r"observation space Box.*vs env Box") as info:
        runner.run_suite(suite, [resolve_policy(str(tmp_path / "pendulum.zip"))], tmp_path)
    assert "(3,)" in str(info.value) and "(20,)" in str(info.value)
    assert not (tmp_path / "episodes").exists()  # failed before the first episode

    (tmp_path / "corrupt.zip").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="cannot load"):
        runner.run_suite(suite, [resolve_policy(str(tmp_path / "corrupt.zip"))], tmp_path)


def test_report_csv_html_and_figures(suite, tmp_path):
    out = evaluate(
        suite, [resolve_policy("2tsm"), resolve_policy("ntsm")], tmp_path, progress=False
    )
    report = load_report(out.report_json)
    assert {"suite", "version", "git_revision", "results", "summary"} <= set(report)
    assert len(report["results"]) == 6
    assert {tuple(sorted(r)) for r in report["results"]} == {
        ("controller", "metrics", "scenario", "seed")
    }
    pair = next(p for p in report["summary"]["pairs"] if p["scenario"] == "lab-left")
    assert pair["n"] == 2 and set(pair["std"]) == set(METRIC_NAMES)
    assert len(out.report_csv.read_text().splitlines()) == 1 + 6
    page = out.html.read_text()
    # the overview, the two aggregate figures (intervals, profiles), three per scenario
    assert page.count("data:image/png;base64,") == 1 + 2 + 3 * 2 and "lab-left" in page
    for paths in out.figures.values():
        for path in paths:
            assert path.stat().st_size > 5000


def test_corrupt_report_names_the_file(tmp_path):
    path = tmp_path / "report.json"
    path.write_text('{"suite": "x", "results": [')
    with pytest.raises(ValueError, match="not valid JSON"):
        load_report(path)
    path.write_text(json.dumps({"suite": "x"}))
    with pytest.raises(ValueError, match="lacks the key"):
        load_report(path)


def _report(values):
    rows = [
        {"controller": "2tsm", "scenario": "s", "seed": i, "metrics": dict(v)}
        for i, v in enumerate(values)
    ]
    return {
        "suite": "s",
        "version": "0",
        "git_revision": None,
        "created": "",
        "results": rows,
        "summary": {},
    }


def test_gate_flags_only_regressions_beyond_tolerance():
    base = _report([{"iae_v": 1.0, "success": 1.0, "sse_w": -0.01}])
    assert regressions(_report([{"iae_v": 1.04, "success": 1.0, "sse_w": 0.0104}]), base) == []
    found = regressions(_report([{"iae_v": 1.2, "success": 0.0, "sse_w": -0.02}]), base)
    assert {r.metric for r in found} == {"iae_v", "success", "sse_w"}
    assert "iae_v = 1.2" in next(r for r in found if r.metric == "iae_v").describe()
    missing = regressions(_report([{"iae_v": 1.0}]), base)
    assert {r.metric for r in missing} == {"success", "sse_w"}
    with pytest.raises(ValueError, match="tolerance"):
        regressions(base, base, tolerance=-1)


def test_resume_reruns_an_episode_whose_scenario_changed(suite, tmp_path, monkeypatch):
    policies = [resolve_policy("2tsm")]
    one = parse_suite(TINY.replace("seeds: [0, 1]", "seeds: [0]"), "one")
    first = runner.run_suite(one, policies, tmp_path, progress=False)
    edited = parse_suite(TINY.replace("seeds: [0, 1]", "seeds: [0]").replace("3.5", "2.0"), "e")
    calls = []
    original = runner.run_episode
    monkeypatch.setattr(
        runner, "run_episode", lambda sc, p, s: (calls.append(sc.name), original(sc, p, s))[1]
    )
    second = runner.run_suite(edited, policies, tmp_path, progress=False)
    assert calls == ["lab-left"]  # the unchanged PyBullet scenario was reused
    assert first[1].metrics != second[1].metrics


@pytest.fixture(scope="module")
def two_agents(tmp_path_factory):
    """Two untrained PPO models saved as ``runs/a/agent.zip`` and ``runs/b/agent.zip``, as two
    ``train`` runs leave them."""
    from stable_baselines3 import PPO

    root = tmp_path_factory.mktemp("runs")
    env = gym.make("wheelchair_gym/DDMRTrack-v0", backend="analytic", episode_length=1.0)
    paths = []
    for seed, name in enumerate("ab"):
        path = root / name / "agent.zip"
        path.parent.mkdir()
        PPO("MlpPolicy", env, n_steps=64, batch_size=64, seed=seed, device="cpu").save(path)
        paths.append(str(path))
    return paths


def test_models_of_the_same_file_name_get_labels_and_episodes_of_their_own(
    suite, tmp_path, two_agents
):
    policies = resolve_policies(two_agents)
    assert [p.label for p in policies] == ["a/agent", "b/agent"]
    lab = Suite("lab", suite.scenarios[:1])
    out = evaluate(lab, policies, tmp_path, progress=False, figures=False)
    rows = out.report["results"]
    assert sorted({r["controller"] for r in rows}) == ["a/agent", "b/agent"] and len(rows) == 4
    by_label = {r["controller"]: r["metrics"]["peak_torque"] for r in rows if r["seed"] == 0}
    assert by_label["a/agent"] != by_label["b/agent"]  # two models, two results
    assert len(list(tmp_path.glob("episodes/*/lab-left/seed*.json"))) == 4


def test_a_policy_twice_or_a_label_unfit_for_a_folder_is_refused_before_any_work(
    suite, tmp_path, two_agents
):
    with pytest.raises(ValueError, match="given more than once"):
        runner.run_suite(suite, resolve_policies([two_agents[0]] * 2), tmp_path, progress=False)
    bad = tmp_path / "my agent.zip"
    bad.write_bytes(Path(two_agents[0]).read_bytes())
    with pytest.raises(ValueError, match="label 'my agent' is not usable as a folder name"):
        runner.run_suite(suite, resolve_policies([str(bad)]), tmp_path, progress=False)
    outside = Scenario("../x", "wheelchair_gym/DDMRTrack-v0", {"backend": "analytic"})
    with pytest.raises(ValueError, match="scenario name '../x' is not usable"):
        runner.run_suite(Suite("s", (outside,)), [resolve_policy("pid")], tmp_path, progress=False)
    assert not (tmp_path / "episodes").exists() and not (tmp_path.parent / "x").exists()


def test_corrupt_or_unverifiable_episode_files_are_run_again_with_a_warning(
    tmp_path, monkeypatch, caplog
):
    three = parse_suite(TINY.replace("seeds: [0, 1]", "seeds: [0, 1, 2, 3]"), "three")
    three = Suite("three", three.scenarios[:1])
    policies = [resolve_policy("2tsm")]
    first = runner.run_suite(three, policies, tmp_path, progress=False)
    folder = tmp_path / "episodes/2tsm/lab-left"
    edited = json.loads((folder / "seed0.json").read_text())
    edited["metrics"]["iae_v"] = float("nan")
    (folder / "seed0.json").write_text(json.dumps(edited))
    npz = (folder / "seed1.npz").read_bytes()
    (folder / "seed1.npz").write_bytes(npz[: len(npz) // 2])
    old = json.loads((folder / "seed2.json").read_text())
    del old["checksum"], old["record_sha256"]
    (folder / "seed2.json").write_text(json.dumps(old))
    calls = []
    original = runner.run_episode
    monkeypatch.setattr(
        runner, "run_episode", lambda sc, p, s: (calls.append(s), original(sc, p, s))[1]
    )
    with caplog.at_level("WARNING", logger=runner.__name__):
        again = runner.run_suite(three, policies, tmp_path, progress=False)
    assert sorted(calls) == [0, 1, 2]  # seed 3 verified and reused
    assert [r.to_dict() for r in again] == [r.to_dict() for r in first]
    messages = "\n".join(caplog.messages)
    assert f"{folder / 'seed0.json'} does not match its checksum" in messages
    assert f"{folder / 'seed1.npz'} does not match the checksum" in messages
    assert f"{folder / 'seed2.json'} has no checksum" in messages
    assert messages.count("running the episode again") == 3
    (folder / "seed1.npz").write_bytes(npz[: len(npz) // 2])
    with pytest.raises(ValueError, match="not a readable episode record"):
        EpisodeRecord.load(folder / "seed1.npz")


def test_an_edited_callable_policy_runs_again(suite, tmp_path, monkeypatch):
    module = tmp_path / "edited_policy.py"
    module.write_text("import numpy as np\n\ndef act(obs):\n    return np.zeros(2, np.float32)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    lab = Suite("lab", suite.scenarios[:1])
    policies = [resolve_policy("edited_policy:act")]
    first = runner.run_suite(lab, policies, tmp_path / "out", progress=False)
    module.write_text(module.read_text().replace("np.zeros(2, np.float32)", "np.full(2, 0.25)"))
    monkeypatch.delitem(sys.modules, "edited_policy")  # as a new process would import it
    calls = []
    original = runner.run_episode
    monkeypatch.setattr(
        runner, "run_episode", lambda sc, p, s: (calls.append(s), original(sc, p, s))[1]
    )
    second = runner.run_suite(lab, policies, tmp_path / "out", progress=False)
    assert calls == [0, 1]
    assert [r.metrics["peak_torque"] for r in first] == [0.0, 0.0]
    assert all(r.metrics["peak_torque"] > 0 for r in second)
    calls.clear()
    runner.run_suite(lab, policies, tmp_path / "out", progress=False)
    assert calls == []  # unchanged since: reused
