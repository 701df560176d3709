"""Terrain features as static PyBullet bodies fixed to the world (docs/pybullet.md §10).

A bump, step or ramp is its profile (:func:`wheelchair_gym.terrain.profile`) cut into pieces
between consecutive profile points, each piece the solid between that stretch of surface and the
floor, extruded across the feature's width: a flat stretch is a box, a sloped one a convex
prism. Box edges are exact (a box's collision margin lies inside it); a prism is built with
collision margin 0, so it does not stand 1 mm proud of its vertices (PyBullet's default margin
for a convex hull). A rough patch is one ``GEOM_HEIGHTFIELD`` with internal-edge filtering
(``GEOM_CONCAVE_INTERNAL_EDGE``). Every piece carries the floor's friction and restitution 0,
and a visual shape so that TinyRenderer draws it (collision-only bodies are invisible there).
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
from pybullet_utils import bullet_client

from wheelchair_gym.terrain import frame, profile, rough_heights

COLOURS = {
    "bump": (0.85, 0.55, 0.15, 1.0),
    "step": (0.55, 0.55, 0.6, 1.0),
    "ramp": (0.45, 0.6, 0.75, 1.0),
    "rough": (0.6, 0.5, 0.35, 1.0),
}

# faces of a prism whose vertices are [near-bottom, near-top, far-bottom, far-top] at v = -w/2,
# then the same at v = +w/2; both windings, so that no face is culled
_PRISM_FACES = [
    (0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6),  # sides
    (1, 3, 7), (1, 7, 5), (0, 4, 6), (0, 6, 2),  # top, bottom
    (0, 1, 5), (0, 5, 4), (2, 6, 7), (2, 7, 3),  # near, far
]  # fmt: skip
_PRISM_INDICES = [i for face in _PRISM_FACES for i in (*face, *face[::-1])]


def build_terrain(c: bullet_client.BulletClient, features, friction: float) -> list[int]:
    """Create the bodies of ``features`` (checked specs) in client ``c``; returns their ids."""
    bodies: list[int] = []
    for f in features:
        if f["type"] == "rough":
            bodies.append(_rough(c, f))
        else:
            bodies.extend(_profile_pieces(c, f))
    for body in bodies:
        c.changeDynamics(
            body, -1, lateralFriction=friction, restitution=0.0, rollingFriction=0.0,
            spinningFriction=0.0,
        )  # fmt: skip
    return bodies


def _profile_pieces(c: bullet_client.BulletClient, f: dict) -> list[int]:
    ox, oy, yaw = frame(f)
    orn = c.getQuaternionFromEuler((0.0, 0.0, yaw))
    cy, sy = math.cos(yaw), math.sin(yaw)
    half_w = f["width"] / 2
    rgba = COLOURS[f["type"]]
    pts = profile(f)
    out = []
    for (u0, z0), (u1, z1) in zip(pts[:-1], pts[1:], strict=True):
        if u1 <= u0 or max(z0, z1) <= 0:
            continue  # a vertical face or bare floor
        if z0 == z1:
            half = [(u1 - u0) / 2, half_w, z0 / 2]
            um = (u0 + u1) / 2
            pos = [ox + um * cy, oy + um * sy, z0 / 2]
            col = c.createCollisionShape(p.GEOM_BOX, halfExtents=half)
            vis = c.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba)
            out.append(c.createMultiBody(0, col, vis, basePosition=pos, baseOrientation=orn))
            continue
        verts = [
            [u, v, z]
            for v in (-half_w, half_w)
            for u, top in ((u0, z0), (u1, z1))
            for z in (0.0, top)
        ]
        col = c.createCollisionShape(p.GEOM_MESH, vertices=verts)
        vis = c.createVisualShape(
            p.GEOM_MESH, vertices=verts, indices=_PRISM_INDICES, rgbaColor=rgba
        )
        body = c.createMultiBody(0, col, vis, basePosition=[ox, oy, 0.0], baseOrientation=orn)
        c.changeDynamics(body, -1, collisionMargin=0.0)
        out.append(body)
    return out


def _rough(c: bullet_client.BulletClient, f: dict) -> int:
    """A heightfield; Bullet centres it on its heights' mid-range, hence the z offset."""
    h = rough_heights(f)
    n, cell = h.shape[0], f["cell"]
    col = c.createCollisionShape(
        p.GEOM_HEIGHTFIELD,
        meshScale=[cell, cell, 1.0],
        heightfieldData=np.asarray(h.T, dtype=float).reshape(-1).tolist(),  # i + j n, i along x
        numHeightfieldRows=n,
        numHeightfieldColumns=n,
        flags=p.GEOM_CONCAVE_INTERNAL_EDGE,
    )
    half = (n - 1) * cell / 2
    body = c.createMultiBody(
        0, col, basePosition=[f["x0"] + half, f["y0"] + half, (h.max() + h.min()) / 2]
    )
    c.changeVisualShape(body, -1, rgbaColor=COLOURS["rough"])  # drawn from its collision shape
    return body
