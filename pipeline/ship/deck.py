"""Motion of a point fixed on the ship (the flight-deck landing spot), its spectral statistics and operability.

Rigid-body kinematics of a point at r (m, body axes from the CoG): with the CoG displacement x(t) and the
rotation R(t) = Rz(ψ) Ry(θ) Rx(φ) of the pose angles (pipeline.rig.rotation),

    p(t) = x(t) + R(t) r − r,   ṗ = ẋ + ω × (R r),   p̈ = ẍ + α × (R r) + ω × (ω × (R r)),

ω = E(φ, θ, ψ) [φ̇, θ̇, ψ̇] (pipeline.rig.rotation.euler_rate_matrix) and α = Ė [φ̇, θ̇, ψ̇] + E [φ̈, θ̈, ψ̈].
Linearised (small angles), the point's RAO is H_p = H_x + H_rot × r; the spectral statistics use it:
σ² = ∫∫ |H(ω, μ̄ + θ)|² S(ω) D(θ) dθ dω (Price & Bishop 1974, ch. 7; the spreading D of pipeline.motion.spectrum),
the significant single amplitude SSA = 2σ (NATO STANAG 4154's measure for ship-motion criteria) and the vertical
velocity's σ from ω_e² |H_z|². Operability over a grid of headings × speeds: a condition is operable if every
SSA is within its limit; the operability is the share of operable conditions, each heading and speed equally
likely.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pipeline.motion.rao import encounter_frequency
from pipeline.motion.sea import Components, realise
from pipeline.motion.spectrum import WaveSpectrum, cos2s
from pipeline.rig.rotation import euler_rate_matrix, rotation_rpy


def point_rao(h: np.ndarray, r: np.ndarray) -> np.ndarray:
    """RAOs (n, 6) of the point r: translations H_x + H_rot × r, rotations unchanged (linear kinematics)."""
    out = np.array(h, dtype=complex)
    out[:, :3] = h[:, :3] + np.cross(h[:, 3:], np.asarray(r, dtype=float)[None, :])
    return out


@dataclass(frozen=True)
class PointResponse:
    """A response ``(ω, μ) -> H (n, 6)`` at speed ``speed``: what pipeline.motion.sea.components draws from."""

    response_fn: Callable[[np.ndarray, np.ndarray], np.ndarray]
    speed: float

    def response(self, omega: np.ndarray, heading: np.ndarray) -> np.ndarray:
        return self.response_fn(omega, heading)


def _euler_rate_dot(rpy: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """Ė (N, 3, 3): the time derivative of :func:`euler_rate_matrix` along the pitch and yaw rates."""
    cp, sp = np.cos(rpy[:, 1]), np.sin(rpy[:, 1])
    cy, sy = np.cos(rpy[:, 2]), np.sin(rpy[:, 2])
    dp, dy = rate[:, 1], rate[:, 2]
    out = np.zeros((rpy.shape[0], 3, 3))
    out[:, 0, 0] = -cy * sp * dp - sy * cp * dy
    out[:, 1, 0] = -sy * sp * dp + cy * cp * dy
    out[:, 2, 0] = -cp * dp
    out[:, 0, 1] = -cy * dy
    out[:, 1, 1] = -sy * dy
    return out


def deck_motion(t: np.ndarray, comp: Components, r: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose, rates and second rates (len(t), 6) of the point r (m, from the CoG) for the CoG component table
    ``comp`` (unscaled: m and rad): [p − r offset (m), roll, pitch, yaw (rad)], exact rigid-body kinematics
    (module docstring), no fade. Velocities of the angles are Euler-angle rates, as in Trajectory."""
    x, xd, xdd = realise(comp, t)
    rpy, rate, rate2 = x[:, 3:], xd[:, 3:], xdd[:, 3:]
    rr = rotation_rpy(rpy) @ np.asarray(r, dtype=float)
    e = euler_rate_matrix(rpy)
    w = np.einsum("nij,nj->ni", e, rate)
    alpha = np.einsum("nij,nj->ni", _euler_rate_dot(rpy, rate), rate) + np.einsum("nij,nj->ni", e, rate2)
    pose = np.column_stack([x[:, :3] + rr - r, rpy])
    vel = np.column_stack([xd[:, :3] + np.cross(w, rr), rate])
    acc = np.column_stack([xdd[:, :3] + np.cross(alpha, rr) + np.cross(w, np.cross(w, rr)), rate2])
    return pose, vel, acc


def spectral_std(response: Callable[[np.ndarray, np.ndarray], np.ndarray], spectrum: WaveSpectrum, heading: float,
                 speed: float, spreading_s: float | None, n_omega: int = 400,
                 n_theta: int = 73) -> tuple[np.ndarray, np.ndarray]:
    """σ of the six responses and of their rates (6,), (6,) by quadrature of |H|² S D over the spectrum's band
    (trapezoid on a log-spaced ω grid; Gauss–Legendre-free midpoint in θ for short-crested seas)."""
    lo, hi = spectrum.band()
    w = np.geomspace(lo, hi, n_omega)
    if spreading_s is None:
        theta, weight = np.zeros(1), np.ones(1)
    else:
        edges = np.linspace(-np.pi, np.pi, n_theta + 1)
        theta = 0.5 * (edges[:-1] + edges[1:])
        weight = cos2s(theta, spreading_s) * np.diff(edges)
        weight /= weight.sum()
    W, T = np.meshgrid(w, theta, indexing="ij")
    mu = heading + T.ravel()
    h2 = np.abs(response(W.ravel(), mu)) ** 2
    we2 = encounter_frequency(W.ravel(), speed, mu) ** 2
    s = (spectrum(W.ravel()) * np.repeat(weight[None, :], w.size, 0).ravel())[:, None]
    var = np.trapezoid((h2 * s).reshape(w.size, theta.size, 6).sum(1), w, axis=0)
    var_rate = np.trapezoid((we2[:, None] * h2 * s).reshape(w.size, theta.size, 6).sum(1), w, axis=0)
    return np.sqrt(var), np.sqrt(var_rate)


def significant(std: np.ndarray, std_rate: np.ndarray) -> dict[str, float]:
    """SSA = 2σ of roll and pitch (deg) and of the vertical velocity (m/s)."""
    return {"roll_deg": float(np.rad2deg(2.0 * std[3])), "pitch_deg": float(np.rad2deg(2.0 * std[4])),
            "vertical_velocity_m_s": float(2.0 * std_rate[2])}


def operable(ssa: dict[str, float], limits: dict[str, float | None]) -> bool:
    """Every SSA with a (non-null) limit within it."""
    return all(ssa[k] <= v for k, v in limits.items() if v is not None)
