"""Marker detection in the camera image and identification of the centre and bow markers.

Two detectors, both returning marker centroids (K,2) in full-resolution pixels and areas (K,) in px^2:

- ``contours`` (default): Otsu threshold and ``cv2.findContours`` on an image downscaled by an integer
  factor (strided sampling), then an intensity-weighted centroid of each marker in a full-resolution ROI,
  with weights ramping from 0 at a quarter to 1 at three quarters of the way from the deck to the marker
  grey level. Any monotone weight of the pixel coverage leaves the centroid of a centrally symmetric blob
  (an ellipse) at its centre; the ramp keeps background noise out of the sums and, saturating inside the
  marker, the noise of the interior pixels too: only the anti-aliased edge band carries weight variation.
- ``blob``: ``cv2.SimpleBlobDetector`` on the full image (binary moments averaged over threshold levels).

``identify`` orders the detections as the deck's markers: the centre marker is the one whose distances to
all others are most nearly equal, the bow marker the ring marker with the largest area, and the others
follow counter-clockwise by angle about the centre in the ground-plane image.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pipeline.vision.camera import Camera, ground
from pipeline.vision.deck import BOW, N_RING
from pipeline.vision.invalid import InvalidFrame

DETECTORS = ("contours", "blob")


@dataclass(frozen=True)
class Detection:
    """Marker centroids (K,2) in pixels (u, v) and their areas (K,) in px^2."""

    centroids: np.ndarray
    areas: np.ndarray


def _levels(small: np.ndarray) -> tuple[float, float, float]:
    """Otsu threshold and the mean grey levels below (deck) and above (markers) it."""
    t, _ = cv2.threshold(small, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    hist = cv2.calcHist([small], [0], None, [256], [0, 256]).ravel()
    lv = np.arange(256.0)
    lo, hi = hist[: int(t) + 1], hist[int(t) + 1:]
    bg = float(lo @ lv[: int(t) + 1] / max(lo.sum(), 1.0))
    fg = float(hi @ lv[int(t) + 1:] / max(hi.sum(), 1.0))
    return float(t), bg, fg


def detect_contours(img: np.ndarray, downscale: int, min_area_px: float = 20.0, margin_px: int = 6) -> Detection:
    """Coarse contours on ``img[::downscale, ::downscale]``, intensity-weighted centroids at full resolution."""
    small = np.ascontiguousarray(img[::downscale, ::downscale])
    t, bg, fg = _levels(small)
    _, binary = cv2.threshold(small, t, 255, cv2.THRESH_BINARY)
    contours, _ = cv2.findContours(binary, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    lo, scale = np.float32(bg + 0.25 * (fg - bg)), np.float32(1.0 / (0.5 * (fg - bg)))
    h, w = img.shape
    cents, areas = [], []
    for c in contours:
        x, y, cw, ch = cv2.boundingRect(c)
        if cw * ch * downscale * downscale < min_area_px:
            continue
        x0, y0 = max(x * downscale - margin_px, 0), max(y * downscale - margin_px, 0)
        x1, y1 = min((x + cw) * downscale + margin_px, w), min((y + ch) * downscale + margin_px, h)
        roi = (img[y0:y1, x0:x1].astype(np.float32) - lo) * scale
        np.clip(roi, 0, 1, out=roi)
        m = cv2.moments(roi)
        if m["m00"] <= 0:
            continue
        area = m["m00"]
        if area < min_area_px:
            continue
        cents.append((x0 + m["m10"] / m["m00"], y0 + m["m01"] / m["m00"]))
        areas.append(area)
    return Detection(np.array(cents, float).reshape(-1, 2), np.array(areas, float))


def detect_blobs(img: np.ndarray, min_area_px: float = 20.0) -> Detection:
    """``cv2.SimpleBlobDetector`` for bright blobs on the full image."""
    p = cv2.SimpleBlobDetector.Params()
    p.filterByColor, p.blobColor = True, 255
    p.filterByArea, p.minArea, p.maxArea = True, float(min_area_px), float(img.size)
    p.filterByCircularity = p.filterByInertia = p.filterByConvexity = False
    _, bg, fg = _levels(np.ascontiguousarray(img[::4, ::4]))
    p.minThreshold, p.maxThreshold = float(bg + 0.2 * (fg - bg)), float(bg + 0.8 * (fg - bg))
    p.thresholdStep = max((p.maxThreshold - p.minThreshold) / 4.0, 1.0)
    p.minRepeatability = 2
    kps = cv2.SimpleBlobDetector.create(p).detect(img)
    cents = np.array([k.pt for k in kps], float).reshape(-1, 2)
    areas = np.array([np.pi * (0.5 * k.size) ** 2 for k in kps], float)
    return Detection(cents, areas)


def detect(img: np.ndarray, method: str, downscale: int) -> Detection:
    """Marker detections with the chosen detector (``DETECTORS``)."""
    if method == "contours":
        return detect_contours(img, downscale)
    if method == "blob":
        return detect_blobs(img)
    raise ValueError(f"unknown detector {method!r}; use one of {DETECTORS}")


def identify(det: Detection, cam: Camera, altitude: float, bow_scale: float) -> np.ndarray:
    """Detections ordered as the deck's markers, (9,2) pixels with NaN rows for missing ones.

    InvalidFrame: fewer than 6 detections (centre + 5 ring, the conic needs 5), more than 9 after dropping
    specks, no distinct bow marker (``bow_missing``) or two detections on one ring slot.
    """
    c, a = det.centroids, det.areas
    if len(c) > N_RING + 1:
        keep = a >= 0.25 * np.median(a)
        c, a = c[keep], a[keep]
    if len(c) < 6:
        raise InvalidFrame("too_few_markers", f"{len(c)} markers detected (need centre + 5 of the ring)")
    if len(c) > N_RING + 1:
        raise InvalidFrame("ambiguous_markers", f"{len(c)} marker-sized blobs, the deck has {N_RING + 1}")
    g = ground(cam, c, altitude)
    d = np.linalg.norm(g[:, None, :] - g[None, :, :], axis=2)
    spread = [np.std(np.delete(d[i], i)) / np.mean(np.delete(d[i], i)) for i in range(len(g))]
    i0 = int(np.argmin(spread))
    ring = np.delete(np.arange(len(g)), i0)
    ib = ring[int(np.argmax(a[ring]))]
    others = a[ring[ring != ib]]
    if a[ib] < 0.5 * (1.0 + bow_scale ** 2) * np.median(others):
        raise InvalidFrame("bow_missing", f"largest ring marker only {a[ib] / np.median(others):.2f}x the median area")
    ang = np.arctan2(*(g[ring] - g[i0]).T[::-1])
    ang0 = np.arctan2(*(g[ib] - g[i0])[::-1])
    slot = np.mod(np.round((ang - ang0) / (2.0 * np.pi / N_RING)).astype(int), N_RING) + BOW
    if len(set(slot.tolist())) != len(slot):
        raise InvalidFrame("ambiguous_markers", "two detections fall on one ring position")
    out = np.full((N_RING + 1, 2), np.nan)
    out[0] = c[i0]
    out[slot] = c[ring]
    return out
