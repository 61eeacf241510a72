"""Closed-form statics of Model S4, eqs. (6.4)–(6.8).

Pitch (front view, pipe tilted by θ): with the paper's symmetry (F1 = F2 = F, R1 = R2, R3 = R4),
    F = m g sin θ / 2,  τ_w = r_d F                                                         (6.5)
    R1 = (c5 m g cos θ − 2 d2 F) / (2 (c5 − c4)),  R3 = (c4 R1 − d2 F) / c5
    τ_s = c1 R1 + d3 R3 + c2 F + c3 m g cos θ / 2 − d4 m g sin θ / 2                        (6.5)
Roll (end view, roll φ): F3 = F4 = m g sin φ / 2, τ_c = r_c sin β F3                         (6.6)–(6.8)

R1, R3 > 0 when the wall pushes the wheel (compression). The (6.4) moment balance τ_b is that of the
downhill half about the body centre with no moment carried across it; ``half_statics`` writes the same
balance for either half with consistent signs and gives the SEA torque from the arm's own free body.

Reading of τ_s: its terms are the moments about the SEA shaft of all loads on one half (arm and body),
with F taking the sign of the uphill half while R1 comes from the downhill half's τ_b. With d2, d3 taken
from the other dimensions the half's loads balance and τ_s reduces to exactly 2 c2 F; the SEA itself only
carries the arm's loads, c1 R1 − c2 F (downhill) or c1 R2 + c2 F (uphill).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.s4.geometry import S4Params


@dataclass(frozen=True)
class PitchStatics:
    """Eq. (6.5) over the tilt angles ``theta`` (rad); forces N, torques N·m (per wheel / per SEA)."""

    theta: np.ndarray
    traction: np.ndarray      # F = F1 = F2
    r1: np.ndarray            # driving-wheel normal force
    r3: np.ndarray            # control-wheel normal force
    tau_drive: np.ndarray     # τ_w
    tau_sea: np.ndarray       # τ_s as printed in (6.5)


@dataclass(frozen=True)
class HalfStatics:
    """One half (side −1 downhill, +1 uphill) as its own free body under (6.4)'s centre cut."""

    theta: np.ndarray
    side: int
    traction: np.ndarray
    r_drive: np.ndarray
    r_control: np.ndarray
    tau_sea: np.ndarray       # torque the SEA exerts on its arm, > 0 pressing the wheel onto the wall


@dataclass(frozen=True)
class RollStatics:
    """Eqs. (6.6)–(6.8) over the roll angles ``phi`` (rad)."""

    phi: np.ndarray
    tangential: np.ndarray    # F3 = F4
    tau_control: np.ndarray   # τ_c


def pitch_statics(p: S4Params, theta: np.ndarray, c5_radius: float | None = None) -> PitchStatics:
    """Eq. (6.5) exactly as printed, with the constants c1..c5 and Table 6.4's d2, d3, d4.

    The printed c5 = l/2 + r cos β leaves r unsubscripted; (6.4)'s τ_b has r_c (the default).
    ``c5_radius`` evaluates another reading, e.g. r = r_d.
    """
    theta = np.asarray(theta, dtype=float)
    w = p.weight
    c5 = p.c5 if c5_radius is None else p.body_length / 2 + c5_radius * np.cos(p.control_angle)
    f = w * np.sin(theta) / 2
    r1 = (c5 * w * np.cos(theta) - 2 * p.d2 * f) / (2 * (c5 - p.c4))
    r3 = (p.c4 * r1 - p.d2 * f) / c5
    tau_s = p.c1 * r1 + p.d3 * r3 + p.c2 * f + p.c3 * w * np.cos(theta) / 2 - p.d4 * w * np.sin(theta) / 2
    return PitchStatics(theta, f, r1, r3, p.drive_radius * f, tau_s)


def half_statics(p: S4Params, theta: np.ndarray, side: int) -> HalfStatics:
    """(6.4) for one half with weight m g / 2 at the centre and traction F pointing uphill.

    Axial: F = m g sin θ / 2. Normal: R_d − R_c = m g cos θ / 2. Moment about the centre:
    c4 R_d + side d2 F = c5 R_c (side −1 is the paper's τ_b). Arm free body about the SEA shaft
    (massless arm): τ_sea = c1 R_d + side c2 F.
    """
    if side not in (-1, 1):
        raise ValueError(f"side must be -1 (downhill) or +1 (uphill), got {side}")
    theta = np.asarray(theta, dtype=float)
    w = p.weight
    f = w * np.sin(theta) / 2
    r_d = (p.c5 * w * np.cos(theta) + side * 2 * p.d2 * f) / (2 * (p.c5 - p.c4))
    r_c = r_d - w * np.cos(theta) / 2
    return HalfStatics(theta, side, f, r_d, r_c, p.c1 * r_d + side * p.c2 * f)


def roll_statics(p: S4Params, phi: np.ndarray) -> RollStatics:
    """Eqs. (6.6)–(6.8): τ_c = (r_c sin β) m g sin φ / 2."""
    phi = np.asarray(phi, dtype=float)
    f = p.weight * np.sin(phi) / 2
    return RollStatics(phi, f, p.control_radius * np.sin(p.control_angle) * f)
