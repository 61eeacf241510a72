"""Objectives of a candidate rig, computed with the pipeline's own physics.

* Workspace (seed Ch. 3): per rotation case the feasible share of the grid (pipeline.rig.workspace.check_poses
  with ``floor=True``: statics, cable-cable, cable-platform, frame members, and the floor -- a platform-box
  corner below z = floor_z, min_k (p + R b_k)_z < floor_z, is infeasible). Worst case = min over cases.
* Reference: the share of samples of a desired motion (pose q, rates q̇, q̈) whose Newton–Euler wrench
  w = PlatformModel.inverse_dynamics(q, q̇, q̈, m) is not in the available-wrench set {J τ : lo <= τ <= hi}
  (capacity margin < 0, pipeline.rig.capacity; the same verdict as eq. 1.11 having no solution, as
  pipeline.control.metrics.infeasible_reference), evaluated every ``stride`` samples.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.motion.trajectory import Trajectory
from pipeline.rig.capacity import capacity_margin
from pipeline.rig.dynamics import PlatformModel
from pipeline.rig.geometry import Rig
from pipeline.rig.rotation import rotation_rpy
from pipeline.rig.workspace import check_poses


@dataclass(frozen=True)
class CaseShares:
    """Per case (%, rounded to 1e-3): feasible (floor included), and feasible within the tension limits."""

    feasible_pct: list[float]
    feasible_wrench_pct: list[float]

    @property
    def worst(self) -> float:
        return min(self.feasible_pct)

    @property
    def worst_wrench(self) -> float:
        return min(self.feasible_wrench_pct)


def _pct(mask: np.ndarray) -> float:
    return round(100.0 * float(np.mean(mask)), 3) if mask.size else 0.0


def workspace_shares(rig: Rig, positions: np.ndarray, cases_rpy_deg: list[list[float]],
                     frame_section: float | None) -> CaseShares:
    """Feasible % per case on ``positions`` (module docstring), and the same within rig.tension_min/max."""
    feasible, wrench = [], []
    for case in cases_rpy_deg:
        R = rotation_rpy(np.deg2rad(np.asarray(case, dtype=float)))[0]
        v = check_poses(rig, positions, R, frame_section=frame_section, floor=True)
        feasible.append(_pct(v["feasible"]))
        wrench.append(_pct(v["feasible"] & v["wrench"]))
    return CaseShares(feasible, wrench)


def scaled_rotations(traj: Trajectory, factor: float) -> Trajectory:
    """The motion with roll, pitch and yaw (and their rates) times ``factor``: for the periodic motion of
    Table 4.1 (zero-centred rotation ranges) exactly the motion with each rotation amplitude times ``factor``."""
    k = np.r_[np.ones(3), np.full(3, factor)]
    return Trajectory(traj.t, traj.pose * k, traj.vel * k, traj.acc * k, traj.name)


def reference_infeasible(rig: Rig, traj: Trajectory, tension_min: float | np.ndarray,
                         tension_max: float | np.ndarray, stride: int, mass: np.ndarray | None = None,
                         landed: tuple[Rig, float] | None = None) -> np.ndarray:
    """(n,) bool on the samples 0, stride, 2 stride, ...: the reference wrench about the rig's home pose
    (q = home + traj.pose) is outside the available-wrench set of limits [tension_min, tension_max]. ``mass``
    (per sample of traj, e.g. pipeline.control.simulate.plant_mass with a landed drone), default rig.mass;
    ``landed`` = (the rig carrying the drone, pipeline.rig.parts.loaded; landing time): that rig's mass, CoM and
    inertia from the landing on."""
    sel = np.arange(0, len(traj.t), stride)
    if landed is not None:
        after = traj.t[sel] >= landed[1] - 1e-12
        out = np.empty(len(sel), dtype=bool)
        for r, mask in ((rig, ~after), (landed[0], after)):
            if mask.any():
                out[mask] = _infeasible(r, traj, sel[mask], tension_min, tension_max, None)
        return out
    return _infeasible(rig, traj, sel, tension_min, tension_max, mass)


def _infeasible(rig: Rig, traj: Trajectory, sel: np.ndarray, tension_min: float | np.ndarray,
                tension_max: float | np.ndarray, mass: np.ndarray | None) -> np.ndarray:
    model = PlatformModel(rig)
    q = traj.pose[sel] + np.r_[rig.home, rig.home_rpy]
    n = len(sel)
    m = np.full(n, rig.mass) if mass is None else np.asarray(mass, dtype=float)[sel]
    J = np.asarray(model.structure.map(n)(q.T)).reshape(6, n, rig.m).transpose(1, 0, 2)
    W = np.asarray(model.inverse_dynamics.map(n)(q.T, traj.vel[sel].T, traj.acc[sel].T, m[None])).T
    lo = np.broadcast_to(np.asarray(tension_min, dtype=float), (rig.m,))
    hi = np.broadcast_to(np.asarray(tension_max, dtype=float), (rig.m,))
    return ~capacity_margin(J, W, lo, hi).feasible
