"""Baseline: computed-torque PD wrench, then the feasible tension distribution closest to mid-range.

    q̈_cmd = q̈_d − k_p (q − q_d) − k_d (q̇ − q̇_d),
    w = [m (p̈_cmd + g e_z) ; R (I_b (E_b η̈_cmd + Ė_b η̇) + ω_b × I_b ω_b)]     (Newton–Euler at the actual state),
    τ = argmin |τ − τ_mid|²  s.t.  J(q) τ = w,  τ_min ≤ τ ≤ τ_max,

the distribution being eq. (1.11) with x_ave = (τ_min + τ_max)/2, solved as a 6-row QP (the closed-form
pseudo-inverse solution τ_mid + J⁺ (w − J τ_mid) when no bound is active). If w is not wrench-feasible the
QP fails: counted, last tensions held. V = |e|² + |ė|² is reported for comparison only (no CLF row).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from pipeline.control import config
from pipeline.control.base import StepInfo, TensionController, pose_error_sx
from pipeline.control.plant import PlatformModel
from pipeline.control.qp import DenseQP


class PdTensionDistribution(TensionController):
    """Computed-torque PD + minimum-deviation feasible tension distribution."""

    qp: DenseQP

    def __init__(self, model: PlatformModel, params: config.PdTensionDistribution,
                 model_mass: float | None = None) -> None:
        super().__init__(model, params, model_mass)
        self.clf_rate = 0.0
        self._data = self._build(model, params)
        self.qp = DenseQP(self.m, 6, params.solver)
        self.H = 2.0 * np.eye(self.m)
        self.g = -2.0 * self.tau_mid
        self.lbz, self.ubz = self._tension_box()

    def _build(self, model: PlatformModel, p: config.PdTensionDistribution) -> ca.Function:
        x, ref, m = ca.SX.sym("x", 12), ca.SX.sym("ref", 18), ca.SX.sym("m")
        q, qd = x[:6], x[6:]
        e = pose_error_sx(q, ref[:6])
        qdd_cmd = ref[12:18] - p.kp * e - p.kd * (qd - ref[6:12])
        w = model.inverse_dynamics(q, qd, qdd_cmd, m)
        V = ca.dot(e, e) + ca.sumsqr(qd - ref[6:12])
        return ca.Function("pd_data", [x, ref, m], [model.structure(q), w, V])

    def _solve(self, t: float, x: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, StepInfo]:
        J, w, V = (np.asarray(v) for v in self._data(x, ref, self.model_mass))
        w = w.ravel()
        res = self.qp.solve(self.H, self.g, J, w, w, self.lbz, self.ubz)
        assert self._hold is not None   # step() sets it before _solve
        tau = res.z if res.ok else self._hold
        return tau, StepInfo(res.ok, float(V.item()), 0.0, 0.0, res.solve_us)
