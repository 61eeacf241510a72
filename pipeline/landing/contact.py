"""Descent, contact of the feet with the moving deck, the gear's spring-damper impact and the plastic impact of
the drone on the platform.

Descent: the feet's height above the deck centre (the altimeter's reading) follows the cubic Hermite
h(τ) = h₀ (1 − 3s² + 2s³) + h_f (3s² − 2s³) − v T (s³ − s²), s = τ/T, from hover (h₀, at rest) to the flare
height h_f at τ = T with speed v, then h = h_f − v (τ − T) (the slow final approach); the drone is level, its feet
at ``feet`` (world-aligned) about its horizontal position.
Foot i meets the deck plane (through the top-face centre c with normal n) when
g_i = z_c + h + n_z − z_plane(x_i, y_i) ≤ 0, z_plane = c_z − (n_x (x − c_x) + n_y (y − c_y)) / n_z.

Gear (Kelvin–Voigt, relative coordinate δ of the reduced mass μ = m_d m_p / (m_d + m_p), free bodies during the
short impact): μ δ̈ + c δ̇ + k δ = 0, δ(0) = 0, δ̇(0) = v, contact while the force k δ + c δ̇ > 0. With
ω = √(k/μ), ζ = c / (2 √(k μ)) < 1/√2 the force vanishes at ω_d t = π − atan(2ζ√(1−ζ²)/(1−2ζ²)) (ω_d = ω√(1−ζ²)).

Plastic impact (the drone stays on the deck): the drone and the platform become one body with the loaded rig's
mass, CoM and inertia; linear momentum and angular momentum about the combined CoM are conserved.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pipeline.rig.rotation import euler_rate_matrix, rotation_rpy


def descent_height(tau: np.ndarray, h0: float, T: float, v: float, hf: float) -> tuple[np.ndarray, np.ndarray]:
    """Feet height above the deck centre and its rate at times τ ≥ 0 after the descent starts (module docstring)."""
    tau = np.asarray(tau, float)
    s = np.clip(tau / T, 0.0, 1.0)
    h = h0 * (1 - 3 * s**2 + 2 * s**3) + hf * (3 * s**2 - 2 * s**3) - v * T * (s**3 - s**2)
    hd = ((h0 - hf) * (-6 * s + 6 * s**2) - v * T * (3 * s**2 - 2 * s)) / T
    late = tau > T
    h = np.where(late, hf - v * (tau - T), h)
    hd = np.where(late, -v, hd)
    return h, hd


def top_centre(pose: np.ndarray, top: float) -> tuple[np.ndarray, np.ndarray]:
    """Deck top-face centre (N,3) and normal (N,3) of body-frame poses (N,6), the top face ``top`` above the origin."""
    R = rotation_rpy(pose[:, 3:6])
    return pose[:, :3] + top * R[:, :, 2], R[:, :, 2]


@dataclass(frozen=True)
class Contact:
    """First contact: plant index j (the step after it), time, relative vertical velocity of the touching foot
    (m/s, negative approaching), the drone's horizontal offset from the deck centre (m)."""

    j: int
    t: float
    vz_rel: float
    lateral: float


@dataclass(frozen=True)
class Contacts:
    """First contacts of S descents on one time grid: ``found`` (S,); ``k`` the first grid step at or below the
    deck, the gap closing at the fraction ``frac`` of the step before it; time, v_z,rel, lateral offset (NaN where
    none)."""

    found: np.ndarray
    k: np.ndarray
    frac: np.ndarray
    t: np.ndarray
    vz_rel: np.ndarray
    lateral: np.ndarray

    def at(self, y: np.ndarray) -> np.ndarray:
        """Samples y (S, N, ...) linearly interpolated at each contact (NaN where none)."""
        s = np.arange(len(self.k))
        k = np.maximum(self.k, 1)
        f = self.frac.reshape(-1, *([1] * (y.ndim - 2)))
        out = y[s, k - 1] + f * (y[s, k] - y[s, k - 1])
        return np.where(self.found.reshape(f.shape), out, np.nan)


def contacts(t: np.ndarray, h: np.ndarray, normal: np.ndarray, offset: np.ndarray, noise_z: np.ndarray,
             feet: np.ndarray) -> Contacts:
    """First contacts on the grid t (N,) of S descents whose feet are h (N,) above the deck centre (module
    docstring): deck normals (S,N,3), the drone's horizontal offset from the deck centre (S,N,2), its height error
    (S,N). A descent touching at the grid's first step (already below) or never counts as not found."""
    xy = offset[:, :, None, :] + feet[None, None]                       # foot minus centre, (S, N, F, 2)
    slope = -(normal[..., 0, None] * xy[..., 0] + normal[..., 1, None] * xy[..., 1]) / normal[..., 2, None]
    gap = (h[None] + noise_z)[..., None] - slope                        # (S, N, F)
    hit = gap.min(axis=2) <= 0.0
    k = np.argmax(hit, axis=1)
    found = hit[np.arange(len(k)), k] & (k > 0)
    k = np.where(found, k, 1)
    s = np.arange(len(k))
    foot = np.argmin(gap[s, k], axis=1)
    g1, g0 = gap[s, k, foot], gap[s, k - 1, foot]
    dt = t[k] - t[k - 1]
    frac = np.where(found, g0 / np.where(g0 - g1 > 0, g0 - g1, 1.0), 0.0)
    off = offset[s, k - 1] + frac[:, None] * (offset[s, k] - offset[s, k - 1])
    nan = np.where(found, 1.0, np.nan)
    return Contacts(found, k, frac, (t[k - 1] + frac * dt) * nan, (g1 - g0) / dt * nan, np.hypot(*off.T) * nan)


def first_contact(t: np.ndarray, centre: np.ndarray, normal: np.ndarray, offset: np.ndarray, noise_z: np.ndarray,
                  t0: float, h0: float, T: float, v: float, hf: float, feet: np.ndarray) -> Contact | None:
    """The first time from ``t0`` at which a foot meets the deck plane (module docstring), None if never within t.
    ``offset`` (N,2): drone minus deck centre horizontally; ``noise_z`` (N,): its height error."""
    j0 = int(np.searchsorted(t, t0 - 1e-12))
    tt = t[j0:]
    h, _ = descent_height(tt - t0, h0, T, v, hf)
    c = contacts(tt, h, normal[None, j0:], offset[None, j0:], noise_z[None, j0:], feet)
    if not c.found[0]:
        return None
    return Contact(j0 + int(c.k[0]), float(c.t[0]), float(c.vz_rel[0]), float(c.lateral[0]))


@dataclass(frozen=True)
class Impact:
    """The gear's first impact: impulse (N s), duration (s), peak force (N), restitution (rebound / approach)."""

    impulse: float
    duration: float
    peak_force: float
    restitution: float


def gear_impact(v: float, m_drone: float, m_platform: float, k: float, c: float, dt: float = 1e-6) -> Impact:
    """Integrate μ δ̈ + c δ̇ + k δ = 0 from δ = 0, δ̇ = |v| while k δ + c δ̇ > 0 (semi-implicit Euler, step dt)."""
    mu = m_drone * m_platform / (m_drone + m_platform)
    d, dd, t, peak, J = 0.0, abs(v), 0.0, 0.0, 0.0
    while True:
        f = k * d + c * dd
        if t > 0 and f <= 0:
            break
        peak = max(peak, f)
        J += f * dt
        dd -= f / mu * dt
        d += dd * dt
        t += dt
    return Impact(J, t, peak, -dd / abs(v) if v else 0.0)


def gear_impact_closed_form(v: float, m_drone: float, m_platform: float, k: float, c: float) -> Impact:
    """The same impact in closed form (module docstring; ζ < 1/√2)."""
    mu = m_drone * m_platform / (m_drone + m_platform)
    w = np.sqrt(k / mu)
    z = c / (2 * np.sqrt(k * mu))
    wd = w * np.sqrt(1 - z * z)
    te = (np.pi - np.arctan(2 * z * np.sqrt(1 - z * z) / (1 - 2 * z * z))) / wd
    rate = abs(v) * np.exp(-z * w * te) * (np.cos(wd * te) - z * w / wd * np.sin(wd * te))
    return Impact(float(mu * (abs(v) - rate)), float(te), float("nan"), float(-rate / abs(v)))


def plastic_jump(x: np.ndarray, rig: Any, loaded: Any, v_drone: np.ndarray) -> np.ndarray:
    """Platform state (12,) just after the drone (velocity ``v_drone``, world, not rotating) lands and stays:
    momentum and angular momentum about the combined CoM conserved (module docstring); rates back to Euler rates."""
    q, qd = x[:6], x[6:]
    R = rotation_rpy(q[3:])[0]
    E = euler_rate_matrix(q[3:][None])[0]
    w = E @ qd[3:]
    md = loaded.mass - rig.mass
    r_p = R @ np.asarray(rig.com)
    r_g = R @ np.asarray(loaded.com)
    r_d = r_g + (rig.mass * (r_g - r_p)) / md                         # the drone's CoM (combined CoM relation)
    v_p = qd[:3] + np.cross(w, r_p)
    v_g = (rig.mass * v_p + md * np.asarray(v_drone)) / loaded.mass
    H = (R @ np.asarray(rig.inertia) @ R.T) @ w + rig.mass * np.cross(r_p - r_g, v_p) \
        + md * np.cross(r_d - r_g, np.asarray(v_drone))
    w1 = np.linalg.solve(R @ np.asarray(loaded.inertia) @ R.T, H)
    out = x.copy()
    out[:3] = q[:3]
    out[6:9] = v_g - np.cross(w1, r_g)
    out[9:] = np.linalg.solve(E, w1)
    return out
