"""plant="real": the real chair's stages inside the env (drive, latency, encoders, odometry and
fix, sustained tip test) on both backends."""

import gymnasium as gym
import numpy as np
import pytest

import wheelchair_gym  # noqa: F401  (registers the ids)
from wheelchair_gym.evaluation.rollout import rollout, zero_action
from wheelchair_gym.plant.stage import PlantState
from wheelchair_gym.plant.tipping import SustainedTipTest

CHAIR = "wheelchair_gym/WheelchairTrackResidual-v0"
BACKENDS = ("analytic", "pybullet")


def _episode(backend, seed=0, **kwargs):
    env = gym.make(CHAIR, backend=backend, plant="real", **kwargs)
    try:
        return rollout(env, zero_action(env), seed)
    finally:
        env.close()


@pytest.mark.parametrize("backend", BACKENDS)
def test_real_plant_is_deterministic_bit_for_bit(backend):
    a = _episode(backend, seed=3, episode_length=3.0)
    b = _episode(backend, seed=3, episode_length=3.0)
    for key in ("pose", "velocity", "torque", "wheel_torque", "command"):
        np.testing.assert_array_equal(a.steps[key], b.steps[key])


@pytest.mark.parametrize("backend", BACKENDS)
def test_real_chair_tracks_to_millimetres_not_tenths_of_millimetres(backend):
    ideal = gym.make(CHAIR, backend=backend, plant="ideal", episode_length=8.0)
    ideal_error = rollout(ideal, zero_action(ideal), 0).steps["pos_error"]
    ideal.close()
    real = _episode(backend, episode_length=8.0).steps["pos_error"]
    rms = np.sqrt(np.mean(real**2))
    assert 1e-3 < rms < 0.1  # a real chair's magnitude: millimetres to centimetres
    assert rms > 10 * np.sqrt(np.mean(ideal_error**2))


def test_the_wheels_get_what_the_drive_delivers_not_the_command():
    steps = _episode("analytic", episode_length=2.0).steps
    gap = np.abs(steps["wheel_torque"] - steps["torque"])
    assert gap.max() > 0.5  # current-loop lag, friction and backlash show


def test_latency_shifts_the_torque_by_exactly_its_seconds():
    env = gym.make(
        "wheelchair_gym/WheelchairTrack-v0",
        backend="analytic",
        plant="real",
        real_plant={"latency": 0.03},
        episode_length=1.0,
    )
    env.reset(seed=0)
    torques = [env.step(np.array([0.5, 0.5], dtype=np.float32))[-1]["torque"] for _ in range(6)]
    np.testing.assert_array_equal(torques[:3], np.zeros((3, 2)))  # 3 control periods of 10 ms
    np.testing.assert_allclose(torques[3:], np.full((3, 2), 20.0))


@pytest.mark.parametrize("backend", BACKENDS)
def test_termination_reason_says_path_lost_on_both_backends(backend):
    episode = _episode(backend, max_tracking_error=0.001, episode_length=5.0)
    assert episode.terminated
    assert episode.last["termination_reason"] == "path_lost"
    assert not episode.last["tipped"]
    assert all(r is None for r in episode.steps["termination_reason"][:-1])


def _truth(margin, tilt) -> PlantState:
    """A robot's true state with the given stability ``margin`` (k,) and ``tilt`` (k,) rad."""
    k = len(margin)
    zero = np.zeros((k, 2))
    return PlantState(np.zeros((k, 3)), zero, zero, margin, np.zeros(k, bool), tilt=tilt)


def test_a_single_substep_load_jump_is_no_tip_but_a_sustained_one_is():
    # The margin of a recorded false tip: positive, one negative step, positive again.
    test = SustainedTipTest(1, hold=0.05, angle=np.radians(10), dt=0.01)
    margins = [30.0, 25.0, -5.0, 28.0, 30.0]
    assert not any(test.step(_truth(np.array([m]), np.zeros(1)))[0] for m in margins)
    sustained = [test.step(_truth(np.array([-1.0]), np.zeros(1)))[0] for _ in range(5)]
    assert sustained == [False] * 4 + [True]
    assert test.step(_truth(np.array([10.0]), np.array([np.radians(12)])))[0]  # tilted body
    with pytest.raises(ValueError, match=r"margin must have shape \(1,\)"):
        test.step(_truth(np.zeros(2), np.zeros(2)))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"plant": "rel"}, "plant"),
        ({"plant": "real", "real_plant": {"latencyy": 0.02}}, "latencyy"),
        ({"plant": "ideal", "real_plant": {"latency": 0.02}}, "plant='real'"),
        ({"plant": "real", "real_plant": {"localization": "gps"}}, "localization"),
        ({"plant": "real", "real_plant": {"counts_per_rev": 4}}, "counts_per_rev"),
        ({"plant": "real", "real_plant": {"drive": {"backlash": -1}}}, "backlash"),
    ],
)
def test_bad_real_plant_arguments_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(CHAIR, backend="analytic", **kwargs)


def test_a_reference_faster_than_the_drive_is_refused_unless_allowed():
    fast = dict(backend="analytic", plant="real", trajectory_kwargs={"size": 3.0, "speed": 2.2})
    with pytest.raises(ValueError, match="torque-speed limit.*allow_infeasible"):
        gym.make(CHAIR, **fast)
    gym.make(CHAIR, allow_infeasible=True, **fast).close()
    with pytest.raises(ValueError, match="traction"):
        gym.make(CHAIR, backend="analytic", plant="real", floor_friction=0.05)


def test_the_controllers_see_the_estimate_and_info_carries_both_poses():
    steps = _episode("analytic", episode_length=4.0).steps
    gap = np.hypot(*(steps["estimated_pose"][:, :2] - steps["pose"][:, :2]).T)
    assert 1e-4 < gap.max() < 0.2  # odometry + a 2.5 cm fix: not the truth, not lost


@pytest.mark.parametrize("env_id", [CHAIR.replace("Residual", ""), "wheelchair_gym/DDMRTrack-v0"])
def test_backends_agree_on_the_real_plant_within_the_stated_tolerance(env_id):
    """Every stage on, the casters' friction and scrub included (lumped in the analytic model);
    the thesis' 2TSM, whose gains no re-tune moves."""
    from wheelchair_gym.studies.sim_to_sim import REAL_PLANT_IAE_RATIO, compare_backends

    (row,) = compare_backends(env_id, ("2tsm-thesis",), plant="real")
    low, high = REAL_PLANT_IAE_RATIO
    assert low < row["iae_ratio_v"] < high and low < row["iae_ratio_w"] < high


def test_the_tuned_chairs_yaw_rates_on_the_two_backends_stay_within_half_the_peak():
    """The fair-baselines target for the tuned 2TSM and LSM-BL on the real chair: the largest
    instantaneous yaw-rate gap between the backends at most half the reference's peak."""
    from wheelchair_gym.studies.sim_to_sim import compare_backends

    for row in compare_backends(CHAIR.replace("Residual", ""), ("2tsm", "lsm-bl"), plant="real"):
        assert row["max_gap_w"] <= 0.5, row


@pytest.mark.parametrize("controller", ["2tsm-thesis", "2tsm"])
def test_without_the_lumped_casters_the_backends_would_not_agree(controller):
    """The same comparison with the casters' resistance taken out of the analytic model only.
    The thesis-gain 2TSM tracks worse against the casters (PyBullet twice the bare model's yaw
    IAE), and the lumped model is much the nearer (measured: 0.45 PyBullet, 0.55 lumped, 0.22
    bare). The tuned 2TSM feeds the casters' moment forward (docs/baselines.md §3): on PyBullet
    the casters cost it 18 % of yaw IAE (0.180 against 0.153 bare), while the lumped model
    predicts 29 % (0.197): the lumped casters overstate what a controller that compensates them
    meets (docs/equations.md §12)."""
    from wheelchair_gym.evaluation.metrics import iae
    from wheelchair_gym.studies.sim_to_sim import record_velocities

    chair = CHAIR.replace("Residual", "")
    kwargs = dict(plant="real", episode_length=10.0)
    pyb = record_velocities(chair, "pybullet", controller, **kwargs)
    lumped = record_velocities(chair, "analytic", controller, **kwargs)
    bare = record_velocities(
        chair,
        "analytic",
        controller,
        real_plant={"caster_friction": 0.0, "caster_scrub": 0.0, "caster_damping": 0.0},
        **kwargs,
    )
    w = {k: iae(r["t"], r["error"])[1] for k, r in (("p", pyb), ("l", lumped), ("b", bare))}
    if controller == "2tsm-thesis":
        assert abs(np.log(w["p"] / w["l"])) < abs(np.log(w["p"] / w["b"])) / 3
        assert w["p"] > 1.5 * w["b"]
    else:
        assert abs(np.log(w["p"] / w["b"])) < np.log(1.25) and w["p"] < w["l"]


def test_braking_downhill_moves_the_drive_wheels_load_onto_the_casters():
    from wheelchair_gym.envs.feasibility import drive_wheel_load
    from wheelchair_gym.robots import get_robot, seated_user
    from wheelchair_gym.trajectories import ReferenceSample

    params = get_robot("power_wheelchair").params
    body = params.rigid_body(seated_user(100.0, offset_x=0.15))
    c, d, h, m = params.caster_x, body.cog_x, body.cog_z, body.mass
    zero = np.zeros(3)
    table = ReferenceSample(
        x=zero, y=zero, theta=np.array([0.0, 0.0, np.pi]), v=zero, w=zero,
        dv=np.array([0.0, -1.0, -1.0]), dw=zero,
    )  # fmt: skip
    flat, ramp = (
        drive_wheel_load(body, params, table, 0.0, 0.0),
        drive_wheel_load(body, params, table, 0.0831, 0.0),
    )
    assert flat[0] == pytest.approx(m * 9.81 * (c - d) / c, rel=1e-3)  # the static share
    assert flat[1] == pytest.approx(flat[0] - m * 1.0 * h / c, rel=1e-9)  # braking at 1 m/s^2
    # braking while facing down the ramp takes another m g sin(slope) h / c off the drive wheels
    assert ramp[2] == pytest.approx(flat[1] - m * 9.81 * np.sin(0.0831) * h / c, rel=1e-3)
    assert ramp[2] < 0.7 * flat[0]  # a third of the drive wheels' grip gone


def test_a_hard_stop_downhill_is_refused_for_traction_naming_the_braking():
    stop = dict(
        payload={"mass": 100.0, "offset_x": 0.15}, slope=0.0831, floor_friction=0.4,
        trajectory="line", plant="real",
        trajectory_kwargs={"length": 5.0, "speed": 1.2, "stop_time": 0.8, "heading": np.pi},
    )  # fmt: skip
    with pytest.raises(ValueError, match="beyond traction.*braking and the grade included"):
        gym.make("wheelchair_gym/WheelchairTrack-v0", **stop)
    gentle = {**stop, "trajectory_kwargs": {**stop["trajectory_kwargs"], "stop_time": 2.5}}
    gentle["floor_friction"] = 0.8
    gym.make("wheelchair_gym/WheelchairTrack-v0", **gentle).close()
