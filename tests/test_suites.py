"""Suite files: the shipped ones load, user files work the same, bad files name the problem."""

import numpy as np
import pytest

from wheelchair_gym.envs import ENV_IDS
from wheelchair_gym.evaluation.suites import load_suite, parse_suite, suite_names

GOOD = """
name: mine
seeds: [3, 4]
scenarios:
  - name: lab-left
    env_id: wheelchair_gym/DDMRTrack-v0
    env: {backend: analytic, payload: {mass: 3.5, offset_y: 0.05}, episode_length: 2.0}
  - name: chair-heavy
    env_id: wheelchair_gym/WheelchairTrack-v0
    seeds: [7]
    env: {backend: analytic, payload: {mass: 100.0, offset_x: 0.15}}
"""


def test_shipped_suites_load_with_several_seeds_per_scenario():
    assert {"quick", "nominal", "standard", "hard", "ci"} <= set(suite_names())
    for name in suite_names():
        suite = load_suite(name)
        assert suite.name == name and suite.scenarios
        for sc in suite.scenarios:
            assert sc.env_id in ENV_IDS
            assert sc.config.task.episode_length > 0
        assert max(len(sc.seeds) for sc in suite.scenarios) >= 2


def test_quick_suite_is_the_thesis_comparison_on_the_lab_robot():
    suite = load_suite("quick")
    configs = [sc.config for sc in suite.scenarios if sc.config.task.robot == "lab_ddmr"]
    assert {c.task.trajectory for c in configs} == {"circle", "square"}
    assert sorted({c.plant.payload.offset_y for c in configs}) == [0.0, 0.05]
    assert {c.plant.payload.mass for c in configs} == {3.5}
    chairs = [sc.config for sc in suite.scenarios if sc.config.task.robot == "power_wheelchair"]
    assert [(c.plant.payload.mass, c.plant.payload.offset_x) for c in chairs] == [(100.0, 0.15)]
    assert all(len(sc.seeds) >= 2 for sc in suite.scenarios)


def test_nominal_suite_is_the_ideal_plant_with_users_offsets_floors_ramp_push_and_noise():
    configs = [sc.config for sc in load_suite("nominal").scenarios]
    assert {c.plant.plant for c in configs} == {"ideal"}
    chairs = [c for c in configs if c.task.robot == "power_wheelchair"]
    seated = [c.plant.payload for c in chairs if c.plant.payload is not None]
    assert {50.0, 75.0, 100.0} <= {p.mass for p in seated}
    assert max(max(abs(p.offset_x), abs(p.offset_y)) for p in seated) == pytest.approx(0.15)
    frictions = [c.floor.floor_friction[0] for c in chairs]
    assert min(frictions) < 0.5 < max(frictions)
    assert any(c.floor.slope > 0.08 for c in chairs)
    assert any(c.disturbances.push.rate > 0 for c in chairs)
    assert any(c.disturbances.sensor_noise > 0 for c in chairs)
    assert any(c.task.robot == "lab_ddmr" for c in configs)
    assert all(p.height > 0.5 for p in seated)  # a seated user's CoG, not a point on the floor


def _features(config, kind):
    return [f for f in config.floor.terrain if f["type"] == kind]


def test_standard_suite_is_the_everyday_chair_on_the_real_plant():
    suite = load_suite("standard")
    configs = {sc.name: sc.config for sc in suite.scenarios}
    assert all(len(sc.seeds) >= 5 for sc in suite.scenarios)
    assert {c.plant.plant for c in configs.values()} == {"real"}
    assert {c.task.robot for c in configs.values()} == {"power_wheelchair"}
    fixed = [c.plant.payload for c in configs.values() if c.plant.payload is not None]
    assert min(p.mass for p in fixed) == 50.0 and max(p.mass for p in fixed) == 100.0
    assert max(max(abs(p.offset_x), abs(p.offset_y)) for p in fixed) == pytest.approx(0.15)
    drawn = [c for c in configs.values() if c.plant.payload is None and c.plant.randomize]
    assert drawn  # a drawn user
    assert min(c.floor.floor_friction[0] for c in configs.values()) < 0.5
    assert any(c.floor.slope > 0.08 for c in configs.values())
    assert any(c.floor.cross_slope > 0.08 for c in configs.values())
    assert any(c.disturbances.push.rate > 0 for c in configs.values())
    thresholds = [f for c in configs.values() for f in _features(c, "bump")]
    assert {0.013, 0.02} <= {f["height"] for f in thresholds}
    ramp = _features(configs["wc-ramp-transitions"], "ramp")[0]
    assert ramp["rise"] / ramp["length"] == pytest.approx(1 / 12) and ramp["transition"] > 0
    corridor = configs["wc-corridor-turn"].task.make_trajectory()
    end = corridor.sample(corridor.duration)
    assert float(end.theta) == pytest.approx(np.pi / 2, abs=0.02)  # a 90-degree corner
    pivot = configs["wc-doorway-pivot"].task.make_trajectory().sample(np.linspace(0, 15, 1501))
    assert np.any((pivot.v == 0) & (np.abs(pivot.w) > 0.5))  # turning in place
    lift = configs["wc-lift-reverse"].task.make_trajectory().sample(np.linspace(0, 15, 1501))
    assert lift.v.min() < -0.3  # reversing


def test_hard_suite_reaches_the_edges_of_the_envelope():
    suite = load_suite("hard")
    configs = {sc.name: sc.config for sc in suite.scenarios}
    assert all(len(sc.seeds) >= 5 for sc in suite.scenarios)
    assert {c.plant.plant for c in configs.values()} == {"real"}
    assert not any(c.plant.allow_infeasible for c in configs.values())

    def peaks(name):
        task = configs[name].task
        s = task.make_trajectory().sample(np.arange(0.0, task.episode_length, 0.01))
        return np.abs(s.v).max(), np.abs(s.v * s.w).max(), s.dv.min()

    assert peaks("hard-top-speed")[0] > 1.49  # 90 % of the chair's 1.67 m/s
    assert peaks("hard-lateral-2ms2")[1] == pytest.approx(2.0, rel=0.02)
    stop = configs["hard-downhill-stop"]
    assert stop.floor.slope > 0.08
    assert stop.plant.payload.mass == 100.0 and stop.plant.payload.offset_x > 0
    assert np.cos(float(stop.task.make_trajectory().sample(0.0).theta)) == pytest.approx(
        -1.0
    )  # downhill
    turn = configs["hard-cross-slope-turn"]
    assert turn.floor.cross_slope > 0.08
    assert turn.plant.payload.offset_y < 0  # the user on the downhill side
    assert configs["hard-ice"].floor.floor_friction == (0.1, 0.3)
    assert max(configs["hard-latency-80ms"].plant.real_plant.latency) == pytest.approx(0.08)
    assert min(configs["hard-heavy-pushes"].disturbances.push.force) >= 150.0
    assert max(f["height"] for f in _features(configs["hard-kerb-5cm"], "bump")) == 0.05
    assert configs["hard-steep-start-no-rollers"].plant.real_plant.anti_tip is None


def test_user_suite_file_works_like_a_shipped_one(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(GOOD)
    suite = load_suite(path)
    assert [sc.name for sc in suite.scenarios] == ["lab-left", "chair-heavy"]
    assert [sc.seeds for sc in suite.scenarios] == [(3, 4), (7,)]
    assert suite.scenarios[0].config.plant.payload.offset_y == 0.05


@pytest.mark.parametrize(
    ("text", "field", "reason"),
    [
        (GOOD.replace("seeds: [3, 4]", "seeds: [3, 4]\ncolour: red"), "colour", "unknown key"),
        (GOOD.replace("    seeds: [7]", "    seed: [7]"), "seed", "unknown key"),
        (GOOD.replace("seeds: [7]", "seeds: 7"), "seeds", "list of integers"),
        (GOOD.replace("mass: 100.0", "mass: -10.0"), "mass", ">= 0"),
        (GOOD.replace("offset_x: 0.15", "offset_x: 0.5"), "payload_max_offset", "exceeds"),
        (GOOD.replace("episode_length: 2.0", "episode_length: fast"), "episode_length", "number"),
        (GOOD.replace("backend: analytic, payload", "slope: 0.5, payload"), "slope", "number in"),
        (GOOD.replace("DDMRTrack-v0", "Nope-v0"), "env_id", "not a wheelchair_gym env"),
        (
            GOOD.replace("backend: analytic, payload", "action_mode: torque, payload"),
            "action_mode",
            "belong to the policy",
        ),
        (GOOD.replace("chair-heavy", "lab-left"), "lab-left", "unique"),
        (GOOD.replace("name: lab-left", "name: ../../x"), "name '../../x'", "folder name"),
        (GOOD.replace("name: lab-left", "name: a/b"), "name 'a/b'", "folder name"),
        (GOOD.replace("name: lab-left", "name: .."), "name '..'", "folder name"),
        (GOOD.replace("name: lab-left", "name: .hidden"), "name '.hidden'", "not starting"),
        ("name: x\nscenarios: []\n", "scenarios", "non-empty"),
        ("- just\n- a list\n", "mapping", "mapping"),
        ("name: [unclosed\n", "YAML", "not valid YAML"),
    ],
)
def test_bad_suite_files_are_rejected_with_file_field_and_reason(tmp_path, text, field, reason):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        load_suite(path)
    message = str(info.value)
    assert str(path) in message and field in message and reason in message


def test_unknown_suite_name_lists_the_shipped_ones():
    with pytest.raises(ValueError, match="quick"):
        load_suite("nonexistent-suite")


def test_scenario_errors_name_the_scenario():
    with pytest.raises(ValueError, match=r"scenarios\[1\] \(chair-heavy\)"):
        parse_suite(GOOD.replace("mass: 100.0", "mass: -1.0"), "inline")


def _path(task) -> tuple:
    """A reference as (family, its kwargs), hashable for comparison."""
    return task.trajectory, repr(sorted(task.trajectory_kwargs.items()))


def test_generalisation_suite_holds_out_every_training_path_and_every_other_suites_seeds():
    from wheelchair_gym.envs.config import env_config
    from wheelchair_gym.training.config import config_names, load_config

    held_out = load_suite("generalisation")
    assert all(sc.config.plant.plant == "real" for sc in held_out.scenarios)
    families = {sc.config.task.trajectory for sc in held_out.scenarios}
    assert len(families) >= 5  # more than one reference family
    paths = {_path(sc.config.task) for sc in held_out.scenarios}
    for name in config_names():
        cfg = load_config(name)
        for kwargs in (cfg.train_env_kwargs, cfg.eval_env_kwargs):
            assert _path(env_config(cfg.env_id, **kwargs).task) not in paths, name
    seeds = {s for sc in held_out.scenarios for s in sc.seeds}
    for other in set(suite_names()) - {"generalisation"}:
        suite = load_suite(other)
        assert not paths & {_path(sc.config.task) for sc in suite.scenarios}, other
        assert not seeds & {s for sc in suite.scenarios for s in sc.seeds}, other
