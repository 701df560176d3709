"""The gains a controller runs with: its class defaults, the tuned gains stored per robot and
plant, and a caller's overrides (docs/baselines.md §4).

A controller's gains are one dict (``controller_gains``): ``outer`` holds the Kanayama outer
loop's ``kx, ky, kth, dead_band`` (docs/equations.md §7), every other key is a keyword argument
of the inner-loop controller (``gamma1``, ``kp``, ``boundary_layer``, ...). The tuned gains of
the real plant live in ``control/tuned/<robot>-<plant>.yaml``, one entry per controller beside
the study that made them (written by ``wheelchair-gym tune --write-defaults``). The ideal plant
has no such file: its controllers keep the class defaults, the gains the ideal-plant tables
were made with. ``controller_gains="defaults"`` runs the class defaults on any plant (the
untuned baselines).
"""

from __future__ import annotations

import functools
from pathlib import Path

import yaml

DEFAULTS = "defaults"
"""``controller_gains`` that skips the stored tuning: the classes' own defaults."""
OUTER_KEYS = ("kx", "ky", "kth", "dead_band")
"""The outer loop's gains (docs/equations.md §7)."""
TUNED_DIR = Path(__file__).with_name("tuned")


def tuned_file(robot: str, plant: str) -> Path:
    """Where the tuned gains of ``robot`` on ``plant`` are stored."""
    return TUNED_DIR / f"{robot}-{plant}.yaml"


@functools.cache
def load_tuned(robot: str, plant: str) -> dict:
    """The stored tuning of ``robot`` on ``plant``: ``{"study": {...}, "controllers": {name:
    gains}}``, or an empty one when none is stored. A corrupt file is a ValueError naming it."""
    path = tuned_file(robot, plant)
    if not path.exists():
        return {"study": {}, "controllers": {}}
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ValueError(f"{path} is not valid YAML ({exc}); restore it from git") from None
    if not isinstance(data, dict) or not isinstance(data.get("controllers"), dict):
        raise ValueError(
            f"{path} must map 'controllers' to a dict of gains per controller; restore it from git"
        )
    return {"study": data.get("study", {}), "controllers": data["controllers"]}


def resolve_gains(robot: str, plant: str, controller: str, overrides: dict | str | None) -> dict:
    """The gains ``controller`` runs with on ``robot`` and ``plant``: the stored tuned gains,
    then ``overrides`` (``outer`` merged key by key); :data:`DEFAULTS`: none."""
    if overrides == DEFAULTS:
        return {}
    base = load_tuned(robot, plant)["controllers"].get(controller, {})
    overrides = overrides or {}
    outer = {**base.get("outer", {}), **overrides.get("outer", {})}
    merged = {**base, **overrides}
    merged.pop("outer", None)
    if outer:
        merged["outer"] = outer
    return merged


def split_gains(gains: dict) -> tuple[dict, dict]:
    """``(outer, inner)``: the outer loop's keyword arguments and the inner controller's."""
    inner = {k: v for k, v in gains.items() if k != "outer"}
    return dict(gains.get("outer", {})), inner


def check_gains(robot: str, controller: str, gains: object) -> None:
    """ValueError naming the problem unless ``gains`` is a valid ``controller_gains`` dict for
    ``controller`` on ``robot`` (the controller and outer loop are built to check it)."""
    from wheelchair_gym.control.factory import make_controller
    from wheelchair_gym.control.kinematic import KanayamaLaw
    from wheelchair_gym.robots import get_robot

    if gains == DEFAULTS:
        return
    if not isinstance(gains, dict):
        raise ValueError(
            f"controller_gains must be a dict (outer-loop gains under 'outer', the controller's "
            f"keyword arguments beside) or {DEFAULTS!r} (the untuned defaults), got {gains!r}"
        )
    outer, inner = split_gains(gains)
    if not isinstance(gains.get("outer", {}), dict) or set(outer) - set(OUTER_KEYS):
        raise ValueError(
            f"controller_gains['outer'] must be a dict with keys from {list(OUTER_KEYS)}, got "
            f"{gains.get('outer')!r}"
        )
    KanayamaLaw(**outer)
    make_controller(controller, get_robot(robot), 0.01, **inner)
