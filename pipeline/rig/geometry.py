"""CDPR geometry: frame, pulleys a_i, platform attachments b_i and inertia (seed Ch. 1, §3.1, Fig. 3.1/3.3/4.1).

World frame: origin at the centre of the ground face of the cubic frame, z up; one pulley (cable exit
point) at each of the 8 corners. Body frame: at the platform centre of mass, axes along the cuboid edges.

Attachment reading (seed summary §1; the seed gives no drawing with coordinates): the cables are
"cross-connected" -- the upper cable of the pulley at corner (sx, sy, top) attaches to the platform's
bottom corner (sx w/2, sy w/2, -h/2); the lower cable of the pulley at (sx, sy, bottom) attaches to the
top face on its edge, c in from the corner: (sx (w/2 - c), sy w/2, +h/2).
Cable order: i = 0..3 upper with (sx, sy) = (+,+), (-,+), (-,-), (+,-); i = 4..7 lower, same order.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

GRAVITY = 9.81
"""Gravitational acceleration g (m/s^2) used throughout (the seed's G = [0 0 g 0 0 0], eq. (1.4))."""

KEVLAR_YOUNGS_MODULUS = 76e9
"""Young's modulus of the Kevlar cable (Pa), seed §4.2."""

N_CABLES = 8
CORNER_SIGNS = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
"""(sx, sy) of the four corners, in cable order."""


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Rig:
    """One 8-cable rig design. Arrays are read-only; equality and hashing are by identity."""

    frame_size: float
    width: float
    height: float
    attach_offset: float
    mass: float
    cable_diameter: float
    tension_min: float
    tension_max: float
    pulleys: np.ndarray      # (8,3) a_i, world frame
    attachments: np.ndarray  # (8,3) b_i, body frame
    upper: np.ndarray        # (8,) bool, True for cables from the top pulleys
    inertia: np.ndarray      # (3,3) body-frame inertia about the CoM
    home: np.ndarray         # (3,) frame centre
    youngs_modulus: float = KEVLAR_YOUNGS_MODULUS

    @property
    def weight(self) -> float:
        """m g (N)."""
        return self.mass * GRAVITY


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


def make_rig(frame_size: float, width: float, height: float, attach_offset: float, mass: float,
             cable_diameter: float, tension_min: float, tension_max: float,
             youngs_modulus: float = KEVLAR_YOUNGS_MODULUS) -> Rig:
    """Build a :class:`Rig` from the design parameters (SI units; attach_offset is the seed's c)."""
    return Rig(
        frame_size=float(frame_size), width=float(width), height=float(height),
        attach_offset=float(attach_offset), mass=float(mass), cable_diameter=float(cable_diameter),
        tension_min=float(tension_min), tension_max=float(tension_max),
        pulleys=_frozen(pulley_positions(frame_size)),
        attachments=_frozen(attachment_points(width, height, attach_offset)),
        upper=_frozen(np.arange(N_CABLES) < 4),
        inertia=_frozen(cuboid_inertia(mass, width, height)),
        home=_frozen(np.array([0.0, 0.0, frame_size / 2.0])),
        youngs_modulus=float(youngs_modulus),
    )


def rig_from_dict(cfg: Mapping[str, Any]) -> Rig:
    """Build a Rig from the plain ``rig`` config subtree (``OmegaConf.to_container(cfg.rig, resolve=True)``)."""
    return make_rig(
        frame_size=cfg["frame"]["size"],
        width=cfg["platform"]["width"], height=cfg["platform"]["height"],
        attach_offset=cfg["platform"]["attach_offset"], mass=cfg["platform"]["mass"],
        cable_diameter=cfg["cable"]["diameter"],
        tension_min=cfg["tension"]["min"], tension_max=cfg["tension"]["max"],
        youngs_modulus=cfg["cable"].get("youngs_modulus_pa", KEVLAR_YOUNGS_MODULUS),
    )
