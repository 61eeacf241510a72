"""Figures of the camera stage (cf. seed Figs. 5.6, 5.10, 5.11, 5.14): matplotlib, no state."""
from __future__ import annotations

import cv2
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from pipeline.vision.camera import Camera
from pipeline.vision.ellipse import Ellipse

NAMES = ("roll", "pitch", "yaw")


def frame_figure(img: np.ndarray, uv: np.ndarray, cam: Camera, altitude: float, distorted: Ellipse | None,
                 title: str, max_px: int = 900) -> Figure:
    """Crop of a rendered frame around the markers with detections, the fitted (distorted) ellipse and its
    centre (the seed's black star, Fig. 5.6); downscaled to at most ``max_px`` wide."""
    ok = np.all(np.isfinite(uv), axis=1)
    lo = np.floor(uv[ok].min(0)).astype(int)
    hi = np.ceil(uv[ok].max(0)).astype(int)
    pad = int(0.25 * (hi - lo).max())
    x0, y0 = np.maximum(lo - pad, 0)
    x1, y1 = np.minimum(hi + pad, [img.shape[1], img.shape[0]])
    crop = img[y0:y1, x0:x1]
    s = min(1.0, max_px / crop.shape[1])
    small = cv2.resize(crop, None, fx=s, fy=s, interpolation=cv2.INTER_AREA) if s < 1 else crop
    fig, ax = plt.subplots(figsize=(7, 7 * small.shape[0] / small.shape[1]))
    ax.imshow(small, cmap="gray", vmin=0, vmax=255, extent=(x0, x1, y1, y0))
    ax.plot(uv[ok, 0], uv[ok, 1], "r+", ms=12, mew=1.5, label="detected centroids")
    ax.plot(uv[1, 0], uv[1, 1], "o", mfc="none", mec="orange", ms=16, mew=2, label="bow marker")
    if distorted is not None:
        # ground-plane ellipse relative to the centre marker -> pixels: x_world = h yn, y_world = h xn
        a = np.linspace(0, 2 * np.pi, 200)
        pts = distorted.centre + np.outer(distorted.p * np.cos(a), distorted.major_dir) \
            + np.outer(distorted.q * np.sin(a), distorted.minor_dir)
        xn0, yn0 = (uv[0, 0] - cam.cx) / cam.fx, (uv[0, 1] - cam.cy) / cam.fy
        u = cam.cx + cam.fx * (xn0 + pts[:, 1] / altitude)
        v = cam.cy + cam.fy * (yn0 + pts[:, 0] / altitude)
        ax.plot(u, v, "c-", lw=1, label="fitted ellipse (5.3)-(5.4)")
        cu = cam.cx + cam.fx * (xn0 + distorted.centre[1] / altitude)
        cv = cam.cy + cam.fy * (yn0 + distorted.centre[0] / altitude)
        ax.plot(cu, cv, "k*", ms=12, label="ellipse centre (shifted)")
    ax.set_xlabel("u (px)")
    ax.set_ylabel("v (px)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
    return fig


def angles_figure(t: np.ndarray, true_rpy: np.ndarray, est: dict[str, np.ndarray], title: str,
                  xlabel: str = "time (s)") -> Figure:
    """Estimated (solid) vs true (dashed) roll, pitch, yaw in degrees, plus the errors."""
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    colors = ("C0", "C1", "C2")
    for k, (name, c) in enumerate(zip(NAMES, colors, strict=True)):
        axes[0].plot(t, np.degrees(true_rpy[:, k]), "--", color=c, lw=1.2, label=f"{name} true")
    for label, rpy in est.items():
        for k, (name, c) in enumerate(zip(NAMES, colors, strict=True)):
            axes[0].plot(t, np.degrees(rpy[:, k]), "-", color=c, lw=0.8, alpha=0.8,
                         label=f"{name} {label}" if k == 0 or len(est) == 1 else None)
            err = np.degrees(np.angle(np.exp(1j * (rpy[:, k] - true_rpy[:, k]))))
            axes[1].plot(t, err, ".", color=c, ms=2.5, label=f"{name}" if label == next(iter(est)) else None)
    axes[0].set_ylabel("angle (deg)")
    axes[0].legend(fontsize=7, ncol=3)
    axes[0].set_title(title, fontsize=10)
    axes[1].set_ylabel("error (deg)")
    axes[1].set_xlabel(xlabel)
    axes[1].legend(fontsize=7, ncol=3)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def windows_figure(t: np.ndarray, true_rpy: np.ndarray, est_rpy: np.ndarray, true_mask: np.ndarray,
                   est_mask: np.ndarray, threshold: float, title: str) -> Figure:
    """Roll and pitch with the true and estimated landing windows shaded."""
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t, np.degrees(true_rpy[:, 0]), "k--", lw=1, label="roll true")
    ax.plot(t, np.degrees(est_rpy[:, 0]), "C0-", lw=0.8, label="roll estimated")
    ax.plot(t, np.degrees(true_rpy[:, 1]), "k:", lw=1, label="pitch true")
    ax.plot(t, np.degrees(est_rpy[:, 1]), "C1-", lw=0.8, label="pitch estimated")
    for lvl in (-threshold, threshold):
        ax.axhline(np.degrees(lvl), color="grey", lw=0.7)
    ymax = np.degrees(np.nanmax(np.abs(true_rpy[:, :2]))) * 1.1
    ax.fill_between(t, -ymax, -0.9 * ymax, where=true_mask, color="green", alpha=0.5, step="mid",
                    label="true windows")
    ax.fill_between(t, 0.9 * ymax, ymax, where=est_mask, color="blue", alpha=0.4, step="mid",
                    label="estimated windows")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("angle (deg)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
