"""Scores of a closed-loop run: tracking RMSE / NRMSE (Table 4.2), tensions, QP record, CLF check, landing.

NRMSE as the seed (§4.1.2): RMSE over (max − min) of the desired signal. Errors are plant pose − desired pose
on the plant grid (angles wrapped), over the whole run.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.control.base import TensionController, pose_error
from pipeline.control.plant import PlatformModel
from pipeline.control.simulate import Landing, Reference, SimResult
from pipeline.motion.names import RANGE_KEYS as DOF_KEYS
from pipeline.rig.statics import min_std_tensions

TENSION_TOL = 1e-6
DELTA_TOL = 1e-9


def _dof_dict(values: np.ndarray) -> dict[str, float]:
    """Per-DOF values with the rotations converted to degrees."""
    out = np.array(values, dtype=float)
    out[3:] = np.rad2deg(out[3:])
    return {k: float(v) for k, v in zip(DOF_KEYS, out, strict=True)}


def ranges(t: np.ndarray, mask: np.ndarray, gap: float) -> list[list[float]]:
    """[start, end] time ranges where ``mask`` holds; samples closer than ``gap`` join one range."""
    out: list[list[float]] = []
    for ti in t[np.asarray(mask, dtype=bool)]:
        if out and ti - out[-1][1] <= gap + 1e-12:
            out[-1][1] = float(ti)
        else:
            out.append([float(ti), float(ti)])
    return out


def tracking_error(sim: SimResult, ref: Reference) -> np.ndarray:
    """Pose error (N,6) of the plant against the reference on the plant grid."""
    return pose_error(sim.x[:, :6], ref.pose[:len(sim.t)])


def tracking(err: np.ndarray, ref: Reference, mask: np.ndarray | None = None) -> dict[str, dict[str, float]]:
    """RMSE and NRMSE (%) per DOF over the samples in ``mask`` (all by default)."""
    m = np.ones(len(err), dtype=bool) if mask is None else mask
    rmse = np.sqrt(np.mean(err[m] ** 2, axis=0))
    ptp = np.ptp(ref.pose, axis=0)
    nrmse = np.where(ptp > 0, 100.0 * rmse / np.where(ptp > 0, ptp, 1.0), 0.0)
    return {"rmse": _dof_dict(rmse), "nrmse_pct": {k: float(v) for k, v in zip(DOF_KEYS, nrmse, strict=True)}}


def tensions(sim: SimResult, groups: dict[str, np.ndarray], lo: np.ndarray, hi: np.ndarray) -> dict[str, object]:
    """Tension range of each cable group (name -> (m,) bool) and the count of samples outside the per-cable
    limits [lo, hi] (±1e-6 N)."""
    viol = (sim.tau < lo - TENSION_TOL) | (sim.tau > hi + TENSION_TOL)
    ranges = {f"{g}_{end}": float(getattr(sim.tau[:, sel], end)()) for g, sel in sorted(groups.items())
              for end in ("min", "max")}
    return {"tension_n": ranges, "tension_violations": int(viol.sum())}


def chatter(sim: SimResult, rate_hz: float) -> dict[str, object]:
    """Tension total variation Σ_k Σ_i |τ_i(k+1) − τ_i(k)| (N), the largest step between control periods (N), and
    the count of solves longer than the control period 1/rate_hz."""
    steps = np.abs(np.diff(sim.tau, axis=0))
    return {"tension_tv_n": float(steps.sum()), "tension_step_max_n": float(steps.max()) if steps.size else 0.0,
            "late_solves": int(np.sum(sim.solve_us > 1e6 / rate_hz))}


@dataclass(frozen=True)
class ClfCheck:
    """Per control interval: plant V at both ends, interval-mean V̇ and the residual V̇ + λ V̄ − δ."""

    V0: np.ndarray
    Vdot: np.ndarray
    residual: np.ndarray
    rate: float


def clf_check(sim: SimResult, ref: Reference, controller: TensionController) -> ClfCheck:
    """The CLF condition V̇ + λ V ≤ δ on the simulated plant, per control interval [t_k, t_k+1]:
    V̇ = (V(t_k+1) − V(t_k)) / (t_k+1 − t_k), V̄ = (V(t_k) + V(t_k+1))/2, V from the plant state."""
    n = len(sim.t)
    j0 = sim.idx
    j1 = np.minimum(np.r_[sim.idx[1:], n - 1], n - 1)
    keep = j1 > j0
    j0, j1 = j0[keep], j1[keep]
    R = ref.stacked[:n]

    def V(j: np.ndarray) -> np.ndarray:
        e = np.hstack([pose_error(sim.x[j, :6], R[j, :6]), sim.x[j, 6:] - R[j, 6:12]])
        return controller.lyapunov(e, np.zeros_like(e))[0]

    V0, V1 = V(j0), V(j1)
    Vdot = (V1 - V0) / (sim.t[j1] - sim.t[j0])
    delta = np.nan_to_num(sim.delta[keep], nan=0.0)
    residual = Vdot + controller.clf_rate * 0.5 * (V0 + V1) - delta
    return ClfCheck(V0, Vdot, residual, controller.clf_rate)


def clf_summary(chk: ClfCheck, sim: SimResult, tol: float = 1e-9) -> dict[str, object]:
    """Share of control intervals meeting the condition (residual ≤ tol + 1e-6 |V̇|) and the worst residual."""
    ok = chk.residual <= tol + 1e-6 * np.abs(chk.Vdot)
    t = sim.t[sim.idx[:len(ok)]]
    return {"lambda": float(chk.rate), "intervals": int(len(ok)), "satisfied_pct": float(100.0 * ok.mean()),
            "violations": int((~ok).sum()), "max_residual": float(chk.residual.max()),
            "violation_ranges_s": ranges(t, ~ok, 2.0 * (t[1] - t[0]) if len(t) > 1 else 0.0)[:20]}


def landing_response(err: np.ndarray, t: np.ndarray, landing: Landing, window_s: float = 2.0,
                     settle: float = 0.05) -> dict[str, object]:
    """Peak error per DOF in [t_land, t_land + window] and the recovery time: the time after the landing from
    which the position-error norm stays within max(settle × its post-landing peak, its peak over the
    second before the landing)."""
    after = (t >= landing.time_s) & (t <= landing.time_s + window_s)
    before = (t >= landing.time_s - 1.0) & (t < landing.time_s)
    if not after.any():
        return {"peak_error": _dof_dict(np.zeros(6)), "recovery_time_s": 0.0}
    peak = np.max(np.abs(err[after]), axis=0)
    norm = np.linalg.norm(err[:, :3], axis=1)
    band = max(settle * norm[after].max(), norm[before].max() if before.any() else 0.0)
    ta, na = t[after], norm[after]
    outside = np.flatnonzero(na > band)
    rec = float(ta[outside[-1]] - landing.time_s) if len(outside) else 0.0
    return {"peak_error": _dof_dict(peak), "peak_position_error_m": float(norm[after].max()),
            "recovery_time_s": rec, "recovery_band_m": float(band)}


def infeasible_reference(model: PlatformModel, ref: Reference, mass: np.ndarray, stride: int = 10,
                         landed: tuple[PlatformModel, float] | None = None) -> np.ndarray:
    """Mask (N,) of reference samples whose Newton–Euler wrench is not reachable with tensions in the rig's
    limits at the desired pose (eq. 1.11 has no solution); evaluated every ``stride`` samples, held between.
    ``landed`` = (the model of the rig carrying the rigid drone, landing time): its wrench from then on."""
    rig = model.rig
    sel = np.arange(0, len(ref.t), stride)
    J = np.asarray(model.structure.map(len(sel))(ref.pose[sel].T)).reshape(6, len(sel), rig.m).transpose(1, 0, 2)
    W = np.empty((len(sel), 6))
    after = ref.t[sel] >= landed[1] - 1e-12 if landed is not None else np.zeros(len(sel), dtype=bool)
    for mdl, mask in ((model, ~after), (landed[0] if landed else model, after)):
        if mask.any():
            s = sel[mask]
            W[mask] = np.asarray(mdl.inverse_dynamics.map(len(s))(ref.pose[s].T, ref.vel[s].T, ref.acc[s].T,
                                                                  mass[s][None])).T
    bad = np.isnan(min_std_tensions(J, W, rig.tension_min, rig.tension_max)).any(axis=1)
    return np.repeat(bad, stride)[:len(ref.t)]
