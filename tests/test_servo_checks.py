"""The servo checks on the real chair with the tuned baselines (docs/baselines.md §1, §5).

The thresholds are the measured results with a margin, beside the targets they are held to.
LSM-BL holds every straight-line target on the nominal casters and at both ends of their
friction range (0.006 rad/s, 2.3 N m, 12 Wh/km nominal). PID and 2TSM do not hold the yaw-rate
and torque targets (<= 0.02 rad/s, <= 5 N m; PID 0.028 / 5.8, 2TSM 0.049 / 7.7 measured,
docs/baselines.md §5 says why) but stay within the energy target and far from the thesis law's
hunting (0.13 rad/s). On the step both meet both targets on both backends."""

from __future__ import annotations

import pytest

from wheelchair_gym.evaluation.servo_checks import LINE_TARGETS, straight_line, velocity_step

LINE_LIMITS = {  # controller: (yaw-rate std rad/s, torque std N m)
    "pid": (0.035, 6.5),
    "2tsm": (0.06, 8.5),
}


@pytest.mark.parametrize("controller", sorted(LINE_LIMITS))
def test_the_tuned_baselines_hold_a_straight_line(controller):
    line = straight_line(controller)
    yaw, torque = LINE_LIMITS[controller]
    assert line.yaw_rate_std <= yaw
    assert line.torque_std <= torque
    assert line.energy_wh_per_km <= LINE_TARGETS["energy_wh_per_km"]
    assert line.rmse_lateral < 0.03  # m, while holding it


@pytest.mark.parametrize("caster_friction", [0.3, 1.0, 1.5])  # N m: the range and nominal
def test_the_tuned_lsm_bl_meets_every_line_target_across_the_casters_range(caster_friction):
    line = straight_line("lsm-bl", real_plant={"caster_friction": caster_friction})
    assert line.shortfall() == 0.0, line
    assert line.rmse_lateral < 0.05  # m: its dead band leaves up to 47 mm (stiff casters)


def test_the_thesis_2tsm_hunts_on_the_same_line():
    assert straight_line("2tsm-thesis").yaw_rate_std > 0.1


@pytest.mark.parametrize("backend", ["pybullet", "analytic"])
def test_the_tuned_2tsm_follows_a_velocity_step(backend):
    step = velocity_step("2tsm", backend)
    assert step.share_1s >= 0.8
    assert abs(step.share_2s - 1.0) <= 0.1


@pytest.mark.parametrize("backend", ["pybullet", "analytic"])
def test_the_tuned_pid_follows_a_velocity_step(backend):
    step = velocity_step("pid", backend)
    assert step.share_1s >= 0.8
    assert abs(step.share_2s - 1.0) <= 0.1


def test_the_thesis_2tsm_cannot_follow_the_step():
    assert velocity_step("2tsm-thesis", "analytic").share_2s < 0.5


def test_a_line_lost_before_its_cruise_is_refused_naming_the_cause():
    from wheelchair_gym.evaluation.servo_checks import straight_line

    with pytest.raises(ValueError, match="before its cruise window"):
        straight_line("pid", backend="analytic", controller_gains={"kp": 0.0, "ki": 0.0})
