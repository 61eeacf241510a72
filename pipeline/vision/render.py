"""Render the deck markers as the camera sees them, with OpenCV's anti-aliased sub-pixel drawing.

Each marker disk (radius rho, centre P_k, in the deck plane) is mapped to the image by the homography
``H = K T [R e_x, R e_y, p + R P_k - C]`` of (5.5); its image is the conic ``H^-T diag(1, 1, -rho^2) H^-1``,
an ellipse (not a circle: the deck is tilted and, with the seed's focal angles, f_x != f_y). The ellipse is
drawn filled with ``cv2.ellipse(..., LINE_AA, shift)``: centre and axes in fixed point with ``shift``
fractional bits. Then optional Gaussian blur (optics), exposure gain, additive Gaussian noise (sensor).
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pipeline.vision.camera import Camera, T
from pipeline.vision.deck import Deck
from pipeline.vision.ellipse import Conic, Ellipse, ellipse_from_conic
from pipeline.vision.scene import View


@dataclass(frozen=True)
class Look:
    """Grey levels (8-bit DN) of deck and markers, blur sigma (px), exposure gain, noise std (DN)."""

    background: float
    foreground: float
    blur_sigma_px: float
    exposure: float
    noise_std: float


def disk_conics(cam: Camera, deck: Deck, view: View) -> list[Conic]:
    """Image conics (pixel coordinates) of the 9 marker disks."""
    conics = []
    e1, e2 = view.R[:, 0], view.R[:, 1]
    for P, rho in zip(deck.points, deck.disk_radii, strict=True):
        centre = view.p + view.R @ P - view.cam_pos
        H = cam.K @ T @ np.column_stack([e1, e2, centre])
        Hi = np.linalg.inv(H)
        Q = Hi.T @ np.diag([1.0, 1.0, -rho * rho]) @ Hi
        Q = Q / np.max(np.abs(Q[:2, :2]))
        conics.append(Conic(Q[0, 0], 2 * Q[0, 1], Q[1, 1], 2 * Q[0, 2], 2 * Q[1, 2], Q[2, 2]))
    return conics


def disk_ellipses(cam: Camera, deck: Deck, view: View) -> list[Ellipse]:
    """Image ellipses (pixels) of the 9 marker disks."""
    return [ellipse_from_conic(k) for k in disk_conics(cam, deck, view)]


def draw_ellipse(img: np.ndarray, el: Ellipse, value: float, shift: int = 8) -> None:
    """Filled anti-aliased ellipse with sub-pixel centre and axes (``shift`` fractional bits)."""
    s = float(1 << shift)
    centre = (int(round(el.centre[0] * s)), int(round(el.centre[1] * s)))
    axes = (int(round(el.p * s)), int(round(el.q * s)))
    cv2.ellipse(img, centre, axes, float(np.degrees(el.phi)), 0.0, 360.0, float(value), -1, cv2.LINE_AA, shift)


def render(cam: Camera, deck: Deck, view: View, look: Look, rng: np.random.Generator | None = None,
           shift: int = 8) -> np.ndarray:
    """8-bit grey image (height, width) of the deck markers."""
    img: np.ndarray = np.full((cam.height, cam.width), int(round(look.background)), np.uint8)
    for el in disk_ellipses(cam, deck, view):
        draw_ellipse(img, el, look.foreground, shift)
    if look.blur_sigma_px > 0:
        img = cv2.GaussianBlur(img, (0, 0), look.blur_sigma_px)
    if look.exposure != 1.0 or look.noise_std > 0:
        f = img.astype(np.float32)
        if look.exposure != 1.0:
            f *= np.float32(look.exposure)
        if look.noise_std > 0:
            if rng is None:
                raise ValueError("noise_std > 0 needs a random generator")
            f += rng.standard_normal(f.shape, dtype=np.float32) * np.float32(look.noise_std)
        img = np.clip(f + 0.5, 0, 255).astype(np.uint8)
    return img
