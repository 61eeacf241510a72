"""The seed's CLF-QP, eq. (2.7), as printed (Jang, Zhao & Bewley, ICRAE 2022; seed Ch. 2).

    min_{u, δ}  (u − u_d)ᵀ (u − u_d) + p δ²
    s.t.        L_f V + L_g V u + λ V ≤ δ,     u_min ≤ u ≤ u_max,     J u = M r̈_d + C ṙ_d + M G,

with V = ‖x − x_d‖² (x = [r, ṙ], 12 entries mixing m, rad, m/s, rad/s), ∂V/∂x = 2 (x − x_d)ᵀ, eq. (2.2)/(2.5):
L_f V = 2 (x − x_d)ᵀ [ṙ ; a₀(x)], L_g V = 2 (x − x_d)ᵀ [0 ; B(x)], u_d = (u_min + u_max)/2, p = 0.01, λ = 1,
one QP every 0.1 s (10 Hz). J is the structure matrix at the actual pose.

Two substitutions, both forced by the printed model being unsound: the drift a₀ and input matrix B are the
rigid-body ones of plant.py (the seed's C = [[0, 0], [0, I_g + ω × I_g]] adds an inertia to an angular
momentum), and the right-hand side of the equality is the Newton–Euler wrench of the desired motion,
w_d = [m (p̈_d + g e_z) ; R_d (I_b ω̇_d + ω_d × I_b ω_d)] (PlatformModel.inverse_dynamics at (r_d, ṙ_d, r̈_d)).

What this formulation can and cannot do:

* The equality fixes the wrench, so every feasible u gives the same J u and hence the same
  L_g V u = 2 (ṙ − ṙ_d)ᵀ B u (B = blkdiag(I/m, E_b⁻¹ I_b⁻¹ Rᵀ) J, so B u depends on u only through J u).
  The CLF row therefore cannot shape u at all:
  it only sets δ = max(0, L_f V + L_g V u + λ V). The tensions are the point of {J u = w_d} closest to
  u_d inside the box (a tension distribution), and the QP is infeasible whenever w_d leaves the wrench-
  feasible set at the actual pose (the failure is counted, the last tensions held).
* There is no feedback: the wrench is the feed-forward of the desired trajectory. Tracking errors from the
  zero-order hold (0.1 s), from J(q) ≠ J(q_d) and from any model error are never corrected; the error of a
  double integrator driven open-loop drifts. An unannounced mass change (the drone) is not rejected: the
  platform falls with (m_model/m_true − 1) g.
* As printed, ∂V/∂x f ignores that x_d moves (no −∂V/∂x ẋ_d term), so the row's "V̇" is not the time
  derivative of V along the motion; we report both (StepInfo.Vdot is the printed one, ``lyapunov`` the true).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from pipeline.control import config
from pipeline.control.base import StepInfo, TensionController
from pipeline.control.plant import PlatformModel
from pipeline.control.qp import DenseQP


class ClfQpPaper(TensionController):
    """Eq. (2.7) with the wrench equality (see module docstring for what it can and cannot do)."""

    qp: DenseQP

    def __init__(self, model: PlatformModel, params: config.ClfQpPaper, model_mass: float | None = None) -> None:
        super().__init__(model, params, model_mass)
        self.clf_rate = float(params.decay_rate)
        self._data = self._build(model)
        self.qp = DenseQP(self.m + 1, 7, params.solver)
        self.H = np.diag(np.r_[np.full(self.m, 2.0), 2.0 * params.penalty])
        self.g = np.r_[-2.0 * self.tau_mid, 0.0]
        self.lbz, self.ubz = self._tension_box(1)

    def _build(self, model: PlatformModel) -> ca.Function:
        x, ref, m = ca.SX.sym("x", 12), ca.SX.sym("ref", 18), ca.SX.sym("m")
        q, qd = x[:6], x[6:]
        a0, B = model.affine(q, qd, m)
        J = model.structure(q)
        w_d = model.inverse_dynamics(ref[:6], ref[6:12], ref[12:18], m)
        e = x - ref[:12]
        V = ca.dot(e, e)
        LfV = 2.0 * ca.dot(e, ca.vertcat(qd, a0))
        LgV = 2.0 * e[6:].T @ B
        A = ca.vertcat(ca.horzcat(J, ca.DM.zeros(6, 1)), ca.horzcat(LgV, -1.0))
        lba = ca.vertcat(w_d, -ca.inf)
        uba = ca.vertcat(w_d, -LfV - self.clf_rate * V)
        return ca.Function("clf_qp_paper_data", [x, ref, m], [A, lba, uba, V, LfV])

    def _solve(self, t: float, x: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, StepInfo]:
        A, lba, uba, V, LfV = (np.asarray(v) for v in self._data(x, ref, self.model_mass))
        res = self.qp.solve(self.H, self.g, A, lba.ravel(), uba.ravel(), self.lbz, self.ubz)
        assert self._hold is not None   # step() sets it before _solve
        tau = res.z[:self.m] if res.ok else self._hold
        vdot = float(LfV.item()) + float(A[6, :self.m] @ tau)
        return tau, StepInfo(res.ok, float(V.item()), vdot, float(res.z[self.m]) if res.ok else float("nan"),
                             res.solve_us)
