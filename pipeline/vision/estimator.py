"""The seed's estimator end to end (§5.2): identified marker pixels -> corrected image -> 3-1-3 -> rpy.

Steps: pixels -> ground-plane image in metres relative to the centre marker, p_i = m_i - m_0 (§5.3.2,
inverse of (5.5)-(5.6)); conic (5.3) of the distorted ring -> ellipse (5.4), whose centre shift gives the
sign of beta; corrected image (5.7); conic of the corrected ring -> alpha, beta, gamma (§5.2.3); quaternion
and roll/pitch/yaw. The translation (§8.2): the camera's horizontal offset from the deck centre is
``-h ray_0``; the estimator needs no centring since (5.7) is applied in its general form.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pipeline.rig.rotation import tilt
from pipeline.vision.camera import Camera, rays
from pipeline.vision.deck import BOW, N_RING
from pipeline.vision.ellipse import Ellipse, corrected_points, fit_ellipse
from pipeline.vision.euler313 import angles_313, beta_sign, matrix_313, quaternion_313, rpy_from_quaternion
from pipeline.vision.invalid import InvalidFrame

Fitter = Callable[[np.ndarray], Ellipse]


@dataclass(frozen=True)
class Estimate:
    """Deck roll/pitch/yaw (rad), rotation R (deck -> world), camera offset from the deck centre (m)."""

    rpy: np.ndarray
    R: np.ndarray
    offset: np.ndarray
    angles_313: np.ndarray | None = None
    distorted: Ellipse | None = None
    corrected: Ellipse | None = None

    @property
    def tilt(self) -> float:
        return float(tilt(self.R))


def opposite_pairs(valid: np.ndarray) -> list[tuple[int, int]]:
    """Ring index pairs (k, k + 4) with both markers present; ``valid`` (9,) bool, row 0 the centre."""
    half = N_RING // 2
    return [(k, k + half) for k in range(1, half + 1) if valid[k] and valid[k + half]]


def check_markers(uv: np.ndarray) -> np.ndarray:
    """Validity mask (9,) of identified markers; InvalidFrame if the estimate cannot be supported."""
    valid = np.all(np.isfinite(uv), axis=1)
    if not valid[0] or valid[1:].sum() < 5:
        raise InvalidFrame("too_few_markers", f"centre {bool(valid[0])}, ring {int(valid[1:].sum())} of 8 (need 5)")
    if not valid[BOW]:
        raise InvalidFrame("bow_missing")
    return valid


def estimate_paper(cam: Camera, uv: np.ndarray, altitude: float, fitter: Fitter = fit_ellipse) -> Estimate:
    """The seed's estimator on identified pixels ``uv`` (9,2) (NaN rows for missing markers).

    ``fitter`` maps ring points (N,2) to an Ellipse: the seed's (5.3)-(5.4) by default, or OpenCV's fits.
    """
    valid = check_markers(uv)
    ring = np.flatnonzero(valid[1:]) + 1
    r = np.full((len(uv), 3), np.nan)
    r[valid] = rays(cam, uv[valid])
    g = altitude * r[:, :2]
    distorted = fitter(g[ring] - g[0])
    Q = corrected_points(r, altitude, opposite_pairs(valid))
    corrected = fitter(Q[ring, :2])
    ang = angles_313(corrected, Q[ring], Q[BOW], beta_sign(distorted.centre, corrected.minor_dir))
    q = quaternion_313(ang)
    return Estimate(rpy_from_quaternion(q), matrix_313(ang), -g[0], ang, distorted, corrected)
