# ruff: noqa: E501, E741  (a one-off generator; short inertia names I as in the textbooks)
"""Generate assets/lab_ddmr.urdf and assets/power_wheelchair.urdf with the arithmetic in comments.

Run from the repository root: `.venv/bin/python tools/gen_urdf.py`; the URDFs carry every number
and formula it used, so reading them needs no code.
"""

from __future__ import annotations

import pathlib
import sys

REPO = pathlib.Path(__file__).resolve().parents[1]
ASSETS = REPO / "assets"
sys.path.insert(0, str(REPO))
from wheelchair_gym.robots import LAB_DDMR, POWER_WHEELCHAIR, seated_user  # noqa: E402

COLLISION_WIDTH = 0.002
COLLISION_NOTE = (
    "<!-- collision: a 2 mm wide implicit cylinder in the wheel's mid-plane. PyBullet's implicit"
    " cylinder touches a plane at one END of its axis (the sign of a ~0 number picks which), which"
    " moved each contact by half the tyre width and made a straight run drift 28 deg in 3 s (lab"
    " DDMR); a thin disc keeps the contact in the mid-plane (drift < 1 deg) -->"
)


def f(x: float) -> str:
    s = f"{x:.6g}"
    return "0" if s in ("-0", "0") else s


def box_I(m, lx, ly, lz):
    return (m * (ly**2 + lz**2) / 12, m * (lx**2 + lz**2) / 12, m * (lx**2 + ly**2) / 12)


def box_I_txt(m, lx, ly, lz):
    return (
        f"solid box m={f(m)} kg, {f(lx)} x {f(ly)} x {f(lz)} m: "
        f"ixx = m(ly^2+lz^2)/12, iyy = m(lx^2+lz^2)/12, izz = m(lx^2+ly^2)/12"
    )


def wheel_transverse(rp, width):
    m, R = rp.wheel_mass, rp.wheel_radius
    return m * (3 * R**2 + width**2) / 12 + (rp.wheel_spin_inertia - m * R**2 / 2) / 2


def wheel_surplus(rp, width):
    """URDF wheel yaw inertia beyond the m r^2/4 that RobotParams.rigid_body uses."""
    return wheel_transverse(rp, width) - rp.wheel_mass * rp.wheel_radius**2 / 4


def cyl_y_I(m, r, h):
    """Cylinder with its axis along y."""
    t = m * (3 * r**2 + h**2) / 12
    return (t, m * r**2 / 2, t)


class Doc:
    def __init__(self, name: str, header: str):
        self.lines = [
            '<?xml version="1.0"?>',
            "<!--",
            *header.strip("\n").splitlines(),
            "-->",
            f'<robot name="{name}">',
        ]
        self.parts = []  # (name, mass, (x,y,z) in base frame, (ixx,iyy,izz) own, chassis?)

    def add(self, s: str):
        self.lines.extend(("  " + ln) if ln else "" for ln in s.strip("\n").splitlines())
        self.lines.append("")

    def material(self, name, rgba):
        self.lines.append(f'  <material name="{name}"><color rgba="{rgba}"/></material>')

    def text(self):
        return "\n".join([*self.lines, "</robot>", ""])


def inertial(m, I, comment, xyz=(0, 0, 0)):
    ixx, iyy, izz = I
    return f"""<inertial>
  <!-- {comment} -->
  <origin xyz="{f(xyz[0])} {f(xyz[1])} {f(xyz[2])}" rpy="0 0 0"/>
  <mass value="{f(m)}"/>
  <inertia ixx="{f(ixx)}" ixy="0" ixz="0" iyy="{f(iyy)}" iyz="0" izz="{f(izz)}"/>
</inertial>"""


def box_geom(lx, ly, lz, xyz=(0, 0, 0)):
    return (
        f'<origin xyz="{f(xyz[0])} {f(xyz[1])} {f(xyz[2])}" rpy="0 0 0"/>\n'
        f'<geometry><box size="{f(lx)} {f(ly)} {f(lz)}"/></geometry>'
    )


def cyl_y_geom(r, h, xyz=(0, 0, 0)):
    return (
        f'<origin xyz="{f(xyz[0])} {f(xyz[1])} {f(xyz[2])}" rpy="1.5707963267949 0 0"/>\n'
        f'<geometry><cylinder radius="{f(r)}" length="{f(h)}"/></geometry>'
    )


def visual(geom, mat):
    return "<visual>\n" + indent(geom) + f'\n  <material name="{mat}"/>\n</visual>'


def collision(geom):
    return "<collision>\n" + indent(geom) + "\n</collision>"


def indent(s, n=2):
    return "\n".join(" " * n + ln for ln in s.splitlines())


def link(name, body, contact=None):
    c = ""
    if contact is not None:
        c = (
            "\n  <contact>\n"
            f'    <lateral_friction value="{contact}"/>\n'
            '    <rolling_friction value="0"/>\n'
            '    <spinning_friction value="0"/>\n'
            "  </contact>"
        )
    return f'<link name="{name}">{c}\n' + indent(body) + "\n</link>"


def joint(name, kind, parent, child, xyz, axis=None, comment=None):
    a = f'\n  <axis xyz="{axis}"/>' if axis else ""
    d = '\n  <dynamics damping="0" friction="0"/>' if kind != "fixed" else ""
    c = f"\n  <!-- {comment} -->" if comment else ""
    return (
        f'<joint name="{name}" type="{kind}">{c}\n'
        f'  <parent link="{parent}"/>\n  <child link="{child}"/>\n'
        f'  <origin xyz="{f(xyz[0])} {f(xyz[1])} {f(xyz[2])}" rpy="0 0 0"/>{a}{d}\n</joint>'
    )


def composite(parts):
    m = sum(p[1] for p in parts)
    c = [sum(p[1] * p[2][k] for p in parts) / m for k in range(3)]
    izz = sum(p[3][2] + p[1] * ((p[2][0] - c[0]) ** 2 + (p[2][1] - c[1]) ** 2) for p in parts)
    return m, c, izz


def wheels(doc, rp, width, mat):
    R, L = rp.wheel_radius, rp.half_track
    m = rp.wheel_mass
    t = wheel_transverse(rp, width)
    I = (t, rp.wheel_spin_inertia, t)
    for side, y in (("right", -L), ("left", L)):
        body = "\n".join(
            [
                inertial(
                    m,
                    I,
                    f"params.wheel_mass = {f(m)} kg on the axle. iyy (spin) = params."
                    f"wheel_spin_inertia = {f(rp.wheel_spin_inertia)} kg m^2 (wheel + reflected"
                    f" rotor inertia, see params.py). ixx = izz = m(3r^2+w^2)/12 (disc r={f(R)}"
                    f" m, w={f(width)} m) + (iyy - m r^2/2)/2: the reflected rotor inertia"
                    " beyond the disc's own m r^2/2 enters as an equivalent thin disc (transverse"
                    " = half its spin inertia), because PyBullet zeroes a tensor that breaks the"
                    " triangle inequality iyy <= ixx + izz",
                ),
                visual(cyl_y_geom(R, width), mat),
                COLLISION_NOTE,
                collision(cyl_y_geom(R, COLLISION_WIDTH)),
            ]
        )
        doc.add(link(f"wheel_{side}", body, contact=1.0))
        doc.add(
            joint(
                f"wheel_{side}_joint",
                "continuous",
                "base_link",
                f"wheel_{side}",
                (0, y, 0),
                "0 1 0",
                f"drive wheel centre at y = {'-' if y < 0 else '+'}params.half_track = {f(y)} m;"
                " +rotation about +y drives forward",
            )
        )
        doc.parts.append((f"wheel_{side}", m, (0, y, 0), (t, 0, t), False))


def caster(
    doc, tag, parent_xyz_base, parent, swivel_xyz_base, trail, r, width, mfork, fork_dims, mwheel, R
):
    """Swivel (z) + axle (y) joints; swivel axis ``trail`` ahead of the wheel axle."""
    sx, sy, sz = swivel_xyz_base
    drop = sz - (r - R)  # swivel height above the caster wheel centre
    fl = fork_dims
    fork_c = (-trail / 2, 0, -drop / 2)
    If = box_I(mfork, *fl)
    doc.add(
        joint(
            f"caster_{tag}_swivel",
            "continuous",
            parent,
            f"caster_{tag}_fork",
            tuple(s - p for s, p in zip(swivel_xyz_base, parent_xyz_base, strict=True)),
            "0 0 1",
            f"swivel axis at x = {f(sx)} m, y = {f(sy)} m, {f(sz + R)} m above the floor;"
            f" zero friction (docs/pybullet.md §2)",
        )
    )
    body = "\n".join(
        [
            inertial(mfork, If, box_I_txt(mfork, *fl) + " (fork + swivel bearing)", fork_c),
            visual(box_geom(*fl, fork_c), "steel"),
        ]
    )
    doc.add(link(f"caster_{tag}_fork", body))
    Iw = cyl_y_I(mwheel, r, width)
    doc.add(
        joint(
            f"caster_{tag}_axle",
            "continuous",
            f"caster_{tag}_fork",
            f"caster_{tag}_wheel",
            (-trail, 0, -drop),
            "0 1 0",
            f"trail {f(trail)} m: the contact point sits at x = {f(sx - trail)} m = params.caster_x"
            " when the caster trails for forward motion",
        )
    )
    body = "\n".join(
        [
            inertial(
                mwheel,
                Iw,
                f"solid caster wheel m={f(mwheel)} kg, r={f(r)} m, w={f(width)} m: iyy = m r^2/2,"
                " ixx = izz = m(3r^2+w^2)/12",
            ),
            visual(cyl_y_geom(r, width), "rubber"),
            COLLISION_NOTE,
            collision(cyl_y_geom(r, COLLISION_WIDTH)),
        ]
    )
    doc.add(link(f"caster_{tag}_wheel", body, contact=1.0))
    doc.parts.append((f"caster_{tag}_fork", mfork, (sx + fork_c[0], sy, sz + fork_c[2]), If, True))
    doc.parts.append((f"caster_{tag}_wheel", mwheel, (sx - trail, sy, sz - drop), Iw, True))


def fixed_box(
    doc,
    name,
    parent,
    parent_xyz_base,
    xyz_base,
    m,
    dims,
    mat,
    coll=True,
    I=None,
    icomment=None,
    comment=None,
):
    I = I or box_I(m, *dims)
    icomment = icomment or box_I_txt(m, *dims)
    parts = [inertial(m, I, icomment), visual(box_geom(*dims), mat)]
    if coll:
        parts.append(collision(box_geom(*dims)))
    doc.add(
        joint(
            f"{name}_joint",
            "fixed",
            parent,
            name,
            tuple(a - b for a, b in zip(xyz_base, parent_xyz_base, strict=True)),
            comment=comment,
        )
    )
    doc.add(link(name, "\n".join(parts)))
    doc.parts.append((name, m, xyz_base, I, True))


def drive_unit(doc, m_motor, r, length, y, mat, what):
    # two cylinders on the axle at +-y: composite at the origin, diagonal by symmetry
    t = m_motor * (3 * r**2 + length**2) / 12
    ixx = 2 * (t + m_motor * y**2)
    iyy = 2 * m_motor * r**2 / 2
    izz = ixx
    I = (ixx, iyy, izz)
    com = (
        f"base_link = drive unit: two {what} of {f(m_motor)} kg, cylinders r={f(r)} m,"
        f" length {f(length)} m along y at y = +-{f(y)} m; CoG on the axle midpoint by symmetry,"
        f" so the base pose PyBullet reports IS the axle midpoint. ixx = izz ="
        f" 2[m(3r^2+l^2)/12 + m y^2], iyy = 2 m r^2/2"
    )
    geoms = []
    for s in (-1, 1):
        geoms.append(visual(cyl_y_geom(r, length, (0, s * y, 0)), mat))
    body = "\n".join([inertial(2 * m_motor, I, com), *geoms])
    doc.add(link("base_link", body))
    doc.parts.append(("base_link", 2 * m_motor, (0, 0, 0), I, True))


def check(doc, rp):
    ch = [p for p in doc.parts if p[4]]
    m, c, izz = composite(ch)
    return m, c, izz


# ---------------------------------------------------------------- lab DDMR
def lab():
    rp = LAB_DDMR.params
    R = rp.wheel_radius
    cube = 0.20
    body_floor = 0.04  # cube bottom above the floor
    body_c = (rp.payload_origin_x, 0.0, body_floor + cube / 2 - R)  # base frame
    m_motor = 0.25
    m_batt, batt_dims = 0.70, (0.14, 0.08, 0.04)
    m_fork, fork_dims = 0.03, (0.02, 0.03, 0.025)
    m_cw, r_c, w_c, trail = 0.02, 0.02, 0.015, rp.caster_trail
    swivel = (rp.caster_x + trail, 0.0, 0.045 - R)
    m_body = rp.chassis_mass - 2 * m_motor - m_batt - m_fork - m_cw
    # battery position solving the chassis CoG (x, z)
    fork_pos = (swivel[0] - trail / 2, swivel[2] - (swivel[2] - (r_c - R)) / 2)
    cw_pos = (swivel[0] - trail, r_c - R)
    target_x = rp.chassis_cog_x * rp.chassis_mass
    target_z = (rp.chassis_cog_height - R) * rp.chassis_mass
    bx = (target_x - m_body * body_c[0] - m_fork * fork_pos[0] - m_cw * cw_pos[0]) / m_batt
    bz = (target_z - m_body * body_c[2] - m_fork * fork_pos[1] - m_cw * cw_pos[1]) / m_batt
    batt = (bx, 0.0, bz)
    # body inertia: shell (5/18 m a^2 about each axis for a thin-walled closed cube) + solid
    # electronics (m a^2/6), concentric; shell share chosen so the chassis yaw inertia matches
    # params.chassis_inertia_zz
    # other parts' yaw inertia about chassis CoG
    doc = Doc("lab_ddmr", "")
    # temporary composite to get others' contribution
    mm = m_motor
    t = mm * (3 * 0.0185**2 + 0.07**2) / 12
    I_du_zz = 2 * (t + mm * 0.055**2)
    cx = rp.chassis_cog_x
    others = (
        I_du_zz
        + 2 * mm * cx**2
        + box_I(m_batt, *batt_dims)[2]
        + m_batt * (bx - cx) ** 2
        + box_I(m_fork, *fork_dims)[2]
        + m_fork * (fork_pos[0] - cx) ** 2
        + cyl_y_I(m_cw, r_c, w_c)[2]
        + m_cw * (cw_pos[0] - cx) ** 2
        + m_body * (body_c[0] - cx) ** 2
    )
    need = rp.chassis_inertia_zz - 2 * wheel_surplus(rp, 0.025) - others
    a2 = cube**2
    # need = m_s 5 a^2/18 + (m_body - m_s) a^2/6
    m_shell = (need - m_body * a2 / 6) / (5 * a2 / 18 - a2 / 6)
    m_elec = m_body - m_shell
    Ib = m_shell * 5 * a2 / 18 + m_elec * a2 / 6
    header = f"""
Lab differential-drive robot of thesis 4.5.2, generated to agree with
wheelchair_gym.robots.LAB_DDMR (every number below comes from there or is an
assumption stated next to it).

Frames: x forward, y left, z up. base_link origin = drive-axle midpoint at wheel-centre height,
so the floor is at z = -R = -{f(R)} m and the base pose PyBullet reports is the axle midpoint
(the base_link CoG sits there too, by symmetry of the drive unit).

Masses (params.chassis_mass = {f(rp.chassis_mass)} kg = everything except the drive wheels and
the payload):
  drive unit (2 gearmotors)   {f(2 * m_motor)} kg
  body (0.20 m cube)          {f(m_body)} kg  ({f(m_shell)} kg aluminium sheet as a thin-walled
                                       cube + {f(m_elec)} kg electronics as a solid cube)
  battery (12 V 6 Ah pack)    {f(m_batt)} kg  (position solved so the chassis CoG is at params)
  caster fork + wheel         {f(m_fork)} + {f(m_cw)} kg
  drive wheels                2 x {f(rp.wheel_mass)} kg
  payload                     0 kg by default; wheelchair_gym.pybullet_sim.urdf_with_payload rewrites it
Chassis composite (casters trailing): CoG x = {f(rp.chassis_cog_x)} m ahead of the axle,
{f(rp.chassis_cog_height)} m above the floor, yaw inertia about its CoG
{f(need + others)} kg m^2 = params.chassis_inertia_zz - 2 x {f(wheel_surplus(rp, 0.025))}: the
drive wheels carry {f(wheel_surplus(rp, 0.025))} kg m^2 each of yaw inertia beyond params' m r^2/4
(see the wheel links), and the sheet/electronics split above is solved so that the whole robot's
yaw inertia about the axle midpoint equals RobotParams.rigid_body().inertia_p.
Caster: contact {f(rp.caster_x)} m ahead of the axle (params.caster_x), trail {f(trail)} m.
Drive wheels: r = {f(R)} m, track {f(2 * rp.half_track)} m (params). Load with
URDF_USE_IMPLICIT_CYLINDER and URDF_USE_INERTIA_FROM_FILE.
"""
    doc = Doc("lab_ddmr", header)
    for n, c in (
        ("aluminium", "0.75 0.77 0.8 1"),
        ("rubber", "0.1 0.1 0.1 1"),
        ("motor", "0.3 0.3 0.35 1"),
        ("battery", "0.15 0.35 0.7 1"),
        ("steel", "0.55 0.55 0.58 1"),
        ("payload", "0.85 0.45 0.1 1"),
    ):
        doc.material(n, c)
    drive_unit(doc, m_motor, 0.0185, 0.07, 0.055, "motor", "12 V gearmotors (assumption)")
    wheels(doc, rp, 0.025, "rubber")
    fixed_box(
        doc,
        "body",
        "base_link",
        (0, 0, 0),
        body_c,
        m_body,
        (cube, cube, cube),
        "aluminium",
        I=(Ib, Ib, Ib),
        icomment=(
            f"m = {f(m_body)} kg: {f(m_shell)} kg thin-walled closed cube, I = 5 m a^2/18 about"
            f" each axis, + {f(m_elec)} kg solid cube, I = m a^2/6; a = {f(cube)} m. Centre ="
            f" payload reference point, params.payload_origin_x = {f(rp.payload_origin_x)} m;"
            f" bottom {f(body_floor)} m above the floor"
        ),
        comment="body centre = payload reference point (params.payload_origin_x)",
    )
    fixed_box(
        doc,
        "battery",
        "body",
        body_c,
        batt,
        m_batt,
        batt_dims,
        "battery",
        coll=False,
        comment=(
            "battery position solved so the chassis composite CoG matches params: centre"
            f" {f(batt[0])} m ahead of the axle, {f(batt[2] + R)} m above the floor"
        ),
    )
    caster(doc, "front", body_c, "body", swivel, trail, r_c, w_c, m_fork, fork_dims, m_cw, R)
    # payload
    ph = LAB_DDMR.payload_range.height
    pz = ph - R
    doc.add(
        joint(
            "payload_joint",
            "fixed",
            "body",
            "payload",
            (0, 0, pz - body_c[2]),
            comment=(
                "rewritten by urdf_with_payload: origin = payload CoG = reference point +"
                f" (offset_x, offset_y) at Payload.height above the floor (default"
                f" {f(ph)} m, the spec's payload_range)"
            ),
        )
    )
    doc.add(
        link(
            "payload",
            inertial(
                0.0,
                (0, 0, 0),
                "mass 0 by default; urdf_with_payload writes Payload.mass and inertia_zz"
                " (ixx = iyy = izz = inertia_zz, assumption)",
            )
            + "\n"
            + visual(box_geom(0.12, 0.12, 0.02), "payload"),
        )
    )
    return doc, rp


# ---------------------------------------------------------------- wheelchair
def chair():
    rp = POWER_WHEELCHAIR.params
    R = rp.wheel_radius
    m_motor, r_m, l_m, y_m = 6.0, 0.06, 0.20, 0.14
    m_batt, batt_dims = 24.0, (0.25, 0.35, 0.20)
    m_seat, seat_dims = 10.0, (0.46, 0.46, 0.08)
    seat_c = (rp.payload_origin_x, 0.0, 0.46 - R)
    m_back, back_dims = 6.0, (0.06, 0.46, 0.50)
    back_c = (rp.payload_origin_x - seat_dims[0] / 2 - back_dims[0] / 2, 0.0, 0.75 - R)
    m_foot, foot_dims = 2.0, (0.20, 0.40, 0.03)
    foot_c = (0.78, 0.0, 0.115 - R)
    m_fork, fork_dims = 0.8, (0.07, 0.06, 0.16)
    m_cw, r_c, w_c, trail = 1.2, 0.10, 0.05, rp.caster_trail
    swivel_h = 0.25
    frame_dims = (0.82, 0.46, 0.06)
    frame_c = (0.29, 0.0, 0.14 - R)
    m_frame = (
        rp.chassis_mass - 2 * m_motor - m_batt - m_seat - m_back - m_foot - 2 * (m_fork + m_cw)
    )
    sx = rp.caster_x + trail
    drop = swivel_h - r_c
    fork_pos = (sx - trail / 2, swivel_h - drop / 2 - R)
    cw_pos = (sx - trail, r_c - R)
    fixed = [
        (m_seat, seat_c),
        (m_back, back_c),
        (m_foot, foot_c),
        (m_frame, frame_c),
        (2 * m_fork, (fork_pos[0], 0, fork_pos[1])),
        (2 * m_cw, (cw_pos[0], 0, cw_pos[1])),
    ]
    tx = rp.chassis_cog_x * rp.chassis_mass - sum(m * c[0] for m, c in fixed)
    tz = (rp.chassis_cog_height - R) * rp.chassis_mass - sum(m * c[2] for m, c in fixed)
    batt = (tx / m_batt, 0.0, tz / m_batt)
    # perimeter tube frame inertia
    a, b = frame_dims[0], frame_dims[1]
    lam = m_frame / (2 * a + 2 * b)
    ma, mb = lam * a, lam * b
    fixx = 2 * (ma * b**2 / 4) + 2 * (mb * b**2 / 12)
    fiyy = 2 * (ma * a**2 / 12) + 2 * (mb * a**2 / 4)
    fizz = fixx + fiyy
    header = f"""
Power wheelchair (mid/rear-wheel-drive base, two front swivel casters), generated to agree with
wheelchair_gym.robots.POWER_WHEELCHAIR (every number below comes from there or is an
assumption stated next to it). Drive wheel radius and track after the RIC/NURIC wheelchair
URDF (docs/robots.md §3).

Frames: x forward, y left, z up. base_link origin = drive-axle midpoint at wheel-centre height,
so the floor is at z = -R = -{f(R)} m and the base pose PyBullet reports is the axle midpoint
(the base_link CoG sits there too, by symmetry of the drive unit).

Masses (params.chassis_mass = {f(rp.chassis_mass)} kg = everything except the drive wheels and
the user; docs/robots.md §3: chassis + 2 x 12 V batteries ~70 kg):
  drive unit (2 motors + gearboxes)  {f(2 * m_motor)} kg  (assumption)
  battery box (2 x 12 V, 24 V)       {f(m_batt)} kg  (docs/robots.md §3: batteries 20-27 kg; position
                                                  solved so the chassis CoG is at params)
  frame (perimeter tube frame)       {f(m_frame)} kg  (remainder)
  seat (pan + cushion + mounting)    {f(m_seat)} kg  (assumption)
  backrest                           {f(m_back)} kg  (assumption)
  footrest                           {f(m_foot)} kg  (assumption)
  casters 2 x (fork + wheel)         2 x ({f(m_fork)} + {f(m_cw)}) kg (assumption: 8" caster)
  drive wheels                       2 x {f(rp.wheel_mass)} kg (params.wheel_mass)
  user                               75 kg seated user by default (payload_range nominal);
                                     wheelchair_gym.pybullet_sim.urdf_with_payload rewrites it
Chassis composite (casters trailing): CoG x = {f(rp.chassis_cog_x)} m ahead of the axle,
{f(rp.chassis_cog_height)} m above the floor (= params). Its yaw inertia about its CoG is
IZZ_PLACEHOLDER kg m^2 from the parts below, and each drive wheel carries
{f(wheel_surplus(rp, 0.05))} kg m^2 of yaw inertia beyond params' m r^2/4 (see the wheel links), so
the chassis + wheels contribute EFFECTIVE_PLACEHOLDER kg m^2, the value of
params.chassis_inertia_zz ({f(rp.chassis_inertia_zz)} kg m^2), so both models agree.
Casters: radius {f(r_c)} m, contact {f(rp.caster_x)} m ahead of the drive axle (params.caster_x)
at y = +-{f(rp.caster_half_track)} m (params.caster_half_track), trail {f(trail)} m, swivel
axis {f(swivel_h)} m above the floor.
Drive wheels: r = {f(R)} m, track {f(2 * rp.half_track)} m. Seat top {f(seat_c[2] + R + 0.04)}
m above the floor, seat centre {f(rp.payload_origin_x)} m ahead of the axle
(params.payload_origin_x). Load with URDF_USE_IMPLICIT_CYLINDER and URDF_USE_INERTIA_FROM_FILE.
"""
    doc = Doc("power_wheelchair", header)
    for n, c in (
        ("frame", "0.2 0.2 0.22 1"),
        ("rubber", "0.08 0.08 0.08 1"),
        ("motor", "0.35 0.35 0.38 1"),
        ("battery", "0.15 0.35 0.7 1"),
        ("steel", "0.6 0.6 0.62 1"),
        ("upholstery", "0.1 0.12 0.2 1"),
        ("user", "0.85 0.6 0.45 1"),
    ):
        doc.material(n, c)
    drive_unit(doc, m_motor, r_m, l_m, y_m, "motor", "24 V motor + gearbox units (assumption)")
    wheels(doc, rp, 0.05, "rubber")
    fixed_box(
        doc,
        "frame",
        "base_link",
        (0, 0, 0),
        frame_c,
        m_frame,
        frame_dims,
        "frame",
        I=(fixx, fiyy, fizz),
        icomment=(
            f"perimeter tube frame m={f(m_frame)} kg, a={f(a)} m long, b={f(b)} m wide, as four"
            f" slender rods (mass per length {f(lam)} kg/m): ixx = 2 m_a b^2/4 + 2 m_b b^2/12,"
            f" iyy = 2 m_a a^2/12 + 2 m_b a^2/4, izz = ixx + iyy (m_a = {f(ma)}, m_b = {f(mb)}"
            " kg); collision/visual: the deck box"
        ),
        comment=f"deck {f(frame_c[2] + R - frame_dims[2] / 2)}-{f(frame_c[2] + R + frame_dims[2] / 2)} m above the floor",
    )
    fixed_box(
        doc,
        "battery",
        "frame",
        frame_c,
        batt,
        m_batt,
        batt_dims,
        "battery",
        comment=(
            "battery box position solved so the chassis composite CoG matches params: centre"
            f" {f(batt[0])} m ahead of the axle, {f(batt[2] + R - batt_dims[2] / 2)}-"
            f"{f(batt[2] + R + batt_dims[2] / 2)} m above the floor (on a tray above the deck,"
            " under the seat)"
        ),
    )
    fixed_box(
        doc,
        "seat",
        "frame",
        frame_c,
        seat_c,
        m_seat,
        seat_dims,
        "upholstery",
        comment="seat centre = payload reference point (params.payload_origin_x)",
    )
    fixed_box(doc, "backrest", "seat", seat_c, back_c, m_back, back_dims, "upholstery")
    fixed_box(doc, "footrest", "frame", frame_c, foot_c, m_foot, foot_dims, "steel")
    for tag, s in (("right", -1), ("left", 1)):
        caster(
            doc,
            tag,
            frame_c,
            "frame",
            (sx, s * rp.caster_half_track, swivel_h - R),
            trail,
            r_c,
            w_c,
            m_fork,
            fork_dims,
            m_cw,
            R,
        )
    u = seated_user(75.0)
    doc.add(
        joint(
            "user_joint",
            "fixed",
            "seat",
            "user",
            (0, 0, u.height - R - seat_c[2]),
            comment=(
                "rewritten by urdf_with_payload: origin = user CoG = seat centre + (offset_x,"
                f" offset_y) at Payload.height above the floor (default {f(u.height)} m,"
                " USER_COG_HEIGHT)"
            ),
        )
    )
    doc.add(
        link(
            "user",
            inertial(
                u.mass,
                (u.inertia_zz,) * 3,
                f"default: seated_user(75): inertia_zz = m (0.4^2+0.45^2)/12 ="
                f" {f(u.inertia_zz)} kg m^2 (robots.USER_INERTIA_PER_KG); ixx = iyy = izz"
                " (assumption; Payload carries only the yaw inertia)",
            )
            + "\n"
            + visual(box_geom(0.40, 0.45, 0.50), "user"),
        )
    )
    return doc, rp


def urdf_texts(verbose: bool = False) -> dict[str, str]:
    """The URDF text of each robot, by robot name."""
    out = {}
    for fn in (lab, chair):
        doc, rp = fn()
        m, c, izz = check(doc, rp)
        w = 0.025 if rp.name == "lab_ddmr" else 0.05
        eff = izz + 2 * wheel_surplus(rp, w)
        out[rp.name] = (
            doc.text().replace("IZZ_PLACEHOLDER", f(izz)).replace("EFFECTIVE_PLACEHOLDER", f(eff))
        )
        if verbose:
            R = rp.wheel_radius
            print(rp.name, "effective chassis izz", eff)
            print(rp.name, "chassis m", m, "cog", c[0], c[1], c[2] + R, "izz", izz)
            print("  params.chassis_inertia_zz", rp.chassis_inertia_zz)
            for part in doc.parts:
                print("  ", part[0], round(part[1], 4), [round(v, 4) for v in part[2]])
    return out


def main(out_dir: pathlib.Path = ASSETS) -> None:
    for name, text in urdf_texts(verbose=True).items():
        (out_dir / f"{name}.urdf").write_text(text)


if __name__ == "__main__":
    main()
