"""The servo checks on the real chair with the tuned baselines (docs/baselines.md §1, §5).

The thresholds are the measured results with a margin, beside the targets they are held to.
On the straight line none of the three holds the yaw-rate target (<= 0.02 rad/s; 2TSM 0.027,
LSM-BL 0.032, PID 0.047 measured over the cruise, docs/baselines.md §5 says why), but none hunts
as the thesis law does (0.10 rad/s); every tuned controller stays within the energy target
(<= 25 Wh/km) and none within the torque-ripple target (<= 5 N m; 6.5-7.6 measured). On the
step 2TSM meets both targets; PID reaches the yaw rate by 1 s but overshoots it by 11-15 % at
2 s (target 10 %)."""

from __future__ import annotations

import pytest

from wheelchair_gym.evaluation.servo_checks import straight_line, velocity_step

LINE_LIMITS = {  # controller: (yaw-rate std rad/s, torque std N m)
    "lsm-bl": (0.035, 7.0),
    "pid": (0.05, 8.0),
    "2tsm": (0.03, 8.0),
}


@pytest.mark.parametrize("controller", sorted(LINE_LIMITS))
def test_the_tuned_baselines_hold_a_straight_line(controller):
    line = straight_line(controller)
    yaw, torque = LINE_LIMITS[controller]
    assert line.yaw_rate_std <= yaw
    assert line.torque_std <= torque
    assert line.energy_wh_per_km <= 25.0
    assert line.rmse_lateral < 0.02  # m, while holding it


def test_the_thesis_2tsm_hunts_on_the_same_line():
    assert straight_line("2tsm-thesis").yaw_rate_std > 2 * LINE_LIMITS["2tsm"][0]


@pytest.mark.parametrize("backend", ["pybullet", "analytic"])
def test_the_tuned_2tsm_follows_a_velocity_step(backend):
    step = velocity_step("2tsm", backend)
    assert step.share_1s >= 0.8
    assert abs(step.share_2s - 1.0) <= 0.1


@pytest.mark.parametrize("backend", ["pybullet", "analytic"])
def test_the_tuned_pid_follows_a_velocity_step(backend):
    step = velocity_step("pid", backend)
    assert step.share_1s >= 0.8
    assert abs(step.share_2s - 1.0) <= 0.2  # the target is 0.1: measured 1.11 and 1.15


def test_the_thesis_2tsm_cannot_follow_the_step():
    assert velocity_step("2tsm-thesis", "analytic").share_2s < 0.5


def test_a_line_lost_before_its_cruise_is_refused_naming_the_cause():
    from wheelchair_gym.evaluation.servo_checks import straight_line

    with pytest.raises(ValueError, match="before its cruise window"):
        straight_line("pid", backend="analytic", controller_gains={"kp": 0.0, "ki": 0.0})
