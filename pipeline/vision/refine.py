"""Perspective bias of marker centroids, and its removal (beyond the seed).

A detector measures the centroid of a marker's image, which is the centre of the projected ellipse; the
estimators want the image of the disk's centre. The two differ by a second-order perspective term, about
``(rho/Z)^2 sin(tilt)`` in normalised units (0.1-0.3 px here, larger for the bigger bow marker). Given a pose
estimate, the difference is predicted from the exact disk conics (render.disk_ellipses) and subtracted.
"""
from __future__ import annotations

import numpy as np

from pipeline.vision.camera import Camera, project
from pipeline.vision.deck import Deck
from pipeline.vision.invalid import InvalidFrame
from pipeline.vision.pnp import estimate_pnp
from pipeline.vision.render import disk_ellipses
from pipeline.vision.scene import View, marker_world


def centroid_bias(cam: Camera, deck: Deck, view: View) -> np.ndarray:
    """(9,2) px: image-ellipse centre minus projected disk centre, for every marker."""
    centres = np.array([e.centre for e in disk_ellipses(cam, deck, view)])
    return centres - project(cam, marker_world(deck, view), view.cam_pos)


def debias(cam: Camera, deck: Deck, uv: np.ndarray, R: np.ndarray, offset: np.ndarray, altitude: float) -> np.ndarray:
    """Detections (9,2) minus the bias predicted for the estimated orientation R and camera offset."""
    view = View(np.asarray(R, float), np.zeros(3), np.array([offset[0], offset[1], altitude]))
    return np.asarray(uv, float) - centroid_bias(cam, deck, view)


def refine_detections(cam: Camera, deck: Deck, uv: np.ndarray, altitude: float) -> np.ndarray:
    """Detections with the bias removed for a first SQPnP pose; unchanged if PnP declines the frame."""
    try:
        first = estimate_pnp(cam, uv, deck, "sqpnp")
    except InvalidFrame:
        return uv
    return debias(cam, deck, uv, first.R, first.offset, altitude)
