"""The paper's parametric family (seed Ch. 1, §3.1, Fig. 3.1/3.3/4.1, Table 3.2), generated into the general model.

World frame: origin at the centre of the ground face of the cubic frame (edge L), z up; one pulley (cable
exit point) at each of the 8 corners. Body frame: at the platform centre of mass, axes along the edges of
the w x w x h cuboid platform.

Attachment reading (seed summary §1; the seed gives no drawing with coordinates): the cables are
"cross-connected" -- the upper cable of the pulley at corner (sx, sy, top) attaches to the platform's
bottom corner (sx w/2, sy w/2, -h/2); the lower cable of the pulley at (sx, sy, bottom) attaches to the
top face on its edge, c in from the corner: (sx (w/2 - c), sy w/2, +h/2).
Cable order: 0..3 upper with (sx, sy) = (+,+), (-,+), (-,-), (+,-); 4..7 lower, same order (groups
"upper" and "lower"). The floor is the frame's ground face, z = 0.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from pipeline.rig.geometry import Rig, RigError, make
from pipeline.rig.parts import Body, PartsError, builder_violation, parts_body, platform_parts

CORNER_SIGNS = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
"""(sx, sy) of the four corners, in cable order."""

PARAMS = ("frame_size", "width", "height", "attach_offset")
"""The family's design parameters (L, w, h, c), kept on the Rig as ``params``."""


def pulley_positions(frame_size: float) -> np.ndarray:
    """a_i (8,3): top corners for cables 0..3, bottom corners for 4..7."""
    half = frame_size / 2.0
    xy = np.vstack([CORNER_SIGNS, CORNER_SIGNS]) * half
    z = np.r_[np.full(4, frame_size), np.zeros(4)]
    return np.column_stack([xy, z])


def attachment_points(width: float, height: float, attach_offset: float) -> np.ndarray:
    """b_i (8,3) in the body frame, per the cross-connected reading in the module docstring."""
    half_w, half_h = width / 2.0, height / 2.0
    upper = np.column_stack([CORNER_SIGNS * half_w, np.full(4, -half_h)])
    lower = np.column_stack([CORNER_SIGNS[:, 0] * (half_w - attach_offset),
                             CORNER_SIGNS[:, 1] * half_w, np.full(4, half_h)])
    return np.vstack([upper, lower])


def cuboid_inertia(mass: float, width: float, height: float) -> np.ndarray:
    """Inertia of a solid w x w x h cuboid about its CoM: diag(m(w²+h²)/12, m(w²+h²)/12, m w²/6)."""
    ixx = mass * (width**2 + height**2) / 12.0
    return np.diag([ixx, ixx, mass * width**2 / 6.0])


def cube_rig(name: str, frame_size: float, width: float, height: float, attach_offset: float, mass: float,
             cable_diameter: float, youngs_modulus: float, tension_min: Any, tension_max: Any, gravity: float,
             body: Body | None = None) -> Rig:
    """One design of the family (SI units; attach_offset is the seed's c) in the general form: the solid
    cuboid of ``mass`` (CoM at the box centre), or the parts' mass properties ``body`` (pipeline.rig.parts)."""
    L = float(frame_size)
    mass, com, inertia = ((mass, (0.0, 0.0, 0.0), cuboid_inertia(mass, width, height)) if body is None
                          else (body.mass, body.com, body.inertia))
    return make(name, pulley_positions(L), attachment_points(width, height, attach_offset), tension_min,
                tension_max, mass=mass, com=com, inertia=inertia, cable_diameter=cable_diameter,
                youngs_modulus=youngs_modulus, gravity=gravity, home=(0.0, 0.0, L / 2.0),
                bounds=[[-L / 2, L / 2], [-L / 2, L / 2], [0.0, L]], floor_z=0.0,
                platform_box=np.array([width, width, height]) / 2.0,
                groups={"upper": (0, 1, 2, 3), "lower": (4, 5, 6, 7)},
                params=dict(zip(PARAMS, (L, float(width), float(height), float(attach_offset)), strict=True)),
                geometry_key="platform")


def cube_rig_from_dict(cfg: Mapping[str, Any]) -> Rig:
    """The design of a ``family: cube`` rig config (``frame.size``, ``platform.{width,height,attach_offset,mass}``,
    ``cable.*``, ``tension.{min,max}``)."""
    p = cfg["platform"]
    body = parts_of(p, p["width"], p["height"], p["attach_offset"]) if p.get("mass_model") == "parts" else None
    return cube_rig(cfg["name"], cfg["frame"]["size"], p["width"], p["height"], p["attach_offset"], p["mass"],
                    cfg["cable"]["diameter"], cfg["cable"]["youngs_modulus_pa"], cfg["tension"]["min"],
                    cfg["tension"]["max"], cfg["gravity"], body=body)


def parts_of(platform: Mapping[str, Any], width: float, height: float, attach_offset: float,
             check_builder: bool = True) -> Body:
    """The parts-based mass properties of a w x w x h platform of the family (``rig.platform.{deck, hardware,
    parts}``); with ``check_builder`` a design a builder would refuse raises RigError (one line)."""
    half = np.array([width, width, height]) / 2.0
    b = attachment_points(width, height, attach_offset)
    try:
        parts = platform_parts(platform, half, b)
    except PartsError as exc:
        raise RigError(str(exc)) from None
    if check_builder and (why := builder_violation(parts, half, b)):
        raise RigError(why)
    return parts_body(parts)


def variant(rig: Rig, **scale: float) -> Rig:
    """A design of the family derived from ``rig`` with some of PARAMS scaled, e.g. ``variant(d0, width=0.5)``."""
    size, width, height, offset = (float(rig.params[k]) * scale.get(k, 1.0) for k in PARAMS)
    return cube_rig(rig.name, size, width, height, offset, mass=rig.mass, cable_diameter=rig.cable_diameter,
                    youngs_modulus=rig.youngs_modulus, tension_min=rig.tension_min, tension_max=rig.tension_max,
                    gravity=rig.gravity)
