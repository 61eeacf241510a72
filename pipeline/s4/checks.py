"""Checks of the seed's S4 numbers: torque maxima over the sweeps, readings of (6.5), Pinocchio vs closed forms.

Torques are reported in mN·m (the seed's unit in §6.2), angles in degrees, as metrics.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from pipeline.s4.geometry import S4Params
from pipeline.s4.pinocchio_statics import Sweep, relative_gap
from pipeline.s4.statics import half_statics, pitch_statics, roll_statics


def torque_maxima(p: S4Params, theta: np.ndarray, phi: np.ndarray) -> dict[str, float]:
    """Maxima of τ_w, τ_s (6.5) over the pitch sweep ``theta`` and of τ_c (6.8) over the roll sweep ``phi``."""
    st, rl = pitch_statics(p, theta), roll_statics(p, phi)
    return {"mass_kg": p.mass, "tau_drive_max_mNm": float(st.tau_drive.max() * 1e3),
            "tau_sea_max_mNm": float(st.tau_sea.max() * 1e3), "tau_control_max_mNm": float(rl.tau_control.max() * 1e3),
            "theta_at_tau_sea_max_deg": float(np.degrees(theta[np.argmax(st.tau_sea)])),
            "phi_at_tau_control_max_deg": float(np.degrees(phi[np.argmax(rl.tau_control)]))}


def tau_sea_readings(p: S4Params, p_paper: S4Params, theta: np.ndarray) -> list[dict[str, Any]]:
    """τ_s max under the readings of (6.5) a reader might use, at both masses."""
    out = []
    for q in (p, p_paper):
        for name, c5_radius, params in (
                ("(6.5) as printed, c5 with r_c as in (6.4)", None, q),
                ("c5 = l/2 + r_d cos β (unsubscripted r read as r_d)", q.drive_radius, q),
                ("(6.5) with d2, d3 from the other dimensions", None, q.with_geometric_levers())):
            out.append({"reading": name, "mass_kg": q.mass,
                        "tau_sea_max_mNm": float(pitch_statics(params, theta, c5_radius).tau_sea.max() * 1e3)})
    return out


def closed_form_gaps(p: S4Params, pitch: Sweep, roll: Sweep) -> dict[str, float]:
    """Pinocchio (paper masses) against the closed forms, per quantity: max gap / max |closed form|."""
    st, rl = pitch_statics(p, pitch.theta), roll_statics(p, roll.phi)
    down, up = half_statics(p, pitch.theta, -1), half_statics(p, pitch.theta, 1)
    return {
        "tau_drive": max(relative_gap(pitch.tau_drive[:, k], st.tau_drive) for k in (0, 1)),
        "tau_control": max(relative_gap(roll.tau_control[:, k], rl.tau_control) for k in (0, 1)),
        "r1": relative_gap(pitch.r_drive[:, 0], st.r1), "r3": relative_gap(pitch.r_control[:, 0], st.r3),
        "r2_uphill": relative_gap(pitch.r_drive[:, 1], up.r_drive),
        "r4_uphill": relative_gap(pitch.r_control[:, 1], up.r_control),
        "tau_sea_downhill": relative_gap(pitch.tau_sea[:, 0], down.tau_sea),
        "tau_sea_uphill": relative_gap(pitch.tau_sea[:, 1], up.tau_sea)}
