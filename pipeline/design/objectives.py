"""Objectives of a candidate rig, computed with the pipeline's own physics.

* Workspace (seed Ch. 3): per rotation case the feasible share of the grid (pipeline.rig.workspace.check_poses
  with ``floor=True``: statics, cable-cable, cable-platform, frame members, and the floor -- a platform-box
  corner below z = floor_z, min_k (p + R b_k)_z < floor_z, is infeasible) and, with a landed drone, no cable
  through the drone's volume (:func:`drone_box`, :func:`cable_box_contact`: a landed drone is not an obstacle
  of check_poses). Worst case = min over cases.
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
from pipeline.rig.interference import TRIM_M, segment_box_contact
from pipeline.rig.parts import Drone
from pipeline.rig.rotation import rotation_rpy
from pipeline.rig.workspace import check_poses


@dataclass(frozen=True)
class CaseShares:
    """Per case (%, rounded to 1e-3): feasible (floor and drone included), feasible within the tension limits, and
    feasible without the drone's volume (= feasible_pct when no drone is carried)."""

    feasible_pct: list[float]
    feasible_wrench_pct: list[float]
    ignoring_drone_pct: list[float]

    @property
    def worst(self) -> float:
        return min(self.feasible_pct)

    @property
    def worst_wrench(self) -> float:
        return min(self.feasible_wrench_pct)


def _pct(mask: np.ndarray) -> float:
    return round(100.0 * float(np.mean(mask)), 3) if mask.size else 0.0


def drone_box(drone: Drone, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Corners (lo, hi) of the body-frame box a landed drone occupies on a platform box of half extents ``half``:
    over its feet in x-y (``landing.drone.feet_m``, about the deck centre), from the deck's top face z = h/2 up to
    h/2 + 2 ``com_height_m`` (ASSUMED: its CoM at mid-height; rotors reaching past the feet are not modelled)."""
    feet = np.asarray(drone.feet_m, dtype=float)
    return (np.r_[feet.min(axis=0), half[2]], np.r_[feet.max(axis=0), half[2] + 2.0 * drone.com_height_m])


def cable_box_contact(rig: Rig, p: np.ndarray, R: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(N, m) bool: cable i's centreline without its first and last TRIM_M (as pipeline.rig.interference's
    frame test) meets the closed box [lo, hi] carried by the platform (body frame). In the body frame the cable
    runs from b_i to Rᵀ(a_i − p); slab test (interference.segment_box_contact). p (N,3), R (3,3) or (N,3,3)."""
    p = np.asarray(p, dtype=float).reshape(-1, 3)
    world = rig.pulleys[None] - p[:, None, :]
    a = world @ R if np.ndim(R) == 2 else np.einsum("nji,nkj->nki", R, world)     # Rᵀ (a_i − p)
    ell = a - rig.attachments[None]
    u = ell / np.linalg.norm(ell, axis=-1, keepdims=True)
    return segment_box_contact(rig.attachments[None] + TRIM_M * u, a - TRIM_M * u, lo[None], hi[None])


def workspace_shares(rig: Rig, positions: np.ndarray, cases_rpy_deg: list[list[float]],
                     frame_section: float | None, carried: tuple[np.ndarray, np.ndarray] | None = None) -> CaseShares:
    """Feasible % per case on ``positions`` (module docstring), the same within rig.tension_min/max, and without
    the drone; ``carried``: the landed drone's body-frame box (:func:`drone_box`), no cable may meet it."""
    feasible, wrench, ignoring = [], [], []
    for case in cases_rpy_deg:
        R = rotation_rpy(np.deg2rad(np.asarray(case, dtype=float)))[0]
        v = check_poses(rig, positions, R, frame_section=frame_section, floor=True)
        ok = v["feasible"].copy()
        ignoring.append(_pct(ok))
        if carried is not None:
            todo = np.flatnonzero(ok)
            ok[todo] = ~cable_box_contact(rig, positions[todo], R, *carried).any(axis=1)
        feasible.append(_pct(ok))
        wrench.append(_pct(ok & v["wrench"]))
    return CaseShares(feasible, wrench, ignoring)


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
