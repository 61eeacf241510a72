"""Inverse kinematics (1.1), structure matrix (1.3) and forward kinematics (1.2), vectorised over poses.

Shapes: positions (N,3), rotations (N,3,3); a single pose given as (3,) / (3,3) is promoted to N = 1.
"""
from __future__ import annotations

import functools

import numpy as np

from pipeline.rig.geometry import Rig


def _batch(a: np.ndarray, ndim: int) -> np.ndarray:
    """Promote a single item of ``ndim`` dims to a batch of one."""
    a = np.asarray(a, dtype=float)
    return a[None] if a.ndim == ndim else a


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to (−π, π]: π − ((π − a) mod 2π)."""
    return np.pi - np.mod(np.pi - np.asarray(a), 2.0 * np.pi)


def rotation_rpy(rpy: np.ndarray) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), rpy = [roll, pitch, yaw] (rad); (N,3) or (3,) -> (N,3,3)."""
    rpy = _batch(rpy, 1)
    cr, sr = np.cos(rpy[:, 0]), np.sin(rpy[:, 0])
    cp, sp = np.cos(rpy[:, 1]), np.sin(rpy[:, 1])
    cy, sy = np.cos(rpy[:, 2]), np.sin(rpy[:, 2])
    R = np.empty((rpy.shape[0], 3, 3))
    R[:, 0, 0] = cy * cp
    R[:, 0, 1] = cy * sp * sr - sy * cr
    R[:, 0, 2] = cy * sp * cr + sy * sr
    R[:, 1, 0] = sy * cp
    R[:, 1, 1] = sy * sp * sr + cy * cr
    R[:, 1, 2] = sy * sp * cr - cy * sr
    R[:, 2, 0] = -sp
    R[:, 2, 1] = cp * sr
    R[:, 2, 2] = cp * cr
    return R


def rpy_from_rotation(R: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rotation_rpy` for |pitch| < 90 deg; (N,3,3) or (3,3) -> (N,3)."""
    R = _batch(R, 2)
    roll = np.arctan2(R[:, 2, 1], R[:, 2, 2])
    pitch = np.arcsin(np.clip(-R[:, 2, 0], -1.0, 1.0))
    yaw = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    return np.column_stack([roll, pitch, yaw])


def quaternion_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w), w >= 0, of one rotation matrix (Shepperd's method)."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = np.array([(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.zeros(4)
        q[i], q[j], q[k], q[3] = 0.25 * s, (R[j, i] + R[i, j]) / s, (R[k, i] + R[i, k]) / s, (R[k, j] - R[j, k]) / s
    return -q if q[3] < 0 else q


def attachments_world(rig: Rig, R: np.ndarray) -> np.ndarray:
    """R b_i (N,8,3): attachment points relative to the platform CoM, world axes."""
    return np.einsum("nij,kj->nki", _batch(R, 2), rig.attachments)


def cable_vectors(rig: Rig, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Cable vectors, eq. (1.1): l_i = a_i - R b_i - p (attachment -> pulley); (N,8,3)."""
    p = _batch(p, 1)
    return rig.pulleys[None] - attachments_world(rig, R) - p[:, None, :]


def cable_lengths(rig: Rig, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """|l_i| (N,8)."""
    return np.linalg.norm(cable_vectors(rig, p, R), axis=-1)


def structure_matrix(rig: Rig, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Structure matrix J, eq. (1.3): column i = [u_i ; (R b_i) x u_i], u_i = l_i/|l_i|; f = J tau. (N,6,8)."""
    rb = attachments_world(rig, R)
    l = rig.pulleys[None] - rb - _batch(p, 1)[:, None, :]
    u = l / np.linalg.norm(l, axis=-1, keepdims=True)
    return np.concatenate([u, np.cross(rb, u)], axis=-1).transpose(0, 2, 1)


class _FKSolver:
    """Levenberg-Marquardt solver for eq. (1.2) on a CasADi residual/Jacobian, built once per rig geometry.

    Unknown x = [p, rpy]; residuals r_i(x) = |a_i - R(rpy) b_i - p| - L_i (m). The seed minimises
    eta = sum_i |v_i| with v_i = |a_i - R b_i - p|^2 - L_i^2; both vanish exactly at the true pose for
    consistent lengths. We minimise 1/2 |r|^2 (8 residuals, 6 unknowns): Gauss-Newton steps
    dx = -(J_r^T J_r + mu I)^-1 J_r^T r with the damping mu adapted by step acceptance, which converges
    quadratically for consistent lengths and gives the least-squares pose for noisy ones. The seed's box
    0 <= p <= d is not imposed during the iteration; the result is checked against it instead.
    """

    def __init__(self, pulleys: np.ndarray, attachments: np.ndarray) -> None:
        import casadi as ca

        x = ca.SX.sym("x", 6)
        L = ca.SX.sym("L", 8)
        r, p_, y = x[3], x[4], x[5]
        Rz = ca.vertcat(ca.horzcat(ca.cos(y), -ca.sin(y), 0), ca.horzcat(ca.sin(y), ca.cos(y), 0),
                        ca.horzcat(0, 0, 1))
        Ry = ca.vertcat(ca.horzcat(ca.cos(p_), 0, ca.sin(p_)), ca.horzcat(0, 1, 0),
                        ca.horzcat(-ca.sin(p_), 0, ca.cos(p_)))
        Rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, ca.cos(r), -ca.sin(r)),
                        ca.horzcat(0, ca.sin(r), ca.cos(r)))
        R = Rz @ Ry @ Rx
        res = ca.vertcat(*[ca.norm_2(ca.DM(pulleys[i]) - R @ ca.DM(attachments[i]) - x[:3]) - L[i]
                           for i in range(8)])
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
def _fk_solver(pulleys: bytes, attachments: bytes) -> _FKSolver:
    return _FKSolver(np.frombuffer(pulleys).reshape(8, 3), np.frombuffer(attachments).reshape(8, 3))


def forward_kinematics(rig: Rig, lengths: np.ndarray, guess_p: np.ndarray | None = None,
                       guess_rpy: np.ndarray | None = None, grad_tol: float = 1e-12,
                       max_residual: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """Forward kinematics, eq. (1.2): the pose (p (3,), rpy (3,)) whose cable lengths best match ``lengths`` (8,).

    Starts from (guess_p, guess_rpy), default the home pose; for noisy lengths the least-squares pose is
    returned. Raises ValueError if the iteration does not reach |J_r^T r| <= grad_tol, ends outside the
    frame's bounding box (the seed's 0 <= p <= d), or leaves a cable-length mismatch above max_residual (m).
    """
    lengths = np.asarray(lengths, dtype=float).reshape(8)
    if not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
        raise ValueError(f"forward_kinematics: cable lengths must be finite and positive, got {lengths}")
    solver = _fk_solver(np.ascontiguousarray(rig.pulleys, dtype=float).tobytes(),
                        np.ascontiguousarray(rig.attachments, dtype=float).tobytes())
    p0 = rig.home if guess_p is None else np.asarray(guess_p, dtype=float).reshape(3)
    rpy0 = np.zeros(3) if guess_rpy is None else np.asarray(guess_rpy, dtype=float).reshape(3)
    x, grad = solver.solve(lengths, np.r_[p0, rpy0])
    finite = bool(np.all(np.isfinite(x)))
    half = rig.frame_size / 2.0
    inside = finite and bool(np.all(np.abs(x[:2]) <= half) and 0.0 <= x[2] <= rig.frame_size)
    mismatch = float(np.max(np.abs(np.asarray(solver.residual_jacobian(x, lengths)[0])))) if finite else np.inf
    if not (grad <= grad_tol and inside and mismatch <= max_residual):
        raise ValueError(f"forward_kinematics: no converged pose inside the frame for lengths {lengths} "
                         f"(|grad| = {grad:.3g}, max length mismatch = {mismatch:.3g} m, x = {x}); "
                         "check the lengths or give a closer guess_p / guess_rpy")
    return x[:3].copy(), rpy_from_rotation(rotation_rpy(x[3:]))[0]
