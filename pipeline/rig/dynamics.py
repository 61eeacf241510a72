"""Platform rigid-body dynamics in the pose coordinates r = [p, rpy], the corrected form of eq. (1.4).

Newton-Euler about the CoM, world axes, with the cable wrench f = J tau (1.3) on the left:

    m p_dd                         = F - m g e_z
    I_w omega_dot + omega x (I_w omega) = M,        I_w = R I_b R^T

and the Euler-rate kinematics omega = E(rpy) rpy_d, omega_dot = E rpy_dd + E_dot rpy_d, give

    J tau = M(r) r_dd + C(r, r_d) r_d + G,
    M = [[m I, 0], [0, I_w E]],   C = [[0, 0], [0, I_w E_dot + [omega]x I_w E]],   G = [0, 0, m g, 0, 0, 0].

The seed's M = diag(m I, I_g) and C block "I_g + omega x I_g" are dimensionally inconsistent; this is the
standard rigid-body form (checked against Pinocchio's RNEA in the tests). M is not symmetric because the
left side is a Cartesian wrench while the coordinates are Euler angles; it is singular at pitch = +-90 deg.
Shapes: rpy (N,3) or (3,), velocities/accelerations (N,6) or (6,); results carry the leading N.
"""
from __future__ import annotations

import numpy as np

from pipeline.rig.geometry import Rig
from pipeline.rig.kinematics import _batch, rotation_rpy
from pipeline.rig.statics import gravity_wrench


def skew(v: np.ndarray) -> np.ndarray:
    """[v]x (N,3,3) with [v]x w = v x w."""
    v = _batch(v, 1)
    S = np.zeros(v.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2] = -v[..., 2], v[..., 1]
    S[..., 1, 0], S[..., 1, 2] = v[..., 2], -v[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -v[..., 1], v[..., 0]
    return S


def euler_rate_matrix(rpy: np.ndarray) -> np.ndarray:
    """E (N,3,3) with omega_world = E(rpy) [roll_d, pitch_d, yaw_d] for R = Rz(yaw) Ry(pitch) Rx(roll).

    omega = yaw_d e_z + pitch_d Rz e_y + roll_d Rz Ry e_x:
    E = [[c_y c_p, -s_y, 0], [s_y c_p, c_y, 0], [-s_p, 0, 1]].
    """
    rpy = _batch(rpy, 1)
    cp, sp = np.cos(rpy[:, 1]), np.sin(rpy[:, 1])
    cy, sy = np.cos(rpy[:, 2]), np.sin(rpy[:, 2])
    E = np.zeros((rpy.shape[0], 3, 3))
    E[:, 0, 0], E[:, 0, 1] = cy * cp, -sy
    E[:, 1, 0], E[:, 1, 1] = sy * cp, cy
    E[:, 2, 0], E[:, 2, 2] = -sp, 1.0
    return E


def euler_rate_matrix_dot(rpy: np.ndarray, rpy_dot: np.ndarray) -> np.ndarray:
    """dE/dt (N,3,3) = dE/dpitch pitch_d + dE/dyaw yaw_d."""
    rpy, rd = _batch(rpy, 1), _batch(rpy_dot, 1)
    cp, sp = np.cos(rpy[:, 1]), np.sin(rpy[:, 1])
    cy, sy = np.cos(rpy[:, 2]), np.sin(rpy[:, 2])
    pd, yd = rd[:, 1], rd[:, 2]
    Ed = np.zeros((max(rpy.shape[0], rd.shape[0]), 3, 3))
    Ed[:, 0, 0] = -cy * sp * pd - sy * cp * yd
    Ed[:, 0, 1] = -cy * yd
    Ed[:, 1, 0] = -sy * sp * pd + cy * cp * yd
    Ed[:, 1, 1] = -sy * yd
    Ed[:, 2, 0] = -cp * pd
    return Ed


def angular_velocity(rpy: np.ndarray, rpy_dot: np.ndarray) -> np.ndarray:
    """omega_world (N,3) = E rpy_d."""
    return np.einsum("nij,nj->ni", euler_rate_matrix(rpy), _batch(rpy_dot, 1))


def inertia_world(rig: Rig, rpy: np.ndarray, inertia: np.ndarray | None = None) -> np.ndarray:
    """I_w = R I_b R^T (N,3,3); ``inertia`` overrides the rig's body-frame inertia."""
    R = rotation_rpy(rpy)
    I_b = rig.inertia if inertia is None else np.asarray(inertia, dtype=float)
    return np.einsum("nij,jk,nlk->nil", R, I_b, R)


def mass_matrix(rig: Rig, rpy: np.ndarray, mass: float | None = None,
                inertia: np.ndarray | None = None) -> np.ndarray:
    """M(r) (N,6,6) = [[m I, 0], [0, I_w E]]: maps r_dd to the wrench (see module docstring)."""
    m = rig.mass if mass is None else float(mass)
    IwE = np.einsum("nij,njk->nik", inertia_world(rig, rpy, inertia), euler_rate_matrix(rpy))
    M = np.zeros((IwE.shape[0], 6, 6))
    M[:, :3, :3] = m * np.eye(3)
    M[:, 3:, 3:] = IwE
    return M


def coriolis_matrix(rig: Rig, rpy: np.ndarray, rpy_dot: np.ndarray,
                    inertia: np.ndarray | None = None) -> np.ndarray:
    """C(r, r_d) (N,6,6) = [[0, 0], [0, I_w E_dot + [omega]x I_w E]], so C r_d = [0; I_w E_dot rpy_d + omega x I_w omega]."""
    Iw = inertia_world(rig, rpy, inertia)
    E = euler_rate_matrix(rpy)
    omega = np.einsum("nij,nj->ni", E, _batch(rpy_dot, 1))
    block = (np.einsum("nij,njk->nik", Iw, euler_rate_matrix_dot(rpy, rpy_dot))
             + np.einsum("nij,njk,nkl->nil", skew(omega), Iw, E))
    C = np.zeros((block.shape[0], 6, 6))
    C[:, 3:, 3:] = block
    return C


def inverse_dynamics(rig: Rig, pose: np.ndarray, vel: np.ndarray, acc: np.ndarray, mass: float | None = None,
                     inertia: np.ndarray | None = None) -> np.ndarray:
    """Wrench J tau (N,6) needed for (pose, vel, acc) in [p, rpy] coordinates: M r_dd + C r_d + G."""
    pose, vel, acc = _batch(pose, 1), _batch(vel, 1), _batch(acc, 1)
    M = mass_matrix(rig, pose[:, 3:], mass, inertia)
    C = coriolis_matrix(rig, pose[:, 3:], vel[:, 3:], inertia)
    return (np.einsum("nij,nj->ni", M, acc) + np.einsum("nij,nj->ni", C, vel)
            + gravity_wrench(rig, mass)[None])


def forward_dynamics(rig: Rig, pose: np.ndarray, vel: np.ndarray, wrench: np.ndarray, mass: float | None = None,
                     inertia: np.ndarray | None = None) -> np.ndarray:
    """Acceleration r_dd (N,6) = M^-1 (J tau - C r_d - G), eq. (1.5)-(1.6) with the corrected M, C."""
    pose, vel = _batch(pose, 1), _batch(vel, 1)
    M = mass_matrix(rig, pose[:, 3:], mass, inertia)
    C = coriolis_matrix(rig, pose[:, 3:], vel[:, 3:], inertia)
    rhs = _batch(wrench, 1) - np.einsum("nij,nj->ni", C, vel) - gravity_wrench(rig, mass)[None]
    return np.linalg.solve(M, rhs[..., None])[..., 0]
