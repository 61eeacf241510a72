"""Linear ship response: encounter frequency and complex RAOs of the six rigid-body motions.

Frames and signs: body axes x forward, y to port, z up (the rig's world axes); roll φ about x (starboard
down positive), pitch θ about y (bow down positive), yaw ψ about z (bow to port positive). The wave heading
μ is the angle from the ship's x axis to the direction in which the waves *travel*, counter-clockwise seen
from above: μ = 0 following seas, 90° beam seas travelling to port, 180° head seas (the convention of
Fossen 2011, *Handbook of Marine Craft Hydrodynamics and Motion Control*, ch. 8, and of Lloyd 1989,
*Seakeeping: Ship Behaviour in Rough Weather*). A regular wave of amplitude a, frequency ω and deep-water wave number
k = ω²/g, seen from a ship at speed U, is

    η(x, y, t) = Re{a exp(i(ω_e t − k (x cos μ + y sin μ) + ε))},  ω_e = ω − ω² U cos μ / g,

the encounter frequency (Price & Bishop 1974, *Probabilistic Theory of Ship Dynamics*, ch. 3; Fossen 2011;
Lloyd 1989). In following and quartering seas (cos μ > 0) ω_e becomes negative for ω > g/(U cos μ): the ship
overtakes the wave. The time signal Re{H a e^{i(ω_e t + ε)}} is then still right *as written* — it is the
same as a wave at |ω_e| with conjugate phase — provided the dynamic factor below is evaluated at the
signed ω_e, where G(−ω_e) = conj G(ω_e) holds automatically. Nothing is folded or clipped.

RAO H_j(ω, μ) = excitation_j(k, μ) · G_j(ω_e), per unit wave amplitude (m/m, rad/m), phase relative to η at
the centre of gravity:

* excitation — the long-wave (Froude–Krylov) "hull follows the water" response, averaged over a box hull of
  length L, beam B and draft T, with the Smith pressure-attenuation factor κ = exp(−kT) (Jensen, Mansour &
  Olsen 2004, "Estimation of ship motions using closed-form expressions", Ocean Eng. 31:61–85):
  heave: κ·s₀(q_x)s₀(q_y); pitch: −∂η/∂x averaged = i k_x κ s₁(q_x) s₀(q_y); roll: ∂η/∂y averaged =
  −i k_y κ s₀(q_x) s₁(q_y); surge / sway: horizontal particle displacement −i cos μ / −i sin μ times
  κ s₀ s₀; yaw: alignment of the hull with the sway-displacement field, ∂ξ_y/∂x = −k_x sin μ κ s₁(q_x) s₀(q_y).
  Here k_x = k cos μ, k_y = k sin μ, q_x = k_x L/2, q_y = k_y B/2, s₀(q) = sin q / q (mean over the hull)
  and s₁(q) = 3 (sin q − q cos q)/q³ (least-squares slope over the hull; both → 1 as q → 0). As ω → 0:
  heave → 1, pitch → k cos μ, roll → k sin μ (the wave slope), surge/sway → the particle orbit.
* G_j — for a DOF with a natural period T_n and damping ratio ζ, the second-order response
  G = 1 / (1 − r² + 2iζr), r = ω_e T_n / 2π (mass–spring–damper driven at the encounter frequency; Lloyd
  1989; Fossen 2011 ch. 5); |G(r = 1)| = 1/(2ζ). A DOF without a natural period (default: surge,
  sway, yaw — no hydrostatic restoring; speed control and autopilot keep their drift bounded) has G = 1.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GRAVITY = 9.80665


@dataclass(frozen=True)
class Mode:
    """Dynamics of one DOF: natural period (s) or None for the quasi-static response, damping ratio ζ."""

    natural_period: float | None
    damping: float


@dataclass(frozen=True)
class Ship:
    """Box-hull approximation of a ship (m, m/s) and the dynamics of surge, sway, heave, roll, pitch, yaw."""

    length: float
    beam: float
    draft: float
    speed: float
    modes: tuple[Mode, Mode, Mode, Mode, Mode, Mode]

    def response(self, omega: np.ndarray, heading: np.ndarray) -> np.ndarray:
        """The complex RAOs (n, 6) of :func:`rao` (what pipeline.motion.sea.components draws from)."""
        return rao(omega, heading, self)


def wave_number(omega: np.ndarray, g: float = GRAVITY) -> np.ndarray:
    """Deep-water dispersion k = ω²/g."""
    return np.asarray(omega, dtype=float) ** 2 / g


def encounter_frequency(omega: np.ndarray, speed: float, heading: np.ndarray, g: float = GRAVITY) -> np.ndarray:
    """ω_e = ω − ω² U cos μ / g (signed: negative when the ship overtakes the wave)."""
    omega = np.asarray(omega, dtype=float)
    return omega - omega**2 * speed * np.cos(heading) / g


def second_order(omega_e: np.ndarray, mode: Mode) -> np.ndarray:
    """G(ω_e) = 1 / (1 − r² + 2iζr), r = ω_e T_n / 2π; 1 for a quasi-static mode."""
    omega_e = np.asarray(omega_e, dtype=float)
    if mode.natural_period is None:
        return np.ones_like(omega_e, dtype=complex)
    r = omega_e * mode.natural_period / (2.0 * np.pi)
    return 1.0 / (1.0 - r**2 + 2j * mode.damping * r)


def _mean(q: np.ndarray) -> np.ndarray:
    """s₀(q) = sin q / q."""
    return np.sinc(q / np.pi)


def _slope(q: np.ndarray) -> np.ndarray:
    """s₁(q) = 3 (sin q − q cos q) / q³, with its series 1 − q²/10 near 0."""
    q = np.asarray(q, dtype=float)
    small = np.abs(q) < 1e-3
    qs = np.where(small, 1.0, q)
    return np.where(small, 1.0 - q**2 / 10.0, 3.0 * (np.sin(qs) - qs * np.cos(qs)) / qs**3)


def excitation(omega: np.ndarray, heading: np.ndarray, ship: Ship, g: float = GRAVITY) -> np.ndarray:
    """Quasi-static response per unit wave amplitude (n, 6), complex, before the dynamic factor."""
    k = wave_number(omega, g)
    kx, ky = k * np.cos(heading), k * np.sin(heading)
    qx, qy = kx * ship.length / 2.0, ky * ship.beam / 2.0
    kappa = np.exp(-k * ship.draft)
    m0 = kappa * _mean(qx) * _mean(qy)
    return np.stack([
        -1j * np.cos(heading) * m0,
        -1j * np.sin(heading) * m0,
        m0.astype(complex),
        -1j * ky * kappa * _mean(qx) * _slope(qy),
        1j * kx * kappa * _slope(qx) * _mean(qy),
        (-kx * np.sin(heading) * kappa * _slope(qx) * _mean(qy)).astype(complex),
    ], axis=-1)


def rao(omega: np.ndarray, heading: np.ndarray, ship: Ship, g: float = GRAVITY) -> np.ndarray:
    """Complex RAOs H (n, 6) of surge, sway, heave (m/m) and roll, pitch, yaw (rad/m)."""
    omega = np.asarray(omega, dtype=float)
    heading = np.broadcast_to(np.asarray(heading, dtype=float), omega.shape)
    we = encounter_frequency(omega, ship.speed, heading, g)
    dyn = np.stack([second_order(we, m) for m in ship.modes], axis=-1)
    return excitation(omega, heading, ship, g) * dyn
