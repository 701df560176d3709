"""A dynamic tip on the real plant: a wheelie-over at a full-torque start up a 1:12 ramp, without
the anti-tip rollers; with them (the chair's default) the same start rocks back onto them.

The manoeuvre: a 100 kg user sitting back (CoG 15 cm behind the seat centre), the chair at rest
facing up a 1:12 ramp (the steepest the env takes), both wheels commanded the full 40 N m from
the first step and held there. The drive delivers ~38 N m (its stall torque is ~98 N m, so the
40 N m action limit is the cap), which is enough to lift the casters: the chair rears up and goes
over backwards (docs/pybullet.md §6: rearward is the weakest direction).

Measured (PyBullet, control at 100 Hz, seeds 0-9): the force-angle margin goes negative for good
at t = 0.11 s with the body pitched ~1.4 deg; the sustained tip test (50 ms) ends the episode as
``"tipped"`` at 0.15 s with ~2 deg of pitch; with the test held off, the pitch passes 10 deg at
0.35-0.39 s (0.24-0.28 s after the margin) and 80 deg at ~0.8 s, roll staying below 0.001 deg.

To time the tilt the episode must outlive the default tip test, so a second run of the same seed
raises ``tip_hold`` to 1 s and ``tip_angle`` to 80 deg; the detector does not act on the physics,
so both runs are identical up to the first one's end (asserted).

With the rollers (30 cm behind the axle, 4 cm clear: rest pitch 7.8 deg) the chair rears up within
~0.3 s, lands on them at 7.8-7.9 deg nose up, drives on
up the ramp on the rollers and the drive wheels, and leaves the slow reference: the episode ends
as ``"path_lost"`` at ~1.3 s; the margin never goes negative.
"""

import math
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import pytest

import wheelchair_gym  # noqa: F401  (registers the ids)
from wheelchair_gym.robots import POWER_WHEELCHAIR

CHAIR = "wheelchair_gym/WheelchairTrack-v0"
RAMP = math.atan(1 / 12)
WHEELIE_START = {
    "trajectory": "line",  # the reference barely moves (0.2 m/s, 2 s ramp): no path loss
    "trajectory_kwargs": {"length": 2.0, "speed": 0.2, "ramp_time": 2.0},
    "episode_length": 2.0,
    "action_mode": "torque",
    "randomize": False,
    "payload": {"mass": 100.0, "offset_x": -0.15},
    "slope": RAMP,
}
NO_ANTI_TIP = {"anti_tip": False}
FULL_FORWARD = np.array([1.0, 1.0], dtype=np.float32)
"""Both wheels at +40 N m (the torque limit), from rest."""
WATCH_TILT = {**NO_ANTI_TIP, "tip_hold": 1.0, "tip_angle": math.radians(80.0)}
"""Overrides that keep the episode going until the chair is nearly on its back."""
DT = 0.01
TEN_DEG = math.radians(10.0)


@dataclass
class Series:
    t: np.ndarray
    margin: np.ndarray  # info["stability_margin"], N rad
    roll: np.ndarray  # rad, the PyBullet body relative to the floor
    pitch: np.ndarray  # rad, + nose down
    reason: object  # info["termination_reason"] of the last step
    tipped: bool

    @property
    def tilt(self) -> np.ndarray:
        return np.maximum(np.abs(self.roll), np.abs(self.pitch))


def _wheelie(seed: int, **overrides) -> Series:
    env = gym.make(CHAIR, **WHEELIE_START, **overrides)
    try:
        env.reset(seed=seed)
        world = env.unwrapped.backend.world
        rows, info = [], {}
        for _ in range(200):
            _, _, terminated, truncated, info = env.step(FULL_FORWARD)
            s = world.state()
            rows.append((info["t"], info["stability_margin"], s.roll, s.pitch))
            if terminated or truncated:
                break
    finally:
        env.close()
    t, margin, roll, pitch = map(np.array, zip(*rows, strict=True))
    return Series(t, margin, roll, pitch, info["termination_reason"], bool(info["tipped"]))


@pytest.mark.parametrize("seed", [0, 4, 7])  # 4: a one-step negative margin at 0.05 s
def test_full_torque_start_up_a_ramp_tips_the_chair_and_the_margin_leads_the_tilt(seed):
    default = _wheelie(seed, real_plant=NO_ANTI_TIP)
    watched = _wheelie(seed, real_plant=WATCH_TILT)

    # The real plant ends the episode on the sustained negative margin, early.
    assert default.reason == "tipped" and default.tipped
    t_end = default.t[-1]
    assert t_end < 0.3
    hold = round(0.05 / DT)
    assert np.all(default.margin[-hold:] < 0) and default.margin[-hold - 1] >= 0
    assert default.tilt[-1] < math.radians(5.0)  # the margin, not the 10 deg test, ended it

    # Same physics in both runs up to the default run's end.
    n = default.t.size
    np.testing.assert_array_equal(watched.margin[:n], default.margin)
    np.testing.assert_array_equal(watched.pitch[:n], default.pitch)

    # It really goes over: backwards, straight, to 80 deg.
    assert watched.reason == "tipped" and watched.tipped
    assert watched.pitch[-1] < -math.radians(80.0)
    assert np.abs(watched.roll).max() < math.radians(1.0)

    # The margin goes negative, and stays negative, shortly before the pitch passes 10 deg.
    k10 = int(np.argmax(watched.tilt > TEN_DEG))
    assert watched.tilt[k10] > TEN_DEG and watched.pitch[k10] < 0
    k_neg = int(np.flatnonzero(watched.margin[: k10 + 1] >= 0)[-1]) + 1
    t_neg, t_10 = watched.t[k_neg], watched.t[k10]
    assert np.all(watched.margin[k_neg : k10 + 1] < 0)
    assert watched.tilt[k_neg] < math.radians(3.0)  # negative while the body is still level
    assert 0.15 <= t_10 - t_neg <= 0.40  # measured 0.24-0.28 s
    assert t_end == pytest.approx(t_neg + (hold - 1) * DT)  # the 5th negative step
    assert t_end < t_10 - 0.1  # the tip test fires >= 0.1 s before the 10 deg test would


@pytest.mark.parametrize("seed", [0, 7])
def test_the_anti_tip_rollers_catch_the_same_start(seed):
    caught = _wheelie(seed)
    rest = POWER_WHEELCHAIR.real.anti_tip.rest_pitch(POWER_WHEELCHAIR.params.wheel_radius)
    assert caught.reason == "path_lost" and not caught.tipped
    assert np.all(caught.margin > 0)
    nose_up = -caught.pitch
    assert abs(nose_up.max() - rest) < math.radians(0.5)  # on the rollers, no further
    assert np.abs(caught.roll).max() < math.radians(1.0)
