"""The estimators compared on the same detections: the seed's, with OpenCV conic fits, and PnP."""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pipeline.vision.camera import Camera
from pipeline.vision.deck import Deck
from pipeline.vision.estimator import Estimate, estimate_paper
from pipeline.vision.pnp import estimate_pnp, fit_ellipse_cv, fit_ellipse_direct

Method = Callable[[Camera, np.ndarray, float, Deck], Estimate]

METHODS: dict[str, Method] = {
    "paper": lambda cam, uv, h, deck: estimate_paper(cam, uv, h),
    "fitEllipse": lambda cam, uv, h, deck: estimate_paper(cam, uv, h, fit_ellipse_cv),
    "fitEllipseDirect": lambda cam, uv, h, deck: estimate_paper(cam, uv, h, fit_ellipse_direct),
    "ippe": lambda cam, uv, h, deck: estimate_pnp(cam, uv, deck, "ippe"),
    "sqpnp": lambda cam, uv, h, deck: estimate_pnp(cam, uv, deck, "sqpnp"),
}
"""name -> estimator(camera, identified pixels (9,2), altitude, deck)."""
