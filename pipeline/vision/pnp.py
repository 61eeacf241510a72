"""OpenCV baselines on the same detections: solvePnP (IPPE, SQPnP) and fitEllipse / fitEllipseDirect.

PnP: the 9 known marker positions (deck frame, z = 0) and their pixels give ``X_cam = R_c X + t``;
with ``X_cam = T (R X + p - C)`` (5.5) the deck orientation is ``R = T^T R_c`` and the deck centre relative
to the camera ``p - C = T^T t``. The OpenCV conic fits replace (5.3)-(5.4) inside the seed's estimator.
"""
from __future__ import annotations

import cv2
import numpy as np

from pipeline.rig.rotation import rpy_from_rotation
from pipeline.vision.camera import Camera, T
from pipeline.vision.deck import Deck
from pipeline.vision.ellipse import Ellipse
from pipeline.vision.estimator import Estimate
from pipeline.vision.invalid import InvalidFrame

PNP_FLAGS = {"ippe": cv2.SOLVEPNP_IPPE, "sqpnp": cv2.SOLVEPNP_SQPNP}


def estimate_pnp(cam: Camera, uv: np.ndarray, deck: Deck, method: str = "ippe") -> Estimate:
    """Deck pose from ``cv2.solvePnP`` on the identified markers (NaN rows skipped), no distortion."""
    valid = np.all(np.isfinite(uv), axis=1)
    if valid.sum() < 4:
        raise InvalidFrame("too_few_markers", f"PnP needs >= 4 markers, got {int(valid.sum())}")
    ok, rvec, tvec = cv2.solvePnP(deck.points[valid].astype(np.float64), uv[valid].astype(np.float64),
                                  cam.K, None, flags=PNP_FLAGS[method])
    if not ok:
        raise InvalidFrame("pnp_failed", method)
    R = T.T @ cv2.Rodrigues(rvec)[0]
    rel = T.T @ tvec.ravel()
    return Estimate(rpy_from_rotation(R)[0], R, -rel[:2])


def _ellipse_cv(points: np.ndarray, direct: bool) -> Ellipse:
    pts = np.asarray(points, float)
    if len(pts) < 5:
        raise InvalidFrame("too_few_markers", f"fitEllipse needs >= 5 points, got {len(pts)}")
    s = float(np.sqrt(np.mean(np.sum(pts * pts, axis=1))))
    fit = cv2.fitEllipseDirect if direct else cv2.fitEllipse
    (xc, yc), (w, h), ang = fit((pts / s).astype(np.float32))
    if not (w > 0 and h > 0 and np.isfinite(w * h)):
        raise InvalidFrame("degenerate_conic", "OpenCV ellipse fit failed")
    phi = np.radians(ang if w >= h else ang + 90.0)
    phi = (phi + 0.5 * np.pi) % np.pi - 0.5 * np.pi
    if phi <= -0.5 * np.pi:
        phi += np.pi
    return Ellipse(np.array([xc, yc]) * s, 0.5 * max(w, h) * s, 0.5 * min(w, h) * s, float(phi))


def fit_ellipse_cv(points: np.ndarray) -> Ellipse:
    """``cv2.fitEllipse`` (algebraic fit, float32) as an Ellipse."""
    return _ellipse_cv(points, direct=False)


def fit_ellipse_direct(points: np.ndarray) -> Ellipse:
    """``cv2.fitEllipseDirect`` (Fitzgibbon's direct ellipse fit) as an Ellipse."""
    return _ellipse_cv(points, direct=True)
