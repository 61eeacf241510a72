"""Kalman fusion of load-cell and encoder-derived tension (seed §4.3, §8.1), with filterpy.

State per cable x = [τ, τ̇, b]: the tension, its rate and the bias b of the encoder-derived tension
(homing error of the cable length times the stiffness, plus the stiffness error). Constant-rate model

    τ_{k+1} = τ_k + Δt τ̇_k,   τ̇_{k+1} = τ̇_k + w_a,   b_{k+1} = b_k + w_b,

w_a white with the tension acceleration the motor model can produce for a typical command change
(σ_a = k r T_s ΔV / (J V_s), :func:`motor_accel_std`), w_b a random walk. Measurements:

    encoder  z_e = τ + b + v_e                  (every tick),
    load cell z_l = τ(t − d) + v_l ≈ τ − d τ̇ + v_l   (on arrival, d the radio latency).

Gaps: a NaN or missing measurement is simply not used; the filter coasts on prediction and the step's
NIS has fewer degrees of freedom (zero when both are missing). The NIS of a step is the sum of the
sequential scalar updates' NIS, equal to the joint NIS for independent measurement noise.

``PerCableKalman`` runs one 3-state filter per cable (as arrays over the cables: the eight filterpy filters it
replaced took 0.9 s of an 11 s twin run); ``JointKalman`` one
3m-state filter whose encoder measurement noise is the full m×m covariance of the encoder-derived
tensions (the elastic-equilibrium solve correlates them, :func:`encoder_tension_covariance`).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from filterpy.common import Q_discrete_white_noise
from scipy.stats import chi2

from pipeline.sensing.fk_estimate import ElasticFk
from pipeline.sensing.motor import GearMotor


@dataclass(frozen=True)
class KalmanParams:
    """Filter tuning (SI). Arrays are per cable (m,)."""

    dt: float
    accel_std: np.ndarray        # σ_a, N/s²
    offset_walk: float           # σ_b growth, N/√s
    encoder_std: np.ndarray      # σ_e, N
    loadcell_std: np.ndarray     # σ_l, N
    latency_s: float
    initial_std: tuple[float, float, float] = (1.0, 1.0, 1.0)   # τ (N), τ̇ (N/s), b (N)

    def __post_init__(self) -> None:
        if not self.dt > 0:
            raise ValueError(f"KalmanParams.dt: must be > 0, got {self.dt}")
        m = np.size(self.accel_std)
        for name in ("accel_std", "encoder_std", "loadcell_std"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (m,) or not np.all(np.isfinite(v)) or np.any(v <= 0):
                raise ValueError(f"KalmanParams.{name}: need {m} finite values > 0 (one per cable), got {v}")
        if not (self.offset_walk > 0 and self.latency_s >= 0):
            raise ValueError(f"KalmanParams: offset_walk must be > 0 and latency_s >= 0, got "
                             f"{self.offset_walk}, {self.latency_s}")


def motor_accel_std(motor: GearMotor, k: np.ndarray, volts: float) -> np.ndarray:
    """σ_a = k r (T_s/V_s) ΔV / J: the tension acceleration a command change ΔV = ``volts`` produces."""
    return np.asarray(k, dtype=float) * motor.roller_radius * motor.torque_per_volt * volts / motor.inertia


def encoder_tension_covariance(fk: ElasticFk, pose: np.ndarray, k: np.ndarray, length_var: np.ndarray) -> np.ndarray:
    """Covariance (m,m) of τ_e from independent length errors of variance ``length_var`` (m,) (m²).

    Linearising the elastic-equilibrium solve: τ_e − τ = −K Π n, Π = I − A (J K A)⁻¹ J K, A = ∂L/∂q.
    """
    G = np.asarray(k, dtype=float)[:, None] * fk.projector(pose, k)
    return G @ np.diag(length_var) @ G.T


def nis_bounds(dof: np.ndarray, level: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """Two-sided chi-square bounds of the NIS for ``dof`` degrees of freedom (NaN where dof = 0)."""
    dof = np.asarray(dof, dtype=float)
    safe = np.where(dof > 0, dof, 1.0)
    lo = chi2.ppf((1.0 - level) / 2.0, safe)
    hi = chi2.ppf(1.0 - (1.0 - level) / 2.0, safe)
    return np.where(dof > 0, lo, np.nan), np.where(dof > 0, hi, np.nan)


def _transition(dt: float) -> np.ndarray:
    return np.array([[1.0, dt, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])


def _process_noise(dt: float, accel_std: float, offset_walk: float) -> np.ndarray:
    Q = np.zeros((3, 3))
    Q[:2, :2] = Q_discrete_white_noise(2, dt, accel_std**2)
    Q[2, 2] = offset_walk**2 * dt
    return Q


def joseph_update(x: np.ndarray, P: np.ndarray, y: np.ndarray, H: np.ndarray, R: np.ndarray,
                  S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x + K y and the Joseph form (I − K H) P (I − K H)ᵀ + K R Kᵀ with K = P Hᵀ S⁻¹ (filterpy's update, without its
    log-likelihood); every argument may carry leading batch axes (x (..., n), y (..., k), matrices (..., ·, ·))."""
    K = P @ np.swapaxes(H, -1, -2) @ np.linalg.inv(S)
    I_KH = np.eye(x.shape[-1]) - K @ H
    return x + (K @ y[..., None])[..., 0], I_KH @ P @ np.swapaxes(I_KH, -1, -2) + K @ R @ np.swapaxes(K, -1, -2)


class PerCableKalman:
    """One independent filter per cable over [τ, τ̇, b] (see module docstring), the m filters as arrays:
    x (m, 3), P (m, 3, 3); the same predict and Joseph-form update as filterpy's KalmanFilter, per cable."""

    def __init__(self, params: KalmanParams, tau0: np.ndarray, offset0: np.ndarray | None = None) -> None:
        self.params = params
        self.h_enc = np.array([1.0, 0.0, 1.0])
        self.h_lc = np.array([1.0, -params.latency_s, 0.0])
        m = len(tau0)
        offset0 = np.zeros(m) if offset0 is None else np.asarray(offset0, dtype=float)
        self.x = np.column_stack([np.asarray(tau0, dtype=float), np.zeros(m), offset0])
        self.P = np.tile(np.diag(np.square(params.initial_std)), (m, 1, 1))
        self.F = _transition(params.dt)
        self.Q = np.stack([_process_noise(params.dt, float(a), params.offset_walk) for a in params.accel_std])
        self.innovation = np.full(m, np.nan)     # the last step's normalised load-cell innovation y/√S (NaN: none)

    @classmethod
    def concat(cls, filters: list[PerCableKalman]) -> PerCableKalman:
        """One filter over the channels of ``filters`` (e.g. the cables of several twin runs), in their order: the
        same arithmetic per channel. They must share dt and the latency."""
        first = filters[0].params
        if any(f.params.dt != first.dt or f.params.latency_s != first.latency_s for f in filters):
            raise ValueError("PerCableKalman.concat: every filter needs the same dt and latency_s")
        out = cls.__new__(cls)
        out.params = replace(first, accel_std=np.concatenate([f.params.accel_std for f in filters]),
                             encoder_std=np.concatenate([f.params.encoder_std for f in filters]),
                             loadcell_std=np.concatenate([f.params.loadcell_std for f in filters]))
        out.h_enc, out.h_lc, out.F = filters[0].h_enc, filters[0].h_lc, filters[0].F
        for name in ("x", "P", "Q", "innovation"):
            setattr(out, name, np.concatenate([getattr(f, name) for f in filters]))
        return out

    @property
    def tension(self) -> np.ndarray:
        return self.x[:, 0].copy()

    @property
    def offset(self) -> np.ndarray:
        return self.x[:, 2].copy()

    @property
    def tension_std(self) -> np.ndarray:
        return np.sqrt(self.P[:, 0, 0])

    def _update(self, z: np.ndarray, h: np.ndarray, std: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Scalar update of every cable with a finite z; returns (NIS (m,), used (m,), y/√S (m,), NaN where unused)."""
        ok = np.isfinite(z)
        R = np.square(np.asarray(std, dtype=float))
        y = np.where(ok, z - self.x @ h, 0.0)
        PH = self.P @ h                                            # (m, 3)
        S = PH @ h + R
        K = PH / S[:, None]
        I_KH = np.eye(3)[None] - K[:, :, None] * h[None, None, :]
        P = I_KH @ self.P @ np.transpose(I_KH, (0, 2, 1)) + R[:, None, None] * K[:, :, None] * K[:, None, :]
        self.x = np.where(ok[:, None], self.x + K * y[:, None], self.x)
        self.P = np.where(ok[:, None, None], P, self.P)
        return np.where(ok, y * y / S, 0.0), ok, np.where(ok, y / np.sqrt(S), np.nan)

    def step(self, z_enc: np.ndarray | None, z_lc: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Predict one tick, then fold in the finite measurements; returns (τ̂ (m,), NIS (m,), dof (m,))."""
        m = len(self.x)
        p = self.params
        self.x = self.x @ self.F.T
        self.P = self.F @ self.P @ self.F.T + self.Q
        nis, dof = np.zeros(m), np.zeros(m, dtype=int)
        self.innovation = np.full(m, np.nan)
        for z, h, std in ((z_enc, self.h_enc, p.encoder_std), (z_lc, self.h_lc, p.loadcell_std)):
            if z is None:
                continue
            n, ok, nu = self._update(np.asarray(z, dtype=float), h, std)
            nis, dof = nis + n, dof + ok
            if h is self.h_lc:
                self.innovation = nu
        return self.tension, np.where(dof > 0, nis, np.nan), dof


class JointKalman:
    """One 3m-state filter over all m cables, x = [τ (m), τ̇ (m), δ (m)], δ the cable-length errors (m).

    The elastic-equilibrium solve maps a length error δ into the encoder tensions as G(q) δ with
    G = −K Π(q) (fk_estimate.ElasticFk.projector): the bias is confined to null(J) and known in shape, so
    the encoder is trusted fully in the 6 directions that carry the wrench and the load cells only have
    to pin the m − 6 internal-force directions. Encoder noise: the full covariance ``encoder_cov`` (m,m);
    δ is a random walk of σ = ``length_walk`` (m/√s), starting at ``length_std`` (m).

    :meth:`concat` stacks the filters of several runs (x (R, 3m), P (R, 3m, 3m)); :meth:`step` then takes (R, m)
    measurements (NaN rows: none) and the arithmetic per run is the one of a single filter.
    """

    def __init__(self, params: KalmanParams, tau0: np.ndarray, encoder_cov: np.ndarray, bias_map: np.ndarray,
                 offset0: np.ndarray, length_std: float, length_walk: float) -> None:
        self.params = params
        dt = params.dt
        self.m = m = len(tau0)
        eye, Z = np.eye(m), np.zeros((m, m))
        self.F = np.block([[eye, dt * eye, Z], [Z, eye, Z], [Z, Z, eye]])
        qa = np.square(params.accel_std)
        Q = np.zeros((3 * m, 3 * m))
        Q[:m, :m] = np.diag(qa * dt**4 / 4)
        Q[:m, m:2 * m] = Q[m:2 * m, :m] = np.diag(qa * dt**3 / 2)
        Q[m:2 * m, m:2 * m] = np.diag(qa * dt**2)
        Q[2 * m:, 2 * m:] = length_walk**2 * dt * eye
        self.H_lc = np.hstack([eye, -params.latency_s * eye, Z])
        G = np.asarray(bias_map, dtype=float)
        delta0 = np.linalg.lstsq(G, np.asarray(offset0, dtype=float), rcond=1e-9)[0]
        s_tau, s_rate, _ = params.initial_std
        P = np.diag(np.r_[np.full(m, s_tau**2), np.full(m, s_rate**2), np.full(m, length_std**2)])
        self.single = True
        self.x, self.P, self.Q = np.r_[tau0, np.zeros(m), delta0][None], P[None], Q[None]
        self.R_enc, self.G = np.asarray(encoder_cov, dtype=float)[None], G[None]
        self.R_lc = np.diag(np.square(params.loadcell_std))[None]
        self._innovation = np.full((1, m), np.nan)  # the last step's whitened load-cell innovation (NaN: none)

    @classmethod
    def concat(cls, filters: list[JointKalman]) -> JointKalman:
        """The filters of several runs as one batch (shared dt and latency), in their order."""
        first = filters[0]
        if any(f.params.dt != first.params.dt or f.params.latency_s != first.params.latency_s for f in filters):
            raise ValueError("JointKalman.concat: every filter needs the same dt and latency_s")
        out = cls.__new__(cls)
        out.params, out.m, out.F, out.H_lc, out.single = first.params, first.m, first.F, first.H_lc, False
        for name in ("x", "P", "Q", "R_enc", "G", "R_lc", "_innovation"):
            setattr(out, name, np.concatenate([getattr(f, name) for f in filters]))
        return out

    def _out(self, v: np.ndarray) -> np.ndarray:
        return v[0].copy() if self.single else v.copy()

    @property
    def tension(self) -> np.ndarray:
        return self._out(self.x[:, :self.m])

    @property
    def offset(self) -> np.ndarray:
        """Current encoder-tension bias G δ (N)."""
        return self._out((self.G @ self.x[:, 2 * self.m:, None])[..., 0])

    @property
    def tension_std(self) -> np.ndarray:
        return self._out(np.sqrt(np.diagonal(self.P, axis1=1, axis2=2)[:, :self.m]))

    @property
    def tension_cov(self) -> np.ndarray:
        """Covariance of τ̂ (m, m), or (R, m, m) for a batch."""
        return self._out(self.P[:, :self.m, :self.m])

    @property
    def innovation(self) -> np.ndarray:
        return self._out(self._innovation)

    def _update(self, z: np.ndarray, H: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Update every run on the finite entries of its z (R, k) with H (R, k, 3m), noise R (R, k, k); returns per
        run (NIS, dof, the whitened innovation L⁻¹ y with S = L Lᵀ, NaN where unused). The runs whose entries are all
        finite are updated as one stack, each partly finite one alone on its finite entries."""
        ok = np.isfinite(z)
        nis, dof, white = np.zeros(len(z)), ok.sum(axis=1), np.full(z.shape, np.nan)
        full = ok.all(axis=1)
        for rows in [np.flatnonzero(full)] + [np.array([r]) for r in np.flatnonzero(ok.any(axis=1) & ~full)]:
            if not rows.size:
                continue
            sel = ok[rows[0]]
            Hk, Rk = H[rows][:, sel], R[rows][:, sel][:, :, sel]
            x, P = self.x[rows], self.P[rows]
            y = z[rows][:, sel] - (Hk @ x[..., None])[..., 0]
            S = Hk @ P @ np.swapaxes(Hk, -1, -2) + Rk
            self.x[rows], self.P[rows] = joseph_update(x, P, y, Hk, Rk, S)
            white[np.ix_(rows, np.flatnonzero(sel))] = np.linalg.solve(np.linalg.cholesky(S), y[..., None])[..., 0]
            nis[rows] = (y[:, None, :] @ np.linalg.solve(S, y[..., None]))[:, 0, 0]
        return nis, dof, white

    def step(self, z_enc: np.ndarray | None, z_lc: np.ndarray | None,
             bias_map: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | float, np.ndarray | int]:
        """Predict one tick, then fold in the finite measurements (``bias_map`` G at the current pose); returns
        (τ̂ (m,), NIS, dof), for a batch (R, m), (R,), (R,) (NIS NaN where no measurement was used)."""
        B, m = len(self.x), self.m
        if bias_map is not None:
            self.G = np.asarray(bias_map, dtype=float).reshape(B, m, m)
        self.x = (self.F @ self.x[..., None])[..., 0]
        self.P = self.F @ self.P @ self.F.T + self.Q
        nis, dof = np.zeros(B), np.zeros(B, dtype=int)
        self._innovation = np.full((B, m), np.nan)
        if z_enc is not None:
            H_enc = np.concatenate([np.broadcast_to(np.eye(m), (B, m, m)), np.zeros((B, m, m)), self.G], axis=2)
            n, d, _ = self._update(np.asarray(z_enc, dtype=float).reshape(B, m), H_enc, self.R_enc)
            nis, dof = nis + n, dof + d
        if z_lc is not None:
            n, d, self._innovation = self._update(np.asarray(z_lc, dtype=float).reshape(B, m),
                                                  np.broadcast_to(self.H_lc, (B, m, 3 * m)), self.R_lc)
            nis, dof = nis + n, dof + d
        nis = np.where(dof > 0, nis, np.nan)
        if self.single:
            return self.tension, float(nis[0]), int(dof[0])
        return self.tension, nis, dof
