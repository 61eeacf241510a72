"""Rapidly exponentially stabilising CLF-QP (Ames et al. 2014; Galloway et al. 2015) for the platform of any cable
robot.

Feedback-linearised error dynamics. With the control-affine model q̈ = a₀(q, q̇) + B(q) τ + d̂ (plant.py;
d̂ the disturbance estimate below) and the reference (q_d, q̇_d, q̈_d), the virtual input
μ = q̈ − q̈_d = μ₀ + B τ, μ₀ = a₀ + d̂ − q̈_d, makes the output error y = q − q_d a chain of double integrators:

    η_ε = (y/ε, ẏ),   η̇_ε = (1/ε) F η_ε + G μ,   F = [[0, I], [0, 0]], G = [0; I].

CLF. P solves the CARE Fᵀ P + P F − P G R⁻¹ Gᵀ P + Q = 0 (scipy.linalg.solve_continuous_are), with
Q = diag(q_pos I, q_vel I), R = r_input I; V = η_εᵀ P η_ε. The LQR law μ* = −(1/ε) R⁻¹ Gᵀ P η_ε gives
V̇ = −(1/ε) η_εᵀ (Q + P G R⁻¹ Gᵀ P) η_ε ≤ −(γ/ε) V with the decay rate γ = λ_min(Q)/λ_max(P), so
the RES-CLF condition is

    L_F V + L_G V μ ≤ −(γ/ε) V + δ,   L_F V = (1/ε) η_εᵀ (Fᵀ P + P F) η_ε,   L_G V = 2 η_εᵀ P G.

QP (decision variables the m tensions and the relaxation δ; the wrench J τ is free):

    min  |μ₀ + B τ − μ*|²_W + w |N (τ − τ_mid)|² + p δ²
    s.t. L_F V + L_G V (μ₀ + B τ) + (γ/ε) V ≤ δ,     τ_min ≤ τ ≤ τ_max   (hard bounds),

with N = I − Jᵀ (J Jᵀ)⁻¹ J the projector onto null(J) = null(B): the first term tracks the CARE's own
stabilising input in the range of J, the second keeps the internal tension (null space of J) at the
mid-range for the largest tension margin, as the paper intends (seed §2.3); neither competes with the
other. Whenever μ* is reachable within the tension limits it is the optimum and δ = 0; otherwise the
QP trades tracking for δ > 0 and never becomes infeasible. W = diag(tracking_weights) decides which DOF gives
way when the reference leaves the wrench-feasible set (the periodic motion of Table 4.1 does for ~2 s with
this rig): weighting the translational accelerations 1000:1 puts the deviation into yaw, which restores
feasibility at the least cost (measured, see the report).

Sampled data. The tensions are held for the control period T while the platform moves, and the wrench
J(q) τ changes fast with the pose (the cables' geometric stiffness against the tiny platform inertia: at
home with the tension distribution of the weight, −∂q̈/∂q has modes of 15–71 rad/s, comparable with 1/T at
100 Hz). The QP is therefore posed at
the predicted mid-point of the coming hold, x_m = (q + T/2 q̇ + T²/8 q̈_d, q̇ + T/2 q̈_d), with the error
η_ε taken there too (midpoint rule: the held τ then gives the interval's mean acceleration to O(T²)).
Accordingly the CLF condition is checked on the plant as the interval mean,
(V_{k+1} − V_k)/T + λ (V_k + V_{k+1})/2 ≤ δ_k (metrics.clf_check).

Disturbance observer (rejects the unannounced drone landing; pipeline/control/observer.py): after each control
period the model's velocity prediction for it, v̂_k = q̇_{k−1} + T q̈_model(x_m,k−1, τ_{k−1}) (without d̂), against
the measured q̇_k, and φ_k = T ∂B/∂θ(x_m,k−1) τ_{k−1} for the mass estimate (``observer_mass``); d̂ enters μ₀, so
the QP (and its CLF row) act on the corrected model, and an estimated mass is the model mass of the next step.
By default only the translational DOFs are estimated (``observer_rotations``): the landing (a point mass at the
CoM) acts on them alone, and on the rotations the residual is the O(T²) sampled-data error, which a
one-interval-late estimate makes worse (measured: ship roll RMSE 0.0137° with, 0.0111° without at 100 Hz).
"""
from __future__ import annotations

import casadi as ca
import numpy as np
from scipy.linalg import solve_continuous_are

from pipeline.control import config
from pipeline.control.base import StepInfo, TensionController, pose_error_sx
from pipeline.control.observer import DisturbanceObserver
from pipeline.control.plant import PlatformModel
from pipeline.control.qp import DenseQP


def care_clf(q_pos: float, q_vel: float, r_input: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(P (12,12), K = R⁻¹ Gᵀ P (6,12), γ = λ_min(Q)/λ_max(P)) for six decoupled double integrators."""
    F = np.block([[np.zeros((6, 6)), np.eye(6)], [np.zeros((6, 6)), np.zeros((6, 6))]])
    G = np.vstack([np.zeros((6, 6)), np.eye(6)])
    Q = np.diag(np.r_[np.full(6, q_pos), np.full(6, q_vel)])
    R = r_input * np.eye(6)
    P = solve_continuous_are(F, G, Q, R)
    P = 0.5 * (P + P.T)
    K = np.linalg.solve(R, G.T @ P)
    gamma = float(np.min(np.linalg.eigvalsh(Q)) / np.max(np.linalg.eigvalsh(P)))
    return P, K, gamma


class EsClfQp(TensionController):
    """RES-CLF-QP tension controller with a disturbance observer (see module docstring)."""

    qp: DenseQP
    observer: DisturbanceObserver

    def __init__(self, model: PlatformModel, params: config.EsClfQp, model_mass: float | None = None) -> None:
        super().__init__(model, params, model_mass)
        eps = params.epsilon
        self.P, self.K, self.gamma = care_clf(params.q_pos, params.q_vel, params.r_input)
        self.clf_rate = self.gamma / eps
        self.observer = self._observer()
        self._data = self._build(model, params)
        self.qp = DenseQP(self.m + 1, 1, params.solver)
        self.lbz, self.ubz = self._tension_box(1)
        self.reset()

    def reset(self) -> None:
        """Base reset (the observer's too), plus no previous step for the observer."""
        super().reset()
        self._prev: tuple[float, np.ndarray, np.ndarray, np.ndarray] | None = None  # (t, q̇, q̈_model, ∂q̈/∂θ)

    def _build(self, model: PlatformModel, p: config.EsClfQp) -> ca.Function:
        eps, T = p.epsilon, self.period
        x, ref, m, dhat = ca.SX.sym("x", 12), ca.SX.sym("ref", 18), ca.SX.sym("m"), ca.SX.sym("dhat", 6)
        qdd_d = ref[12:18]
        q_m = x[:6] + 0.5 * T * x[6:] + 0.125 * T**2 * qdd_d          # predicted mid-interval state
        qd_m = x[6:] + 0.5 * T * qdd_d
        a0, B = model.affine(q_m, qd_m, m)
        J = model.structure(q_m)
        B_theta = ca.reshape(-m**2 * ca.jacobian(ca.vec(B), m), 6, self.m)     # ∂B/∂θ, θ = 1/m
        e = pose_error_sx(x[:6], ref[:6])
        ed = x[6:] - ref[6:12]
        eta = ca.vertcat((e + 0.5 * T * ed) / eps, ed)                 # error at the mid-point
        P = ca.DM(self.P)
        F = ca.DM(np.block([[np.zeros((6, 6)), np.eye(6)], [np.zeros((6, 6)), np.zeros((6, 6))]]))
        V = ca.bilin(P, eta, eta)
        LfV = ca.bilin(F.T @ P + P @ F, eta, eta) / eps
        LgV = 2.0 * (P @ eta)[6:].T
        mu0 = a0 + dhat - qdd_d
        mu_star = -(ca.DM(self.K) @ eta) / eps
        N = ca.DM.eye(self.m) - J.T @ ca.solve(J @ J.T, J)
        w = p.margin_weight
        W = ca.diag(ca.DM(list(p.tracking_weights)))
        H = ca.diagcat(2.0 * (B.T @ W @ B) + 2.0 * w * N, 2.0 * p.penalty)
        g = ca.vertcat(2.0 * B.T @ W @ (mu0 - mu_star) - 2.0 * w * N @ ca.DM(self.tau_mid), 0.0)
        row = ca.horzcat(LgV @ B, -1.0)
        vdot0 = LfV + LgV @ mu0
        uba = -vdot0 - self.clf_rate * V
        return ca.Function("es_clf_qp_data", [x, ref, m, dhat], [H, g, row, uba, V, vdot0, a0, B, B_theta])

    def _solve(self, t: float, x: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, StepInfo]:
        obs = self.observer
        if self._prev is not None:
            t_prev, qd_prev, qdd_prev, dqdd = self._prev
            dt = t - t_prev
            obs.update(x[6:], qd_prev + dt * qdd_prev, dt, dt * dqdd)
            if obs.estimate_mass:
                self.model_mass = obs.mass
        H, g, row, uba, V, vdot0, a0, B, B_theta = (np.asarray(v) for v in
                                                   self._data(x, ref, self.model_mass, obs.dhat))
        res = self.qp.solve(H, g, row, np.array([-np.inf]), uba.ravel(), self.lbz, self.ubz)
        assert self._hold is not None   # step() sets it before _solve
        tau = res.z[:self.m] if res.ok else self._hold
        row = row.ravel()
        self._prev = (t, x[6:].copy(), a0.ravel() + B @ tau, B_theta @ tau)
        vdot = float(vdot0.item()) + float(row[:self.m] @ tau)
        delta = float(res.z[self.m]) if res.ok else float("nan")
        return tau, StepInfo(res.ok, float(V.item()), vdot, delta, res.solve_us)

    def lyapunov(self, e: np.ndarray, e_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """V = η_εᵀ P η_ε and V̇ = 2 η_εᵀ P η̇_ε with η_ε = (e_q/ε, e_q̇) (N,12)."""
        eps = self.params.epsilon
        eta = np.concatenate([e[:, :6] / eps, e[:, 6:]], axis=1)
        eta_dot = np.concatenate([e_dot[:, :6] / eps, e_dot[:, 6:]], axis=1)
        V = np.einsum("ni,ij,nj->n", eta, self.P, eta)
        Vdot = 2.0 * np.einsum("ni,ij,nj->n", eta, self.P, eta_dot)
        return V, Vdot

