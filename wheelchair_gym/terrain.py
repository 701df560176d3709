"""Terrain features on the floor: their specs, validation and geometry (docs/pybullet.md §10).

A terrain is a list of features, each a dict with a ``type`` and its geometry, in the floor frame
(x, y on the floor, z its normal; on a tilted-gravity ramp the features sit on the tilted floor):

- ``bump``: a door threshold across the path, ``height`` high and ``depth`` deep, its near face
  at ``x``; optional ``bevel`` (m, the horizontal run of a chamfer on each side; 0: square).
- ``step``: a kerb up ``height`` at ``x``, a platform ``length`` long (its far end is a kerb
  down of the same height).
- ``ramp``: a slope of ``rise`` over ``length`` that meets the floor at ``x0`` (the gradient is
  ``rise / length``), each kink rounded by a parabolic transition ``transition`` long centred on
  it (a road's vertical curve: gradient and rise stay exact), then a landing ``landing`` long.
- ``rough``: a rough floor patch, the square ``[x0, x0 + size] x [y0, y0 + size]``, heights
  uniform in ``[0, amplitude]`` on a grid of ``cell``, drawn from ``seed``, zero on its border;
  at most :data:`MAX_GRID` grid nodes a patch and :data:`MAX_TOTAL_GRID` in all.

``bump``, ``step`` and ``ramp`` are profiles extruded across ``width`` (centred on ``y``/``y0``)
and may be turned by ``yaw`` (rad, the direction in which the chair crosses them; 0: along +x).
Engine-free: PyBullet builds the bodies in :mod:`wheelchair_gym.pybullet_sim.terrain`.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from wheelchair_gym.validation import integer, number

TERRAIN_TYPES = ("bump", "step", "ramp", "rough")
MAX_HEIGHT = 0.2
"""m; no chair ever meets a threshold or kerb higher (a 5 cm kerb is already a hard one)."""
MAX_RISE = 0.76
"""m; the largest rise of one ramp run that accessibility codes allow (30 in)."""
MAX_GRADIENT = 1.0 / 8.0
"""The steepest ramp the codes allow (1:8, for short rises); steeper, the real plant's 10° tilt
test would count the ramp itself as a tip."""
MAX_AMPLITUDE = 0.05
"""m; a rougher patch is a field of obstacles, not a floor."""
MAX_FEATURES = 64
MAX_GRID = 250_000
"""Nodes of one rough patch's grid (``(size / cell + 1)^2``)."""
MAX_TOTAL_GRID = 500_000
"""Nodes of all the rough patches' grids together: PyBullet spends 1-2 kB on each, so a
maximal patch costs 230-500 MB and this budget about 1 GB."""
TRANSITION_CHORD = 0.025
"""m; a ramp transition's parabola is built from chords at most this long (sag < 0.1 mm)."""

_POS = 1000.0  # m, bound of a position
_WIDTH = 10.0  # m, default width of the profile features
_LONG = 10.0  # m, default platform / landing length

# type -> (required keys, {optional key: default})
_KEYS: dict[str, tuple[tuple[str, ...], dict[str, float]]] = {
    "bump": (("x", "height", "depth"), {"y": 0.0, "yaw": 0.0, "width": _WIDTH, "bevel": 0.0}),
    "step": (("x", "height"), {"y": 0.0, "yaw": 0.0, "width": _WIDTH, "length": _LONG}),
    "ramp": (
        ("x0", "length", "rise"),
        {"y0": 0.0, "yaw": 0.0, "width": _WIDTH, "transition": 0.0, "landing": _LONG},
    ),
    "rough": (("x0", "y0", "size", "amplitude"), {"seed": 0, "cell": 0.05}),
}


def check_terrain(value: object) -> tuple[dict, ...]:
    """``terrain``: a list of feature dicts, checked, each returned with its defaults filled in
    (a tuple of new dicts); ValueError naming the feature, the field and the reason."""
    if value is None:
        return ()
    if isinstance(value, dict) or not isinstance(value, (list, tuple)):
        raise ValueError(
            "terrain must be a list of feature dicts, e.g. [{'type': 'bump', 'x': 2.0, "
            "'height': 0.02, 'depth': 0.05}], got " + repr(value)
        )
    if len(value) > MAX_FEATURES:
        raise ValueError(f"terrain has {len(value)} features; at most {MAX_FEATURES}")
    features = tuple(_feature(k, f) for k, f in enumerate(value))
    _check_rough_budget(features)
    return features


def _check_rough_budget(features: tuple[dict, ...]) -> None:
    """ValueError if the rough patches' grids hold more than :data:`MAX_TOTAL_GRID` nodes in
    all, naming each patch's share."""
    nodes = {k: _grid_nodes(f) ** 2 for k, f in enumerate(features) if f["type"] == "rough"}
    total = sum(nodes.values())
    if total > MAX_TOTAL_GRID:
        shares = ", ".join(f"terrain[{k}]: {n:,}" for k, n in nodes.items())
        raise ValueError(
            f"terrain: the rough patches' grids have {total:,} nodes in all ({shares}), more "
            f"than the budget of {MAX_TOTAL_GRID:,} (MAX_TOTAL_GRID, about 1 GB in PyBullet); "
            "use larger cells, smaller patches or fewer of them"
        )


def _feature(k: int, spec: object) -> dict:
    name = f"terrain[{k}]"
    if not isinstance(spec, dict):
        raise ValueError(f"{name} must be a dict with a 'type' and its geometry, got {spec!r}")
    kind = spec.get("type")
    if kind not in TERRAIN_TYPES:
        raise ValueError(
            f"{name}.type={kind!r} is not a terrain feature; choose one of {list(TERRAIN_TYPES)}"
        )
    required, optional = _KEYS[kind]
    missing = [key for key in required if key not in spec]
    if missing:
        raise ValueError(f"{name} ({kind}) lacks the key(s) {missing}; required: {list(required)}")
    unknown = sorted(set(spec) - {"type", *required, *optional})
    if unknown:
        raise ValueError(
            f"{name} ({kind}) has unknown key(s) {unknown}; accepted: "
            f"{['type', *required, *optional]}"
        )
    f = {"type": kind, **optional, **{key: spec[key] for key in spec if key != "type"}}
    n = f"{name} ({kind})"
    for key in ("x", "y", "x0", "y0"):
        if key in f:
            f[key] = number(f"{n}.{key} (m)", f[key], -_POS, _POS)
    if "yaw" in f:
        f["yaw"] = number(f"{n}.yaw (rad)", f["yaw"], -4 * math.pi, 4 * math.pi)
    if "width" in f:
        f["width"] = number(f"{n}.width (m)", f["width"], 0.0, 100.0, open_low=True)
    if kind in ("bump", "step"):
        f["height"] = _height(f"{n}.height", f["height"], MAX_HEIGHT)
    if kind == "bump":
        f["depth"] = number(f"{n}.depth (m)", f["depth"], 0.0, 2.0, open_low=True)
        f["bevel"] = number(f"{n}.bevel (m)", f["bevel"], 0.0, f["depth"] / 2)
    elif kind == "step":
        f["length"] = number(
            f"{n}.length (m, the platform)", f["length"], 0.0, 100.0, open_low=True
        )
    elif kind == "ramp":
        f["length"] = number(f"{n}.length (m)", f["length"], 0.0, 100.0, open_low=True)
        f["rise"] = _height(f"{n}.rise", f["rise"], MAX_RISE)
        if f["rise"] > MAX_GRADIENT * f["length"] * (1 + 1e-12):
            raise ValueError(
                f"{n}: rise {f['rise']} m over length {f['length']} m is a gradient of "
                f"1:{f['length'] / f['rise']:.3g}, steeper than 1:{1 / MAX_GRADIENT:g} (the "
                f"steepest ramp codes allow); make it at least {f['rise'] / MAX_GRADIENT:g} m long"
            )
        f["transition"] = number(
            f"{n}.transition (m; at most the ramp's length)", f["transition"], 0.0, f["length"]
        )
        f["landing"] = number(f"{n}.landing (m)", f["landing"], 0.0, 100.0, open_low=True)
    elif kind == "rough":
        f["size"] = number(f"{n}.size (m)", f["size"], 0.0, 50.0, open_low=True)
        f["amplitude"] = _height(f"{n}.amplitude", f["amplitude"], MAX_AMPLITUDE)
        f["cell"] = number(f"{n}.cell (m)", f["cell"], 0.005, f["size"] / 2)
        if _grid_nodes(f) ** 2 > MAX_GRID:
            raise ValueError(
                f"{n}: size / cell = {f['size'] / f['cell']:.0f} cells a side is more than "
                f"{MAX_GRID} grid nodes; use a larger cell or a smaller patch"
            )
        if isinstance(f["seed"], numbers.Integral) and not isinstance(f["seed"], bool):
            f["seed"] = integer(f"{n}.seed", f["seed"], 0)
        else:
            raise ValueError(f"{n}.seed must be an integer >= 0, got {f['seed']!r}")
    return f


def _height(name: str, value: object, high: float) -> float:
    """A height in (0, high] m, with a reason for a negative, zero or too large one."""
    h = number(f"{name} (m)", value, -math.inf)
    if h <= 0:
        raise ValueError(
            f"{name} must be > 0 m, got {value!r}: features stand on the floor (a kerb down is "
            "the far end of a step's platform)"
        )
    if h > high:
        raise ValueError(
            f"{name} {h} m is beyond {high} m, more than a wheelchair could ever meet; is it in "
            "metres?"
        )
    return h


# ------------------------------------------------------------------------------ geometry


def _grid_nodes(f: dict) -> int:
    return int(round(f["size"] / f["cell"])) + 1


def frame(f: dict) -> tuple[float, float, float]:
    """``(x, y, yaw)`` of a profile feature's origin: its near edge (``x``/``x0``) on its centre
    line (``y``/``y0``), the profile running along ``yaw``."""
    return (f.get("x", f.get("x0")), f.get("y", f.get("y0")), f["yaw"])


def profile(f: dict) -> np.ndarray:
    """(K, 2) polyline ``(u, z)`` of a bump, step or ramp: ``u`` along the feature's axis from its
    origin, ``z`` the surface height; the solid is everything between it and the floor."""
    kind = f["type"]
    if kind == "bump":
        d, b, h = f["depth"], f["bevel"], f["height"]
        pts = [(0.0, 0.0), (b, h), (d - b, h), (d, 0.0)]
    elif kind == "step":
        pts = [(0.0, 0.0), (0.0, f["height"]), (f["length"], f["height"]), (f["length"], 0.0)]
    elif kind == "ramp":
        return _ramp_profile(f)
    else:
        raise ValueError(f"a {kind} has no profile")
    return np.array(pts)


def _ramp_profile(f: dict) -> np.ndarray:
    length, rise, t = f["length"], f["rise"], f["transition"]
    g = rise / length
    end = length + t / 2 + f["landing"]
    if t == 0:
        return np.array([(0.0, 0.0), (length, rise), (end, rise), (end, 0.0)])
    n = max(4, math.ceil(t / TRANSITION_CHORD))
    s = np.linspace(0.0, t, n + 1)  # along each transition, from its start
    foot = np.stack([s - t / 2, g * s * s / (2 * t)], -1)  # tangent to 0 and to g at its ends
    top = np.stack([length - t / 2 + s, rise - g * (t - s) ** 2 / (2 * t)], -1)
    if t == length:  # the two transitions meet: drop the duplicated joint
        top = top[1:]
    return np.concatenate([foot, top, [(end, rise), (end, 0.0)]])


def extent(f: dict) -> tuple[float, float]:
    """``(u_min, u_max)`` of a profile feature's footprint along its axis."""
    u = profile(f)[:, 0]
    return float(u.min()), float(u.max())


def rough_heights(f: dict) -> np.ndarray:
    """(n, n) heights of a rough patch's grid, ``[i, j]`` at ``(x0 + i cell, y0 + j cell)``:
    uniform in ``[0, amplitude]`` from ``seed``, zero on the border (no step at its edge)."""
    n = _grid_nodes(f)
    h = np.random.default_rng(f["seed"]).uniform(0.0, f["amplitude"], size=(n, n))
    h[0, :] = h[-1, :] = h[:, 0] = h[:, -1] = 0.0
    return h


def height(features, x, y) -> np.ndarray:
    """Surface height of the terrain at floor points ``(x, y)`` (arrays), m: the highest feature
    there (rough patches linear on their grid's triangles), 0 on the bare floor."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    out = np.zeros(x.shape)
    for f in features:
        if f["type"] == "rough":
            z = _rough_height(f, x, y)
        else:
            ox, oy, yaw = frame(f)
            c, s = math.cos(yaw), math.sin(yaw)
            u = (x - ox) * c + (y - oy) * s
            v = -(x - ox) * s + (y - oy) * c
            prof = profile(f)
            z = _profile_height(prof, u)
            z[np.abs(v) > f["width"] / 2] = 0.0
        out = np.maximum(out, z)
    return out


def _profile_height(prof: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The profile's top at ``u`` (the higher side at a vertical face), 0 outside it."""
    u0, u1 = prof[0, 0], prof[-1, 0]
    keep = np.ones(len(prof), dtype=bool)  # a vertical face: np.interp wants increasing u
    keep[1:] = np.diff(prof[:, 0]) > 0
    top = prof[keep]
    if prof[0, 0] == prof[1, 0]:  # vertical near face (a step): start at its top
        top[0, 1] = prof[1, 1]
    if prof[-1, 0] == prof[-2, 0]:  # vertical far face
        top[-1, 1] = prof[-2, 1]
    z = np.interp(u, top[:, 0], top[:, 1])
    z[(u < u0) | (u > u1)] = 0.0
    return z


def _rough_height(f: dict, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Linear on the grid's triangles, split along the diagonal from ``(i + 1, j)`` to
    ``(i, j + 1)`` as Bullet's heightfield splits them (measured with ray tests)."""
    h, cell = rough_heights(f), f["cell"]
    n = h.shape[0]
    gx, gy = (x - f["x0"]) / cell, (y - f["y0"]) / cell
    inside = (gx >= 0) & (gx <= n - 1) & (gy >= 0) & (gy <= n - 1)
    i = np.clip(np.floor(gx).astype(int), 0, n - 2)
    j = np.clip(np.floor(gy).astype(int), 0, n - 2)
    a, b = np.clip(gx - i, 0, 1), np.clip(gy - j, 0, 1)
    h00, h10, h01, h11 = h[i, j], h[i + 1, j], h[i, j + 1], h[i + 1, j + 1]
    low = h00 + a * (h10 - h00) + b * (h01 - h00)
    high = h11 + (1 - a) * (h01 - h11) + (1 - b) * (h10 - h11)
    return np.where(inside, np.where(a + b <= 1, low, high), 0.0)


def distance_to(f: dict, x: float, y: float) -> float:
    """Distance on the floor from ``(x, y)`` to the feature's footprint (0 inside it)."""
    if f["type"] == "rough":
        dx = max(f["x0"] - x, 0.0, x - f["x0"] - f["size"])
        dy = max(f["y0"] - y, 0.0, y - f["y0"] - f["size"])
        return math.hypot(dx, dy)
    ox, oy, yaw = frame(f)
    c, s = math.cos(yaw), math.sin(yaw)
    u = (x - ox) * c + (y - oy) * s
    v = -(x - ox) * s + (y - oy) * c
    u0, u1 = extent(f)
    du = max(u0 - u, 0.0, u - u1)
    dv = max(abs(v) - f["width"] / 2, 0.0)
    return math.hypot(du, dv)


def start_clearance(robot) -> float:
    """m; how far a feature must keep from a robot's start pose (its axle midpoint): the reach
    of its ground contacts (drive wheels at ``half_track``, casters at ``caster_x``,
    ``caster_half_track``) plus a wheel radius, the run within which a wheel touches a kerb's
    edge."""
    reach = math.hypot(abs(robot.caster_x), max(robot.half_track, robot.caster_half_track))
    return reach + robot.wheel_radius


def check_start_clear(features, pose, clearance: float) -> None:
    """ValueError if a feature's footprint comes within ``clearance`` (m, the robot's reach
    around its axle midpoint) of the start ``pose``: the robot is placed on the bare floor."""
    x, y = float(pose[0]), float(pose[1])
    for k, f in enumerate(features):
        d = distance_to(f, x, y)
        if d < clearance:
            raise ValueError(
                f"terrain[{k}] ({f['type']}) lies under the start pose ({x:.3g}, {y:.3g}): its "
                f"footprint is {d:.3g} m from it, and a feature must keep {clearance:.3g} m clear "
                "of the robot's start (the robot starts on the bare floor); move the feature "
                "further along the path"
            )
