"""The hydro analysis of one ship config: BEM → ship model, its checks, and its storage as Parquet tables.

Checks: the long-wave limits of the RAOs at ω → 0 (heave → 1, pitch → i k cos μ, roll → −i k sin μ: the hull
follows the wave surface, pipeline.motion.rao's conventions) from a separate BEM solve at ``long_wave_omega``;
the frequency grid must resolve the roll resonance, i.e. its spacing near ω_φ must not exceed the half-power
half-width ζ_φ ω_φ (otherwise the RAO table misses the peak and interpolating A, B across it is unsafe).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline.errors import ConfigError
from pipeline.motion.names import DOFS
from pipeline.ship import bem
from pipeline.ship.response import Coefficients, ShipModel, station_keeping, viscous_roll
from pipeline.ship.vessel import Vessel, build

RESTORED = (2, 3, 4)   # heave, roll, pitch: the dofs with hydrostatic restoring
SHOWN_DEG = (0.0, 45.0, 90.0, 135.0, 180.0)   # headings of the RAO figure and the mesh-convergence peaks
FINE = np.linspace(0.2, 2.0, 721)             # ω of peak searches and figures (the model interpolates A, B, F)


@dataclass(frozen=True)
class Hydro:
    vessel: Vessel
    model: ShipModel


def grid(spec: list[float], key: str, positive: bool = False) -> np.ndarray:
    """linspace of a [min, max, count] config list; ConfigError naming ``key`` if it is not one (``positive``:
    min > 0, as the frequencies need: capytaine's diffraction at ω = 0 is NaN)."""
    low = "<" if positive else "<="
    if not (isinstance(spec, list) and len(spec) == 3 and float(spec[2]).is_integer() and spec[2] >= 2
            and (0 < spec[0] if positive else 0 <= spec[0]) and spec[0] < spec[1]):
        raise ConfigError(f"{key}: must be [min, max, count] with 0 {low} min < max and an integer count >= 2, "
                          f"got {spec}")
    return np.linspace(float(spec[0]), float(spec[1]), int(spec[2]))


def analyse(ship: dict[str, Any], resolution: float = 1.0) -> Hydro:
    """Build the vessel, solve the BEM over the config's ω × μ grid and assemble the ship model."""
    vessel = build(ship, resolution)
    b = ship["bem"]
    omega = grid(b["omega_rad_s"], "ship.bem.omega_rad_s", positive=True)
    heading = grid(b["heading_deg"], "ship.bem.heading_deg")
    if not (heading[0] == 0.0 and heading[-1] == 180.0):
        raise ConfigError(f"ship.bem.heading_deg: must span [0, 180] deg (the other half follows by symmetry), "
                          f"got {b['heading_deg']}")
    ds = bem.solve(vessel.body, omega, np.deg2rad(heading), vessel.rho, vessel.g, int(b["n_jobs"]))
    return Hydro(vessel, _model(vessel, bem.coefficients(ds), ship))


def _model(vessel: Vessel, coeffs: Coefficients, ship: dict[str, Any], free: bool = False) -> ShipModel:
    """The ship model: hydrostatics, viscous roll damping and (unless ``free``) the station-keeping springs."""
    c = vessel.restoring()
    bv = viscous_roll(coeffs, vessel.mass_matrix, c, float(ship["hull"]["roll_damping_ratio"]))
    if not free:
        sk = ship["station_keeping"]
        cs, bs = station_keeping(coeffs, vessel.mass_matrix, float(sk["period_s"]), float(sk["damping_ratio"]))
        c, bv = c + cs, bv + bs
    return ShipModel(coeffs, vessel.mass_matrix, c, bv, vessel.g)


def check_roll_resolved(model: ShipModel, key: str = "ship.bem.omega_rad_s") -> None:
    """ConfigError unless the ω grid spans the roll natural frequency with a spacing ≤ ζ_φ ω_φ there."""
    w, wn, zeta = model.coeffs.omega, model.natural_frequency(3), model.damping_ratio(3)
    if not w[0] < wn < w[-1]:
        raise ConfigError(f"{key}: the grid {w[0]:.3g}–{w[-1]:.3g} rad/s does not contain the roll resonance "
                          f"ω_φ = {wn:.3f} rad/s")
    i = int(np.searchsorted(w, wn))
    step = float(w[i] - w[i - 1])
    if step > zeta * wn:
        raise ConfigError(f"{key}: spacing {step:.4f} rad/s near the roll resonance ω_φ = {wn:.3f} rad/s exceeds its "
                          f"half-power half-width ζω_φ = {zeta * wn:.4f} rad/s (ζ = {zeta:.3f}); use more frequencies")


def long_wave(vessel: Vessel, ship: dict[str, Any]) -> dict[str, float]:
    """|H/H_∞ − 1| of heave, pitch and roll at ``long_wave_omega`` and ``long_wave_heading`` μ (zero speed), with
    H_∞ = 1, i k cos μ, −i k sin μ; one extra BEM solve of one frequency and heading. The model's heading grid spans
    [0, 180°] and mirrors the headings past 180° (response.py), so for μ in (180°, 360°) the solve is at 360° − μ
    and the model's mirrored response is compared with the limits at μ (the config refuses multiples of 90°, where
    a limit is 0). The hull floats free here (no station-keeping springs, whose period is of the order of the long
    wave's)."""
    b = ship["bem"]
    w, mu = float(b["long_wave_omega_rad_s"]), float(np.deg2rad(b["long_wave_heading_deg"]))
    solved = mu if mu <= np.pi else 2.0 * np.pi - mu
    ds = bem.solve(vessel.body, np.array([w, 1.01 * w]), np.array([0.0, solved]), vessel.rho, vessel.g,
                   int(b["n_jobs"]))
    h = _model(vessel, bem.coefficients(ds), ship, free=True).rao(np.array([w]), np.array([mu]))[0]
    k = w**2 / vessel.g
    limit = {"heave": 1.0, "pitch": 1j * k * np.cos(mu), "roll": -1j * k * np.sin(mu)}
    return {d: float(abs(h[DOFS.index(d)] / v - 1.0)) for d, v in limit.items()}


def hemisphere_reference(path: Path, ka_max: float, key: str = "ship.validation.ka_max") -> pd.DataFrame:
    """The rows ka <= ``ka_max`` of the Hulme (1982) hemisphere table at ``path`` (ka, added_mass, damping);
    ConfigError naming ``key`` if none is (checked before the BEM, which would otherwise run for nothing)."""
    table = pd.read_csv(path, comment="#")
    if not (table["ka"] <= ka_max).any():
        raise ConfigError(f"{key}: {ka_max!r} is below the first tabulated ka {table['ka'].min():g} of "
                          f"{path.name}: no point to compare the hemisphere at")
    return table[table["ka"] <= ka_max]


def natural_periods(model: ShipModel) -> dict[str, float]:
    """T_j = 2π/ω_j of heave, roll, pitch (s)."""
    return {DOFS[j]: float(2.0 * np.pi / model.natural_frequency(j)) for j in RESTORED}


def rao_peaks(model: ShipModel) -> np.ndarray:
    """max over ω of |H| (zero speed) per shown heading and DOF (5, 6)."""
    return np.array([np.abs(model.rao(FINE, np.full(FINE.size, np.deg2rad(mu)))).max(0) for mu in SHOWN_DEG])


def mesh_convergence(ship: dict[str, Any], model: ShipModel) -> dict[str, Any]:
    """The largest relative change of an RAO peak (heave, roll, pitch; headings where the DOF is excited, peak
    ≥ 10 % of its largest) between the default mesh and one with twice the panels in each direction."""
    fine = analyse(ship, resolution=2.0).model
    p1, p2 = rao_peaks(model), rao_peaks(fine)
    change = {}
    for j in RESTORED:
        keep = p1[:, j] >= 0.1 * p1[:, j].max()
        change[DOFS[j]] = float(np.max(np.abs(p2[keep, j] / p1[keep, j] - 1.0)))
    return {"rao_peak_rel_change_max": max(change.values()), "rao_peak_rel_change": change}
