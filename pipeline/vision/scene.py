"""Where the camera is and what it looks at: the deck pose and the hovering quadrotor.

The deck centre sits at ``p`` with orientation ``R`` (deck -> world); the quadrotor hovers ``altitude``
above the deck centre, shifted horizontally by ``offset`` (the tracking error of §8.2), camera level and
looking down. Its altimeter reads ``altitude``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.vision.deck import Deck


@dataclass(frozen=True)
class View:
    """One frame's geometry: deck orientation R (3,3), deck centre p (3,), camera position (3,)."""

    R: np.ndarray
    p: np.ndarray
    cam_pos: np.ndarray

    @property
    def altitude(self) -> float:
        return float(self.cam_pos[2] - self.p[2])

    @property
    def offset(self) -> np.ndarray:
        """Horizontal position of the camera relative to the deck centre (m)."""
        return self.cam_pos[:2] - self.p[:2]


def hover_view(R: np.ndarray, altitude: float, offset: np.ndarray | None = None,
               p: np.ndarray | None = None) -> View:
    """Camera ``altitude`` above the deck centre ``p`` (default origin), shifted by ``offset`` (2,)."""
    p = np.zeros(3) if p is None else np.asarray(p, float)
    off = np.zeros(2) if offset is None else np.asarray(offset, float)
    return View(np.asarray(R, float), p, p + np.array([off[0], off[1], altitude]))


def marker_world(deck: Deck, view: View) -> np.ndarray:
    """(9,3) world positions of the marker centres, ``p + R P_k``."""
    return view.p + deck.points @ view.R.T


def hover_views(R: np.ndarray, altitude: float, offsets: np.ndarray | None = None) -> list[View]:
    """Views for a stack of deck orientations R (N,3,3) with optional per-frame offsets (N,2)."""
    offs = np.zeros((len(R), 2)) if offsets is None else np.asarray(offsets, float)
    return [hover_view(r, altitude, o) for r, o in zip(R, offs, strict=True)]


def disk_offsets(rng: np.random.Generator, n: int, radius: float) -> np.ndarray:
    """(n,2) hovering offsets drawn uniformly from the disk of ``radius`` (m)."""
    r = radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    a = rng.uniform(-np.pi, np.pi, n)
    return np.column_stack([r * np.cos(a), r * np.sin(a)])
