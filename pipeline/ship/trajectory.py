"""`trajectory.kind: ship_bem`: the motion of the ship group's deck point in the trajectory's sea, from the BEM model.

The sea is the trajectory preset's (spectrum, H_s, modal period, heading, cos-2s spreading, speed); its components
are drawn exactly as for the closed-form model (pipeline.motion.sea.components: the same seeds, bins and phases),
through the BEM RAOs at the CoG; the deck point then moves by exact rigid-body kinematics
(:func:`pipeline.ship.deck.deck_motion`), is scaled (translations × translation_scale, rotations × rotation_scale)
and faded in and out like every ship trajectory. Its statistics (significant amplitudes, operability) come from the
linearised point RAOs and the spectrum (:mod:`pipeline.ship.deck`), no time domain needed.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from pipeline.motion import sea, window
from pipeline.motion.names import DOFS
from pipeline.motion.params import Generated
from pipeline.motion.spectrum import WaveSpectrum
from pipeline.motion.trajectory import Trajectory, time_grid
from pipeline.ship import deck
from pipeline.ship.response import ShipModel

KNOT = 1852.0 / 3600.0   # m/s


def _sea(params: dict[str, Any]) -> tuple[WaveSpectrum, float, float, Any]:
    s = params["ship"]["sea"]
    return (WaveSpectrum(s["spectrum"], s["hs_m"], s["modal_period_s"], s["gamma"]),
            float(np.deg2rad(s["heading_deg"])),
            float(params["ship"]["vessel"]["speed_mps"]), s["spreading_s"])


def deck_point(ship: dict[str, Any], cog: np.ndarray) -> np.ndarray:
    """r = deck point − CoG (m, body axes) of the ship config."""
    return np.asarray(ship["deck"]["point_m"], dtype=float) - cog


def cog_components(params: dict[str, Any], model: ShipModel) -> sea.Components:
    """The trajectory's wave components through the BEM RAOs at the CoG (unscaled: m, rad)."""
    spectrum, heading, speed, spreading = _sea(params)
    s = params["ship"]
    cog = deck.PointResponse(lambda w, mu: model.rao(w, mu, speed), speed)
    return sea.components(spectrum, cog, heading, s["components"], params["seed"], spreading, bool(s["jitter"]))


def generate(params: dict[str, Any], model: ShipModel, r: np.ndarray) -> Generated:
    """The scaled, faded deck trajectory of a ``ship_bem`` trajectory config (validated by pipeline.motion.check:
    no target_range); ``r`` the deck point from the CoG."""
    comp = cog_components(params, model)
    t = time_grid(params["duration_s"], params["rest_s"], params["dt_s"])
    pose, vel, acc = deck.deck_motion(t, comp, r)
    s = params["ship"]
    k = np.array([s["translation_scale"]] * 3 + [s["rotation_scale"]] * 3, dtype=float)
    pose, vel, acc = window.apply(window.fade(t, params["duration_s"], params["ramp_s"]), pose * k, vel * k, acc * k)
    info = {"hs_recovered_m": comp.hs, "hs_m": float(s["sea"]["hs_m"]),
            "omega_band": [float(comp.omega.min()), float(comp.omega.max())],
            "negative_encounter_components": int(np.sum(comp.omega_e < 0)),
            "gain": dict(zip(DOFS, [1.0] * 6, strict=True)), "deck_point_from_cog_m": [float(v) for v in r]}
    gen = Generated(Trajectory(t, pose, vel, acc, params["name"]), comp, info)
    return gen if params["scale"] == 1.0 else gen.scaled(float(params["scale"]))


def rms_check(params: dict[str, Any], model: ShipModel, r: np.ndarray, record_s: float, dt: float) -> dict[str, Any]:
    """Spectral σ_j = √∫∫|H_p|² S D (linear point RAOs) against the RMS of a ``record_s`` long unfaded record of the
    same components through the exact kinematics (unscaled), per deck DOF: |RMS/σ − 1|."""
    spectrum, heading, speed, spreading = _sea(params)
    comp = cog_components(params, model)
    pose, _, _ = deck.deck_motion(np.arange(0.0, record_s, dt), comp, r)
    rms = np.sqrt(np.mean(pose**2, axis=0))
    sigma, _ = deck.spectral_std(lambda w, mu: deck.point_rao(model.rao(w, mu, speed), r), spectrum, heading,
                                 speed, spreading)
    err = np.abs(rms / sigma - 1.0)
    return {"spectral_vs_time_rms_rel_err_max": float(err.max()),
            "spectral_vs_time_rms_rel_err": dict(zip(DOFS, err.tolist(), strict=True)), "rms_record_s": float(record_s)}


def deck_statistics(params: dict[str, Any], ship: dict[str, Any], model: ShipModel,
                    r: np.ndarray) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Significant single amplitudes at the deck point in the trajectory's sea, and the operability over the
    ship group's heading × speed grid (share of operable conditions, %). Returns metrics and the grid arrays."""
    spectrum, heading, speed, spreading = _sea(params)
    limits = ship["operability"]["limits"]

    def ssa(mu: float, u: float) -> dict[str, float]:
        std, std_rate = deck.spectral_std(lambda w, m: deck.point_rao(model.rao(w, m, u), r), spectrum, mu, u,
                                          spreading, n_omega=200, n_theta=37)
        return deck.significant(std, std_rate)

    here = ssa(heading, speed)
    spec = ship["operability"]["heading_deg"]
    headings = np.linspace(spec[0], spec[1], int(spec[2]))
    speeds = np.asarray(ship["operability"]["speed_kn"], dtype=float)
    roll = np.empty((headings.size, speeds.size))
    pitch, vz, ok = np.empty_like(roll), np.empty_like(roll), np.zeros_like(roll, dtype=bool)
    for i, mu in enumerate(np.deg2rad(headings)):
        for j, u in enumerate(speeds * KNOT):
            v = ssa(float(mu), float(u))
            roll[i, j], pitch[i, j], vz[i, j] = v["roll_deg"], v["pitch_deg"], v["vertical_velocity_m_s"]
            ok[i, j] = deck.operable(v, limits)
    metrics = {"significant_amplitude": {"roll_deg": here["roll_deg"], "pitch_deg": here["pitch_deg"]},
               "vertical_velocity_significant_m_s": here["vertical_velocity_m_s"],
               "operable_here": deck.operable(here, limits),
               "operability_pct": float(100.0 * ok.mean()), "limits": limits,
               "operability_grid": {"heading_deg": headings.tolist(), "speed_kn": speeds.tolist()}}
    return metrics, {"heading_deg": headings, "speed_kn": speeds, "roll": roll, "pitch": pitch, "vz": vz, "ok": ok}
