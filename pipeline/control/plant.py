"""Rigid-body platform dynamics in the trajectory's coordinates, and the fixed-step RK4 plant.

Generalised coordinates q = [p, η] with p the CoM position (world, m) and η = [roll, pitch, yaw] (rad),
R(η) = Rz(yaw) Ry(pitch) Rx(roll); velocities q̇ = [ṗ, η̇] are Euler-angle rates, as in the trajectory.

Body angular velocity ω_b = E_b(η) η̇ with (ZYX Euler angles, φ roll, θ pitch)

    E_b = [[1, 0, −sθ], [0, cφ, sφ cθ], [0, −sφ, cφ cθ]].

Newton–Euler with the cable wrench w = J τ of eq. (1.3) (J at the *actual* pose, world frame, moment
about the CoM) and gravity:

    m p̈ = f − m g e_z,      I_b ω̇_b + ω_b × I_b ω_b = Rᵀ n,      ω̇_b = E_b η̈ + Ė_b η̇.

Solved for q̈ this is control-affine in τ: q̈ = a₀(q, q̇) + B(q) τ with

    a₀ = [−g e_z ; E_b⁻¹(−I_b⁻¹(ω_b × I_b ω_b) − Ė_b η̇)],   B = [U/m ; E_b⁻¹ I_b⁻¹ Rᵀ (R b_i × u_i)].

Premultiplying the rotational row by E_bᵀ gives the Lagrangian form M(q) q̈ + h(q, q̇) = Q(q) τ with
M = blkdiag(m I, E_bᵀ I_b E_b), h = [m g e_z ; E_bᵀ(I_b Ė_b η̇ + ω_b × I_b ω_b)], Q = [I 0 ; 0 E_bᵀ Rᵀ] J.
This replaces the seed's (1.4)–(1.6), whose Coriolis block I_g + ω × I_g is not dimensionally sound; it is
checked against Pinocchio's free-flyer model in tests/control/test_plant.py.

The landed drone (seed §4.1.1) is a point mass at the CoM: it adds to m only (inertia unchanged).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from pipeline.rig.geometry import GRAVITY, Rig

NX = 12
"""State size: x = [q (6), q̇ (6)]."""


def rotation_sx(eta: ca.SX) -> ca.SX:
    """R = Rz(yaw) Ry(pitch) Rx(roll), symbolic."""
    cr, sr, cp, sp, cy, sy = (ca.cos(eta[0]), ca.sin(eta[0]), ca.cos(eta[1]), ca.sin(eta[1]),
                              ca.cos(eta[2]), ca.sin(eta[2]))
    return ca.vertcat(
        ca.horzcat(cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        ca.horzcat(sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        ca.horzcat(-sp, cp * sr, cp * cr))


def euler_rate_body_sx(eta: ca.SX) -> ca.SX:
    """E_b(η) with ω_b = E_b η̇ for R = Rz Ry Rx."""
    cr, sr, cp, sp = ca.cos(eta[0]), ca.sin(eta[0]), ca.cos(eta[1]), ca.sin(eta[1])
    return ca.vertcat(ca.horzcat(1, 0, -sp), ca.horzcat(0, cr, sr * cp), ca.horzcat(0, -sr, cr * cp))


def euler_rate_body_inv_sx(eta: ca.SX) -> ca.SX:
    """E_b(η)⁻¹ (singular at pitch = ±90°)."""
    cr, sr, cp, tp = ca.cos(eta[0]), ca.sin(eta[0]), ca.cos(eta[1]), ca.tan(eta[1])
    return ca.vertcat(ca.horzcat(1, sr * tp, cr * tp), ca.horzcat(0, cr, -sr), ca.horzcat(0, sr / cp, cr / cp))


def structure_matrix_sx(rig: Rig, p: ca.SX, R: ca.SX) -> ca.SX:
    """J (6×8), eq. (1.3): column i = [u_i ; (R b_i) × u_i], u_i = (a_i − R b_i − p)/|·|."""
    cols = []
    for a, b in zip(rig.pulleys, rig.attachments):
        rb = R @ ca.DM(b)
        l = ca.DM(a) - rb - p
        u = l / ca.norm_2(l)
        cols.append(ca.vertcat(u, ca.cross(rb, u)))
    return ca.horzcat(*cols)


@dataclass(frozen=True)
class PlatformModel:
    """Symbolic rigid-body model of one rig (CasADi Functions built once per instance)."""

    rig: Rig
    gravity: float = GRAVITY

    @cached_property
    def _syms(self) -> dict[str, ca.SX]:
        q, qd, m = ca.SX.sym("q", 6), ca.SX.sym("qd", 6), ca.SX.sym("m")
        p, eta, etad = q[:3], q[3:], qd[3:]
        R = rotation_sx(eta)
        Eb, Ebi = euler_rate_body_sx(eta), euler_rate_body_inv_sx(eta)
        Ib = ca.DM(np.asarray(self.rig.inertia, dtype=float))
        Ibi = ca.DM(np.linalg.inv(self.rig.inertia))
        w = ca.SX.sym("w", 3)
        Ebdot_etad = ca.substitute(ca.jtimes(Eb @ w, eta, etad), w, etad)   # Ė_b η̇
        wb = Eb @ etad
        gyro = ca.cross(wb, Ib @ wb)
        J = structure_matrix_sx(self.rig, p, R)
        ez = ca.DM([0.0, 0.0, 1.0])
        a0 = ca.vertcat(-self.gravity * ez, Ebi @ (-(Ibi @ gyro) - Ebdot_etad))
        B = ca.vertcat(J[:3, :] / m, Ebi @ Ibi @ R.T @ J[3:, :])
        M = ca.diagcat(m * ca.DM.eye(3), Eb.T @ Ib @ Eb)
        h = ca.vertcat(m * self.gravity * ez, Eb.T @ (Ib @ Ebdot_etad + gyro))
        Q = ca.vertcat(J[:3, :], Eb.T @ R.T @ J[3:, :])
        return dict(q=q, qd=qd, m=m, R=R, J=J, a0=a0, B=B, M=M, h=h, Q=Q, wb=wb, Eb=Eb,
                    Ebdot_etad=Ebdot_etad)

    def sx(self, name: str) -> ca.SX:
        """A symbolic expression of the model (inputs ``q``, ``qd``, ``m``)."""
        return self._syms[name]

    @cached_property
    def affine(self) -> ca.Function:
        """(q, q̇, m) -> (a₀ (6), B (6×8)) with q̈ = a₀ + B τ."""
        s = self._syms
        return ca.Function("affine", [s["q"], s["qd"], s["m"]], [s["a0"], s["B"]],
                           ["q", "qd", "m"], ["a0", "B"])

    @cached_property
    def lagrangian(self) -> ca.Function:
        """(q, q̇, m) -> (M (6×6), h (6), Q (6×8)) with M q̈ + h = Q τ."""
        s = self._syms
        return ca.Function("lagrangian", [s["q"], s["qd"], s["m"]], [s["M"], s["h"], s["Q"]],
                           ["q", "qd", "m"], ["M", "h", "Q"])

    @cached_property
    def structure(self) -> ca.Function:
        """q -> J (6×8) at pose q (world-frame wrench about the CoM)."""
        s = self._syms
        return ca.Function("J", [s["q"]], [s["J"]])

    @cached_property
    def xdot(self) -> ca.Function:
        """(x, τ, m) -> ẋ = [q̇ ; a₀ + B τ]."""
        s = self._syms
        x, tau = ca.vertcat(s["q"], s["qd"]), ca.SX.sym("tau", 8)
        return ca.Function("xdot", [x, tau, s["m"]], [ca.vertcat(s["qd"], s["a0"] + s["B"] @ tau)])

    @cached_property
    def inverse_dynamics(self) -> ca.Function:
        """(q, q̇, q̈, m) -> the world-frame wrench w = J τ the cables must supply for acceleration q̈:

        w = [m (p̈ + g e_z) ; R (I_b (E_b η̈ + Ė_b η̇) + ω_b × I_b ω_b)]   (Newton–Euler, cf. eq. (1.4)).
        """
        s = self._syms
        qdd = ca.SX.sym("qdd", 6)
        Ib = ca.DM(np.asarray(self.rig.inertia, dtype=float))
        wb = s["wb"]
        wdot = s["Eb"] @ qdd[3:] + s["Ebdot_etad"]
        w = ca.vertcat(s["m"] * (qdd[:3] + ca.DM([0.0, 0.0, self.gravity])),
                       s["R"] @ (Ib @ wdot + ca.cross(wb, Ib @ wb)))
        return ca.Function("inverse_dynamics", [s["q"], s["qd"], qdd, s["m"]], [w],
                           ["q", "qd", "qdd", "m"], ["w"])

    def accel(self, x: np.ndarray, tau: np.ndarray, mass: float) -> np.ndarray:
        """q̈ (6,) at state x (12,) under tensions τ (8,) with platform mass ``mass``."""
        return np.asarray(self.xdot(x, tau, mass)).ravel()[6:]


def rk4_sx(f: ca.Function, x: ca.SX, dt: float, *held: ca.SX) -> ca.SX:
    """One classical RK4 step of ẋ = f(x, *held) with the inputs held: x + dt/6 (k₁ + 2k₂ + 2k₃ + k₄)."""
    k1 = f(x, *held)
    k2 = f(x + 0.5 * dt * k1, *held)
    k3 = f(x + 0.5 * dt * k2, *held)
    k4 = f(x + dt * k3, *held)
    return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def rk4_step(model: PlatformModel, dt: float) -> ca.Function:
    """One classical RK4 step of length dt with τ and m held: (x, τ, m) -> x⁺."""
    x, tau, m = ca.SX.sym("x", NX), ca.SX.sym("tau", 8), ca.SX.sym("m")
    return ca.Function("rk4", [x, tau, m], [rk4_sx(model.xdot, x, dt, tau, m)])


class Plant:
    """Fixed-step RK4 integration of the platform, n_sub steps of dt per call (tensions held, ZOH).

    ``advance(x, tau, masses)`` integrates len(masses) steps of dt with the platform mass of each step
    (the drone landing switches it) and returns the states after each step, (n, 12). One compiled
    CasADi ``mapaccum`` per distinct n keeps the per-step Python overhead out of the loop.
    """

    def __init__(self, model: PlatformModel, dt: float) -> None:
        if not dt > 0:
            raise ValueError(f"Plant: dt must be > 0, got {dt}")
        self.model, self.dt = model, float(dt)
        self._step = rk4_step(model, self.dt)
        self._accum: dict[int, ca.Function] = {}

    def _fn(self, n: int) -> ca.Function:
        if n not in self._accum:
            self._accum[n] = self._step.mapaccum("plant", n)
        return self._accum[n]

    def advance(self, x: np.ndarray, tau: np.ndarray, masses: np.ndarray) -> np.ndarray:
        """States after each of the len(masses) steps, (n, 12)."""
        masses = np.asarray(masses, dtype=float).reshape(1, -1)
        n = masses.shape[1]
        taus = np.repeat(np.asarray(tau, dtype=float).reshape(8, 1), n, axis=1)
        return np.asarray(self._fn(n)(x, taus, masses)).T

