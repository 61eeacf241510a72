"""Kalman fusion of load-cell and encoder-derived tension (seed §4.3, §8.1).

Per cable (``PerCableKalman``) the true tension is split into the part the encoder sees and a coloured part it
misses, τ = τ_s + d. The encoder tension is the elastic FK's quasi-static balance of the reference wrench
(fk_estimate.py): on the twin its error e = τ_e − τ is not white (measured, README "Kalman consistency"): std
0.13–0.83 N, autocorrelation 0.93–0.98 over one 10 ms tick and ≈ 0.63 over ten, and its increments are
anti-correlated with those of τ — the platform's dynamic share of the tension, which a static balance cannot hold.
State x = [τ_s, τ̇_s, b, d, τ_{k−1}, …, τ_{k−L}] (L = the radio latency in ticks):

    τ_s,k+1 = τ_s,k + Δt τ̇_s,k,   τ̇_s,k+1 = τ̇_s,k + w_a     (constant rate, white acceleration σ_a)
    b_k+1 = b_k + w_b                                         (encoder bias random walk, σ_b √Δt)
    d_k+1 = φ d_k + w_d,  φ = exp(−Δt/T_d),  Var w_d = σ_d² (1 − φ²)   (shaping filter: first-order Gauss–Markov
                                                              process of variance σ_d², autocorrelation φ^j)
    τ_{k−1} ← τ_s,k + d_k, τ_{k−j−1} ← τ_{k−j}               (delayed-state shift register, no noise)

σ_a = k r T_s ΔV / (J V_s) (:func:`motor_accel_std`) for a typical command change ΔV, and per tick, from the
commands the rig itself sent (the PID and feed-forward voltages, before the drivers' dead band and saturation),
the acceleration the linear no-load motor model gives them (:class:`CommandAccel`; a voltage step
ΔV accelerates the winch by T_s ΔV / (J V_s), decaying with the motor time constant τ_m), so that

    Var w_a,k = σ_a² + (β a_k)²,   a_k = k r (T_s / (J V_s)) (V_k−1 − V̄_k−1),   V̄ the command low-passed with τ_m,

β = ``command_share`` (a_k only scales the noise: as a deterministic input the per-cable model is no better than a
constant, README "Kalman consistency"); the joint filter adds the same term. Measurements:

    encoder  z_e,k = τ_s,k + b_k + v_e                        (every tick),
    load cell z_l,k = τ_{k−L} + v_l                            (on arrival: the sample taken L ticks earlier, an
                                                              exact delayed-measurement update, no τ̇ extrapolation),

and the estimate τ̂ = τ̂_s + d̂ with variance hᵀ P h, h = [1, 0, 0, 1, 0…]. Gaps: a NaN or missing measurement is
simply not used; the filter coasts on prediction and the step's NIS has fewer degrees of freedom (zero when both are
missing). The NIS of a step is the sum of the sequential scalar updates' NIS, equal to the joint NIS for independent
measurement noise.

``PerCableKalman`` runs these filters as arrays over the cables (the eight filterpy filters it replaced took 0.9 s of
an 11 s twin run); ``JointKalman`` one 3m-state filter x = [τ, τ̇, δ] with the constant-rate model, the encoder as
τ + G δ + v_e with the full m×m covariance of the encoder-derived tensions (the elastic-equilibrium solve correlates
them, :func:`encoder_tension_covariance`) and the load cell as τ(t − d) ≈ τ − d τ̇ + v_l.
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
    dynamic_std: float           # σ_d, N: the Gauss–Markov tension share the encoder misses (per-cable filter)
    dynamic_time_s: float        # T_d, s: its correlation time
    command_share: float         # β: share of the commands' motor acceleration a_k added to σ_a (per-cable filter)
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
        if not (self.dynamic_std > 0 and self.dynamic_time_s > 0 and self.command_share >= 0):
            raise ValueError(f"KalmanParams: dynamic_std and dynamic_time_s must be > 0 and command_share >= 0, got "
                             f"{self.dynamic_std}, {self.dynamic_time_s}, {self.command_share}")

    @property
    def latency_ticks(self) -> int:
        """The radio latency in whole filter ticks, round(latency_s / dt)."""
        return int(round(self.latency_s / self.dt))


def motor_accel_std(motor: GearMotor, k: np.ndarray, volts: float) -> np.ndarray:
    """σ_a = k r (T_s/V_s) ΔV / J: the tension acceleration a command change ΔV = ``volts`` produces."""
    return np.asarray(k, dtype=float) * motor.roller_radius * motor.torque_per_volt * volts / motor.inertia


class CommandAccel:
    """a_k = g (V_k−1 − V̄_k−1): the tension acceleration (N/s²) the linear no-load motor model gives the commands sent
    so far (before the dead band and saturation: below the dead band it overstates what the winch does), with
    V̄_k = e^(−Δt/τ_m) V̄_k−1 + (1 − e^(−Δt/τ_m)) V_k−1 (V̄_0 = V_0) and g = k r T_s / (J V_s)
    (:func:`motor_accel_std` of 1 V): after a step ΔV, a = g ΔV e^(−t/τ_m), the no-load winch's k r ω̇.
    ``gain`` and ``time_constant`` broadcast against the commands (e.g. (R, m) and (R, 1))."""

    def __init__(self, gain: np.ndarray, time_constant: np.ndarray, dt: float) -> None:
        self.gain = np.asarray(gain, dtype=float)
        self.decay = np.exp(-dt / np.asarray(time_constant, dtype=float))
        self.last: np.ndarray | None = None
        self.lowpassed: np.ndarray | None = None

    @property
    def accel(self) -> np.ndarray | None:
        """a_k of the commands pushed so far (None before the first)."""
        if self.last is None or self.lowpassed is None:
            return None
        return self.gain * (self.last - self.lowpassed)

    def push(self, command: np.ndarray) -> None:
        """The command V_k just sent."""
        command = np.array(command, dtype=float)
        if self.last is None or self.lowpassed is None:
            self.lowpassed = command.copy()
        else:
            self.lowpassed = self.decay * self.lowpassed + (1.0 - self.decay) * self.last
        self.last = command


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


def gauss_markov(dt: float, std: float, time_s: float) -> tuple[float, float]:
    """(φ, q) of the first-order Gauss–Markov process sampled every ``dt``: d_k+1 = φ d_k + w, φ = exp(−dt/T),
    Var w = q = σ² (1 − φ²), so its stationary variance is σ² and its autocorrelation at lag j is φ^j."""
    phi = float(np.exp(-dt / time_s))
    return phi, std**2 * (1.0 - phi**2)


def _per_cable_model(p: KalmanParams, accel_std: float) -> tuple[np.ndarray, np.ndarray]:
    """F and Q of :class:`PerCableKalman`'s state [τ_s, τ̇_s, b, d, τ_{k−1} … τ_{k−L}] (module docstring)."""
    n, dt = 4 + p.latency_ticks, p.dt
    phi, q_d = gauss_markov(dt, p.dynamic_std, p.dynamic_time_s)
    F = np.zeros((n, n))
    F[:4, :4] = np.array([[1.0, dt, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, phi]])
    if n > 4:
        F[4, [0, 3]] = 1.0                       # τ_{k−1} ← τ_s + d
        F[5:, 4:-1] = np.eye(n - 5)              # shift
    Q = np.zeros((n, n))
    Q[:2, :2] = Q_discrete_white_noise(2, dt, accel_std**2)
    Q[2, 2], Q[3, 3] = p.offset_walk**2 * dt, q_d
    return F, Q


def joseph_update(x: np.ndarray, P: np.ndarray, y: np.ndarray, H: np.ndarray, R: np.ndarray,
                  S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x + K y and the Joseph form (I − K H) P (I − K H)ᵀ + K R Kᵀ with K = P Hᵀ S⁻¹ (filterpy's update, without its
    log-likelihood); every argument may carry leading batch axes (x (..., n), y (..., k), matrices (..., ·, ·))."""
    K = P @ np.swapaxes(H, -1, -2) @ np.linalg.inv(S)
    I_KH = np.eye(x.shape[-1]) - K @ H
    return x + (K @ y[..., None])[..., 0], I_KH @ P @ np.swapaxes(I_KH, -1, -2) + K @ R @ np.swapaxes(K, -1, -2)


class PerCableKalman:
    """One independent filter per cable over [τ_s, τ̇_s, b, d, τ_{k−1} … τ_{k−L}] (see module docstring), the m
    filters as arrays: x (m, n), P (m, n, n), n = 4 + L; the predict and Joseph-form update of filterpy's
    KalmanFilter, per cable."""

    def __init__(self, params: KalmanParams, tau0: np.ndarray, offset0: np.ndarray | None = None) -> None:
        self.params = params
        m, L = len(tau0), params.latency_ticks
        n = 4 + L
        self.h_tau = np.r_[1.0, 0.0, 0.0, 1.0, np.zeros(L)]
        self.h_enc = np.r_[1.0, 0.0, 1.0, 0.0, np.zeros(L)]
        self.h_lc = np.r_[np.zeros(n - 1), 1.0] if L else self.h_tau
        offset0 = np.zeros(m) if offset0 is None else np.asarray(offset0, dtype=float)
        tau0 = np.asarray(tau0, dtype=float)
        self.x = np.column_stack([tau0, np.zeros(m), offset0, np.zeros(m), np.tile(tau0[:, None], (1, L))])
        s_tau, s_rate, s_b = params.initial_std
        M = np.vstack([np.eye(4), np.tile(self.h_tau[:4], (L, 1))])        # the past samples as the present τ
        self.P = np.tile(M @ np.diag([s_tau**2, s_rate**2, s_b**2, params.dynamic_std**2]) @ M.T, (m, 1, 1))
        model = [_per_cable_model(params, float(a)) for a in params.accel_std]
        self.F = model[0][0]
        self.Q = np.stack([q for _, q in model])
        self.Q_unit = np.zeros((n, n))                 # Q of a unit white tension acceleration (scaled by (β a_k)²)
        self.Q_unit[:2, :2] = Q_discrete_white_noise(2, params.dt, 1.0)
        self.innovation = np.full(m, np.nan)     # the last step's normalised load-cell innovation y/√S (NaN: none)

    @classmethod
    def concat(cls, filters: list[PerCableKalman]) -> PerCableKalman:
        """One filter over the channels of ``filters`` (e.g. the cables of several twin runs), in their order: the
        same arithmetic per channel. They must share dt, the latency and the Gauss–Markov share's model."""
        first = filters[0].params
        same = ("dt", "latency_s", "dynamic_std", "dynamic_time_s", "command_share")
        if any(getattr(f.params, a) != getattr(first, a) for f in filters for a in same):
            raise ValueError(f"PerCableKalman.concat: every filter needs the same {', '.join(same)}")
        out = cls.__new__(cls)
        out.params = replace(first, accel_std=np.concatenate([f.params.accel_std for f in filters]),
                             encoder_std=np.concatenate([f.params.encoder_std for f in filters]),
                             loadcell_std=np.concatenate([f.params.loadcell_std for f in filters]))
        out.h_tau, out.h_enc, out.h_lc, out.F = filters[0].h_tau, filters[0].h_enc, filters[0].h_lc, filters[0].F
        out.Q_unit = filters[0].Q_unit
        for name in ("x", "P", "Q", "innovation"):
            setattr(out, name, np.concatenate([getattr(f, name) for f in filters]))
        return out

    @property
    def tension(self) -> np.ndarray:
        """τ̂ = τ̂_s + d̂ (m,)."""
        return self.x @ self.h_tau

    @property
    def offset(self) -> np.ndarray:
        return self.x[:, 2].copy()

    @property
    def tension_var(self) -> np.ndarray:
        """Var τ̂ = hᵀ P h, h = [1, 0, 0, 1, 0…] (m,)."""
        return np.einsum("i,cij,j->c", self.h_tau, self.P, self.h_tau)

    @property
    def tension_std(self) -> np.ndarray:
        return np.sqrt(self.tension_var)

    def _update(self, z: np.ndarray, h: np.ndarray, std: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Scalar update of every cable with a finite z; returns (NIS (m,), used (m,), y/√S (m,), NaN where unused)."""
        ok = np.isfinite(z)
        R = np.square(np.asarray(std, dtype=float))
        y = np.where(ok, z - self.x @ h, 0.0)
        PH = self.P @ h                                            # (m, n)
        S = PH @ h + R
        K = PH / S[:, None]
        I_KH = np.eye(len(h))[None] - K[:, :, None] * h[None, None, :]
        P = I_KH @ self.P @ np.transpose(I_KH, (0, 2, 1)) + R[:, None, None] * K[:, :, None] * K[:, None, :]
        self.x = np.where(ok[:, None], self.x + K * y[:, None], self.x)
        self.P = np.where(ok[:, None, None], P, self.P)
        return np.where(ok, y * y / S, 0.0), ok, np.where(ok, y / np.sqrt(S), np.nan)

    def step(self, z_enc: np.ndarray | None, z_lc: np.ndarray | None,
             command_accel: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Predict one tick (``command_accel``: a_k (m,) of the commands, N/s², :class:`CommandAccel`; None: 0), then
        fold in the finite measurements (``z_lc``: the load-cell packet arriving this tick, sampled L ticks ago);
        returns (τ̂ (m,), NIS (m,), dof (m,))."""
        m = len(self.x)
        p = self.params
        self.x = self.x @ self.F.T
        self.P = self.F @ self.P @ self.F.T + self.Q
        if command_accel is not None:
            self.P = self.P + np.square(p.command_share * np.asarray(command_accel, dtype=float))[:, None, None] \
                * self.Q_unit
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
        Q = np.zeros((3 * m, 3 * m))
        Q[:2 * m, :2 * m] = np.kron(Q_discrete_white_noise(2, dt, 1.0), np.diag(np.square(params.accel_std)))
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
        """The filters of several runs as one batch (shared dt, latency and command share), in their order."""
        first = filters[0]
        same = ("dt", "latency_s", "command_share")        # the batch steps with the first one's
        if any(getattr(f.params, a) != getattr(first.params, a) for f in filters for a in same):
            raise ValueError(f"JointKalman.concat: every filter needs the same {', '.join(same)}")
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

    def step(self, z_enc: np.ndarray | None, z_lc: np.ndarray | None, bias_map: np.ndarray | None = None,
             command_accel: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | float, np.ndarray | int]:
        """Predict one tick (``command_accel`` a_k (R, m) as in :class:`PerCableKalman`, adding (β a_k)² to each
        cable's white tension acceleration), then fold in the finite measurements (``bias_map`` G at the current
        pose); returns (τ̂ (m,), NIS, dof), for a batch (R, m), (R,), (R,) (NIS NaN where no measurement was used)."""
        B, m = len(self.x), self.m
        if bias_map is not None:
            self.G = np.asarray(bias_map, dtype=float).reshape(B, m, m)
        self.x = (self.F @ self.x[..., None])[..., 0]
        self.P = self.F @ self.P @ self.F.T + self.Q
        if command_accel is not None:
            qa = np.square(self.params.command_share * np.asarray(command_accel, dtype=float).reshape(B, m))
            u = Q_discrete_white_noise(2, self.params.dt, 1.0)
            for (i, j), share in np.ndenumerate(u):
                blk = self.P[:, i * m:(i + 1) * m, j * m:(j + 1) * m]
                blk[:, np.arange(m), np.arange(m)] += share * qa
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
