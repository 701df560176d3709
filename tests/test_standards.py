"""The ISO 7176 / EN 12184 battery (docs/standards.md): each measurement against a case with a
closed form, the scoring of the dynamic tests, the anti-tip rollers, a tipping chair failing
the dynamic test, and the runner's resume, lock, report and command."""

from __future__ import annotations

import contextlib
import importlib.util
import json
import math
import pathlib
import sys

import numpy as np
import pytest

from wheelchair_gym import cli
from wheelchair_gym.io import folder_lock
from wheelchair_gym.pybullet_sim.world import PybulletWorld
from wheelchair_gym.robots import POWER_WHEELCHAIR
from wheelchair_gym.studies.standards import performance, runner, stability
from wheelchair_gym.studies.standards.classes import CLASS_FIGURES, check_class, verdicts
from wheelchair_gym.studies.standards.driving import (
    LIFT_HOLD,
    Joystick,
    Phase,
    Run,
    run,
    scenario_env,
    stability_score,
)
from wheelchair_gym.studies.standards.obstacles import climbing_torque, edge_push, largest
from wheelchair_gym.studies.standards.report import load_report, markdown
from wheelchair_gym.studies.tilt_platform import tip_angles

SPEC = POWER_WHEELCHAIR
DT = 0.01


# ------------------------------------------------------------------ classes and closed forms


def test_the_class_figures_and_verdicts():
    assert CLASS_FIGURES["range"] == (15.0, 25.0, 35.0)
    assert CLASS_FIGURES["obstacle_climbing"] == (0.015, 0.05, 0.10)
    assert verdicts("range", 27.3) == {"A": True, "B": True, "C": False}
    assert verdicts("dynamic_stability", 6.0) == {"A": True, "B": True, "C": False}
    assert verdicts("static_stability", None) == {"A": None, "B": None, "C": None}
    with pytest.raises(ValueError, match="choose one of A, B, C"):
        check_class("D")


def test_stopping_distance_under_a_constant_deceleration():
    """A stop from 1.6 m/s, 0.1 s of delay, then 2 m/s^2 and a small overshoot into reverse:
    the distance is the farthest point, v delay + v^2 / 2a = 0.16 + 0.64 m, in v / a + delay."""
    v0, a, delay, t_stop = 1.6, 2.0, 0.1, 1.0
    t = np.arange(0.0, 4.0, 1e-3)
    v = np.where(t < t_stop + delay, v0, v0 - a * (t - t_stop - delay))
    v = np.maximum(v, -0.1)  # the overshoot into reverse
    travel = np.concatenate([[0.0], np.cumsum(v[:-1]) * 1e-3])
    distance, seconds = performance.stopping_distance(t, travel, t_stop)
    expected = performance.constant_deceleration_distance(v0, a, delay)
    assert expected == pytest.approx(0.8)
    assert distance == pytest.approx(expected, abs=2e-3)
    assert seconds == pytest.approx(delay + v0 / a, abs=2e-3)


def test_edge_push_and_climbing_torque_closed_forms():
    """A wheel of radius r against an edge r/2 high pivots at 60 deg: a push of tan 60 = 1.73
    times its load lifts it, a torque of load x r sin 60 lifts a driven one; the docs' example,
    the chair's casters (260 N each) against a 5 cm edge, need 900 N together."""
    assert edge_push(100.0, 0.1, 0.05) == pytest.approx(100.0 * math.sqrt(3.0))
    assert climbing_torque(100.0, 0.2, 0.1) == pytest.approx(100.0 * 0.2 * math.sin(math.pi / 3))
    assert 2 * edge_push(260.0, 0.1, 0.05) == pytest.approx(900.0, rel=0.01)
    assert edge_push(100.0, 0.1, 0.0) == 0.0
    with pytest.raises(ValueError, match="height"):
        climbing_torque(100.0, 0.17, 0.2)


def test_the_drive_wheels_climb_a_step_at_the_closed_form_torque():
    """PyBullet, the chair with a 100 kg user reversing slowly into a 10 mm step: its drive
    wheels rise once their torque reaches N sqrt(h (2R - h)) (N a drive wheel's settled load,
    the mean of the two), within 5 % (the torque ramps at 5 N m/s; the contact at the edge
    points at the axle, 18.5 deg from the vertical)."""
    h, R = 0.01, SPEC.params.wheel_radius
    world = PybulletWorld(SPEC.params, physics_dt=1e-3)
    try:
        world.reset(
            SPEC.payload_range.payload(100.0),
            rolling_resistance=0.0,
            terrain=[{"type": "step", "x": -0.82, "yaw": math.pi, "height": h, "length": 1.0}],
        )
        for _ in range(300):
            world.step(np.zeros(2))
        expected = climbing_torque(float(world.ground_loads()[0].mean()), R, h)
        tau, still, lifted = 0.0, 0, None
        for _ in range(30_000):
            s = world.state()
            if still < 200:  # back to the edge, slowly near it, until stalled against it
                target = -0.2 if s.pose[0] > -0.65 else -0.03
                tau = float(np.clip(300.0 * (target - s.v), -60.0, 60.0))
                still = still + 1 if s.pose[0] < -0.7 and abs(s.v) < 0.003 else 0
            else:
                tau -= 5.0 * 1e-3
                if s.pitch > math.radians(0.1):
                    lifted = -tau
                    break
            world.step(np.array([tau, tau]))
    finally:
        world.close()
    assert lifted is not None, "the wheels never climbed"
    assert lifted == pytest.approx(expected, rel=0.05)


def test_the_largest_height_is_found_by_bisection():
    tried = []

    def passes(h):
        tried.append(h)
        return h <= 0.032

    height, outcomes = largest(passes)
    assert height == pytest.approx(0.03)
    assert len(tried) <= 7 and [h for h, _ in outcomes] == tried


def test_the_battery_pack_and_its_usable_energy():
    pack = SPEC.battery
    assert (pack.voltage, pack.capacity, pack.chemistry) == (24.0, 36.0, "AGM lead-acid")
    assert pack.usable_wh == pytest.approx(0.8 * 24.0 * 36.0)
    with pytest.raises(ValueError, match="usable_fraction"):
        type(pack)(24.0, 36.0, 1.5, "AGM lead-acid")


# ------------------------------------------------------------------ runs on the analytic plant


def _analytic(controller, phases) -> Run:
    return run(scenario_env(controller, 100.0, backend="analytic", seconds=12.0), phases)


def test_top_speed_and_acceleration_are_the_programmed_ones():
    """Full stick: the command rises at the programmed 1 m/s^2 to the design envelope's
    1.67 m/s (6.0 km/h), and the chair (2TSM, the analytic real plant) follows: its top speed
    within 3 %, its rate within 5 %."""
    result = _analytic("2tsm", (Phase(0.5, 0.0), Phase(5.0, 1.0)))
    v = result.velocity[:, 0]
    top = SPEC.envelope.speed[0]
    assert v[-100:].mean() == pytest.approx(top, rel=0.03)
    assert performance._ramp_rate(result.t, v, top) == pytest.approx(1.0, rel=0.05)


def test_a_normal_stop_is_the_programmed_deceleration_plus_the_command_path():
    """Released at top speed, the command falls at 1 m/s^2: the chair stops in v^2 / 2a =
    1.39 m plus v times the command path's lag (the 20-50 ms latency, the 0.1 s command
    filter, the servo), at most 0.3 s."""
    result = _analytic("2tsm", (Phase(0.5, 0.0), Phase(4.0, 1.0), Phase(4.0, 0.0)))
    speed = float(result.velocity[np.searchsorted(result.t, result.phase_starts[2]), 0])
    distance, _ = performance.stopping_distance(
        result.t, result.travel(0.0), result.phase_starts[2]
    )
    low = performance.constant_deceleration_distance(speed, 1.0)
    assert low <= distance <= performance.constant_deceleration_distance(speed, 1.0, 0.3)


def test_battery_power_at_a_steady_speed_is_the_drive_s_closed_form():
    """At 1 m/s on the flat each wheel needs Crr m g R / 2 at the wheel plus the drivetrain's
    friction at the gear: the current i = tau_m / (N eta Kt), and the battery gives
    R i^2 + Ke N w i per motor (docs/standards.md §8); within 5 % with LSM-BL's smooth torque
    (measured 0.2 %; a chattering torque costs more, its mean i^2 exceeding the mean i squared:
    the tuned PID 10 %, the tuned 2TSM 20 %)."""
    result = _analytic("lsm-bl", (Phase(0.5, 0.0), Phase(6.0, 1.0 / SPEC.envelope.speed[0])))
    cruise = result.t > 4.0
    drive, motor = SPEC.real.drive, SPEC.motor
    v = float(result.velocity[cruise, 0].mean())
    w = v / SPEC.params.wheel_radius
    weight = (100.0 + SPEC.params.own_mass) * 9.81
    wheel = 0.015 * weight * SPEC.params.wheel_radius / 2
    motor_torque = wheel + drive.coulomb_friction + drive.viscous_friction * w
    i = motor_torque / (motor.gear_ratio * motor.efficiency * motor.kt)
    expected = 2 * (motor.resistance * i * i + motor.ke * motor.gear_ratio * w * i)
    assert result.battery_power[cruise].mean() == pytest.approx(expected, rel=0.05)


# ------------------------------------------------------------------ stability scoring


def _run_with(n=100, tipped=False, rollers=None, caster=None) -> Run:
    """A level run of ``n`` steps whose loads are given (default: every wheel loaded)."""
    loads = np.full((n, 2), 500.0)
    casters = np.full((n, 2), 300.0) if caster is None else caster
    return Run(
        t=np.arange(n) * DT,
        pose=np.zeros((n, 3)),
        velocity=np.zeros((n, 2)),
        command=np.zeros((n, 2)),
        drive_load=loads,
        caster_load=casters,
        roller_load=np.zeros(n) if rollers is None else rollers,
        battery_power=np.zeros(n),
        weight=1700.0,
        reason="tipped" if tipped else None,
        phase_starts=(0.0,),
    )


def test_the_scale_of_a_dynamic_test():
    assert stability_score(_run_with())[0] == 3
    bounce = np.full((100, 2), 300.0)
    bounce[40:43, 0] = 0.0  # 30 ms: a bounce, not a lift
    assert stability_score(_run_with(caster=bounce))[0] == 3
    lift = np.full((100, 2), 300.0)
    lift[40 : 40 + int(LIFT_HOLD / DT) + 1, 1] = 0.0
    score, what = stability_score(_run_with(caster=lift))
    assert score == 2 and "caster 2" in what
    rollers = np.zeros(100)
    rollers[50:60] = 400.0
    assert stability_score(_run_with(rollers=rollers))[0] == 1
    assert stability_score(_run_with(tipped=True, rollers=rollers)) == (0, "tipped")


REAR_HEAVY = {"offset_x": -0.15}
"""A user sitting 15 cm back (the dynamic tip of tests/test_dynamic_tip.py)."""
BRISK = Joystick(acceleration=100.0)
"""A controller programmed to pass the stick straight through: a full-torque start."""


def test_a_chair_that_tips_fails_the_dynamic_test_and_rollers_catch_it():
    """PyBullet: a brisk start up the 3 deg class slope with a rear-heavy 100 kg user. Without
    its anti-tip rollers the chair goes over (score 0), and the dynamic test fails every class
    at its first slope; with them it comes to rest on them (score 1, a pass)."""
    kwargs = {
        "joystick": BRISK,
        "payload": REAR_HEAVY,
        "manoeuvres": ("start",),
        "facings": ("up",),
    }
    bare = stability.dynamic_stability("pid", 100.0, real_plant={"anti_tip": False}, **kwargs)
    assert [r["score"] for r in bare["details"]] == [0]
    assert bare["value"] == 0.0 and not any(bare["verdicts"].values())
    slope = math.radians(CLASS_FIGURES["dynamic_stability"][0])
    fitted = stability.dynamic_runs("pid", 100.0, slope, **kwargs)
    assert [r["score"] for r in fitted] == [1]


def test_without_rollers_the_static_rearward_angle_is_smaller():
    """The tilt platform the static test runs (0.5 deg steps here): rearward the chair tips
    near 20 deg without its rollers and near 37 deg with them."""
    rollers = SPEC.real.anti_tip
    (bare,) = tip_angles(SPEC, 100.0, ("rearward",), 0.5)
    (fitted,) = tip_angles(SPEC, 100.0, ("rearward",), 0.5, anti_tip=rollers)
    assert bare["measured_deg"] < 22.0 < 35.0 < fitted["measured_deg"]


def test_the_static_value_is_the_least_angle_of_the_chair_as_delivered(monkeypatch):
    """With its rollers fitted, the least of the rearward, forward and lateral angles."""
    angles = {
        (True, "rearward"): 37.0,
        (True, "forward"): 34.5,
        (True, "left"): 25.25,
        (False, "rearward"): 20.5,
        (False, "forward"): 34.5,
        (False, "left"): 25.25,
    }

    def platform(spec, mass, directions, step, anti_tip=None):
        return [
            {
                "direction": d,
                "measured_deg": angles[anti_tip is not None, d],
                "predicted_deg": 0.0,
                "lift_deg": 0.0,
            }
            for d in directions
        ]

    monkeypatch.setattr(stability, "tip_angles", platform)
    result = stability.static_stability(100.0)
    assert result["value"] == 25.25 and all(result["verdicts"].values())
    assert result["display"] == "25.25° (lateral); rearward without rollers 20.50°"


# ------------------------------------------------------------------ runner, report, command


@pytest.fixture()
def quick_battery(monkeypatch):
    """The battery with two instant tests, counting their runs."""
    calls = []

    def measured(controller, mass):
        calls.append((controller, mass))
        value = 20.0 if controller in (None, "pid") else 4.0
        return {
            "value": value,
            "display": f"{value} deg",
            "verdicts": verdicts("dynamic_stability", value),
            "details": [{"value": value}],
        }

    tests = (
        runner.Test(
            "static_stability", "static stability", "ISO 7176-1", runner._deg, True, False, measured
        ),
        runner.Test(
            "dynamic_stability",
            "dynamic stability",
            "ISO 7176-2",
            runner._deg,
            True,
            True,
            measured,
        ),
    )
    monkeypatch.setattr(runner, "TESTS", tests)
    monkeypatch.setattr(runner, "TEST_NAMES", tuple(t.name for t in tests))
    return calls


def test_the_battery_resumes_and_reruns_what_changed(tmp_path, quick_battery):
    calls = quick_battery
    report = runner.run_battery(["pid", "2tsm"], tmp_path, tests=runner.TEST_NAMES)
    assert calls == [(None, 100.0), ("pid", 100.0), ("2tsm", 100.0)]  # the chair's once
    assert (tmp_path / "results" / "chair" / "static_stability.json").is_file()
    assert report["verdict"]["pid"] == {"class": "B", "pass": True, "failed": []}
    assert report["verdict"]["2tsm"]["failed"] == ["dynamic_stability"]
    runner.run_battery(["pid", "2tsm"], tmp_path, tests=runner.TEST_NAMES)
    assert len(calls) == 3  # every file reused
    path = runner.result_path(tmp_path, runner.TESTS[1], "pid")
    path.write_text("{not json")
    with pytest.warns(UserWarning, match="damaged"):
        runner.run_battery(["pid"], tmp_path, tests=runner.TEST_NAMES)
    assert calls[-1] == ("pid", 100.0) and len(calls) == 4
    with pytest.warns(UserWarning, match="other settings"):
        runner.run_battery(["pid"], tmp_path, 75.0, tests=runner.TEST_NAMES)
    assert calls[-2:] == [(None, 75.0), ("pid", 75.0)]


def test_a_second_run_into_a_locked_folder_is_refused(tmp_path, quick_battery):
    with folder_lock(tmp_path), pytest.raises(ValueError, match="in use by another run"):
        runner.run_battery(["pid"], tmp_path, tests=runner.TEST_NAMES)
    assert quick_battery == []


def test_the_report_table_and_the_command(tmp_path, quick_battery, capsys):
    runner.run_battery(["pid", "2tsm"], tmp_path, chair_class="A", tests=runner.TEST_NAMES)
    report = load_report(tmp_path / "report.json")
    assert report["kind"] == "standards" and report["class"] == "A"
    table = markdown(report).splitlines()
    assert table[0] == "| test | standard | class A | class B | class C | pid | 2tsm |"
    assert (
        table[2] == "| static stability | ISO 7176-1 | 6° | 9° | 15° | 20° (A, B, C) | "
        "20° (A, B, C) |"
    )
    assert table[3].endswith("| 20° (A, B, C) | 4° (A) |")
    assert table[-1].endswith("| pass | pass |")  # 4 deg passes class A's 3 deg
    assert (tmp_path / "index.html").read_text().count("<h2>") == 2
    assert cli.main(["standards", "--report", str(tmp_path / "report.json"), "--markdown"]) == 0
    assert capsys.readouterr().out == markdown(report)


def _readme_tool():
    """tools/readme_tables.py, loaded as tests/test_readme_tables.py loads it."""
    path = pathlib.Path(__file__).resolve().parents[1] / "tools" / "readme_tables.py"
    spec = importlib.util.spec_from_file_location("readme_tables", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_a_readme_marker_checks_the_battery_table(tmp_path, quick_battery, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    runner.run_battery(["pid"], "reports/standards", tests=runner.TEST_NAMES)
    command = "wheelchair-gym standards --report reports/standards/report.json --markdown"
    readme = tmp_path / "README.md"
    readme.write_text(f"# r\n\n<!-- generated by: {command} -->\n| stale |\n\nend\n")
    tool = _readme_tool()
    assert tool.main(["--check", "--readme", str(readme)]) == 1
    assert tool.main(["--write", "--readme", str(readme)]) == 0
    assert markdown(load_report(tmp_path / "reports/standards/report.json")) in readme.read_text()
    assert tool.main(["--check", "--readme", str(readme)]) == 0
    readme.write_text(f"<!-- generated by: {command.replace('--report', '--out')} -->\n| a |\n")
    assert tool.main(["--check", "--readme", str(readme)]) == 2
    assert "give --report" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--controller", "foo", "--out", "OUT"], "unknown controller(s) ['foo']"),
        (["--controller", "pid", "--class", "D", "--out", "OUT"], "choose one of A, B, C"),
        (["--controller", "pid", "--user-mass", "-5", "--out", "OUT"], "--user-mass must be"),
        (["--controller", "pid"], "give --controller A[,B] and --out DIR"),
        (["--report", "missing.json"], "no battery report at missing.json"),
    ],
)
def test_bad_input_is_named(tmp_path, monkeypatch, capsys, argv, message):
    monkeypatch.chdir(tmp_path)
    parsed = "--class" not in argv and "--user-mass" not in argv  # argparse rejects the others
    with contextlib.nullcontext() if parsed else pytest.raises(SystemExit):
        assert cli.main(["standards", *argv]) == 2
    captured = capsys.readouterr()
    assert message in " ".join((captured.out + captured.err).split())
    assert not (tmp_path / "OUT").exists()


def test_a_report_of_another_kind_is_refused(tmp_path):
    path = tmp_path / "report.json"
    path.write_text(json.dumps({"suite": "quick", "results": []}))
    with pytest.raises(ValueError, match="not a standards battery report"):
        load_report(path)
