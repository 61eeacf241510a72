"""Real-time-iteration MPC of the cable tensions: the bound's weighted tracking error over a receding horizon.

Prediction grid. Samples t_k = t + k T, k = 0..K (T the control period, K T = ``horizon_s``), each sample's
tensions held for its period (the plant's ZOH). The plan has N nodes, N m unknowns v_i: node 0 is the coming period
(the move applied now), nodes 1.. are ``node_dt_s`` long (r = node_dt/T samples each), so sample k lies in node
b(k), b(0) = 0, b(k) = 1 + (k − 1) // r, N = b(K − 1) + 1. Node i starts at sample s_i (s_0 = 0, s_i = 1 + (i − 1) r)
and the plan is linear between the starts, v(k) = v_b + (k − s_b)/(s_{b+1} − s_b) (v_{b+1} − v_b) (held over the
last node): v(k) = E_k v. Held per node instead, the plan could not follow the tension ramps a moving reference
needs, and the best held plan starts off the reference: a steady lag (ship, 0.03 s nodes: roll RMSE 0.0112° held,
0.00035° linear, over the first 4.5 s; es_clf_qp 0.0060°).

Model. The platform of pipeline/rig/dynamics.py, q̈ = a₀(q, q̇) + B(q, m) τ + d̂, written for the deviation from
the reference (known in advance: a motion simulator's), z = [e, ė], e = q − q_d (angles wrapped), and linearised
in z along the reference with the geometric stiffness taken at the shifted last plan τ̂ (the real-time iteration's
linearisation point; Diehl et al. 2005, CASPR's RealtimeIterationMPC):

    ż = A_c z + [0; B_d] τ + [0; a₀,d − q̈_d + d̂],   A_c = [[0, I], [∂a₀/∂q + Σ_i τ̂_i ∂B_i/∂q, ∂a₀/∂q̇]],

every term evaluated on the reference (a₀,d = a₀(q_d, q̇_d), B_d = B(q_d)). The dropped terms are O(|z|²) and
O(|z| |τ − τ̂|): sub-millimetre deviations on the rigs here (tests compare with the RK4 plant). Each interval is
discretised exactly for the frozen (interval-mean) A_c to 4th order (the RK4 of a linear system, :func:`zoh4`), the
forcing [0; B_d τ + a₀,d − q̈_d] taken linear along the interval between its values at the two ends (B_d and a₀,d
move with the reference: through the cables' stiffness the held τ's acceleration ramps by ~3 rad/s² in roll over a
10 ms period on the ship; frozen at its mean, the one-period prediction missed 0.06 rad/s² ∝ q̇_d, with the ramp
0.003): z_{k+1} = Φ_k z_k + B_c,k τ_k + w_k, B_c,k = Γ_k B̄_d + Γ₁,k ΔB_d, w_k = Γ_k (c̄ + d̂) + Γ₁,k Δc. All
reference-dependent terms are evaluated once per run
(:meth:`Mpc.preview`, one CasADi map over the control grid, at two masses: B is affine in 1/m, so any model mass
is an exact interpolation); a step is numpy: the stiffness contraction, the discretisation, the condensing
z_k = z̄_k + S_k v and a dense QP.

Pre-stabilised prediction. The tensions of the plan are τ_k = K z_k + E_k v: a fixed LQR gain K (the DARE of
the model at rest at home, stage cost T |z|²_{w_z} (velocity weight at least T²) + ``prestabilise_weight`` T
|τ / τ_half|²) and the held unknowns v. With plain held tensions the blocked plan cannot damp the plant's undamped
15-71 rad/s modes and the loop went unstable for small changes of the weights (node_dt 0.1 s, w_v = 1e-3; the
unconstrained loop's largest |eigenvalue| 1.016 at home); under K it is below 0.93 for all of them, and the
condensed Hessian's condition number drops from ~4e8 to ~1e6. Condensing z_{k+1} = (Φ_k + B_c,k K) z_k +
B_c,k E_k v + w_k gives z_k = z̄_k + S_k v and τ_k = τ̄_k + T_k v.

QP (the bound's S over the horizon, same yardstick s_j of Table 4.2, plus regularisers), in u = v / τ_half:

    min_v  Σ_{k=1..K} T [|e_k / s|² + w_v |ė_k / s|²] + w_T z_Kᵀ P z_K
         + Σ_{k=0..K−1} T w_m |(τ_k − τ_mid) / τ_half|² + T w_r |(τ_k − τ_{k−1}) / (ρ T)|²     (τ_{−1} = τ₋)
    s.t. max(τ_min, τ₋ − ρT) ≤ τ_0 ≤ min(τ_max, τ₋ + ρT)     (the applied tensions: exact, a box on v_0)
         τ_min ≤ τ_k ≤ τ_max at the first sample of every later node (rows),

P the DARE cost-to-go of the model at home with the stage cost above (w_T = ``terminal_weight``, 1 = the LQR's
cost-to-go: the standard terminal cost against short-horizon instability), τ₋ the tensions applied in the last
period, ρ = ``tension_rate_max``, w_v = ``velocity_weight`` (s²), w_m = ``margin_weight`` (the paper's aim of
tensions away from their limits), w_r = ``rate_weight``. The rate limit is hard on the applied step only; in the
rest of the plan it is a cost. Always feasible: v_0 = τ₋ − K z_0 meets the box, and each row's τ_k (k = s_i) is
K z_k + v_i, its own node's value (the rows before it hold only earlier nodes'). Solved by DenseQP (``solver``,
default daqp, DAQP's package: measured, benchmarks/bench_mpc.py). One QP per period; its plan, shifted by one
period, is the next linearisation point.

Start: before a run the cables sit at their lower limits; ρ must bring them to the home tensions (eq. 1.11 for the
weight at home) within one horizon, else the configuration is refused (ConfigError naming the key).

A failed solve (or, with ``drop_late_solves``, one longer than T) is counted and the last good plan's tensions for
the current period are applied (clipped to the rate limit); never an exception.

Disturbance observer (the unannounced landing; pipeline/control/observer.py, as es_clf_qp's): after each period
the velocity the model predicted from z_{k−1} and the applied τ without d̂, v̂_k = q̇_d,k + ė_k^pred (ė^pred the
velocity rows of Φ_0 z_0 + B_c,0 τ + w_0 without d̂), and its sensitivity to θ = 1/m, φ_k = ∂B_c,0/∂θ τ (B is
affine in θ: ∂B/∂θ from the two previewed masses; the stiffness's dependence on θ, O(|z|), is left out); an
estimated mass (``observer_mass``) is the model mass of the next prediction.
"""
from __future__ import annotations

import time

import casadi as ca
import numpy as np
from scipy.linalg import solve_discrete_are
from threadpoolctl import ThreadpoolController

from pipeline.control import config, yardstick
from pipeline.control.base import StepInfo, TensionController, pose_error
from pipeline.control.lag_model import Discrete, LagModel, augment
from pipeline.control.observer import DisturbanceObserver
from pipeline.control.plant import PlatformModel
from pipeline.control.qp import DenseQP
from pipeline.control.simulate import Reference
from pipeline.errors import ConfigError


def node_map(horizon_s: float, node_dt_s: float, period: float) -> np.ndarray:
    """b(k) (K,) for k = 0..K−1: the node whose tensions act over [t + kT, t + (k+1)T] (module docstring).
    ConfigError naming the key for a non-positive horizon or a node spacing that is not a multiple of T."""
    if not horizon_s > 0:
        raise ConfigError(f"controller.horizon_s: must be > 0, got {horizon_s!r}; e.g. 0.5 (s)")
    r = node_dt_s / period
    if not (node_dt_s > 0 and round(r) >= 1 and abs(r - round(r)) < 1e-6):
        raise ConfigError(f"controller.node_dt_s: must be a positive multiple of the control period "
                          f"{period:g} s; got {node_dt_s!r}")
    K = horizon_s / period
    if round(K) < 2 or abs(K - round(K)) > 1e-6:
        raise ConfigError(f"controller.horizon_s: must be a multiple of the control period {period:g} s and at "
                          f"least two periods; got {horizon_s!r}")
    k = np.arange(int(round(K)))
    return np.where(k == 0, 0, 1 + (k - 1) // int(round(r)))


def node_weights(blk: np.ndarray) -> np.ndarray:
    """(K, N) weights of the node values v_i in sample k's v(k): linear between the nodes' first samples
    s_0 = 0, s_i = 1 + (i − 1) r (held after the last), so v(s_i) = v_i (module docstring)."""
    K, N = len(blk), int(blk[-1]) + 1
    knots = np.r_[0, [np.flatnonzero(blk == i)[0] for i in range(1, N)]]
    W = np.zeros((K, N))
    for k, b in enumerate(blk):
        lam = (k - knots[b]) / (knots[b + 1] - knots[b]) if b + 1 < N else 0.0
        W[k, b] += 1.0 - lam
        if lam > 0:
            W[k, b + 1] += lam
    return W


def linearisation(model: PlatformModel) -> ca.Function:
    """(q_d, q̇_d, q̈_d, m) -> (a₀ − q̈_d (6), B (6, m), ∂a₀/∂q (6,6), ∂a₀/∂q̇ (6,6), ∂vec(B)/∂q (6m, 6))."""
    q, qd, mass = model.sx("q"), model.sx("qd"), model.sx("m")
    a0, B = model.sx("a0"), model.sx("B")
    qdd = ca.SX.sym("qdd", 6)
    return ca.Function("mpc_lin", [q, qd, qdd, mass],
                       [a0 - qdd, B, ca.jacobian(a0, q), ca.jacobian(a0, qd), ca.jacobian(ca.vec(B), q)])


HALVE_ABOVE, HALVE_TO = 1.5, 0.25
"""zoh4 halves the interval when the scale of A_c T, r = ‖(A_c T)²‖₁^½ (≈ the largest |eigenvalue| for the platform's
[[0, T I], [K T, D T]]), exceeds HALVE_ABOVE, until r ≤ HALVE_TO: the Taylor terms dropped are O(r⁵/120) per piece.
D0 at 100 Hz: r ≤ 1.07 over the default run (no halving: its numbers unchanged); at 10 Hz r ≈ 10, where the
4th-order series alone is off by orders of magnitude (its Φ grew the MPC's prediction to 1e30 over a 1 s horizon)."""


def zoh4(Ac: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Φ, Γ, Γ₁) of ż = A_c z + u over [0, T] with u(s) = ū + (s/T − ½) Δu (a ramp): z(T) = Φ z(0) + Γ ū + Γ₁ Δu,

        Φ = e^{A_c T},  Γ = ∫₀ᵀ e^{A_c (T−s)} ds,  Γ₁ = ∫₀ᵀ e^{A_c (T−s)} (s/T − ½) ds = −T Σ_{j≥1} j M^j / (2 (j+2)!)

    (M = A_c T; Φ to M⁴, Γ and Γ₁ to M³: the exact discretisation to 4th order, the RK4 of a linear system), for
    (…, n, n) A_c. Where M is large (``HALVE_ABOVE``) the interval is halved j times and the halves composed
    (scaling and squaring): the two halves of a ramp are ramps about ū ∓ Δu/4 with slope Δu/2, so
    Φ = Φ_h², Γ = Φ_h Γ_h + Γ_h, Γ₁ = Φ_h (½ Γ₁,h − ¼ Γ_h) + ½ Γ₁,h + ¼ Γ_h."""
    M = Ac * T
    M2 = M @ M
    r = float(np.sqrt(np.max(np.abs(M2).sum(axis=-2)))) if M2.size else 0.0
    halvings = int(np.ceil(np.log2(r / HALVE_TO))) if r > HALVE_ABOVE else 0
    if halvings:
        Phi, Gam, Gam1 = zoh4(Ac, T / 2**halvings)
        for _ in range(halvings):
            Phi, Gam, Gam1 = Phi @ Phi, Phi @ Gam + Gam, Phi @ (0.5 * Gam1 - 0.25 * Gam) + 0.5 * Gam1 + 0.25 * Gam
        return Phi, Gam, Gam1
    M3 = M2 @ M
    eye = np.eye(Ac.shape[-1])
    return (eye + M + M2 / 2 + M3 / 6 + (M3 @ M) / 24, T * (eye + M / 2 + M2 / 6 + M3 / 24),
            -T * (M / 12 + M2 / 24 + M3 / 80))


class Mpc(TensionController):
    """Receding-horizon tension controller (module docstring); :meth:`preview` the reference before a run."""

    qp: DenseQP
    observer: DisturbanceObserver

    def __init__(self, model: PlatformModel, params: config.Mpc, model_mass: float | None = None,
                 actuator: LagModel | None = None) -> None:
        super().__init__(model, params, model_mass)
        T, m = self.period, self.m
        self.actuator = actuator
        self.act: Discrete | None = actuator.discrete(T) if actuator is not None else None
        self.blk = node_map(params.horizon_s, params.node_dt_s, T)
        self.K = len(self.blk)
        self.N = int(self.blk[-1]) + 1
        self.rho = float(params.tension_rate_max)
        home = self._initial_hold(np.r_[self.rig.home, self.rig.home_rpy])
        need = float(np.max(home - self.lo)) / params.horizon_s
        if self.rho < need:
            raise ConfigError(f"controller.tension_rate_max: {self.rho:g} N/s cannot bring the cables from their lower "
                              f"limits to the home tensions (up to {np.max(home - self.lo):.3g} N above them) within "
                              f"the horizon {params.horizon_s:g} s; use at least {need:.3g} N/s")
        self.s = yardstick.to_si(yardstick.load(params.yardstick_file, params.yardstick_trajectory,
                                                "controller.yardstick_file")[1])
        if not np.all(self.s > 0):
            raise ConfigError(f"controller.yardstick_file: six positive RMSEs needed, got {self.s.tolist()}")
        self.observer = self._observer()
        self._lin = linearisation(model)
        self._build_constant()
        # DAQP's default primal tolerance let rows of the plan miss by up to 5e-5 N, more than DenseQP's check
        # accepts (2 of 1100 solves failed on `periodic`); 1e-9 meets them to 1e-14 at no measurable cost
        tight = {"primal_tol": 1e-9} if params.solver == "daqp" else None
        self.qp = DenseQP(self.N * m, len(self.starts) * m, params.solver, options=tight)
        self._pre: dict[str, np.ndarray] = {}     # set by preview()
        self._blas = ThreadpoolController()
        self.reset()

    # --- construction ------------------------------------------------------------------------------------
    def _build_constant(self) -> None:
        """Node lengths, the sample-to-node map E, the weights, the scaling, the pre-stabilising gain and P."""
        p, m, N, K, T = self.params, self.m, self.N, self.K, self.period
        self.h = np.array([T * np.sum(self.blk == i) for i in range(N)])
        self._E = np.einsum("kn,ij->kinj", node_weights(self.blk), np.eye(m)).reshape(K, m, N * m)  # v(k) = E_k v
        self._cols = m * (np.minimum(self.blk + 2, N))               # columns of v that samples ≤ k use
        self.starts = np.flatnonzero(np.r_[False, np.diff(self.blk) > 0])   # first sample of nodes 1..N−1
        wq = 1.0 / self.s**2
        self.wz = np.r_[wq, p.velocity_weight * wq]                   # per unit time on z = [e, ė]
        self._zrows = np.flatnonzero(self.wz > 0)                     # the weighted rows of z (the residuals')
        self._sqwz = np.sqrt(T * self.wz[self._zrows])
        half = 0.5 * (self.hi - self.lo)
        self.wm = T * p.margin_weight / half**2                       # per sample, on τ − τ_mid
        self._sm = np.sqrt(np.tile(self.wm, K))
        self.wr = p.rate_weight / (self.rho**2 * T)                   # per sample, on τ_k − τ_{k−1}
        self.Dn = np.tile(half, N)                                    # v = τ_half u (u of order 1)
        Phi, Bd = self._home_model()
        pad = np.zeros(self.act.size if self.act is not None else 0)        # the actuator states carry no cost
        if self.act is not None:
            Phi, Bd = augment(Phi[None], Bd[None], np.zeros((1, 12)), self.act, np.zeros(m))[:2]
            Phi, Bd = Phi[0], Bd[0]
        Q = np.diag(T * np.r_[self.wz, pad])
        self.Qpre = np.diag(T * np.r_[wq, wq * max(p.velocity_weight, T**2), pad])
        self.Rpre = np.diag(p.prestabilise_weight * T / half**2)
        self.Kfb = self._lqr(Phi, Bd, self.Qpre, self.Rpre)[0]
        self.P = p.terminal_weight * self._lqr(Phi, Bd, Q, np.diag(self.wm))[1] if p.terminal_weight > 0 else None
        self.Lp = np.linalg.cholesky(self.P).T if self.P is not None and self.act is None else None  # P = L_pᵀ L_p
        if self.P is not None and self.act is not None:     # singular along actuator states that cost nothing yet
            lam, V = np.linalg.eigh(0.5 * (self.P + self.P.T))
            self.Lp = np.sqrt(np.maximum(lam, 0.0))[:, None] * V.T

    def _home_model(self) -> tuple[np.ndarray, np.ndarray]:
        """Φ, Γ B (one period) of the model linearised at rest at home, stiffness at the home tensions."""
        m = self.m
        q = np.r_[self.rig.home, self.rig.home_rpy]
        tau = self._initial_hold(q)
        _, B, dq, dqd, dB = (np.asarray(v) for v in self._lin(q, np.zeros(6), np.zeros(6), self.nominal_mass))
        Ac = np.zeros((12, 12))
        Ac[:6, 6:] = np.eye(6)
        Ac[6:, :6] = dq + np.einsum("irj,i->rj", dB.reshape(m, 6, 6), tau)
        Ac[6:, 6:] = dqd
        Phi, Gam, _ = zoh4(Ac, self.period)
        return Phi, Gam[:, 6:] @ B

    @staticmethod
    def _lqr(Phi: np.ndarray, Bd: np.ndarray, Q: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(K, P): the DARE's cost-to-go P and the gain K = −(R + Bᵀ P B)⁻¹ Bᵀ P Φ (u = K z)."""
        P = solve_discrete_are(Phi, Bd, Q, R)
        return -np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Phi), P

    def reset(self) -> None:
        """Base reset (the observer's too), plus no plan, no previous step and no late solves."""
        super().reset()
        self.plan: np.ndarray | None = None       # (K, m) tensions per sample of the last good plan
        self._pred: tuple[np.ndarray, np.ndarray] | None = None  # ė predicted (without d̂) for the next sample, ∂/∂θ
        self.late = 0
        self._k = 0
        self._xa: np.ndarray | None = None        # the actuator state (lag_model: s, the last commands)
        self._anchor: np.ndarray | None = None
        self._felt: list[tuple[float, np.ndarray]] = []   # (t_k, c + s_k): the model's true tension at each step
        self._sampled = np.full(self.m, -np.inf)  # per cable, the instant of the last load-cell sample taken in

    def correct_actuators(self, t: float, t_sample: np.ndarray, measured: np.ndarray, gain: float) -> None:
        """The load cells into the actuator state, a fixed-gain observer: on each cable whose sample (taken at its
        t_s, ``t_sample`` (m,)) is newer than the last one taken in on that cable, s ← s + L (y − τ̂(t_s)),
        τ̂(t_s) = c + s the model's true tension at t_s (linear between the steps' states; now, at t, the current
        one), L = ``gain`` in [0, 1] (0: open loop). Before the first step (no actuator state yet) nothing."""
        if self.act is None or self._xa is None or self._anchor is None:
            return
        t_sample = np.asarray(t_sample, dtype=float)
        new = (t_sample > self._sampled) & np.isfinite(measured)
        if not new.any():
            return
        self._sampled = np.where(new, t_sample, self._sampled)
        m = self.m
        ts = np.array([h[0] for h in self._felt] + [t])
        felt = np.vstack([h[1] for h in self._felt] + [self._anchor + self._xa[:m]])
        pred = np.array([np.interp(t_sample[i], ts, felt[:, i]) if new[i] else 0.0 for i in range(m)])
        self._xa[:m] += gain * np.where(new, np.asarray(measured, dtype=float) - pred, 0.0)
        # a later sample is newer than every cable's last: the steps before the last one at or before the oldest of
        # those are never interpolated again (the history stays a latency long, not the run's length)
        del self._felt[:max(0, int(np.searchsorted(ts[:-1], self._sampled.min(), side="right")) - 1)]

    def preview(self, ref: Reference) -> None:
        """Evaluate the reference terms of the model on the control grid t₀ + k T (held after the end) at two
        masses. ConfigError if the horizon is longer than the reference."""
        T = self.period
        duration = float(ref.t[-1] - ref.t[0])
        if self.K * T > duration + 1e-9:
            raise ConfigError(f"controller.horizon_s: {self.K * T:g} s is longer than the reference "
                              f"({duration:g} s); shorten the horizon")
        n = int(np.floor(duration / T + 1e-9)) + 1
        tc = ref.t[0] + T * np.arange(n + self.K + 1)
        col = lambda a: np.column_stack([np.interp(tc, ref.t, a[:, i]) for i in range(6)])  # noqa: E731
        pose, vel, acc = col(ref.pose), col(ref.vel), col(ref.acc)
        late = tc > ref.t[-1]
        vel[late], acc[late] = 0.0, 0.0
        f = self._lin.map(len(tc))
        m, L = self.m, len(tc)
        out = {}
        for tag, mass in (("0", self.nominal_mass), ("1", 2.0 * self.nominal_mass)):
            c, B, dq, dqd, dB = (np.asarray(v) for v in f(pose.T, vel.T, acc.T, mass))
            out["c" + tag] = c.T                                                    # (L, 6)
            out["B" + tag] = B.reshape(6, L, m).transpose(1, 0, 2)        # (L, 6, m)
            out["dq" + tag] = dq.reshape(6, L, 6).transpose(1, 0, 2)      # (L, 6, 6)
            out["dqd" + tag] = dqd.reshape(6, L, 6).transpose(1, 0, 2)
            out["dB" + tag] = dB.reshape(6 * m, L, 6).transpose(1, 0, 2).reshape(L, m, 6, 6)
        out["t"], out["pose"], out["vel"] = tc, pose, vel
        self._pre = out

    # --- one step ----------------------------------------------------------------------------------------
    def _terms(self, k0: int) -> dict[str, np.ndarray]:
        """The window [k0, k0 + K] of the previewed terms at the model mass (interpolated in 1/m), and
        ``B_theta`` = ∂B/∂θ (θ = 1/m)."""
        pre, sl = self._pre, slice(k0, k0 + self.K + 1)
        dtheta = 0.5 / self.nominal_mass - 1.0 / self.nominal_mass
        w = (1.0 / self.model_mass - 1.0 / self.nominal_mass) / dtheta
        mix = (lambda a, b: a + w * (b - a)) if w != 0.0 else (lambda a, b: a)  # noqa: E731
        out = {key: mix(pre[key + "0"][sl], pre[key + "1"][sl]) for key in ("c", "B", "dq", "dqd", "dB")}
        out["B_theta"] = (pre["B1"][k0:k0 + 2] - pre["B0"][k0:k0 + 2]) / dtheta   # the first interval's ends
        return out

    def discretise(self, k0: int, guess: np.ndarray) -> tuple[np.ndarray, ...]:
        """Φ_k (K,12,12), B_c,k (K,12,m), w_k (K,12), Γ_k's acceleration columns (K,12,6) of the window at k0
        (module docstring: the stiffness at ``guess`` (K, m), the current d̂), and ∂B_c,0/∂θ (12, m), the first
        interval's sensitivity to θ = 1/m."""
        tm = self._terms(k0)
        T, K = self.period, self.K
        avg = lambda a: 0.5 * (a[:-1] + a[1:])  # noqa: E731
        dB = tm["dB"]                                  # stiffness at both ends of interval k with the tensions of k
        stiff = 0.5 * (tm["dq"][:-1] + tm["dq"][1:]) + 0.5 * np.einsum("kirj,ki->krj", dB[:-1] + dB[1:], guess)
        Ac = np.zeros((K, 12, 12))
        Ac[:, :6, 6:] = np.eye(6)
        Ac[:, 6:, :6] = stiff
        Ac[:, 6:, 6:] = avg(tm["dqd"])
        Phi, Gam, Gam1 = zoh4(Ac, T)
        G, G1 = Gam[:, :, 6:], Gam1[:, :, 6:]
        # a linear along each interval, over the first len(a) − 1 intervals
        ramp = lambda a: G[:len(a) - 1] @ avg(a) + G1[:len(a) - 1] @ np.diff(a, axis=0)  # noqa: E731
        Bd = ramp(tm["B"])
        w = ramp(tm["c"][:, :, None])[:, :, 0] + G @ self.observer.dhat
        return Phi, Bd, w, G, ramp(tm["B_theta"])[0]

    def condense(self, z0: np.ndarray, Phi: np.ndarray, Bd: np.ndarray, w: np.ndarray) -> tuple:
        """The pre-stabilised prediction τ_k = K z_k + E_k v: z_k = z̄_k + S_k v for k = 0..K (z̄ (K+1, 12),
        S (K+1, 12, N m)) and τ_k = τ̄_k + T_k v for k = 0..K−1 (τ̄ (K, m), T (K, m, N m))."""
        K, m, Kfb = self.K, self.m, self.Kfb
        n = self.N * m
        # [z̄_k, S_k] in one recursion: [z̄, S]_{k+1} = Φc_k [z̄, S]_k + [w_k, B_c,k E_k]
        zS = np.zeros((K + 1, Phi.shape[1], 1 + n))
        zS[0, :, 0] = z0
        Phic = Phi + Bd @ Kfb
        drive = np.concatenate([w[:, :, None], Bd @ self._E], axis=2)
        for k in range(K):
            c = 1 + self._cols[k]                           # no columns of later nodes yet
            zS[k + 1, :, :c] = Phic[k] @ zS[k, :, :c] + drive[k, :, :c]
        zbar, S = zS[:, :, 0], zS[:, :, 1:]
        taubar = zbar[:-1] @ Kfb.T
        Tv = Kfb @ S[:-1] + self._E
        return zbar, S, taubar, Tv

    def qp_data(self, t: float, x: np.ndarray, tau_prev: np.ndarray, guess: np.ndarray) -> tuple:
        """(H, g, A, lbA, ubA, lbz, ubz) in u = v / τ_half at time t from state x, the applied τ₋ and the
        linearisation plan, and the prediction (z0, Φ, B_c, w, Γ's acceleration columns, ∂B_c,0/∂θ, z̄, S, τ̄, T)."""
        k0 = int(round((t - self._pre["t"][0]) / self.period))
        k0 = min(max(k0, 0), len(self._pre["t"]) - self.K - 1)
        self._k = k0
        z0 = np.r_[pose_error(x[:6], self._pre["pose"][k0]), x[6:] - self._pre["vel"][k0]]
        Phi, Bd, w, G, Gth = self.discretise(k0, guess)
        if self.act is not None:                  # the prediction through the actuators (lag_model.augment)
            assert self._xa is not None and self._anchor is not None
            z0 = np.r_[z0, self._xa]
            Phi, Bd, w = augment(Phi, Bd, w, self.act, self._anchor)[:3]
        zbar, S, taubar, Tv = self.condense(z0, Phi, Bd, w)
        m, n, rows, sz, sm = self.m, self.N * self.m, self._zrows, self._sqwz, self._sm
        dT = np.diff(Tv, axis=0, prepend=0.0 * Tv[:1]).reshape(-1, n)   # τ_k − τ_{k−1}, τ_{−1} = τ₋
        dt = np.diff(taubar, axis=0, prepend=tau_prev[None, :]).ravel()
        sr = np.sqrt(self.wr)
        # ½ H = MᵀM and ½ g = Mᵀr for the residuals M v + r: weighted errors (rows of weight 0 left out), margins,
        # rates (and the terminal cost)
        blocks = [(sz[:, None] * S[1:, rows]).reshape(-1, n), sm[:, None] * Tv.reshape(-1, n), sr * dT]
        res = [(sz * zbar[1:, rows]).ravel(), sm * (taubar - self.tau_mid).ravel(), sr * dt]
        if self.P is not None:
            blocks.append(self.Lp @ S[-1])
            res.append(self.Lp @ zbar[-1])
        M = np.vstack(blocks)
        H = M.T @ M
        g = M.T @ np.concatenate(res)
        step = self.rho * self.period
        lbz, ubz = np.full(n, -np.inf), np.full(n, np.inf)
        lbz[:m] = np.maximum(self.lo, tau_prev - step) - taubar[0]
        ubz[:m] = np.minimum(self.hi, tau_prev + step) - taubar[0]
        A = Tv[self.starts].reshape(-1, n)
        lba = (self.lo - taubar[self.starts]).ravel()
        uba = (self.hi - taubar[self.starts]).ravel()
        D = self.Dn
        return ((2.0 * D[:, None] * H * D[None, :], 2.0 * D * g, A * D[None, :], lba, uba, lbz / D, ubz / D),
                (z0, Phi, Bd, w, G, Gth, zbar, S, taubar, Tv))

    def _observe(self, x: np.ndarray, t: float) -> None:
        """Observer update from the velocity the last step predicted (module docstring)."""
        if self._pred is None:
            return
        k0 = int(round((t - self._pre["t"][0]) / self.period))
        k0 = min(max(k0, 0), len(self._pre["t"]) - 1)
        vel = self._pre["vel"][k0]
        self.observer.update(x[6:], vel + self._pred[0], self.period, self._pred[1])
        if self.observer.estimate_mass:
            self.model_mass = self.observer.mass

    def _shifted(self) -> np.ndarray:
        """The last good plan advanced by one period (its last sample held); the held tensions if none."""
        if self.plan is None:
            assert self._hold is not None   # step() sets it before _solve
            return np.tile(self._hold, (self.K, 1))
        return np.vstack([self.plan[1:], self.plan[-1:]])

    def _solve(self, t: float, x: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, StepInfo]:
        if not self._pre:
            raise RuntimeError("Mpc: call preview(reference) before the first step (simulate() does)")
        t0 = time.perf_counter()
        assert self._hold is not None   # step() sets it before _solve
        tau_prev = self._hold.copy()
        if self.act is not None and self._xa is None:       # at rest at the first command (lag_model.start)
            assert self.actuator is not None
            self._xa, self._anchor = self.act.start(tau_prev, self.actuator.gain)
        self._observe(x, t)
        guess = np.clip(self._shifted(), self.lo, self.hi)      # the plan between its rows may leave the limits
        with self._blas.limit(limits=1, user_api="blas"):   # threaded BLAS on these sizes: 10-30x slower under load
            data, (z0, Phi, Bd, w, G, Gth, _, _, taubar, Tv) = self.qp_data(t, x, tau_prev, guess)
        res = self.qp.solve(*data)
        elapsed = (time.perf_counter() - t0) * 1e6
        late = elapsed > 1e6 * self.period
        self.late += int(late)
        ok = res.ok and not (late and self.params.drop_late_solves)
        if ok:
            self.plan = taubar + Tv @ (self.Dn * res.z)
            step = self.rho * self.period                       # the box of node 0, met to the solver's tolerance
            tau = np.clip(self.plan[0], np.maximum(self.lo, tau_prev - step), np.minimum(self.hi, tau_prev + step))
        else:
            self.plan = guess
            step = self.rho * self.period
            tau = np.clip(guess[0], np.maximum(self.lo, tau_prev - step), np.minimum(self.hi, tau_prev + step))
            self._hold = tau       # base.step applies _hold after a failure: the fallback
        felt = tau                                               # the tensions the platform gets over the period
        if self.act is not None and self._xa is not None and self._anchor is not None:
            _, _, C, D = self.act.matrices(12)
            self._felt.append((t, self._anchor + self._xa[:self.m]))
            felt = C[:, 12:] @ self._xa + D @ tau + self._anchor
            self._xa = self.act.advance(self._xa, tau)
        self._pred = ((Phi[0] @ z0 + Bd[0] @ tau + w[0])[6:12] - (G[0] @ self.observer.dhat)[6:], (Gth @ felt)[6:])
        V, Vdot = self.lyapunov(z0[None, :12], np.r_[z0[6:12], np.zeros(6)][None, :])
        return tau, StepInfo(ok, float(V[0]), float(Vdot[0]), 0.0, elapsed)

    def lyapunov(self, e: np.ndarray, e_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The stage cost's pose part V = Σ_j (e_j / s_j)² and V̇ = 2 Σ_j e_j ė_j / s_j² (N,12 errors)."""
        w = 1.0 / self.s**2
        return np.einsum("ni,i,ni->n", e[:, :6], w, e[:, :6]), 2.0 * np.einsum("ni,i,ni->n", e[:, :6], w, e_dot[:, :6])
