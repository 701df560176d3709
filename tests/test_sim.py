"""The PyBullet layer: assets, payload placement, world lifecycle, terrain, rolling resistance,
the force-angle stability measure and rendering."""

from __future__ import annotations

import gc
import math
import pathlib
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pybullet as p
import pytest

from wheelchair_gym.dynamics.params import GRAVITY, Payload
from wheelchair_gym.dynamics.stability import (
    body_margin,
    force_angle_margin,
    force_angles,
    support_points,
)
from wheelchair_gym.pybullet_sim import PybulletWorld, asset_path, gravity_vector, urdf_with_payload
from wheelchair_gym.robots import ROBOTS as SPECS

REPO = pathlib.Path(__file__).resolve().parents[1]
LAB_DDMR, POWER_WHEELCHAIR = SPECS["lab_ddmr"].params, SPECS["power_wheelchair"].params
ROBOTS = [LAB_DDMR, POWER_WHEELCHAIR]
IDS = [r.name for r in ROBOTS]
DRIVE_TORQUE = {"lab_ddmr": 0.05, "power_wheelchair": 5.0}  # above rolling resistance


@pytest.fixture(scope="module")
def worlds():
    made = {r.name: PybulletWorld(r, physics_dt=1 / 240) for r in ROBOTS}
    yield made
    for w in made.values():
        w.close()


def heavy(robot, offset=(0.0, 0.0)) -> Payload:
    prange = SPECS.get(robot.name).payload_range
    return prange.payload(prange.mass[1], *offset)


def run(world, steps: int, torque=(0.0, 0.0)) -> None:
    world.apply_wheel_torques(np.asarray(torque, dtype=float))
    for _ in range(steps):
        world.step()


# ---------------------------------------------------------------- assets


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_asset_path_finds_both_urdfs(robot):
    path = asset_path(robot.name)
    assert path.is_file() and path.name == f"{robot.name}.urdf"
    assert asset_path(f"{robot.name}.urdf") == path
    ET.parse(path)  # well-formed


def test_asset_path_names_both_places_when_missing():
    with pytest.raises(FileNotFoundError, match="installed package.*checkout"):
        asset_path("no_such_robot")


def test_asset_path_prefers_the_installed_package(tmp_path):
    """importlib.resources finds wheelchair_gym/assets/ of whatever package is imported."""
    pkg = tmp_path / "wheelchair_gym"
    (pkg / "pybullet_sim").mkdir(parents=True)
    (pkg / "assets").mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "pybullet_sim" / "__init__.py").write_text("")
    shutil.copy(
        REPO / "wheelchair_gym" / "pybullet_sim" / "assets.py", pkg / "pybullet_sim" / "assets.py"
    )
    (pkg / "assets" / "lab_ddmr.urdf").write_text("<robot name='fake'/>")
    code = (
        "from wheelchair_gym.pybullet_sim.assets import asset_path; print(asset_path('lab_ddmr'))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True
    )
    assert pathlib.Path(out.stdout.strip()) == pkg / "assets" / "lab_ddmr.urdf"


def _ships_assets(pyproject_text: str) -> bool:
    """Whether pyproject.toml force-includes assets/ as wheelchair_gym/assets (text match: no
    tomllib on Python 3.10)."""
    section = re.search(
        r"^\[tool\.hatch\.build\.targets\.wheel\.force-include\]\s*$(.*?)(?=^\[|\Z)",
        pyproject_text,
        re.M | re.S,
    )
    pattern = r"^\s*\"?assets/?\"?\s*=\s*\"wheelchair_gym/assets/?\"\s*$"
    return bool(section and re.search(pattern, section.group(1), re.M))


def test_pyproject_ships_the_assets():
    assert _ships_assets((REPO / "pyproject.toml").read_text()), (
        "pyproject.toml needs [tool.hatch.build.targets.wheel.force-include] "
        '"assets" = "wheelchair_gym/assets" so the wheel ships the URDFs'
    )


def test_built_wheel_finds_its_assets(tmp_path):
    """Build a wheel (from a copy, with the force-include added if pyproject lacks it), unpack
    it and look the URDFs up from there: the installed path, not the checkout fallback."""
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(REPO / "wheelchair_gym", src / "wheelchair_gym", ignore=ignore)
    shutil.copytree(REPO / "assets", src / "assets")
    if not _ships_assets((src / "pyproject.toml").read_text()):
        with open(src / "pyproject.toml", "a") as fh:
            fh.write('\n[tool.hatch.build.targets.wheel.force-include]\n"assets" = ')
            fh.write('"wheelchair_gym/assets"\n')
    build = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q"]
    subprocess.run([*build, "-w", str(tmp_path / "dist"), str(src)], check=True)
    (wheel,) = (tmp_path / "dist").glob("*.whl")
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
        zf.extractall(site)
    for robot in ROBOTS:
        assert f"wheelchair_gym/assets/{robot.name}.urdf" in names
    code = (
        "from wheelchair_gym.pybullet_sim.assets import asset_path;"
        "print(asset_path('lab_ddmr')); print(asset_path('power_wheelchair'))"
    )
    env = {"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"}
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    for line in out.stdout.split():
        assert pathlib.Path(line).is_relative_to(site / "wheelchair_gym" / "assets"), line


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_urdf_with_payload_writes_mass_and_cog(robot):
    payload = Payload(7.0, 0.04, -0.03, 0.4, 0.2)
    root = ET.fromstring(urdf_with_payload(robot, payload))
    name = "payload" if robot is LAB_DDMR else "user"
    link = next(lk for lk in root.iter("link") if lk.get("name") == name)
    assert float(link.find("inertial/mass").get("value")) == 7.0
    assert float(link.find("inertial/inertia").get("izz")) == 0.2
    empty = ET.fromstring(urdf_with_payload(robot, Payload()))
    link = next(lk for lk in empty.iter("link") if lk.get("name") == name)
    assert link.find("visual") is None
    with pytest.raises(ValueError, match="exceeds"):
        urdf_with_payload(robot, Payload(1.0, offset_x=robot.payload_max_offset + 0.05))


# ---------------------------------------------------------------- the machine vs params


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_urdf_geometry_and_chassis_agree_with_params(worlds, robot):
    w = worlds[robot.name]
    w.reset(Payload())
    c, rid = w.client, w.robot_id
    state = w.state()
    # drive wheels: radius and track; casters where params puts them (z: the floor)
    floor = support_points(robot)
    np.testing.assert_allclose(state.support_points, floor, atol=1e-6)
    for j in w._drive:
        assert c.getCollisionShapeData(rid, j)[0][3][1] == pytest.approx(robot.wheel_radius)
    assert state.pose == pytest.approx([0, 0, 0], abs=1e-12)
    # chassis = every link but the drive wheels and the payload
    names = {c.getJointInfo(rid, j)[12].decode(): j for j in range(c.getNumJoints(rid))}
    skip = {names["wheel_right"], names["wheel_left"], names.get("payload", names.get("user"))}
    masses, points = [c.getDynamicsInfo(rid, -1)[0]], [c.getBasePositionAndOrientation(rid)[0]]
    for j in set(names.values()) - skip:
        masses.append(c.getDynamicsInfo(rid, j)[0])
        points.append(c.getLinkState(rid, j)[0])
    masses = np.array(masses)
    cog = masses @ np.array(points) / masses.sum()
    assert masses.sum() == pytest.approx(robot.chassis_mass)
    np.testing.assert_allclose(cog, [robot.chassis_cog_x, 0, robot.chassis_cog_height], atol=1e-6)


def _yaw_inertia_about_axle(world) -> float:
    c, rid = world.client, world.robot_id
    total = 0.0
    for j in range(-1, c.getNumJoints(rid)):
        info = c.getDynamicsInfo(rid, j)
        pos = c.getBasePositionAndOrientation(rid)[0] if j < 0 else c.getLinkState(rid, j)[0]
        total += info[2][2] + info[0] * (pos[0] ** 2 + pos[1] ** 2)
    return total


@pytest.mark.parametrize(
    "robot",
    [
        LAB_DDMR,
        POWER_WHEELCHAIR,
    ],
    ids=IDS,
)
def test_yaw_inertia_agrees_with_params(worlds, robot):
    payload = heavy(robot, (0.02, 0.03))
    w = worlds[robot.name]
    w.reset(payload)
    expected = robot.rigid_body(payload).inertia_p
    assert _yaw_inertia_about_axle(w) == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_composite_cog_and_mass_equal_rigid_body(worlds, robot):
    rng = np.random.default_rng(7)
    prange = SPECS.get(robot.name).payload_range
    w = worlds[robot.name]
    for _ in range(4):
        r, a = prange.max_offset * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
        payload = prange.payload(rng.uniform(*prange.mass), r * math.cos(a), r * math.sin(a))
        body = robot.rigid_body(payload)
        w.reset(payload)
        assert w.mass == pytest.approx(body.mass, abs=1e-9)
        expected = [body.cog_x, body.cog_y, body.cog_z]
        np.testing.assert_allclose(w.composite_cog(), expected, atol=1e-3)
        run(w, 60)  # settled on its wheels, still where rigid_body says
        np.testing.assert_allclose(w.state().cog, expected, atol=1e-3)


# ---------------------------------------------------------------- lifecycle


def _rss_kb() -> int:
    for line in pathlib.Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


def _batch_of_worlds(ids: set) -> None:
    batch = [PybulletWorld(LAB_DDMR) for _ in range(4)]
    for w in batch:
        w.reset(Payload())
        ids.add(w.client_id)
    for w in batch:
        w.close()
        w.close()  # idempotent


def test_create_close_cycles_leak_no_client_and_no_memory():
    ids: set[int] = set()
    for _ in range(10):  # warm-up: the allocator keeps 20-50 MB after the first clients
        _batch_of_worlds(ids)
    rss = [_rss_kb()]
    for _ in range(3):  # 3 x 100 worlds, four alive at a time (each DIRECT client ~30 MB)
        for _ in range(25):
            _batch_of_worlds(ids)
        gc.collect()
        rss.append(_rss_kb())
    assert len(ids) == 4
    assert not any(p.isConnected(physicsClientId=i) for i in ids)
    # A leak grows in every window; the allocator grows in occasional steps (seen: one 6 MB
    # arena after other tests). So some window must be flat, and the total must stay small.
    growth = np.diff(rss)
    assert growth.min() < 500, rss  # kB per 100 worlds
    assert rss[-1] - rss[0] < 10_000, rss


def test_del_disconnects_and_closed_world_refuses_work():
    w = PybulletWorld(LAB_DDMR)
    with pytest.raises(RuntimeError, match="reset"):
        w.step()
    cid = w.client_id
    w.reset(Payload())
    del w
    gc.collect()
    assert not p.isConnected(physicsClientId=cid)
    w = PybulletWorld(LAB_DDMR)
    w.reset(Payload())
    w.close()
    with pytest.raises(RuntimeError, match="closed"):
        w.state()


def test_bad_arguments_raise(worlds):
    w = worlds["lab_ddmr"]
    w.reset(Payload())
    with pytest.raises(ValueError, match="tau_r"):
        w.apply_wheel_torques(np.zeros(3))
    with pytest.raises(ValueError, match="force_world"):
        w.apply_push([1.0, 2.0])
    with pytest.raises(ValueError, match="slope"):
        w.reset(Payload(), slope=1.0)


# ---------------------------------------------------------------- physics


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_straight_run_drifts_under_one_degree(worlds, robot):
    w = worlds[robot.name]
    w.reset(heavy(robot))
    tau = DRIVE_TORQUE[robot.name]
    run(w, 720, (tau, tau))  # 3 s
    s = w.state()
    assert s.pose[0] > 0.1
    assert abs(math.degrees(s.pose[2])) < 1.0
    assert s.v == pytest.approx(robot.wheel_radius * s.wheel_speeds.mean(), rel=0.02)


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_free_casters_let_the_robot_turn_at_the_kinematic_rate(worlds, robot):
    w = worlds[robot.name]
    w.reset(heavy(robot))
    tau = 2 * DRIVE_TORQUE[robot.name]
    run(w, 240, (tau, -0.2 * tau))
    s = w.state()
    R, L = robot.wheel_radius, robot.half_track
    right, left = s.wheel_speeds
    assert s.w > 0.2
    assert s.w == pytest.approx(R * (right - left) / (2 * L), rel=0.03)
    assert s.v == pytest.approx(R * (right + left) / 2, rel=0.03, abs=1e-3)


def test_swivel_friction_and_scrub_hold_a_pivot_until_the_drive_overcomes_them(worlds):
    # Pivoting from rest, the casters (0.58 m ahead) must swivel. The drive moment 2 tau L / R
    # loads each caster sideways with F = moment / (2 x 0.58), which twists its swivel by
    # F x trail (0.05 m). Swivel friction 1 N m + scrub (2/3) 0.8 N 0.0125 m (N ~ 300 N) ~ 3 N m
    # holds that at 12 N m per wheel (F ~ 33 N, 1.6 N m) but not at 35 N m (F ~ 96 N, 4.8 N m).
    w = worlds["power_wheelchair"]
    stiff = {"caster_friction": 1.0, "caster_scrub": 0.0125}
    yaw = {}
    for name, tau, kw in (("free", 12.0, {}), ("held", 12.0, stiff), ("forced", 35.0, stiff)):
        w.reset(heavy(POWER_WHEELCHAIR), **kw)
        run(w, 240, (tau, -tau))  # 1 s
        yaw[name] = w.state().pose[2]
    assert yaw["free"] > 0.5
    assert abs(yaw["held"]) < 1e-3
    assert yaw["forced"] > 0.5


@pytest.mark.parametrize(
    "kwarg", ["caster_friction", "caster_damping", "caster_scrub", "tyre_stiffness"]
)
def test_contact_parameters_must_be_non_negative(worlds, kwarg):
    with pytest.raises(ValueError, match=kwarg):
        worlds["lab_ddmr"].reset(heavy(LAB_DDMR), **{kwarg: -1.0})


def test_same_inputs_same_episode(worlds):
    w = worlds["lab_ddmr"]
    out = []
    for _ in range(2):
        w.reset(heavy(LAB_DDMR, (0.0, 0.05)), pose=(1.0, -2.0, 0.3))
        run(w, 120, (0.06, 0.02))
        out.append(w.state().pose)
    np.testing.assert_array_equal(out[0], out[1])
    assert out[0][:2] != pytest.approx([1.0, -2.0], abs=1e-3)


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_floor_friction_is_real(worlds, robot):
    w = worlds[robot.name]
    tau = {"lab_ddmr": 0.3, "power_wheelchair": 20.0}[robot.name]
    slip = {}
    for mu in (0.05, 0.8):
        w.reset(heavy(robot), floor_friction=mu)
        assert w.client.getDynamicsInfo(w._plane_id, -1)[1] == pytest.approx(mu)
        assert w.client.getDynamicsInfo(w.robot_id, w._drive[0])[1] == pytest.approx(1.0)
        run(w, 120, (tau, tau))
        s = w.state()
        slip[mu] = robot.wheel_radius * s.wheel_speeds.mean() - s.v
    assert slip[0.8] < 0.01
    assert slip[0.05] > 0.5


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_ramp_makes_an_unpowered_robot_roll_back(worlds, robot):
    slope = math.atan(1 / 12)
    g = gravity_vector(slope, 0.0)
    assert g == pytest.approx([-GRAVITY * math.sin(slope), 0, -GRAVITY * math.cos(slope)])
    w = worlds[robot.name]
    w.reset(heavy(robot), slope=slope)  # facing uphill
    run(w, 480)
    assert w.state().pose[0] < -0.2


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_rolling_resistance_slows_a_coasting_robot(worlds, robot):
    payload = heavy(robot)
    body = robot.rigid_body(payload)
    decel = {}
    for crr in (0.0, 0.015):
        w = worlds[robot.name]
        w.reset(payload, rolling_resistance=crr)
        tau = 4 * DRIVE_TORQUE[robot.name]
        run(w, 240, (tau, tau))
        run(w, 24)
        v0 = w.state().v
        run(w, 240)  # 1 s coasting
        decel[crr] = v0 - w.state().v
    # Crr m g against the translational inertia m + 2 Iw / R^2
    inertia = body.mass + 2 * robot.wheel_spin_inertia / robot.wheel_radius**2
    assert abs(decel[0.0]) < 2e-3
    assert decel[0.015] == pytest.approx(0.015 * body.mass * GRAVITY / inertia, rel=0.05)


# ---------------------------------------------------------------- stability


SQUARE = np.array([[1, -1, 0], [1, 1, 0], [-1, 1, 0], [-1, -1, 0]], dtype=float)


def test_force_angle_by_hand():
    cog, weight = np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, -10.0])
    # CoG 1 m above the centre of a 2 m square: every edge at atan(1/1) = 45 deg
    assert force_angles(cog, SQUARE, weight) == pytest.approx([math.pi / 4] * 4)
    assert force_angle_margin(cog, SQUARE, weight) == pytest.approx(10 * math.pi / 4)
    assert force_angle_margin(cog, SQUARE[::-1], weight) == pytest.approx(10 * math.pi / 4)
    # cross slope beta toward -y: the downhill edge loses beta
    for beta in (0.2, 0.5, 1.0):
        f = 10 * np.array([0.0, -math.sin(beta), -math.cos(beta)])
        assert force_angle_margin(cog, SQUARE, f) == pytest.approx(10 * (math.pi / 4 - beta))
    # tipped: CoG 0.5 m beyond the x = 1 edge
    out = np.array([1.5, 0.0, 1.0])
    assert force_angle_margin(out, SQUARE, weight) == pytest.approx(-10 * math.atan(0.5))
    # triangle (0,-1), (2,0), (0,1), CoG 1 m above (0.5, 0): slanted edges 1.5/sqrt(5) away
    tri = np.array([[0, -1, 0], [2, 0, 0], [0, 1, 0]], dtype=float)
    d = abs(0.5 * 1 + 2 * 0 - 2) / math.sqrt(5)  # line x + 2y = 2 from (0.5, 0)
    theta = force_angles(np.array([0.5, 0.0, 1.0]), tri, weight)
    assert theta == pytest.approx([math.atan(d), math.atan(d), math.atan(0.5)])
    # a moment about the y = -1 edge (+x axis) tips toward -y: couple (0, -M/2, M/2) for M = 2
    theta = force_angles(cog, SQUARE, weight, net_moment=np.array([2.0, 0.0, 0.0]))
    expected = math.acos((1 + 9) / (math.sqrt(82) * math.sqrt(2)))
    assert theta[3] == pytest.approx(expected)  # edge (-1,-1) -> (1,-1)


def test_force_angle_batches_agree_with_single_robots():
    rng = np.random.default_rng(3)
    n = 32
    cog = rng.normal(size=(n, 3)) * [0.3, 0.3, 0.1] + [0.2, 0.0, 0.5]
    force = rng.normal(size=(n, 3)) * 100 + [0, 0, -700]
    moment = rng.normal(size=(n, 3)) * 20
    polygon = support_points(POWER_WHEELCHAIR)
    batch = force_angles(cog, polygon[:, :2], force, moment)  # (x, y) points: z = 0
    assert batch.shape == (n, 4)
    reverse = force_angles(cog, polygon[::-1], force, moment)  # clockwise input
    for i in range(n):
        one = force_angles(cog[i], polygon, force[i], moment[i])
        np.testing.assert_allclose(batch[i], one, atol=1e-12)
        # edge k of the reversed list joins the original points 3-k and 2-k: edge 2-k
        np.testing.assert_allclose(reverse[i], one[[2, 1, 0, 3]], atol=1e-12)
        one_rev = force_angles(cog[i], polygon[::-1], force[i], moment[i])
        np.testing.assert_allclose(one_rev, reverse[i], atol=1e-12)
    margins = force_angle_margin(cog, polygon, force)
    assert margins.shape == (n,)
    assert margins[5] == pytest.approx(force_angle_margin(cog[5], polygon, force[5]))


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_margin_at_rest_equals_the_analytic_measure(worlds, robot):
    payload = SPECS.get(robot.name).payload_range.nominal
    w = worlds[robot.name]
    w.reset(payload)
    at_reset = w.state().stability_margin
    assert at_reset == pytest.approx(body_margin(robot, payload), rel=1e-5)
    run(w, 48)
    assert w.state().stability_margin == pytest.approx(at_reset, rel=1e-3)
    assert at_reset > 0


def test_margin_falls_with_cross_slope_and_is_negative_when_tipping(worlds):
    robot = POWER_WHEELCHAIR
    w = worlds[robot.name]
    margins = []
    for cross in (0.0, 0.15, 0.3):
        w.reset(heavy(robot), cross_slope=cross)
        margins.append(w.state().stability_margin)
        ref = body_margin(robot, heavy(robot), gravity=gravity_vector(0.0, cross))
        assert margins[-1] == pytest.approx(ref, rel=1e-5)
    assert margins[0] > margins[1] > margins[2] > 0
    # 0.5 rad is beyond the loaded chair's lateral tip angle (~0.44 rad): brake and watch
    w.reset(heavy(robot), cross_slope=0.5)
    assert w.state().stability_margin < 0
    worst = math.inf
    for _ in range(240):
        w.apply_wheel_torques(-300.0 * w.state().wheel_speeds)  # a brake
        w.step()
        worst = min(worst, w.state().stability_margin)
    assert worst < 0
    assert w.state().roll > 0.3  # tipping over its right side (roll +: left side up)


def test_support_points_are_counter_clockwise():
    for robot in ROBOTS:
        pts = support_points(robot)
        area2 = np.sum(pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1) * pts[:, 1])
        assert area2 > 0
    assert len(support_points(LAB_DDMR)) == 3


# ---------------------------------------------------------------- images


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_render_returns_a_non_blank_image(worlds, robot):
    w = worlds[robot.name]
    w.reset(heavy(robot))
    path = np.stack([np.linspace(-0.5, 0.5, 40), np.zeros(40)], -1)
    img = w.render(160, 120, path_xy=path)
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert img.std() > 10
    red = (img[..., 0] > 150) & (img[..., 1] < 60) & (img[..., 2] < 60)
    assert red.sum() > 0  # the path is drawn
    plain = w.render(160, 120)
    red = (plain[..., 0] > 150) & (plain[..., 1] < 60) & (plain[..., 2] < 60)
    assert red.sum() == 0


@pytest.mark.parametrize("robot", [LAB_DDMR, POWER_WHEELCHAIR], ids=IDS)
def test_floor_polygon_margin_equals_the_general_measure(robot):
    from wheelchair_gym.dynamics.stability import FloorPolygonMargin

    rng = np.random.default_rng(0)
    pts = support_points(robot)
    n = 100
    cog = np.stack(
        [rng.uniform(0, 0.3, n), rng.uniform(-0.1, 0.1, n), rng.uniform(0.05, 0.8, n)], -1
    )
    force = np.stack([rng.normal(0, 300, n), rng.normal(0, 300, n), -rng.uniform(200, 2000, n)], -1)
    fast = FloorPolygonMargin(pts)
    fast.prepare(cog)
    general = [force_angle_margin(cog[i], pts, force[i]) for i in range(n)]
    np.testing.assert_allclose(fast(force), general, rtol=1e-9, atol=1e-9)
    with pytest.raises(ValueError, match=r"force must have shape \(100, 3\)"):
        fast(force[:10])
