"""Finding the URDF assets and writing a payload into them.

The URDFs live in the checkout's top-level ``assets/`` folder and ship inside the wheel as
``wheelchair_gym/assets/`` (hatch force-include). :func:`asset_path` looks in the installed
package first and falls back to the checkout.

:func:`urdf_with_payload` rewrites the payload link (``payload`` on the lab DDMR, ``user`` on the
wheelchair) so that its mass and CoG are real in the physics: the link's fixed-joint origin is
placed at the payload's CoG, ``RobotParams.payload_origin_x + offset_x``, ``offset_y``,
``Payload.height`` above the floor, exactly where :meth:`RobotParams.rigid_body` puts it.
"""

from __future__ import annotations

import functools
import importlib.resources
import pathlib
import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # keep this module importable on its own (the packaging test copies it)
    from wheelchair_gym.dynamics.params import AntiTip, Payload, RobotParams

PAYLOAD_LINKS = ("payload", "user")
"""Names of the payload link, one per URDF."""
ANTI_TIP_LINKS = ("anti_tip_left", "anti_tip_right")
"""Names of the anti-tip rollers :func:`urdf_with_anti_tip` adds, left first."""
ANTI_TIP_MASS = 0.01
"""kg per roller: a token mass (PyBullet needs one); the real roller's is part of the frame's."""

_CHECKOUT_ASSETS = pathlib.Path(__file__).resolve().parents[2] / "assets"


def _package_assets() -> pathlib.Path | None:
    try:
        root = importlib.resources.files("wheelchair_gym") / "assets"
    except (ModuleNotFoundError, TypeError):
        return None
    return root if isinstance(root, pathlib.Path) else None


def asset_path(name: str) -> pathlib.Path:
    """Path of ``<name>.urdf``: inside the installed package (``wheelchair_gym/assets``), else in
    the checkout's top-level ``assets/``.

    :param name: robot preset name (``"lab_ddmr"``, ``"power_wheelchair"``), with or without
        the ``.urdf`` suffix.
    :raises FileNotFoundError: naming both places looked in.
    """
    filename = name if name.endswith(".urdf") else f"{name}.urdf"
    package = _package_assets()
    candidates = [c for c in (package, _CHECKOUT_ASSETS) if c is not None]
    for folder in candidates:
        path = folder / filename
        if path.is_file():
            return path
    raise FileNotFoundError(
        f"URDF asset {filename!r} not found; looked in the installed package "
        f"({package if package is not None else 'wheelchair_gym/assets: not a directory'}) and "
        f"in the checkout ({_CHECKOUT_ASSETS}). Reinstall the wheel (it ships "
        f"wheelchair_gym/assets via hatch force-include) or run from a checkout with assets/."
    )


@functools.lru_cache(maxsize=16)
def _read(path: str, mtime_ns: int, size: int) -> str:
    return pathlib.Path(path).read_text()


def _template(path: str) -> str:
    """The file's text, cached while its modification time and size stay the same."""
    st = pathlib.Path(path).stat()
    return _read(path, st.st_mtime_ns, st.st_size)


def _xyz(text: str | None) -> tuple[float, float, float]:
    x, y, z = (float(s) for s in (text or "0 0 0").split())
    return (x, y, z)


def _fmt(value: float) -> str:
    return repr(float(value))


def _link_origin_in_base(root: ET.Element, link: str) -> tuple[float, float, float]:
    """Position of ``link``'s frame in the root link's frame, along a chain of joints with zero
    ``rpy`` (true of every link that carries the payload in these URDFs)."""
    parent_of = {j.find("child").get("link"): j for j in root.iter("joint")}
    x = y = z = 0.0
    while link in parent_of:
        joint = parent_of[link]
        origin = joint.find("origin")
        if origin is not None:
            if any(float(a) != 0.0 for a in origin.get("rpy", "0 0 0").split()):
                raise ValueError(f"joint {joint.get('name')!r} is rotated; expected rpy = 0 0 0")
            dx, dy, dz = _xyz(origin.get("xyz"))
            x, y, z = x + dx, y + dy, z + dz
        link = joint.find("parent").get("link")
    return (x, y, z)


def urdf_with_payload(
    robot: RobotParams, payload: Payload, path: pathlib.Path | None = None
) -> str:
    """URDF text of ``robot`` with ``payload`` written into its payload link.

    The payload link's fixed joint is moved so that the link frame sits at the payload's CoG,
    ``(payload_origin_x + offset_x, offset_y, height - wheel_radius)`` in the base frame (origin:
    drive-axle midpoint at wheel-centre height; ``Payload.height`` is above the floor). Its mass
    is ``Payload.mass`` and its inertia ``ixx = iyy = izz = Payload.inertia_zz`` about that CoG
    (Payload carries only the yaw inertia; equal roll/pitch inertia is an assumption). A massless
    payload keeps no visual. The composite mass and CoG then equal
    :meth:`RobotParams.rigid_body`'s.

    :param robot: the preset whose URDF to use (``robot.name`` picks the asset).
    :param payload: the load; checked with :meth:`RobotParams.check_payload`.
    :param path: URDF to rewrite instead of ``asset_path(robot.name)``.
    """
    robot.check_payload(payload)
    source = path if path is not None else asset_path(robot.name)
    root = ET.fromstring(_template(str(source)))
    links = {lk.get("name"): lk for lk in root.iter("link")}
    name = next((n for n in PAYLOAD_LINKS if n in links), None)
    if name is None:
        raise ValueError(f"{source} has no payload link (one of {PAYLOAD_LINKS})")
    link = links[name]
    joint = next(j for j in root.iter("joint") if j.find("child").get("link") == name)
    if joint.get("type") != "fixed":
        raise ValueError(f"payload joint {joint.get('name')!r} in {source} must be fixed")
    parent = _link_origin_in_base(root, joint.find("parent").get("link"))
    cog = (
        robot.payload_origin_x + payload.offset_x,
        payload.offset_y,
        payload.height - robot.wheel_radius,
    )
    origin = joint.find("origin")
    if origin is None:
        origin = ET.SubElement(joint, "origin")
    origin.set("xyz", " ".join(_fmt(c - p) for c, p in zip(cog, parent, strict=True)))
    origin.set("rpy", "0 0 0")

    inertial = link.find("inertial")
    if inertial is None:
        inertial = ET.SubElement(link, "inertial")
    for tag in ("origin", "mass", "inertia"):
        for old in inertial.findall(tag):
            inertial.remove(old)
    ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=_fmt(payload.mass))
    i = _fmt(payload.inertia_zz)
    ET.SubElement(inertial, "inertia", ixx=i, ixy="0", ixz="0", iyy=i, iyz="0", izz=i)
    if payload.mass == 0:
        for visual in link.findall("visual"):
            link.remove(visual)
    return ET.tostring(root, encoding="unicode")


def urdf_with_anti_tip(urdf: str, robot: RobotParams, anti_tip: AntiTip) -> str:
    """``urdf`` with a pair of rear anti-tip rollers fixed to its base link.

    Each roller is a frictionless sphere of ``anti_tip.radius`` (a free-rolling wheel that the
    floor can only push up on) whose lowest point sits ``anti_tip.clearance`` above the floor,
    ``anti_tip.distance`` behind the drive axle at ``y = +-anti_tip.half_track``; its mass is
    :data:`ANTI_TIP_MASS`, so the chair's mass and CoG stay those of the model.
    """
    root = ET.fromstring(urdf)
    children = {j.find("child").get("link") for j in root.iter("joint")}
    base = next(lk.get("name") for lk in root.iter("link") if lk.get("name") not in children)
    r = anti_tip.radius
    z = anti_tip.clearance + r - robot.wheel_radius  # base frame: the axle at wheel-centre height
    i = _fmt(0.4 * ANTI_TIP_MASS * r * r)
    for name, y in zip(ANTI_TIP_LINKS, (anti_tip.half_track, -anti_tip.half_track), strict=True):
        link = ET.SubElement(root, "link", name=name)
        contact = ET.SubElement(link, "contact")
        ET.SubElement(contact, "lateral_friction", value="0")
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=_fmt(ANTI_TIP_MASS))
        ET.SubElement(inertial, "inertia", ixx=i, ixy="0", ixz="0", iyy=i, iyz="0", izz=i)
        for tag in ("visual", "collision"):
            element = ET.SubElement(link, tag)
            geometry = ET.SubElement(element, "geometry")
            ET.SubElement(geometry, "sphere", radius=_fmt(r))
        joint = ET.SubElement(root, "joint", name=f"{name}_joint", type="fixed")
        ET.SubElement(joint, "parent", link=base)
        ET.SubElement(joint, "child", link=name)
        xyz = " ".join(_fmt(v) for v in (-anti_tip.distance, y, z))
        ET.SubElement(joint, "origin", xyz=xyz, rpy="0 0 0")
    return ET.tostring(root, encoding="unicode")
