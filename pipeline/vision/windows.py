"""Landing windows (beyond the seed, cf. §5 introduction): spans where the deck is level enough to land.

A frame is safe when ``|roll| < threshold`` and ``|pitch| < threshold``; a window is a run of safe frames
lasting at least ``min_duration``. Estimated windows are scored against the true ones by window time:
precision = |est ∩ true| / |est|, recall = |est ∩ true| / |true| (frames weighted by their sample interval).
A frame without a valid estimate counts as not safe.
"""
from __future__ import annotations

import numpy as np


def safe_frames(roll: np.ndarray, pitch: np.ndarray, threshold: float) -> np.ndarray:
    """(N,) bool: both angles finite and below ``threshold`` in magnitude (rad)."""
    roll, pitch = np.asarray(roll, float), np.asarray(pitch, float)
    with np.errstate(invalid="ignore"):
        return np.isfinite(roll) & np.isfinite(pitch) & (np.abs(roll) < threshold) & (np.abs(pitch) < threshold)


def windows(t: np.ndarray, safe: np.ndarray, min_duration: float) -> list[tuple[int, int]]:
    """Index spans [i0, i1) of runs of safe frames whose duration ``t[i1-1] - t[i0] + dt`` >= min_duration."""
    t = np.asarray(t, float)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    edges = np.diff(np.r_[0, np.asarray(safe, int), 0])
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True) if t[b - 1] - t[a] + dt >= min_duration - 1e-9]


def window_mask(n: int, spans: list[tuple[int, int]]) -> np.ndarray:
    mask = np.zeros(n, bool)
    for a, b in spans:
        mask[a:b] = True
    return mask


def landing_mask(t: np.ndarray, roll: np.ndarray, pitch: np.ndarray, threshold: float,
                 min_duration: float) -> np.ndarray:
    """(N,) bool: frames inside a landing window."""
    return window_mask(len(t), windows(t, safe_frames(roll, pitch, threshold), min_duration))


def precision_recall(estimated: np.ndarray, true: np.ndarray) -> tuple[float, float]:
    """Window-time precision and recall of ``estimated`` against ``true`` masks (equal frame spacing).

    An empty estimate has precision 1 (it claims nothing wrong); an empty truth has recall 1.
    """
    est, tru = np.asarray(estimated, bool), np.asarray(true, bool)
    both = float(np.sum(est & tru))
    precision = both / est.sum() if est.any() else 1.0
    recall = both / tru.sum() if tru.any() else 1.0
    return float(precision), float(recall)


def landing_scores(t: np.ndarray, true_rpy: np.ndarray, est_rpy: np.ndarray, threshold: float,
                   min_duration: float) -> tuple[dict, np.ndarray, np.ndarray]:
    """Landing windows of the true and the estimated deck angles (N,3, rad) and how the estimate scores.

    Returns the scores (precision, recall, window counts, time inside windows = frames × median spacing)
    and the true and estimated window masks.
    """
    true_mask = landing_mask(t, true_rpy[:, 0], true_rpy[:, 1], threshold, min_duration)
    est_mask = landing_mask(t, est_rpy[:, 0], est_rpy[:, 1], threshold, min_duration)
    precision, recall = precision_recall(est_mask, true_mask)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    scores = {"precision": precision, "recall": recall, "windows_true": len(windows(t, true_mask, 0.0)),
              "windows_estimated": len(windows(t, est_mask, 0.0)),
              "time_true_s": float(true_mask.sum() * dt), "time_estimated_s": float(est_mask.sum() * dt)}
    return scores, true_mask, est_mask
