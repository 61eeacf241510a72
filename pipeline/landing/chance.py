"""The touchdown predicted from a forecast of the deck, and the chance-constrained descent decision.

For a descent starting now, the deck's roll and pitch over the contact window are jointly Gaussian at the camera
frames (pipeline.landing.forecast.Kalman.path: the mean and covariance of y_k … y_{k+n}). S sample paths y = m + L z
(L Lᵀ = Σ; z standard normal, drawn once per sea: the same numbers at every frame) are put on a fine grid by the
cubic spline through the frames (a fixed linear map W, y_fine = W y); the drone's hover error is sampled from its
Gauss–Markov process conditioned on the drone's estimate of it now (pipeline.landing.hover). Each sample's first
contact (pipeline.landing.contact.contacts) gives the touchdown time, the touching foot, its relative sink speed and
the lateral offset; the deck's roll and pitch are read at that instant. The predicted probability that all limits
hold is the fraction of samples within them; a policy descends at the first frame where it reaches the configured
level (a chance constraint). The oracle applies the same rule to one sample: the true future.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from pipeline.landing.contact import Contacts, contacts
from pipeline.rig.kinematics import wrap_angle
from pipeline.rig.rotation import rotation_rpy


@dataclass(frozen=True)
class Limits:
    """Touchdown limits at the simulator's scale: |roll|, |pitch| (rad), |v_z,rel| (m/s), lateral offset (m)."""

    roll: float
    pitch: float
    vz: float
    lateral: float

    def failed(self, roll: float, pitch: float, vz: float, lateral: float) -> list[str]:
        """The names of the limits a touchdown leaves."""
        return [name for name, v, cap in (("roll", roll, self.roll), ("pitch", pitch, self.pitch),
                                           ("vz", vz, self.vz), ("lateral", lateral, self.lateral))
                if not abs(v) <= cap]

    def held(self, roll: np.ndarray, pitch: np.ndarray, vz: np.ndarray, lateral: np.ndarray) -> np.ndarray:
        """Per sample: every limit held (False where a value is NaN: no contact)."""
        return ((np.abs(roll) <= self.roll) & (np.abs(pitch) <= self.pitch) & (np.abs(vz) <= self.vz)
                & (lateral <= self.lateral))


def scaled_limits(full: Any, translation_scale: float, rotation_scale: float) -> Limits:
    """Full-scale limits × the simulator's scale factors: angles × rotation_scale, lengths × translation_scale,
    velocities × translation_scale (the seed keeps time unscaled: 50 s of ship motion at its own periods)."""
    return Limits(np.radians(full.roll_deg) * rotation_scale, np.radians(full.pitch_deg) * rotation_scale,
                  full.vz_m_s * translation_scale, full.lateral_m * translation_scale)


def spline_matrix(n: int, dt: float, tau: np.ndarray) -> np.ndarray:
    """W (len(tau), n + 1): the not-a-knot cubic spline through values at 0, dt, …, n dt, evaluated at tau."""
    return np.asarray(CubicSpline(np.arange(n + 1) * dt, np.eye(n + 1))(tau))


def sample_paths(mean: np.ndarray, cov: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Samples (S, n) of N(mean, cov) from standard normals z (S, n): mean + L z, L = V √Λ (cov = V Λ Vᵀ, the
    negative rounding of a positive semi-definite covariance clipped)."""
    lam, V = np.linalg.eigh(cov)
    return mean[None] + z @ (V * np.sqrt(np.clip(lam, 0.0, None))).T


@dataclass(frozen=True)
class Prediction:
    """The predicted touchdowns of S samples: contacts (time relative to the grid's), deck roll and pitch there
    (rad, relative to home), each sample's verdict and the probability that all limits hold."""

    contact: Contacts
    roll: np.ndarray
    pitch: np.ndarray
    ok: np.ndarray

    @property
    def prob(self) -> float:
        return float(self.ok.mean())


CHUNK = 40
"""Grid steps searched for contacts at a time (the samples that touched stop being searched)."""


def predict(t: np.ndarray, h: np.ndarray, rpy: np.ndarray, offset: np.ndarray, noise_z: np.ndarray,
            feet: np.ndarray, home_rpy: np.ndarray, lim: Limits) -> Prediction:
    """Touchdowns of S descents on grid t (N,), feet h (N,) above the deck centre, over deck attitudes rpy
    (S,N,3, absolute) with the hover error (offset (S,N,2), height (S,N)), and their verdicts. Searched from the
    last step at which no foot can touch yet: the deck plane rises at most |foot − centre| tan θ above the
    centre, cos θ = cos(roll) cos(pitch) (the tilt of the normal), in chunks of CHUNK steps."""
    S, N = rpy.shape[:2]
    cz = np.cos(rpy[..., 0]) * np.cos(rpy[..., 1])
    reach = np.sqrt(1.0 - cz * cz) / cz * (np.hypot(*offset.T).T + np.hypot(*feet.T).max())
    clear = h[None] + noise_z - reach > 0.0                              # no foot can touch at these steps
    lo = max(int(np.argmin(clear.all(axis=0))) - 1, 0) if not clear.all() else N - 1
    k, frac = np.ones(S, int), np.zeros(S)
    found = np.zeros(S, bool)
    t_c, vz, lat = (np.full(S, np.nan) for _ in range(3))
    todo = np.arange(S)
    while todo.size and lo < N - 1:
        sl = slice(lo, min(lo + CHUNK + 1, N))
        n = rotation_rpy(rpy[todo, sl].reshape(-1, 3))[:, :, 2].reshape(len(todo), -1, 3)
        c = contacts(t[sl], h[sl], n, offset[todo, sl], noise_z[todo, sl], feet)
        hit = todo[c.found]
        found[hit], k[hit], frac[hit] = True, c.k[c.found] + lo, c.frac[c.found]
        t_c[hit], vz[hit], lat[hit] = c.t[c.found], c.vz_rel[c.found], c.lateral[c.found]
        todo, lo = todo[~c.found], sl.stop - 1
    c = Contacts(found, k, frac, t_c, vz, lat)
    att = wrap_angle(c.at(rpy[..., :2]) - home_rpy[:2])
    return Prediction(c, att[:, 0], att[:, 1], lim.held(att[:, 0], att[:, 1], c.vz_rel, c.lateral))
