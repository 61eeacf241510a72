"""Scores of a twin run: estimator and tracking RMSE (seed §4.2.4), platform-state RMSE, gaps, filter consistency
(averaged NIS and NEES with χ² bounds, innovation whiteness).

RMSE over every tick and every cable of a group; NRMSE = RMSE / (max − min of the reference), the seed's
normaliser (Table 4.2, §4.2.4). Tension tracking compares the true cable tension with the desired tension
in force at that tick; the seed's own number compares the *measured* tension, which ``measured_tracking``
reproduces on the load-cell samples that arrived.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from scipy.stats import chi2, norm

from pipeline.motion.trajectory import DOFS
from pipeline.sensing.twin import TwinResult

STATE_KEYS = ("surge_m", "sway_m", "heave_m", "roll_deg", "pitch_deg", "yaw_deg")
HARDWARE_KEYS = ("tension_lower_n", "tension_upper_n", *STATE_KEYS)
"""The seed's eight hardware numbers (§4.2.4, Fig. 4.13/4.15): measured tension RMSE per group, pose RMSE per DOF."""


def rmse(a: np.ndarray, b: np.ndarray) -> float:
    """√mean((a − b)²) over every finite pair; NaN if there is none."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    d = d[np.isfinite(d)]
    return float(np.sqrt(np.mean(d**2))) if d.size else float("nan")


def group_scores(value: np.ndarray, reference: np.ndarray, upper: np.ndarray) -> dict[str, dict[str, float]]:
    """{"rmse_n": {lower, upper}, "nrmse_pct": {lower, upper}} of value vs reference (K,8)."""
    out: dict[str, dict[str, float]] = {"rmse_n": {}, "nrmse_pct": {}}
    for name, cols in (("lower", ~upper), ("upper", upper)):
        r = rmse(value[:, cols], reference[:, cols])
        span = float(np.nanmax(reference[:, cols]) - np.nanmin(reference[:, cols]))
        out["rmse_n"][name] = r
        out["nrmse_pct"][name] = 100.0 * r / span if span > 0 else float("nan")
    return out


M_DEG = np.r_[1.0, 1.0, 1.0, np.degrees(np.ones(3))]
"""Per pose DOF, the factor from m and rad to the reported m and degrees."""


def pose_offset(pose: np.ndarray, base: np.ndarray) -> np.ndarray:
    """pose − base (..., 6) with the angle differences wrapped to ±π."""
    d = pose - base
    d[..., 3:] = np.angle(np.exp(1j * d[..., 3:]))
    return d


def measured_tracking(res: TwinResult, upper: np.ndarray) -> dict[str, dict[str, float]]:
    """Load-cell samples (at their sample time) against the desired tension then in force."""
    got = np.isfinite(res.arrival_t)
    idx = np.clip(np.searchsorted(res.t, res.sample_t[got] - 1e-9), 0, len(res.t) - 1)
    return group_scores(res.samples[got], res.desired[idx], upper)


def state_scores(res: TwinResult) -> dict[str, dict[str, float]]:
    """{"rmse": {surge_m … yaw_deg}, "nrmse_pct": {…}} of the true platform pose against the reference."""
    err = pose_offset(res.pose, res.pose_ref)
    span = np.ptp(res.pose_ref, axis=0)
    r = np.sqrt(np.mean(err**2, axis=0))
    return {"rmse": {k: float(v * s) for k, v, s in zip(STATE_KEYS, r, M_DEG, strict=True)},
            "nrmse_pct": {dof: float(100 * v / w) if w > 0 else float("nan")
                          for dof, v, w in zip(DOFS, r, span, strict=True)}}


def hardware_scores(samples: np.ndarray, desired_at_samples: np.ndarray, pose: np.ndarray, pose_ref: np.ndarray,
                    upper: np.ndarray) -> np.ndarray:
    """The eight numbers of :data:`HARDWARE_KEYS` per run, (R, 8): RMSE of the arrived load-cell samples (R, S, m)
    against the desired tension then in force (R, S, m), per cable group; RMSE of the pose (R, K, 6) against the
    reference (K, 6), angles wrapped to ±π, in m and degrees (the seed's evaluation, §4.2.4)."""
    d = samples - desired_at_samples
    ok = np.isfinite(d)
    d0 = np.where(ok, d, 0.0)
    groups = [np.sqrt(np.sum(d0[..., cols] ** 2, axis=(1, 2)) / np.sum(ok[..., cols], axis=(1, 2)))
              for cols in (~upper, upper)]
    err = pose_offset(pose, pose_ref[None])
    state = np.sqrt(np.mean(err**2, axis=1)) * M_DEG
    return np.column_stack([*groups, state])


def hardware_spans(samples: np.ndarray, desired_at_samples: np.ndarray, pose_ref: np.ndarray,
                   upper: np.ndarray) -> np.ndarray:
    """The NRMSE denominators of :func:`hardware_scores`' eight numbers per run, (R, 8), in their units: max − min of
    the desired tension in force at the arrived samples per cable group (as :func:`measured_tracking`), and of the
    reference (K, 6) per DOF (m, degrees) — the seed's normaliser, the range of the desired trajectory."""
    want = np.where(np.isfinite(samples), desired_at_samples, np.nan)
    groups = [np.nanmax(want[..., cols], axis=(1, 2)) - np.nanmin(want[..., cols], axis=(1, 2))
              for cols in (~upper, upper)]
    pose = np.ptp(pose_ref, axis=0) * M_DEG
    return np.column_stack([*groups, np.tile(pose, (samples.shape[0], 1))])


def motion_rms(pose: np.ndarray, home: np.ndarray) -> np.ndarray:
    """RMS of the poses (..., K, 6) about ``home`` (6,) over the ticks, (..., 6) in m and rad (angles wrapped)."""
    return np.sqrt(np.mean(pose_offset(pose, home) ** 2, axis=-2))


def still_nrmse_pct(pose_ref: np.ndarray, home: np.ndarray) -> np.ndarray:
    """The NRMSE (%) per DOF of a platform that stays at ``home`` under the reference (K, 6): its RMS about home over
    its range. A pure sine of amplitude A about home gives (A/√2)/(2A) = 1/(2√2) = 35.4 %, whatever A."""
    span = np.ptp(pose_ref, axis=0)
    return np.where(span > 0, 100.0 * motion_rms(pose_ref, home) / np.where(span > 0, span, 1.0), np.nan)


def fk_pose_scores(res: TwinResult) -> dict[str, float]:
    """RMSE of the encoder (FK + elastic) pose estimate against the true pose, mm and degrees."""
    err = res.pose_fk - res.pose
    r = np.sqrt(np.mean(err**2, axis=0))
    keys = ("surge_mm", "sway_mm", "heave_mm", "roll_deg", "pitch_deg", "yaw_deg")
    scale = np.r_[1e3, 1e3, 1e3, np.degrees(1.0), np.degrees(1.0), np.degrees(1.0)]
    return {k: float(v * s) for k, v, s in zip(keys, r, scale, strict=True)}


def gaps(res: TwinResult) -> dict[str, float | int]:
    """Load-cell samples that never arrived or arrived NaN: counts per cable, runs, longest gap (s)."""
    missing = ~np.isfinite(res.samples)                       # (S,8): lost packets are NaN rows too
    lost = ~np.isfinite(res.arrival_t)
    period = float(np.median(np.diff(res.sample_t))) if len(res.sample_t) > 1 else 0.0
    runs, longest = 0, 0
    for col in missing.T:
        edges = np.diff(np.r_[0, col.astype(int), 0])
        starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        runs += len(starts)
        longest = max(longest, int(np.max(ends - starts)) if len(starts) else 0)
    return {"samples": int(missing.shape[0]), "packets_lost": int(lost.sum()),
            "nan_values": int((missing & ~lost[:, None]).sum()), "missing_values": int(missing.sum()),
            "missing_per_cable": missing.sum(axis=0).astype(int).tolist(), "gap_runs": runs,
            "longest_gap_s": longest * period, "encoder_ticks_lost": int((~res.encoder_ok).sum())}


def averaged_nis(nis: np.ndarray, dof: np.ndarray, level: float = 0.95) -> dict[str, Any]:
    """Time- (and run-) averaged NIS per degree of freedom, Σ NIS / Σ dof over the steps with a measurement, and
    its two-sided ``level`` bounds χ²_{Σdof}(α/2, 1 − α/2) / Σ dof (Bar-Shalom, Li & Kirubarajan 2001, §5.4.2:
    exact for a consistent filter whose innovations are white; whiteness is tested apart)."""
    nis, dof = np.asarray(nis, dtype=float).ravel(), np.asarray(dof).ravel()
    used = dof > 0
    n = int(dof[used].sum())
    lo, hi = chi2.ppf([(1 - level) / 2, 1 - (1 - level) / 2], max(n, 1)) / max(n, 1)
    value = float(nis[used].sum() / n) if n else float("nan")
    return {"value": value, "bounds": [float(lo), float(hi)], "dof": n, "steps": int(used.sum()),
            "coasting_steps": int((~used).sum()), "passed": bool(n and lo <= value <= hi)}


def averaged_nees(error: np.ndarray, cov: np.ndarray, level: float = 0.95) -> dict[str, Any]:
    """Averaged NEES per dof of the tension estimate against the truth: Σ_k eₖᵀ Pₖ⁻¹ eₖ / Σ dof over ticks k, e (K, m)
    the error, P (K, m, m) the filter's tension covariance; bounds as :func:`averaged_nis`."""
    e, P = np.asarray(error, dtype=float), np.asarray(cov, dtype=float)
    nees = np.einsum("ki,ki->k", e, np.linalg.solve(P, e[..., None])[..., 0])
    n = e.size
    lo, hi = chi2.ppf([(1 - level) / 2, 1 - (1 - level) / 2], n) / n
    value = float(nees.sum() / n)
    return {"value": value, "bounds": [float(lo), float(hi)], "dof": n, "passed": bool(lo <= value <= hi)}


def whiteness(sequences: list[np.ndarray], lags: int = 10) -> dict[str, Any]:
    """Normalised autocorrelation of innovation sequences, ρ_j = Σ νₜ νₜ₊ⱼ / √(Σ νₜ² Σ νₜ₊ⱼ²) for j = 1..lags, each
    sequence's NaNs (no update) dropped, ρ averaged over the sequences weighted by their length. For a white sequence
    of N_tot samples in all each ρ_j ~ N(0, 1/N_tot): ``bound`` ±1.96/√N_tot is each lag's 95 % band (a white
    sequence leaves it at one of 10 lags 40 % of the time), so ``passed`` asks max |ρ_j| <= ``family_bound``
    z(1 − 0.025/lags)/√N_tot, the Bonferroni band that all ``lags`` lags of white noise keep with >= 95 %."""
    rho, weight = np.zeros(lags), 0
    for seq in sequences:
        v = np.asarray(seq, dtype=float)
        v = v[np.isfinite(v)]
        if len(v) <= lags:
            continue
        r = [np.sum(v[:-j] * v[j:]) / np.sqrt(np.sum(v[:-j] ** 2) * np.sum(v[j:] ** 2)) for j in range(1, lags + 1)]
        rho += len(v) * np.asarray(r)
        weight += len(v)
    rho = rho / weight if weight else np.full(lags, np.nan)
    bound = 1.96 / np.sqrt(weight) if weight else float("nan")
    family = norm.ppf(1 - 0.025 / lags) / np.sqrt(weight) if weight else float("nan")
    worst = float(np.max(np.abs(rho)))
    return {"rho": rho.tolist(), "max": worst, "bound": float(bound), "family_bound": float(family),
            "samples": int(weight), "passed": bool(weight and worst <= family)}
