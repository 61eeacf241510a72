"""Inverse kinematics (1.1), structure matrix (1.3) and forward kinematics (1.2), vectorised over poses.

Shapes: positions (N,3), rotations (N,3,3); a single pose given as (3,) / (3,3) is promoted to N = 1.
"""
from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any

import numpy as np

from pipeline.rig.rotation import quaternion_xyzw, rotation_rpy, rotation_sx, rpy_from_rotation

if TYPE_CHECKING:  # the model's type only: geometry checks J at home with this module
    from pipeline.rig.geometry import Rig

__all__ = ["attachments_world", "cable_lengths", "cable_vectors", "forward_kinematics", "quaternion_xyzw",
           "rotation_rpy", "rpy_from_rotation", "structure_matrix", "structure_matrix_sx", "wrap_angle"]


def _batch(a: np.ndarray, ndim: int) -> np.ndarray:
    """Promote a single item of ``ndim`` dims to a batch of one."""
    a = np.asarray(a, dtype=float)
    return a[None] if a.ndim == ndim else a


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to (−π, π]: π − ((π − a) mod 2π)."""
    return np.pi - np.mod(np.pi - np.asarray(a), 2.0 * np.pi)


def attachments_world(rig: Rig, R: np.ndarray) -> np.ndarray:
    """R b_i (N,m,3): attachment points relative to the body origin, world axes."""
    return np.einsum("nij,kj->nki", _batch(R, 2), rig.attachments)


def cable_vectors(rig: Rig, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Cable vectors, eq. (1.1): l_i = a_i - R b_i - p (attachment -> pulley); (N,m,3)."""
    p = _batch(p, 1)
    return rig.pulleys[None] - attachments_world(rig, R) - p[:, None, :]


def cable_lengths(rig: Rig, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """|l_i| (N,m)."""
    return np.linalg.norm(cable_vectors(rig, p, R), axis=-1)


def structure_matrix(rig: Rig, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Structure matrix J, eq. (1.3): column i = [u_i ; (R b_i) x u_i], u_i = l_i/|l_i|; f = J tau. (N,6,m).

    The wrench f is about the body origin, world axes. :func:`structure_matrix_sx` is the symbolic twin.
    """
    rb = attachments_world(rig, R)
    ell = rig.pulleys[None] - rb - _batch(p, 1)[:, None, :]
    u = ell / np.linalg.norm(ell, axis=-1, keepdims=True)
    return np.concatenate([u, np.cross(rb, u)], axis=-1).transpose(0, 2, 1)


def cable_vectors_sx(rig: Rig, p: Any, R: Any) -> tuple[Any, Any]:
    """(l (3×m), R b (3×m)) of eq. (1.1) for symbolic CasADi p (3) and R (3×3): l_i = a_i − R b_i − p."""
    import casadi as ca

    rb = R @ ca.DM(rig.attachments.T)
    return ca.DM(rig.pulleys.T) - rb - ca.repmat(p, 1, rig.pulleys.shape[0]), rb


def structure_matrix_sx(rig: Rig, p: Any, R: Any) -> Any:
    """J (6×m) of :func:`structure_matrix` for symbolic CasADi p (3) and R (3×3)."""
    import casadi as ca

    ell, rb = cable_vectors_sx(rig, p, R)
    u = ell / ca.repmat(ca.sqrt(ca.sum1(ell * ell)), 3, 1)
    return ca.vertcat(u, ca.horzcat(*[ca.cross(rb[:, i], u[:, i]) for i in range(ell.shape[1])]))


class _FKSolver:
    """Levenberg-Marquardt solver for eq. (1.2) on a CasADi residual/Jacobian, built once per rig geometry.

    Unknown x = [p, rpy]; residuals r_i(x) = |a_i - R(rpy) b_i - p| - L_i (m). The seed minimises
    eta = sum_i |v_i| with v_i = |a_i - R b_i - p|^2 - L_i^2; both vanish exactly at the true pose for
    consistent lengths. We minimise 1/2 |r|^2 (m residuals, 6 unknowns): Gauss-Newton steps
    dx = -(J_r^T J_r + mu I)^-1 J_r^T r with the damping mu adapted by step acceptance, which converges
    quadratically for consistent lengths and gives the least-squares pose for noisy ones. The seed's box
    0 <= p <= d is not imposed during the iteration; the result is checked against it instead.
    """

    def __init__(self, pulleys: np.ndarray, attachments: np.ndarray) -> None:
        import casadi as ca

        x = ca.SX.sym("x", 6)
        L = ca.SX.sym("L", pulleys.shape[0])
        R = rotation_sx(x[3:])
        rb = R @ ca.DM(attachments.T)
        ell = ca.DM(pulleys.T) - rb - ca.repmat(x[:3], 1, pulleys.shape[0])
        res = ca.sqrt(ca.sum1(ell * ell)).T - L
        self.residual_jacobian = ca.Function("fk_residual", [x, L], [res, ca.jacobian(res, x)])

    def solve(self, lengths: np.ndarray, x0: np.ndarray, max_iter: int = 100) -> tuple[np.ndarray, float]:
        """Return (x, max |J_r^T r|) after at most ``max_iter`` iterations."""
        x = np.array(x0, dtype=float)
        r, Jr = (np.asarray(v) for v in self.residual_jacobian(x, lengths))
        r = r.ravel()
        cost, mu = r @ r, 1e-6
        grad = Jr.T @ r
        for _ in range(max_iter):
            if np.max(np.abs(grad)) <= 1e-15:
                break
            step = np.linalg.solve(Jr.T @ Jr + mu * np.eye(6), -grad)
            r_new, J_new = (np.asarray(v) for v in self.residual_jacobian(x + step, lengths))
            r_new = r_new.ravel()
            if np.all(np.isfinite(r_new)) and r_new @ r_new <= cost:
                stalled = cost - r_new @ r_new <= 1e-14 * cost  # inconsistent lengths: the least-squares floor
                x, r, Jr, cost = x + step, r_new, J_new, r_new @ r_new
                grad = Jr.T @ r
                mu = max(mu / 10.0, 1e-12)
                if np.max(np.abs(step)) <= 1e-15 or stalled:
                    break
            else:
                mu *= 10.0
                if mu > 1e6:
                    break
        return x, float(np.max(np.abs(grad)))


@functools.lru_cache(maxsize=32)
def _fk_solver(rig: Rig) -> _FKSolver:
    """The compiled solver of ``rig`` (hashable by identity: a run builds its rig once, pipeline/rig/families.py)."""
    return _FKSolver(rig.pulleys, rig.attachments)


def forward_kinematics(rig: Rig, lengths: np.ndarray, guess_p: np.ndarray | None = None,
                       guess_rpy: np.ndarray | None = None, grad_tol: float = 1e-12,
                       max_residual: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """Forward kinematics, eq. (1.2): the pose (p (3,), rpy (3,)) whose cable lengths best match ``lengths`` (m,).

    Starts from (guess_p, guess_rpy), default the home pose; for noisy lengths the least-squares pose is
    returned. Raises ValueError if the iteration does not reach |J_r^T r| <= grad_tol, ends outside the
    frame's bounding box (the seed's 0 <= p <= d, :attr:`Rig.bounds`), or leaves a cable-length mismatch above
    max_residual (m).
    """
    lengths = np.asarray(lengths, dtype=float).reshape(rig.m)
    if not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
        raise ValueError(f"forward_kinematics: cable lengths must be finite and positive, got {lengths}")
    solver = _fk_solver(rig)
    p0 = rig.home if guess_p is None else np.asarray(guess_p, dtype=float).reshape(3)
    rpy0 = rig.home_rpy if guess_rpy is None else np.asarray(guess_rpy, dtype=float).reshape(3)
    x, grad = solver.solve(lengths, np.r_[p0, rpy0])
    finite = bool(np.all(np.isfinite(x)))
    inside = finite and bool(np.all((rig.bounds[:, 0] <= x[:3]) & (x[:3] <= rig.bounds[:, 1])))
    mismatch = float(np.max(np.abs(np.asarray(solver.residual_jacobian(x, lengths)[0])))) if finite else np.inf
    if not (grad <= grad_tol and inside and mismatch <= max_residual):
        raise ValueError(f"forward_kinematics: no converged pose inside the frame for lengths {lengths} "
                         f"(|grad| = {grad:.3g}, max length mismatch = {mismatch:.3g} m, x = {x}); "
                         "check the lengths or give a closer guess_p / guess_rpy")
    return x[:3].copy(), rpy_from_rotation(rotation_rpy(x[3:]))[0]
