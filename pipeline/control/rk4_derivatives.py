"""One RK4 step of the platform with its exact first and second derivatives, by the chain rule through the stages.

The step of ẋ = f(x, τ, m) over h with τ and m held (plant.py's rk4_sx), with c = (0, ½, ½, 1) and
b = h (1, 2, 2, 1) / 6:

    y₁ = x,   k_i = f(y_i, τ, m),   y_{i+1} = x + c_{i+1} h k_i,   Φ(x, τ, m) = x + Σ_i b_i k_i.

Jacobian (forward through the stages, z = (x, τ, m), E_x = ∂x/∂z = [I 0 0], E_τm = [0 I 0; 0 0 1]):

    Y₁ = E_x,   K_i = f_z(y_i) [Y_i ; E_τm],   Y_{i+1} = E_x + c_{i+1} h K_i,   Φ_z = E_x + Σ_i b_i K_i.

Hessian of λᵀΦ over w = (x, τ) (m is data, never a variable): every y_i is linear in x and the earlier k's, so the
second-order chain rule leaves one term per stage,

    ∇²_w (λᵀΦ) = Σ_i Z_iᵀ ∇²_w (μ_iᵀ f)(y_i, τ, m) Z_i,   Z_i = [Y_i ; 0 I] (the w columns),

with the stage weights μ_i = ∂(λᵀΦ)/∂k_i from the reverse sweep

    μ₄ = b₄ λ,   μ_i = b_i λ + c_{i+1} h f_yᵀ(y_{i+1}) μ_{i+1}.

The stage functions (f; f with K_i; f's Lagrangian Hessian; the congruence Zᵀ D Z) stay calls (CasADi's
``never_inline``) so that each C function a compiler sees stays small: gcc's time at -O1 grows faster than the
size of one function (benchmarks/bench_bound.py measures the compile).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from pipeline.control.plant import rk4_sx
from pipeline.rig.dynamics import NX, PlatformModel

C = (0.0, 0.5, 0.5, 1.0)
B = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)
_CALL = {"never_inline": True}


@dataclass(frozen=True)
class StepFunctions:
    """``step`` (x, τ, m) -> Φ; ``jac_step`` (x, τ, m, Φ) -> (Φ_x, Φ_τ, Φ_m) (CasADi's name and signature for the
    Jacobian of ``step``, so a compiled ``step`` keeps its derivative); ``hess_step`` (x, τ, m, λ) -> the upper
    triangle of ∇²_w (λᵀΦ), w = (x, τ)."""

    step: ca.Function
    jac_step: ca.Function
    hess_step: ca.Function

    def all(self) -> list[ca.Function]:
        return [self.step, self.jac_step, self.hess_step]


def _stage_functions(model: PlatformModel) -> tuple[ca.Function, ca.Function, ca.Function, ca.Function]:
    """f (y, τ, m) -> ẏ; stage (y, Y, τ, m) -> (ẏ, f_y, K = f_z [Y ; E_τm]); fww (y, τ, m, μ) -> ∇²_w (μᵀ f);
    cong (Y, D) -> triu(Zᵀ D Z), Z = [Y ; 0 I]."""
    nu = model.rig.m
    y, tau, m, mu = ca.SX.sym("y", NX), ca.SX.sym("tau", nu), ca.SX.sym("m"), ca.SX.sym("mu", NX)
    Y = ca.SX.sym("Y", NX, NX + nu + 1)
    ydot = model.xdot(y, tau, m)
    f = ca.Function("f", [y, tau, m], [ydot], _CALL)
    J = ca.jacobian(ydot, ca.vertcat(y, tau, m))
    K = J @ ca.vertcat(Y, ca.DM.eye(NX + nu + 1)[NX:, :])
    stage = ca.Function("stage", [y, Y, tau, m], [ydot, J[:, :NX], K], _CALL)
    D = ca.hessian(ca.dot(mu, ydot), ca.vertcat(y, tau))[0]
    fww = ca.Function("fww", [y, tau, m, mu], [D], _CALL)
    Yw, Dsym = ca.SX.sym("Y", NX, NX + nu), ca.SX.sym("D", D.sparsity())
    Z = ca.vertcat(Yw, ca.DM.eye(NX + nu)[NX:, :])
    cong = ca.Function("cong", [Yw, Dsym], [ca.triu(Z.T @ Dsym @ Z)], _CALL)
    return f, stage, fww, cong


def rk4_step_functions(model: PlatformModel, h: float) -> StepFunctions:
    """Φ, its Jacobian and its Lagrangian Hessian (module docstring) as SX Functions for a step of ``h`` seconds."""
    nu = model.rig.m
    f, stage, fww, cong = _stage_functions(model)
    x, tau, m, lam, out = (ca.SX.sym("x", NX), ca.SX.sym("tau", nu), ca.SX.sym("m"), ca.SX.sym("lam", NX),
                           ca.SX.sym("out", NX))
    Ex = ca.DM.eye(NX + nu + 1)[:NX, :]
    step = ca.Function("step", [x, tau, m], [rk4_sx(f, x, h, tau, m)], ["x", "tau", "m"], ["xf"])
    ys, A, Ks = [x], [], []
    Ys: list[ca.DM | ca.SX] = [Ex]
    for i in range(4):
        k, fy, K = stage(ys[i], Ys[i], tau, m)
        A.append(fy)
        Ks.append(K)
        if i < 3:
            ys.append(x + C[i + 1] * h * k)
            Ys.append(Ex + C[i + 1] * h * K)
    Phi_z = Ex + h * sum(b * K for b, K in zip(B, Ks, strict=True))
    jac_step = ca.Function("jac_step", [x, tau, m, out], [Phi_z[:, :NX], Phi_z[:, NX:NX + nu], Phi_z[:, NX + nu]])
    mu = [h * B[3] * lam]                                                # μ₃, then μ₂, μ₁, μ₀ put in front
    for i in (2, 1, 0):
        mu.insert(0, h * B[i] * lam + C[i + 1] * h * (A[i + 1].T @ mu[0]))
    H = ca.triu(fww(x, tau, m, mu[0]))                                    # Z₁ = I
    for i in (1, 2, 3):
        H = H + cong(Ys[i][:, :NX + nu], fww(ys[i], tau, m, mu[i]))
    return StepFunctions(step, jac_step, ca.Function("hess_step", [x, tau, m, lam], [H]))
