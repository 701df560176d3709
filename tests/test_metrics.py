"""Every metric on synthetic signals with a known answer."""

import numpy as np
import pytest

from wheelchair_gym.evaluation import metrics
from wheelchair_gym.evaluation.records import EpisodeRecord

DT = 0.01
T = np.arange(0.0, 10.0, DT)


def test_constant_error_iae_is_error_times_duration():
    assert metrics.iae(T, np.full_like(T, -0.3)) == pytest.approx(0.3 * (T[-1] - T[0]))


def test_steady_state_error_is_the_signed_mean_of_the_final_window():
    e = np.where(T >= T[-1] - 1.0, -0.02, 5.0)
    assert metrics.steady_state_error(T, e) == pytest.approx(-0.02)


def test_total_variation_of_a_sine_is_four_amplitudes_per_period():
    # one wheel carries A sin(2 pi f t) over whole periods, the other is constant
    amp, f = 2.0, 1.0
    t = np.arange(0.0, 5.0 + DT / 2, DT)
    torque = np.stack([amp * np.sin(2 * np.pi * f * t), np.ones_like(t)], axis=1)
    assert metrics.torque_total_variation(t, torque) == pytest.approx(4 * amp * f, rel=1e-3)


def test_two_tone_high_frequency_share_is_its_power_share():
    low, high = 1.0, 0.5
    x = low * np.sin(2 * np.pi * 1.0 * T) + high * np.sin(2 * np.pi * 20.0 * T) + 3.0
    ratio = metrics.high_frequency_ratio(DT, np.stack([x, x], axis=1), cutoff=5.0)
    assert ratio == pytest.approx(high**2 / (low**2 + high**2), rel=1e-9)
    assert metrics.high_frequency_ratio(DT, np.ones((T.size, 2))) == 0.0


def test_caps_smoothness_of_a_sine_matches_the_formula():
    # one bin holds amplitude A at f; Sm = 2 / (n fs) * A * f
    amp, f = 0.5, 2.0
    x = amp * np.sin(2 * np.pi * f * T)
    n_bins = T.size // 2 + 1
    expected = 2.0 / (n_bins / DT) * amp * f
    assert metrics.caps_smoothness(DT, x[:, None]) == pytest.approx(expected, rel=1e-9)
    assert metrics.caps_smoothness(DT, x[:, None], scale=amp) == pytest.approx(expected / amp)
    faster = amp * np.sin(2 * np.pi * 4 * f * T)
    assert metrics.caps_smoothness(DT, faster[:, None]) > metrics.caps_smoothness(DT, x[:, None])


def test_energy_of_constant_power_is_power_times_duration():
    torque = np.tile([2.0, -1.0], (T.size, 1))
    speed = np.tile([3.0, 4.0], (T.size, 1))  # |2*3| + |-1*4| = 10 W
    assert metrics.mechanical_energy(T, torque, speed) == pytest.approx(10.0 * (T[-1] - T[0]))


def test_rmse_of_a_constant_is_that_constant():
    assert metrics.rmse(np.full(7, 0.25)) == pytest.approx(0.25)


def _record(**overrides):
    n = T.size
    ref = np.stack([np.cos(0.2 * T), np.sin(0.2 * T), 0.2 * T + np.pi / 2], axis=1)
    fields = dict(
        controller="c",
        scenario="s",
        seed=0,
        t=T + DT,
        pose=ref + [0.03, 0.04, 0.0],  # 5 cm off everywhere
        reference_pose=ref,
        velocity=np.tile([0.21, 0.18], (n, 1)),
        command=np.tile([0.2, 0.2], (n, 1)),
        torque=np.tile([1.0, -2.0], (n, 1)),
        wheel_speed=np.tile([1.0, 1.0], (n, 1)),
        margin=np.linspace(5.0, 2.0, n),
        terminated=False,
        tipped=False,
        torque_limit=4.0,
        max_tracking_error=1.0,
    )
    fields.update(overrides)
    return EpisodeRecord(**fields)


def test_episode_metrics_of_a_known_record():
    m = metrics.episode_metrics(_record())
    assert tuple(m) == metrics.METRIC_NAMES
    span = T[-1] - T[0]
    assert m["iae_v"] == pytest.approx(0.01 * span)
    assert m["iae_w"] == pytest.approx(0.02 * span)
    assert m["sse_v"] == pytest.approx(0.01)
    assert m["sse_w"] == pytest.approx(-0.02)
    assert m["rmse_pos"] == pytest.approx(0.05)
    assert m["max_pos_err"] == pytest.approx(0.05)
    assert m["tv_torque"] == 0.0
    assert m["peak_torque"] == 2.0
    assert m["energy_j"] == pytest.approx(3.0 * span)
    assert m["min_stability_margin"] == pytest.approx(2.0)
    assert (m["tipped"], m["success"]) == (0.0, 1.0)


def test_success_needs_a_full_episode_and_a_small_final_error():
    assert metrics.episode_metrics(_record(terminated=True, tipped=True))["success"] == 0.0
    assert metrics.episode_metrics(_record(terminated=True, tipped=True))["tipped"] == 1.0
    far = _record(pose=_record().reference_pose + [0.2, 0.0, 0.0])
    assert metrics.episode_metrics(far)["success"] == 0.0


def test_gate_value_compares_signed_errors_by_magnitude():
    assert metrics.gate_value("sse_w", -0.3) == 0.3
    assert metrics.gate_value("iae_v", 0.3) == 0.3
    assert metrics.LOWER_IS_BETTER | metrics.HIGHER_IS_BETTER == set(metrics.METRIC_NAMES)


def test_bad_signal_shapes_are_rejected_with_the_shapes():
    with pytest.raises(ValueError, match="shape"):
        metrics.iae(T, np.ones(3))


def test_slip_ratio_counts_the_steps_with_a_slipping_wheel():
    """R = 0.1 m, L = 0.25 m: rolling without slip at v = 0.5 m/s, w = 0.4 rad/s means wheel
    speeds (0.5 +- 0.1) / 0.1 rad/s; the right wheel 20 % faster on half the steps slips there."""
    n = T.size
    velocity = np.tile([0.5, 0.4], (n, 1))
    rolling = np.tile([6.0, 4.0], (n, 1))
    geometry = dict(wheel_radius=0.1, half_track=0.25, velocity=velocity)
    assert metrics.slip_ratio(_record(wheel_speed=rolling, **geometry)) == 0.0
    spinning = rolling.copy()
    spinning[: n // 2, 0] *= 1.2
    assert metrics.slip_ratio(_record(wheel_speed=spinning, **geometry)) == pytest.approx(
        (n // 2) / n
    )
    creeping = rolling.copy()
    creeping[:, 1] *= 1.05  # 5 % creep is below the 10 % threshold
    assert metrics.slip_ratio(_record(wheel_speed=creeping, **geometry)) == 0.0
    still = dict(velocity=np.zeros((n, 2)), wheel_radius=0.1, half_track=0.25)
    jitter = _record(wheel_speed=np.full((n, 2), 0.02), **still)  # 2 mm/s at standstill
    assert metrics.slip_ratio(jitter) == 0.0  # below 10 % of the 0.05 m/s floor
    spin = _record(wheel_speed=np.full((n, 2), 0.3), **still)  # 3 cm/s on the spot
    assert metrics.slip_ratio(spin) == 1.0
    assert np.isnan(metrics.slip_ratio(_record()))  # an old record without the geometry


def test_termination_reasons_are_metrics():
    m = metrics.episode_metrics(_record(terminated=True, tipped=False))
    assert (m["tipped"], m["path_lost"], m["success"]) == (0.0, 1.0, 0.0)
    m = metrics.episode_metrics(_record(terminated=True, tipped=True))
    assert (m["tipped"], m["path_lost"]) == (1.0, 0.0)


def test_a_chair_on_ice_slips_in_pybullet_and_never_in_the_model():
    import gymnasium as gym

    import wheelchair_gym  # noqa: F401
    from wheelchair_gym.evaluation.rollout import zero_action
    from wheelchair_gym.evaluation.runner import record_episode

    def slip(**kwargs):
        env = gym.make("wheelchair_gym/WheelchairTrackResidual-v0", episode_length=4.0, **kwargs)
        try:
            result, _ = record_episode(env, zero_action(env), 0, "2tsm", "s")
        finally:
            env.close()
        return result.metrics["slip_ratio"]

    icy = dict(floor_friction=0.15, allow_infeasible=True)
    assert slip(**icy) > 0.5
    assert slip(backend="analytic") == 0.0
    assert slip() < 0.1  # a dry floor: only the start-up transients
