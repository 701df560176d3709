"""Tests of wheelchair_gym.trajectories: rest start, C2 continuity, kinematic consistency, API."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from wheelchair_gym.trajectories import (
    TRAJECTORY_NAMES,
    ReferenceSample,
    Trajectory,
    make_trajectory,
)

FIELDS = tuple(f.name for f in dataclasses.fields(ReferenceSample))
RATES = ("v", "w", "dv", "dw")

# Non-default kwargs, so that the tests exercise the parameters and not only the defaults.
CASES: dict[str, dict[str, object]] = {
    "circle": {"radius": 0.8, "speed": 0.25, "ramp_time": 1.5, "direction": -1},
    "square": {"side": 0.6, "speed": 0.3, "turn_rate": 0.8, "laps": 2, "direction": -1},
    "figure_eight": {"size": 0.7, "speed": 0.15, "ramp_time": 1.0},
    "lemniscate": {"size": 1.2, "speed": 0.2, "duration": 50.0},
    "line": {"length": 1.5, "speed": 0.3, "heading": 0.7, "stop_time": 0.5},
    "waypoints": {
        "points": [(0, 0), (0.5, 0.2), (1, 1), (0, 1.5), (-0.5, 0.8), (0.2, 0.3)],
        "speed": 0.25,
    },
    "moves": {"moves": [(-0.8, 0.0), (0.6, 1.2), (0.0, -2.0), (1.0, 0.0)], "speed": 0.4},
}

# Documented defaults (class docstrings): (duration s, peak v m/s, peak |w| rad/s).
DOCUMENTED = {
    "circle": (64.83, 0.2, 0.2),
    "square": (61.06, 0.2, 0.5),
    "figure_eight": (90.86, 0.2, 0.4485),
    "lemniscate": (64.83, 0.2, 0.6),
    "line": (12.0, 0.2, 0.0),
    "waypoints": (21.15, 0.2, 0.2812),
    "moves": (14.93, 0.5, 0.8),
}

DT = 1e-3  # fine grid step, s


@pytest.fixture(scope="module", params=TRAJECTORY_NAMES)
def case(request: pytest.FixtureRequest) -> tuple[Trajectory, np.ndarray, ReferenceSample]:
    """A trajectory, a fine time grid from before the start to after the end, and its samples."""
    traj = make_trajectory(request.param, **CASES[request.param])
    t = np.arange(-1.0, traj.duration + 1.0, DT)
    return traj, t, traj.sample(t)


def test_names_and_registry() -> None:
    assert set(CASES) == set(TRAJECTORY_NAMES) == set(DOCUMENTED)
    for name in TRAJECTORY_NAMES:
        traj = make_trajectory(name)
        assert isinstance(traj, Trajectory)
        assert traj.name == name
        assert traj.duration > 0


def test_starts_and_ends_at_rest(case: tuple[Trajectory, np.ndarray, ReferenceSample]) -> None:
    traj, _, _ = case
    t_end = traj.duration
    before, start = traj.sample([-5.0, -1e-9]), traj.sample(0.0)
    after, end = traj.sample([t_end + 1e-9, t_end + 100.0]), traj.sample(t_end)
    for f in RATES:
        for s in (before, start, after, end):
            np.testing.assert_allclose(getattr(s, f), 0.0, atol=1e-12, err_msg=f)
    pose0 = traj.initial_pose()
    for f, p in zip(("x", "y", "theta"), pose0, strict=True):
        assert float(getattr(start, f)) == pytest.approx(p, abs=1e-15)
        np.testing.assert_allclose(getattr(before, f), p, atol=1e-12)
        np.testing.assert_allclose(getattr(after, f), getattr(end, f), atol=1e-12)
    # Smooth start: v ~ t^3, so a millisecond in it is still essentially at rest.
    soon = traj.sample(1e-3)
    for f in ("v", "w"):
        assert abs(float(getattr(soon, f))) < 1e-6


def _trapezoid_tolerance(f: np.ndarray, t_span: float) -> float:
    """Global trapezoid error bound ``t_span * dt^2 / 12 * max|f''|``, ``f''`` by differences.

    Doubled for the estimate of ``max|f''|`` (second differences under-read peaks), plus 1e-9
    for round-off accumulated over ~1e5 steps.
    """
    f2 = np.abs(np.diff(f, 2)).max() / DT**2
    return 2.0 * t_span * DT**2 / 12.0 * f2 + 1e-9


def test_pose_is_the_integral_of_v_and_w(
    case: tuple[Trajectory, np.ndarray, ReferenceSample],
) -> None:
    traj, t, s = case
    span = float(t[-1] - t[0])
    for pose, rate in (
        (s.x, s.v * np.cos(s.theta)),
        (s.y, s.v * np.sin(s.theta)),
        (s.theta, s.w),
    ):
        integral = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * DT)])
        err = np.abs(pose[0] + integral - pose).max()
        assert err <= _trapezoid_tolerance(rate, span), (traj.name, err)


def test_accelerations_match_finite_differences(
    case: tuple[Trajectory, np.ndarray, ReferenceSample],
) -> None:
    """Central differences, h = 1e-6 s: error <= h^2/6 max|f'''| where f'' is smooth and
    <= h J / 4 next to a jump J of f'' (square junctions, J < 3 rad/s^3 here), i.e. < 1e-6;
    round-off ~ eps |v| / h ~ 1e-10."""
    traj, _, _ = case
    rng = np.random.default_rng(0)
    t = rng.uniform(-0.5, traj.duration + 0.5, size=4000)
    h = 1e-6
    lo, mid, hi = traj.sample(t - h), traj.sample(t), traj.sample(t + h)
    for f, df in (("v", "dv"), ("w", "dw")):
        fd = (getattr(hi, f) - getattr(lo, f)) / (2 * h)
        np.testing.assert_allclose(getattr(mid, df), fd, atol=2e-6, rtol=0, err_msg=df)
    # Heading and position rates too (catches a wrong unwrap or sign).
    np.testing.assert_allclose((hi.theta - lo.theta) / (2 * h), mid.w, atol=2e-6)
    np.testing.assert_allclose((hi.x - lo.x) / (2 * h), mid.v * np.cos(mid.theta), atol=2e-6)
    np.testing.assert_allclose((hi.y - lo.y) / (2 * h), mid.v * np.sin(mid.theta), atol=2e-6)


def _max_step(a: np.ndarray, stride: int = 1) -> float:
    return float(np.abs(np.diff(a[::stride])).max())


def test_continuity(case: tuple[Trajectory, np.ndarray, ReferenceSample]) -> None:
    """No steps: pose, v and w move by at most dt * max|derivative| per sample; dv and dw are
    Lipschitz, so their largest step halves when dt halves (a step would not shrink)."""
    traj, _, s = case
    for f, df in (("v", "dv"), ("w", "dw"), ("theta", "w"), ("x", "v"), ("y", "v")):
        bound = DT * np.abs(getattr(s, df)).max() * 1.01 + 1e-12
        assert _max_step(getattr(s, f)) <= bound, (traj.name, f)
    for f in ("dv", "dw"):
        a = getattr(s, f)
        coarse, fine = _max_step(a, stride=2), _max_step(a)
        assert fine <= 0.6 * coarse + 1e-12, (traj.name, f, fine, coarse)
        assert fine / DT < 10.0, (traj.name, f)  # bounded jerk: a 10 m/s^3 jump would show


def test_square_corners_are_smooth() -> None:
    side, speed, turn_rate = 0.6, 0.3, 0.8
    traj = make_trajectory("square", side=side, speed=speed, turn_rate=turn_rate, direction=-1)
    t_side, t_turn = 1.875 * side / speed, 1.875 * (math.pi / 2) / turn_rate
    assert traj.duration == pytest.approx(4 * (t_side + t_turn))
    corners = [(0, 0), (side, 0), (side, -side), (0, -side)]
    for k in range(4):
        for t_c in (k * (t_side + t_turn), k * (t_side + t_turn) + t_side):
            left, right = traj.sample(t_c - 1e-9), traj.sample(t_c + 1e-9)
            for f in FIELDS:
                assert float(getattr(left, f)) == pytest.approx(float(getattr(right, f)), abs=1e-7)
            for f in RATES:
                assert abs(float(getattr(right, f))) < 1e-7
        at = traj.sample(k * (t_side + t_turn))
        assert (float(at.x), float(at.y)) == pytest.approx(corners[k], abs=1e-12)
        assert float(at.theta) == pytest.approx(-k * math.pi / 2, abs=1e-12)
    mid_side, mid_turn = traj.sample(t_side / 2), traj.sample(t_side + t_turn / 2)
    assert float(mid_side.v) == pytest.approx(speed) and float(mid_side.w) == 0.0
    assert float(mid_turn.w) == pytest.approx(-turn_rate) and float(mid_turn.v) == 0.0


@pytest.mark.parametrize("name", TRAJECTORY_NAMES)
def test_documented_defaults_and_peaks(name: str) -> None:
    traj = make_trajectory(name)
    duration, peak_v, peak_w = DOCUMENTED[name]
    s = traj.sample(np.arange(0.0, traj.duration, DT))
    assert traj.duration == pytest.approx(duration, abs=0.006)
    assert np.abs(s.v).max() == pytest.approx(peak_v, rel=1e-6)
    assert np.abs(s.w).max() == pytest.approx(peak_w, abs=6e-5)
    assert np.all(np.isfinite([getattr(s, f) for f in FIELDS]))


@pytest.mark.parametrize("name", TRAJECTORY_NAMES)
def test_peak_speed_equals_speed_kwarg(name: str) -> None:
    traj = make_trajectory(name, **CASES[name])
    s = traj.sample(np.arange(0.0, traj.duration, DT))
    assert np.abs(s.v).max() == pytest.approx(CASES[name]["speed"], rel=1e-6)


def test_analytic_peaks() -> None:
    c = make_trajectory("circle", **CASES["circle"])
    s = c.sample(np.arange(0.0, c.duration, DT))
    assert np.abs(s.w).max() == pytest.approx(0.25 / 0.8, rel=1e-9)
    assert np.abs(s.dv).max() == pytest.approx(1.875 * 0.25 / 1.5, rel=1e-5)
    sq = make_trajectory("square", **CASES["square"])
    s = sq.sample(np.arange(0.0, sq.duration, DT))
    t_side, t_turn = 1.875 * 0.6 / 0.3, 1.875 * (math.pi / 2) / 0.8
    assert np.abs(s.w).max() == pytest.approx(0.8, rel=1e-6)
    assert np.abs(s.dv).max() == pytest.approx(10 / math.sqrt(3) * 0.6 / t_side**2, rel=1e-5)
    assert np.abs(s.dw).max() == pytest.approx(10 / math.sqrt(3) * math.pi / 2 / t_turn**2, 1e-5)
    line = make_trajectory("line", **CASES["line"])
    end = line.sample(line.duration)
    assert (float(end.x), float(end.y)) == pytest.approx((1.5 * math.cos(0.7), 1.5 * math.sin(0.7)))
    s = line.sample(np.arange(0.0, line.duration, DT))
    assert s.dv.max() == pytest.approx(1.875 * 0.3 / 2.0, rel=1e-5)  # speeding up in 2 s
    assert s.dv.min() == pytest.approx(-1.875 * 0.3 / 0.5, rel=1e-5)  # stopping in 0.5 s
    assert line.duration == pytest.approx(1.5 / 0.3 + (2.0 + 0.5) / 2)


def test_a_stop_time_equal_to_the_ramp_time_is_the_symmetric_law_bit_for_bit() -> None:
    t = np.arange(0.0, 15.0, 0.01)
    plain = make_trajectory("line", length=2.0, speed=0.3, ramp_time=1.5).sample(t)
    same = make_trajectory("line", length=2.0, speed=0.3, ramp_time=1.5, stop_time=1.5).sample(t)
    for name in FIELDS:
        assert np.array_equal(getattr(plain, name), getattr(same, name)), name


def test_moves_reverse_pivot_and_arc() -> None:
    back = make_trajectory("moves", moves=[(-1.0, 0.0)], speed=0.5)
    s = back.sample(np.arange(0.0, back.duration + DT, DT))
    assert s.v.min() == pytest.approx(-0.5, rel=1e-6) and s.v.max() <= 0.0
    assert float(s.x[-1]) == pytest.approx(-1.0) and np.all(s.theta == 0.0)
    pivot = make_trajectory("moves", moves=[(0.0, -math.pi / 2)], turn_rate=0.8)
    s = pivot.sample(np.arange(0.0, pivot.duration + DT, DT))
    assert np.all(s.x == 0.0) and np.all(s.v == 0.0)
    assert s.w.min() == pytest.approx(-0.8, rel=1e-6)
    assert float(s.theta[-1]) == pytest.approx(-math.pi / 2)
    arc = make_trajectory("moves", moves=[(math.pi / 2 * 0.7, math.pi / 2)], speed=0.5)
    end = arc.sample(arc.duration)  # a quarter circle of radius 0.7 to the left
    assert (float(end.x), float(end.y), float(end.theta)) == pytest.approx((0.7, 0.7, math.pi / 2))


def test_vectorised_equals_scalar(case: tuple[Trajectory, np.ndarray, ReferenceSample]) -> None:
    traj, _, _ = case
    rng = np.random.default_rng(1)
    t = rng.uniform(-2.0, traj.duration + 2.0, size=(3, 5))
    t[0, :3] = (0.0, traj.duration, traj.duration / 2)
    vec = traj.sample(t)
    scalar = traj.sample(float(t[1, 2]))
    for f in FIELDS:
        a = getattr(vec, f)
        assert isinstance(a, np.ndarray) and a.shape == (3, 5) and a.dtype == np.float64
        b = getattr(scalar, f)
        assert isinstance(b, np.ndarray) and b.shape == ()
    for idx in np.ndindex(t.shape):
        one = traj.sample(float(t[idx]))
        for f in FIELDS:
            assert float(getattr(one, f)) == pytest.approx(getattr(vec, f)[idx], abs=1e-12)
    as_list = traj.sample(t.tolist())
    for f in FIELDS:
        np.testing.assert_array_equal(getattr(as_list, f), getattr(vec, f))


@pytest.mark.parametrize("direction", [1, -1])
def test_circle_radius_and_cruise(direction: int) -> None:
    radius, speed, ramp = 0.8, 0.25, 1.5
    c = make_trajectory("circle", radius=radius, speed=speed, ramp_time=ramp, direction=direction)
    assert c.duration == pytest.approx(4 * math.pi * radius / speed + ramp)
    t = np.linspace(0.0, c.duration, 20001)
    s = c.sample(t)
    np.testing.assert_allclose(np.hypot(s.x, s.y - direction * radius), radius, atol=1e-12)
    cruise = (t >= ramp) & (t <= c.duration - ramp)
    np.testing.assert_allclose(s.v[cruise], speed, rtol=1e-12)
    np.testing.assert_allclose(s.w[cruise], direction * speed / radius, rtol=1e-12)
    end = c.sample(c.duration)
    assert (float(end.x), float(end.y)) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert float(end.theta) == pytest.approx(direction * 4 * math.pi)  # unwrapped: two laps


def test_waypoints_pass_through_points() -> None:
    pts = CASES["waypoints"]["points"]
    traj = make_trajectory("waypoints", **CASES["waypoints"])
    s = traj.sample(np.linspace(0.0, traj.duration, 200001))
    xy = np.stack([s.x, s.y], axis=-1)
    for p in pts:
        assert np.min(np.hypot(*(xy - np.asarray(p, dtype=float)).T)) < 1e-5
    first = np.subtract(pts[1], pts[0])
    assert traj.initial_pose()[2] == pytest.approx(math.atan2(first[1], first[0]))
    two = make_trajectory("waypoints", points=[(1, 1), (2, 3)])
    s = two.sample(np.linspace(0.0, two.duration, 1001))
    np.testing.assert_allclose(s.w, 0.0, atol=1e-9)
    np.testing.assert_allclose(s.theta, math.atan2(2, 1), atol=1e-9)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
        min_size=2,
        max_size=7,
    )
)
def test_waypoints_property(points: list[tuple[float, float]]) -> None:
    """Any accepted point set gives a rest start and accelerations equal to v, w differences."""
    pts = np.asarray(points)
    assume(np.all(np.hypot(*np.diff(pts, axis=0).T) > 0.05))
    try:
        traj = make_trajectory("waypoints", points=points, speed=0.3, ramp_time=0.1)
    except ValueError as exc:
        assume("cusp" not in str(exc) and "too short" not in str(exc))
        raise
    s0 = traj.sample(0.0)
    assert all(float(getattr(s0, f)) == 0.0 for f in RATES)
    t = np.linspace(0.0, traj.duration, 301)
    h = 1e-6
    lo, mid, hi = traj.sample(t - h), traj.sample(t), traj.sample(t + h)
    scale = 1.0 + np.abs(mid.dw).max()
    np.testing.assert_allclose(mid.dv, (hi.v - lo.v) / (2 * h), atol=1e-5 * scale)
    np.testing.assert_allclose(mid.dw, (hi.w - lo.w) / (2 * h), atol=1e-5 * scale)


@pytest.mark.parametrize(
    ("name", "kwargs", "match"),
    [
        ("circles", {}, "figure_eight"),
        ("circle", {"radiuss": 1.0}, r"radiuss.*accepted.*radius"),
        ("square", {"ramp_time": 1.0}, r"ramp_time.*accepted.*turn_rate"),
        ("circle", {"radius": 0.0}, r"radius must be finite and > 0"),
        ("circle", {"radius": -1.0}, "radius"),
        ("circle", {"radius": float("nan")}, "radius"),
        ("circle", {"radius": float("inf")}, "radius"),
        ("circle", {"radius": "1"}, "radius"),
        ("circle", {"radius": True}, "radius"),
        ("circle", {"speed": 0.0}, "speed"),
        ("circle", {"ramp_time": 0.0}, "ramp_time"),
        ("circle", {"duration": -1.0}, "duration"),
        ("circle", {"duration": 3.0, "ramp_time": 2.0}, r"duration must be >= 4 s"),
        ("circle", {"direction": 0}, "direction must be"),
        ("square", {"side": 0.0}, "side"),
        ("square", {"speed": -0.2}, "speed"),
        ("square", {"turn_rate": 0.0}, "turn_rate"),
        ("square", {"laps": 0}, "laps must be an integer >= 1"),
        ("square", {"laps": 1.5}, "laps"),
        ("square", {"direction": 2}, "direction"),
        ("figure_eight", {"size": 0.0}, "size"),
        ("figure_eight", {"duration": 0.0}, "duration"),
        ("lemniscate", {"speed": -1.0}, "speed"),
        ("line", {"length": 0.0}, "length"),
        ("line", {"heading": float("nan")}, "heading"),
        ("line", {"length": 0.1, "speed": 0.2, "ramp_time": 2.0}, "too short"),
        ("waypoints", {"points": [(0.0, 0.0)]}, "at least 2"),
        ("waypoints", {"points": [(0, 0, 0), (1, 1, 1)]}, "at least 2"),
        ("waypoints", {"points": "abc"}, "points"),
        ("waypoints", {"points": [(0, 0), (1, float("nan"))]}, "finite"),
        ("waypoints", {"points": [(0, 0), (1, 1), (1, 1), (2, 0)]}, "points 1 and 2 coincide"),
        ("waypoints", {"points": [(0, 0), (1, 0), (0, 0)]}, "cusp"),
        ("waypoints", {"speed": 0.0}, "speed"),
        ("line", {"stop_time": 0.0}, "stop_time"),
        ("line", {"length": 0.5, "speed": 0.4, "ramp_time": 2.0, "stop_time": 1.0}, "too short"),
        ("moves", {"moves": []}, "at least one"),
        ("moves", {"moves": [(1.0, 0.0), (0.0, 0.0)]}, r"move 1 is \(0, 0\)"),
        ("moves", {"moves": [(1.0, float("inf"))]}, "finite"),
        ("moves", {"moves": "ab"}, "moves"),
        ("moves", {"turn_rate": -1.0}, "turn_rate"),
    ],
)
def test_invalid_arguments(name: str, kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make_trajectory(name, **kwargs)


def test_unknown_name_lists_all() -> None:
    with pytest.raises(ValueError) as info:
        make_trajectory("spiral")
    for name in TRAJECTORY_NAMES:
        assert name in str(info.value)


def test_immutable() -> None:
    for name in TRAJECTORY_NAMES:
        traj = make_trajectory(name)
        with pytest.raises(dataclasses.FrozenInstanceError):
            traj.duration = 1.0  # type: ignore[misc]
        assert hash(traj) == hash(make_trajectory(name))
        assert traj == make_trajectory(name)
    sq = make_trajectory("square")
    with pytest.raises(ValueError, match="read-only"):
        sq._chain.t0[0] = 5.0  # type: ignore[attr-defined]


def test_primitive_arcs_integrate_exactly() -> None:
    """The square's primitive chain also covers arcs (D and Phi both non-zero): closed-form pose."""
    from wheelchair_gym.trajectories import _PrimitiveChain

    chain = _PrimitiveChain.build([(1.0, math.pi / 2, 4.0), (0.5, -math.pi, 3.0), (0.3, 0.0, 2.0)])
    t = np.arange(0.0, chain.duration, DT)
    s = chain.sample(t)
    for pose, rate in ((s.x, s.v * np.cos(s.theta)), (s.y, s.v * np.sin(s.theta))):
        integral = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * DT)])
        assert np.abs(integral - pose).max() <= _trapezoid_tolerance(rate, float(t[-1]))
    # First primitive: quarter circle of arc length 1, radius 2/pi, centre (0, 2/pi).
    end = chain.sample(4.0)
    r = 2 / math.pi
    assert (float(end.x), float(end.y), float(end.theta)) == pytest.approx((r, r, math.pi / 2))
