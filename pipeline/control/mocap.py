"""A motion-capture system as the controller's state source on the hardware twin (issue 27, plant.state_source=mocap).

Frames at t_j = j / f (f = plant.mocap.rate_hz; f divides the twin's loop rate, so frames fall on its ticks) see the
true pose (p, R) at t_j with white noise (seeded from plant.mocap.seed):

    p̃_j = p(t_j) + n_p,  n_p ~ N(0, σ_p² I);    R̃_j = R(t_j) exp([n_r]×),  n_r ~ N(0, σ_r² I) (body axes),

R̃_j reported as the pipeline's rpy. A frame is delivered ``latency`` after its exposure. Read at t: the newest delivered
frame, j* = max{j : t_j + latency ≤ t} (a delayed sample-and-hold of the noisy pose), and the velocity as the slope of
the least-squares line through the newest n delivered frames (n = velocity_frames, fewer at the start),

    v = Σ_j (t_j − t̄)(y_j − ȳ) / Σ_j (t_j − t̄)²,

the angles unwrapped about frame j* (Euler rates, as the twin's state). On a pose linear in t the slope is exact; its
noise is σ² / Σ (t_j − t̄)² = 12 σ² f² / (n (n² − 1)) per position axis.
"""
from __future__ import annotations

from bisect import bisect_right

import numpy as np
from scipy.spatial.transform import Rotation

from pipeline.control.base import pose_error
from pipeline.control.plant_config import MocapConfig
from pipeline.rig.rotation import rotation_rpy, rpy_from_rotation

ON_FRAME = 1e-6
"""A tick at t is a frame when t f is within this of a whole number."""


class Mocap:
    """Frames of the true pose as they are exposed (:meth:`observe`, each tick) and as the controller reads them
    (:meth:`read`)."""

    def __init__(self, cfg: MocapConfig, rng: np.random.Generator) -> None:
        self.cfg, self.rng = cfg, rng
        self.t: list[float] = []
        self.pose: list[np.ndarray] = []

    def observe(self, t: float, pose: np.ndarray) -> None:
        """A tick at t with the true pose (6,) or (1, 6): a frame if t is on the frame grid."""
        ft = t * self.cfg.rate_hz
        if abs(ft - round(ft)) > ON_FRAME:
            return
        q = np.asarray(pose, dtype=float).reshape(6)
        noise = self.rng.standard_normal(6)
        rot = rotation_rpy(q[3:])[0] @ Rotation.from_rotvec(self.cfg.rotation_sigma_rad * noise[3:]).as_matrix()
        self.t.append(float(t))
        self.pose.append(np.r_[q[:3] + self.cfg.position_sigma_m * noise[:3], rpy_from_rotation(rot)[0]])

    def read(self, t: float) -> np.ndarray | None:
        """[pose, velocity] (12,) of the frames delivered by t (module docstring); None before the first."""
        n = bisect_right(self.t, t - self.cfg.latency_s + ON_FRAME / self.cfg.rate_hz)   # frames delivered by t
        if n == 0:
            return None
        newest = self.pose[n - 1]
        first = max(0, n - self.cfg.velocity_frames)
        if n - first < 2:
            return np.r_[newest, np.zeros(6)]
        ts = np.asarray(self.t[first:n])
        ys = newest + pose_error(np.asarray(self.pose[first:n]), newest)      # angles unwrapped about the newest
        dt = ts - ts.mean()
        return np.r_[newest, dt @ (ys - ys.mean(axis=0)) / (dt @ dt)]
