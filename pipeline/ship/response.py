"""The 6-DOF linear equation of motion of a floating ship and its complex RAOs at the centre of gravity.

In the pipeline's exp(+iω_e t) convention (pipeline.motion.rao), for a regular wave of frequency ω, heading μ
and unit amplitude, seen at the encounter frequency ω_e = ω − ω² U cos μ / g (signed):

    [−ω_e² (M + A(|ω_e|)) + i ω_e (B(|ω_e|) + B_v) + C] ξ = F(ω, μ),

M the rigid-body mass matrix at the CoG, A and B the BEM added mass and radiation damping, B_v the viscous roll
damping (below), C the hydrostatic restoring matrix and F the zero-speed excitation (Froude–Krylov + diffraction)
of the wave of wave number k = ω²/g. Forward speed enters through the encounter frequency only (the usual
zero-speed-coefficients approximation, e.g. Journée & Massie 2001, *Offshore Hydromechanics*, §6; Faltinsen 1990,
*Sea Loads on Ships and Offshore Structures*, ch. 5): the excitation keeps the wave's spatial form at its wave
number, the radiation coefficients are read at |ω_e|, and for ω_e < 0 the signed ω_e makes the response the
complex conjugate (the same real signal, as in pipeline.motion.rao). capytaine's forward-speed correction is not
used: it needs one BEM solve per speed and heading, and the operability grid sweeps both. A and B are interpolated
linearly in ω and held at the grid ends outside it (the waves of an SS6 spectrum reach ω_e outside 0.2–2 rad/s
only with a negligible share of their energy); F is interpolated linearly in ω and in μ, and for μ in (180°, 360°)
taken from the mirror heading 360° − μ with sway, roll and yaw reversed (a port–starboard symmetric hull). Above
the grid F is 0 (waves shorter than 2π g/ω_max² ≈ 15 m at 2 rad/s hardly move a frigate; the SS6 Bretschneider
spectrum, H_s 5 m, T_p 12.4 s, puts 0.51 % of its m0 there: 1 − exp(−(5/4)(ω_p/2)⁴), ω_p = 2π/12.4 s, and
WaveSpectrum.moment(0, 2.0)/moment(0) = 0.00514), below it F is held (the SS6 spectrum has nothing below 0.2 rad/s).

Station keeping: a free-floating hull has no restoring in surge, sway and yaw, so waves met at ω_e → 0 (following
seas, ω near g/(U cos μ)) would drive them without bound. The ship's speed control and autopilot hold them; they
are modelled as a soft spring and damper on each, C_jj = (M_jj + A_jj) ω_s², B_jj = 2 ζ_s √(C_jj (M_jj + A_jj)),
with A_jj at the grid's lowest ω: responses at encounter periods well below 2π/ω_s are those of the free hull.

Viscous roll damping: potential flow gives only the wave-radiation part of roll damping, which for a slender
hull is a few per cent of critical, so it overpredicts the roll resonance. The friction, eddy-making and
bilge-keel parts (Ikeda's components; Himeno 1981, *Prediction of Ship Roll Damping — State of the Art*, Univ. of
Michigan, Dept. of Naval Architecture report 239) are added as one equivalent linear damping ratio ζ_v of the
roll mode: B_v,44 = 2 ζ_v √(C_44 (I_44 + A_44(ω_φ))), at the roll natural frequency ω_φ.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from pipeline.motion.names import DOFS
from pipeline.motion.rao import GRAVITY, encounter_frequency


@dataclass(frozen=True)
class Coefficients:
    """A (nω, 6, 6) kg / kg m / kg m², B (nω, 6, 6), F (nω, nμ, 6) N/m or N m/m in the exp(+iωt) convention,
    on ω (rad/s) and headings μ (rad)."""

    omega: np.ndarray
    heading: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray
    excitation: np.ndarray


MIRROR = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])   # sign of each dof under y → −y


@dataclass(frozen=True)
class ShipModel:
    """BEM coefficients with the ship's mass matrix M, restoring C and viscous damping B_v (6, 6), SI."""

    coeffs: Coefficients
    mass: np.ndarray
    restoring: np.ndarray
    viscous: np.ndarray
    g: float = GRAVITY

    def radiation(self, omega_abs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A, B (n, 6, 6) at |ω_e|, linear in ω, held outside the grid."""
        w = self.coeffs.omega

        def flat(m: np.ndarray) -> np.ndarray:
            return np.stack([np.interp(omega_abs, w, m[:, i, j]) for i in range(6) for j in range(6)], -1)

        return flat(self.coeffs.added_mass).reshape(-1, 6, 6), flat(self.coeffs.damping).reshape(-1, 6, 6)

    def excitation(self, omega: np.ndarray, heading: np.ndarray) -> np.ndarray:
        """F (n, 6) at wave frequency ω and heading μ (rad, any angle): bilinear in (ω, μ), mirrored past 180°."""
        mu = np.mod(np.asarray(heading, dtype=float), 2.0 * np.pi)
        mirrored = mu > np.pi
        mu = np.where(mirrored, 2.0 * np.pi - mu, mu)
        w, h, f = self.coeffs.omega, self.coeffs.heading, self.coeffs.excitation
        iw = np.clip(np.searchsorted(w, omega) - 1, 0, w.size - 2)
        ih = np.clip(np.searchsorted(h, mu) - 1, 0, h.size - 2)
        tw = np.clip((omega - w[iw]) / (w[iw + 1] - w[iw]), 0.0, 1.0)[:, None]
        th = np.clip((mu - h[ih]) / (h[ih + 1] - h[ih]), 0.0, 1.0)[:, None]
        out = ((1 - tw) * (1 - th) * f[iw, ih] + tw * (1 - th) * f[iw + 1, ih]
               + (1 - tw) * th * f[iw, ih + 1] + tw * th * f[iw + 1, ih + 1])
        out = np.where((np.asarray(omega) > w[-1])[:, None], 0.0, out)
        return np.where(mirrored[:, None], out * MIRROR, out)

    def rao(self, omega: np.ndarray, heading: np.ndarray, speed: float = 0.0) -> np.ndarray:
        """Complex RAOs ξ (n, 6) at the CoG per unit wave amplitude (m/m, rad/m) — see the module docstring."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        heading = np.broadcast_to(np.asarray(heading, dtype=float), omega.shape)
        we = encounter_frequency(omega, speed, heading, self.g)
        a, b = self.radiation(np.abs(we))
        z = (-(we**2)[:, None, None] * (self.mass + a) + 1j * we[:, None, None] * (b + self.viscous)
             + self.restoring)
        return np.linalg.solve(z, self.excitation(omega, heading)[..., None])[..., 0]

    def natural_frequency(self, j: int, iterations: int = 50) -> float:
        """ω_j = √(C_jj / (M_jj + A_jj(ω_j))) by fixed-point iteration (rad/s); nan without restoring."""
        if not self.restoring[j, j] > 0:
            return float("nan")
        w = np.sqrt(self.restoring[j, j] / self.mass[j, j])
        for _ in range(iterations):
            a, _ = self.radiation(np.array([w]))
            w = float(np.sqrt(self.restoring[j, j] / (self.mass[j, j] + a[0, j, j])))
        return w

    def damping_ratio(self, j: int) -> float:
        """ζ_j = (B_jj(ω_j) + B_v,jj) / (2 √(C_jj (M_jj + A_jj(ω_j)))) at the natural frequency."""
        w = self.natural_frequency(j)
        a, b = self.radiation(np.array([w]))
        return float((b[0, j, j] + self.viscous[j, j]) / (2.0 * np.sqrt(self.restoring[j, j]
                                                                        * (self.mass[j, j] + a[0, j, j]))))


def viscous_roll(coeffs: Coefficients, mass: np.ndarray, restoring: np.ndarray, zeta_v: float) -> np.ndarray:
    """B_v (6, 6): 2 ζ_v √(C_44 (I_44 + A_44(ω_φ))) in roll only (module docstring)."""
    bare = ShipModel(coeffs, mass, restoring, np.zeros((6, 6)))
    w = bare.natural_frequency(3)
    a, _ = bare.radiation(np.array([w]))
    out = np.zeros((6, 6))
    out[3, 3] = 2.0 * zeta_v * np.sqrt(restoring[3, 3] * (mass[3, 3] + a[0, 3, 3]))
    return out


def station_keeping(coeffs: Coefficients, mass: np.ndarray, period: float,
                    zeta: float) -> tuple[np.ndarray, np.ndarray]:
    """Soft restoring and damping (6, 6) in surge, sway and yaw for the speed control and autopilot (module
    docstring): natural period ``period`` (s), damping ratio ``zeta``."""
    c, b = np.zeros((6, 6)), np.zeros((6, 6))
    ws = 2.0 * np.pi / period
    for j in (0, 1, 5):
        inertia = mass[j, j] + coeffs.added_mass[0, j, j]
        c[j, j] = inertia * ws**2
        b[j, j] = 2.0 * zeta * np.sqrt(c[j, j] * inertia)
    return c, b


def rao_frame(model: ShipModel, omega: np.ndarray, heading_deg: np.ndarray, speed: float) -> pd.DataFrame:
    """Long table omega_rad_s, heading_deg, dof, amplitude (m/m or rad/m), phase_rad (relative to the wave
    crest at the origin, exp(+iωt) convention) on the grid ω × μ."""
    W, H = np.meshgrid(omega, heading_deg, indexing="ij")
    xi = model.rao(W.ravel(), np.deg2rad(H.ravel()), speed)
    n = W.size
    return pd.DataFrame({"omega_rad_s": np.repeat(W.ravel(), 6), "heading_deg": np.repeat(H.ravel(), 6),
                         "dof": np.tile(DOFS, n), "amplitude": np.abs(xi).ravel(), "phase_rad": np.angle(xi).ravel()})
