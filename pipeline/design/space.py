"""The design space of the search (issue 17): candidate rigs of the paper's cube frame, built with geometry.make.

Fixed (from the base rig, a ``family: cube`` design such as D0): the frame edge L, its 8 corner pulleys, the
platform mass, the tension limits, the cable. Free: platform width w, height h, attachment offset
c = f · w/2 (f in [0, 1], so c always lies on the platform edge), one attachment *kind* per cable and,
optionally, each cable group's pulley travel along a frame member.

Cable i sits at corner (sx, sy) of its tier (upper: pulley at z = L, tier sign s_z = +1; lower: z = 0, s_z = -1;
order and signs as pipeline.rig.cube). Its platform point, body frame, with the *near* face z = s_z h/2 and the
*far* face z = -s_z h/2:

    corner    (sx w/2,        sy w/2,        z)      edge_x  (sx (w/2 - c), sy w/2,        z)
    face      (sx (w/2 - c),  sy (w/2 - c),  z)      edge_y  (sx w/2,        sy (w/2 - c), z)
    mid       (sx w/2,        sy w/2,        0)      (the vertical edge's midpoint)

D0's cross-connected reading (pipeline.rig.cube) is upper ``corner_far``, lower ``edge_x_far``; the straight
pattern is upper ``corner_near``, lower ``edge_x_near``. A pulley's travel t moves it from its corner along
one of the three frame members meeting there, into the frame: a = a_corner - t · s_k e_k for member k in
{x, y, z} (s_k the corner's sign on that axis), 0 <= t <= the configured travel.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pipeline.rig import cube, parts
from pipeline.rig.geometry import Rig, RigError, make

KINDS = ("corner_far", "corner_near", "edge_x_far", "edge_x_near", "edge_y_far", "edge_y_near", "face_far",
         "face_near", "mid")
"""Attachment kinds of one cable (module docstring)."""

PATTERNS = {"cross": {"upper": "corner_far", "lower": "edge_x_far"},
            "straight": {"upper": "corner_near", "lower": "edge_x_near"}}
"""Named patterns: one kind per cable group."""

MEMBERS = ("x", "y", "z")

CORNERS = len(cube.CORNER_SIGNS)
"""Corners per tier; the cube frame has 2 x CORNERS pulleys (upper tier first, as pipeline.rig.cube)."""


@dataclass(frozen=True)
class Base:
    """What the search keeps from the base rig (a cube-family design): frame, mass, limits, cable."""

    frame_size: float
    mass: float
    tension_min: np.ndarray
    tension_max: np.ndarray
    cable_diameter: float
    youngs_modulus: float
    gravity: float
    parts: Mapping[str, Any] | None = None   # the base's rig.platform (deck, hardware, parts): the parts mass model

    @classmethod
    def of(cls, rig: Rig, parts: Mapping[str, Any] | None = None) -> Base:
        if "frame_size" not in rig.params:
            raise ValueError(f"{rig.name}: the design search needs a cube-family base rig (rig.family: cube)")
        return cls(float(rig.params["frame_size"]), rig.mass, np.asarray(rig.tension_min), np.asarray(rig.tension_max),
                   rig.cable_diameter, rig.youngs_modulus, rig.gravity, parts)


@dataclass(frozen=True)
class Design:
    """One point of the space: sizes (m), attach-offset fraction f (c = f w/2), a kind per cable (KINDS) and per
    cable the pulley's member (MEMBERS) and travel (m)."""

    width: float
    height: float
    offset_frac: float
    kinds: tuple[str, ...]
    members: tuple[str, ...]
    travel: tuple[float, ...]

    @property
    def attach_offset(self) -> float:
        return self.offset_frac * self.width / 2.0


def corner_signs() -> np.ndarray:
    """(2 CORNERS, 3) signs (sx, sy, s_z) of each cable's corner, cable order of pipeline.rig.cube."""
    xy = np.vstack([cube.CORNER_SIGNS, cube.CORNER_SIGNS])
    return np.column_stack([xy, np.r_[np.ones(CORNERS), -np.ones(CORNERS)]])


def cables() -> int:
    """Cables of the cube frame: one per pulley."""
    return 2 * CORNERS


def group_of(i: int) -> str:
    """Cable group of cable i (upper: the first CORNERS, lower: the rest)."""
    return "upper" if i < CORNERS else "lower"


def attachment_points(design: Design) -> np.ndarray:
    """b_i (m,3), body frame, per the kinds of the module docstring."""
    s = corner_signs()
    hw, hh, c = design.width / 2.0, design.height / 2.0, design.attach_offset
    out = np.empty((len(design.kinds), 3))
    for i, kind in enumerate(design.kinds):
        sx, sy, sz = s[i]
        if kind == "mid":
            out[i] = (sx * hw, sy * hw, 0.0)
            continue
        where, side = kind.rsplit("_", 1)
        z = sz * hh if side == "near" else -sz * hh
        x = hw - c if where in ("edge_x", "face") else hw
        y = hw - c if where in ("edge_y", "face") else hw
        out[i] = (sx * x, sy * y, z)
    return out


def pulley_points(frame_size: float, design: Design) -> np.ndarray:
    """a_i (m,3): the corner pulleys of pipeline.rig.cube moved by each cable's travel along its member."""
    a = cube.pulley_positions(frame_size).copy()
    s = corner_signs()
    for i, (member, t) in enumerate(zip(design.members, design.travel, strict=True)):
        k = MEMBERS.index(member)
        a[i, k] -= t * s[i, k]
    return a


def design_rig(name: str, design: Design, base: Base, check_builder: bool = True) -> Rig:
    """The candidate as a general Rig (geometry.make): groups upper/lower, platform box, frame bounds, floor z = 0,
    home at the frame centre; the cuboid's inertia for the base mass, or with ``base.parts`` the parts' mass
    properties (pipeline.rig.parts), a design a builder would refuse raising RigError (``check_builder``)."""
    L = base.frame_size
    body = parts_body_of(design, base, check_builder) if base.parts is not None else None
    mass, com, inertia = ((base.mass, (0.0, 0.0, 0.0), cube.cuboid_inertia(base.mass, design.width, design.height))
                          if body is None else (body.mass, body.com, body.inertia))
    return make(name, pulley_points(L, design), attachment_points(design), base.tension_min, base.tension_max,
                mass=mass, com=com, inertia=inertia,
                cable_diameter=base.cable_diameter, youngs_modulus=base.youngs_modulus, gravity=base.gravity,
                home=(0.0, 0.0, L / 2.0),
                bounds=[[-L / 2, L / 2], [-L / 2, L / 2], [0.0, L]], floor_z=0.0,
                platform_box=np.array([design.width, design.width, design.height]) / 2.0,
                groups={"upper": range(CORNERS), "lower": range(CORNERS, cables())},
                params=dict(zip(cube.PARAMS, (L, design.width, design.height, design.attach_offset), strict=True)))


def _parts(design: Design, base: Base) -> tuple[list[parts.Part], np.ndarray, np.ndarray]:
    half = np.array([design.width, design.width, design.height]) / 2.0
    b = attachment_points(design)
    try:
        return parts.platform_parts(base.parts or {}, half, b), half, b
    except parts.PartsError as exc:
        raise RigError(str(exc)) from None


def builder_violation(design: Design, base: Base) -> str | None:
    """What a builder would refuse in a parts-model design (pipeline.rig.parts.builder_violation), else None."""
    try:
        found, half, b = _parts(design, base)
    except RigError as exc:
        return str(exc)
    return parts.builder_violation(found, half, b, height_key="design.ranges.height_m",
                                   spacing_key="design.ranges.width_m")


def parts_body_of(design: Design, base: Base, check_builder: bool = True) -> parts.Body:
    """Mass, CoM, inertia of the design's platform from the base's parts; RigError if a builder would refuse it."""
    if check_builder and (why := builder_violation(design, base)):
        raise RigError(why)
    return parts.parts_body(_parts(design, base)[0])


def pattern_kinds(pattern: str) -> tuple[str, ...]:
    """The per-cable kinds of a named pattern (PATTERNS)."""
    return tuple(PATTERNS[pattern][group_of(i)] for i in range(cables()))


def of_cube(rig: Rig) -> Design:
    """A cube-family rig (cross-connected, corner pulleys) as a point of the space."""
    w, c = float(rig.params["width"]), float(rig.params["attach_offset"])
    return Design(w, float(rig.params["height"]), 2.0 * c / w, pattern_kinds("cross"), ("z",) * rig.m, (0.0,) * rig.m)


def is_cube(design: Design) -> bool:
    """True when the design is a member of the paper's family (cross pattern, no pulley travel)."""
    return design.kinds == pattern_kinds("cross") and not any(design.travel)


def rig_config(name: str, design: Design, rig: Rig, platform_parts: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A ``rig`` config (conf/rig/*.yaml layout, every key of its family's dataclass, pipeline/rig/config.py):
    ``family: cube`` when the design is in the paper's family, else ``family: explicit`` with every anchor and
    attachment written out (its mass properties as computed: mass model ``fixed``)."""
    head: dict[str, Any] = {"name": name, "gravity": rig.gravity}
    cable = {"diameter": rig.cable_diameter, "youngs_modulus_pa": rig.youngs_modulus}
    lo, hi = np.unique(rig.tension_min), np.unique(rig.tension_max)
    uniform = len(lo) == 1 and len(hi) == 1
    tension = {"min": float(lo[0]), "max": float(hi[0])} if uniform else {"min": None, "max": None}
    no_parts = {"deck": None, "hardware": None, "parts": None}
    if is_cube(design):
        mass_model = ({"mass_model": "parts", **{k: platform_parts.get(k) for k in no_parts}} if platform_parts
                      else {"mass_model": "fixed", **no_parts})
        return {"defaults": ["cube_schema", "_self_"], **head, "family": "cube",
                "frame": {"size": rig.params["frame_size"]},
                "platform": {"width": design.width, "height": design.height, "attach_offset": design.attach_offset,
                             "mass": rig.mass, **mass_model},
                "cable": cable, "tension": tension}
    box = rig.platform_box
    assert box is not None   # a design's rig has its platform box
    return {"defaults": ["explicit_schema", "_self_"], **head, "family": "explicit",
            "cables": {"anchors": _rows(rig.pulleys), "attachments": _rows(rig.attachments),
                       "tension_min": None if uniform else rig.tension_min.tolist(),
                       "tension_max": None if uniform else rig.tension_max.tolist(),
                       "groups": {g: np.flatnonzero(mask).tolist() for g, mask in rig.groups.items()}},
            "platform": {"mass_model": "fixed", "mass": rig.mass, "com": rig.com.tolist(),
                         "inertia": _rows(rig.inertia), "box": (2.0 * box).tolist(), **no_parts},
            "frame": {"bounds": _rows(rig.bounds), "floor_z": rig.floor_z},
            "home": {"position": rig.home.tolist(), "rpy_deg": np.rad2deg(rig.home_rpy).tolist()},
            "cable": cable, "tension": tension}


def _rows(a: np.ndarray) -> list[list[float]]:
    return [[float(x) for x in row] for row in np.asarray(a)]


def describe(design: Design) -> dict[str, Any]:
    """Plain record of a design (for tables and metrics)."""
    return {"width_m": design.width, "height_m": design.height, "attach_offset_m": design.attach_offset,
            "attach_offset_frac": design.offset_frac, "kinds": list(design.kinds),
            "pulley_members": list(design.members), "pulley_travel_m": list(design.travel)}


def from_choices(width: float, height: float, offset_frac: float, kinds: Sequence[str],
                 travel: Mapping[str, tuple[str, float]] | None = None) -> Design:
    """A design from its sizes, per-cable kinds and per-group pulley travel {group: (member, t)}."""
    m = cables()
    if len(kinds) != m:
        raise ValueError(f"{len(kinds)} attachment kinds for the {m} cables of the cube frame")
    travel = travel or {}
    members = tuple(travel.get(group_of(i), ("z", 0.0))[0] for i in range(m))
    dist = tuple(float(travel.get(group_of(i), ("z", 0.0))[1]) for i in range(m))
    return Design(float(width), float(height), float(offset_frac), tuple(kinds), members, dist)
