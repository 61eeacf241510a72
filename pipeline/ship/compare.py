"""The BEM ship model beside the closed-form box-hull model (pipeline.motion.rao) of the same trajectory preset.

Per DOF at the preset's mean heading and the ship config's ``speed_mps`` (the one speed of the hydro stage's
outputs; the preset's own vessel speed is replaced): the RAO peak |H| over ω and where it lies, and the standard
deviation σ = √∫|H|²S dω of the CoG motion in the preset's sea (long-crested, the same spectrum for both).
"""
from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from pipeline.motion.names import DOFS, TRANSLATIONS
from pipeline.motion.params import ship_model
from pipeline.motion.rao import Ship
from pipeline.motion.spectrum import WaveSpectrum
from pipeline.ship.deck import PointResponse, spectral_std
from pipeline.ship.response import ShipModel


def closed_form(preset: dict[str, Any], speed: float) -> tuple[WaveSpectrum, Ship, float]:
    """The preset's spectrum, box-hull model and mean heading (rad), the box at ``speed`` (m/s)."""
    spectrum, box, mu = ship_model(preset)
    return spectrum, replace(box, speed=float(speed)), mu


def per_dof(model: ShipModel, preset: dict[str, Any], omega: np.ndarray,
            speed: float) -> dict[str, dict[str, float]]:
    """{dof: {bem_peak, closed_form_peak, bem_peak_omega, closed_form_peak_omega, bem_std, closed_form_std}} in
    m/m or deg/m (peaks), rad/s, and m or deg (σ), both models at ``speed`` (m/s)."""
    spectrum, box, mu = closed_form(preset, speed)
    bem = PointResponse(lambda w, m: model.rao(w, m, speed), speed)
    h_bem = bem.response(omega, np.full(omega.size, mu))
    h_box = box.response(omega, np.full(omega.size, mu))
    s_bem, _ = spectral_std(bem.response, spectrum, mu, speed, None)
    s_box, _ = spectral_std(box.response, spectrum, mu, speed, None)
    out = {}
    for j, dof in enumerate(DOFS):
        unit = 1.0 if dof in TRANSLATIONS else float(np.rad2deg(1.0))
        ib, ic = int(np.argmax(np.abs(h_bem[:, j]))), int(np.argmax(np.abs(h_box[:, j])))
        out[dof] = {"bem_peak": float(np.abs(h_bem[ib, j]) * unit),
                    "closed_form_peak": float(np.abs(h_box[ic, j]) * unit),
                    "bem_peak_omega": float(omega[ib]), "closed_form_peak_omega": float(omega[ic]),
                    "bem_std": float(s_bem[j] * unit), "closed_form_std": float(s_box[j] * unit)}
    return out


WHY = {
    "surge": "closed form: the hull follows the wave orbit (quasi-static, no dynamics); BEM: Froude–Krylov + "
             "diffraction surge force on the free hull held by the station-keeping spring, plus coupling to pitch",
    "sway": "closed form: the wave orbit again; BEM: sway couples to roll (added mass A_24 and the hull's sway force "
            "lever), so it shares the roll resonance at ω_e ≈ ω_φ",
    "heave": "both tend to 1 in long waves (hull follows the surface); the closed form assumes T_n = 7 s, ζ = 0.3 "
             "and averages the wave over a box, the BEM has T_n from the waterplane and A_33 and radiation damping "
             "of this hull: similar σ because SS6 waves are long against the hull",
    "roll": "the largest difference: the closed form assumes T_φ and ζ (perry_ss6.yaml) and averages the wave slope "
            "over a box beam with the Smith factor exp(−kT); the BEM computes T_φ from GM and I_44 + A_44 and the full "
            "roll moment, with the assumed viscous ζ_v; where the encounter-shifted resonance sits against the SS6 "
            "peak (ω_p = 0.51 rad/s) sets the σ",
    "pitch": "peak at the pitch resonance: assumed T_n = 6.5 s (closed form) against the BEM's ≈ 5 s (waterplane "
             "inertia and A_55 of this hull); σ is set by the long waves, where both follow the wave slope",
    "yaw": "closed form: alignment with the sway-displacement field; BEM: the wave yaw moment on a free hull, held "
           "only by the station-keeping spring (an autopilot stand-in), so it depends on that assumption",
}
"""Why the two models differ, per DOF (shown in the report beside the numbers)."""

