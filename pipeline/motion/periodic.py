"""Periodic desired motion of Table 4.1: one sinusoid per DOF, faded in and out, then rest at home.

The table itself is the config, conf/trajectory/periodic.yaml (pipeline/motion/params.py builds the DOFs).

Per DOF q(t) = w(t) · (c + A sin(2π t / T + φ)) with c = (hi + lo)/2, A = (hi − lo)/2 from the table's
range [lo, hi] and period T; w is the C² fade of :mod:`pipeline.motion.window`. Velocity and acceleration
are the analytic derivatives (product rule). With φ = 0 every extremum of the table's sinusoids lies at
t ∈ {T/4, 3T/4, …} ⊂ [1.25, 8.75] s, so a fade of ≤ 1.25 s leaves the ranges of Table 4.1 exact while the
motion starts and ends at the home pose with zero velocity and acceleration. Heave's range −0.050…0.059 m is
not symmetric: its mean 4.5 mm is faded in with the sinusoid (the paper's Table 4.2 NRMSE implies a
0.100 m heave range instead; see data/paper/trajectory.csv).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pipeline.motion import window
from pipeline.motion.trajectory import Trajectory, time_grid


@dataclass(frozen=True)
class PeriodicDof:
    """One DOF of Table 4.1: range [lo, hi] (m or rad), period (s), phase (rad)."""

    lo: float
    hi: float
    period: float
    phase: float

    @property
    def offset(self) -> float:
        """c = (lo + hi)/2."""
        return 0.5 * (self.hi + self.lo)

    @property
    def amplitude(self) -> float:
        """A = (hi − lo)/2."""
        return 0.5 * (self.hi - self.lo)


def periodic(dofs: Sequence[PeriodicDof], duration: float, rest: float, dt: float, ramp: float,
             name: str = "periodic") -> Trajectory:
    """Sample the six faded sinusoids on [0, duration + rest] every ``dt``; rest = home pose, zero rates."""
    if len(dofs) != 6:
        raise ValueError(f"periodic: need 6 DOFs, got {len(dofs)}")
    if min(d.period for d in dofs) <= 0 or dt <= 0 or duration <= 0 or rest < 0:
        raise ValueError("periodic: periods, dt and duration must be > 0 and rest >= 0")
    t = time_grid(duration, rest, dt)
    omega = np.array([2.0 * np.pi / d.period for d in dofs])
    arg = t[:, None] * omega + np.array([d.phase for d in dofs])
    amp = np.array([d.amplitude for d in dofs])
    f = np.array([d.offset for d in dofs]) + amp * np.sin(arg)
    df = amp * omega * np.cos(arg)
    ddf = -amp * omega**2 * np.sin(arg)
    pose, vel, acc = window.apply(window.fade(t, duration, ramp), f, df, ddf)
    return Trajectory(t, pose, vel, acc, name)
