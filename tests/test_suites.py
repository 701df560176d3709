"""Suite files: the shipped ones load, user files work the same, bad files name the problem."""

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
    assert {"quick", "standard", "ci"} <= set(suite_names())
    for name in suite_names():
        suite = load_suite(name)
        assert suite.name == name and suite.scenarios
        for sc in suite.scenarios:
            assert sc.env_id in ENV_IDS
            assert sc.config.duration > 0
        assert max(len(sc.seeds) for sc in suite.scenarios) >= 2


def test_quick_suite_is_the_thesis_comparison_on_the_lab_robot():
    suite = load_suite("quick")
    configs = [sc.config for sc in suite.scenarios if sc.config.robot == "lab_ddmr"]
    assert {c.trajectory for c in configs} == {"circle", "square"}
    assert sorted({c.payload.offset_y for c in configs}) == [0.0, 0.05]
    assert {c.payload.mass for c in configs} == {3.5}
    chairs = [sc.config for sc in suite.scenarios if sc.config.robot == "power_wheelchair"]
    assert [(c.payload.mass, c.payload.offset_x) for c in chairs] == [(100.0, 0.15)]
    assert all(len(sc.seeds) >= 2 for sc in suite.scenarios)


def test_standard_suite_covers_users_offsets_floors_ramp_push_and_noise():
    configs = [sc.config for sc in load_suite("standard").scenarios]
    chairs = [c for c in configs if c.robot == "power_wheelchair"]
    masses = {c.payload.mass for c in chairs if c.payload is not None}
    assert {50.0, 75.0, 100.0} <= masses
    offsets = [max(abs(c.payload.offset_x), abs(c.payload.offset_y)) for c in chairs if c.payload]
    assert max(offsets) == pytest.approx(0.15)
    assert min(c.floor_friction[0] for c in chairs) < 0.5 < max(c.floor_friction[0] for c in chairs)
    assert any(c.slope > 0.08 for c in chairs)
    assert any(c.push.rate > 0 for c in chairs)
    assert any(c.sensor_noise > 0 for c in chairs)
    assert any(c.robot == "lab_ddmr" for c in configs)
    seated = [c.payload for c in chairs if c.payload is not None]
    assert all(p.height > 0.5 for p in seated)  # a seated user's CoG, not a point on the floor


def test_user_suite_file_works_like_a_shipped_one(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(GOOD)
    suite = load_suite(path)
    assert [sc.name for sc in suite.scenarios] == ["lab-left", "chair-heavy"]
    assert [sc.seeds for sc in suite.scenarios] == [(3, 4), (7,)]
    assert suite.scenarios[0].config.payload.offset_y == 0.05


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
