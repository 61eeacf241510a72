"""Scalar roll-pitch-yaw rotations of the deck, R = Rz(yaw) Ry(pitch) Rx(roll) (the project's pose convention).

:func:`pipeline.rig.kinematics.rotation_rpy` is the vectorised closed form of the same matrix; the two agree
to rounding (1 ulp), and the camera stage's numbers are computed with these.
"""
from __future__ import annotations

import numpy as np


def rot_x(a: float) -> np.ndarray:
    """Rx(a) = [[1, 0, 0], [0, c, −s], [0, s, c]]."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """Ry(a) = [[c, 0, s], [0, 1, 0], [−s, 0, c]]."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """Rz(a) = [[c, −s, 0], [s, c, 0], [0, 0, 1]]."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), deck -> world."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def rpy_from_matrix(R: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll); pitch in [-pi/2, pi/2]."""
    roll = np.arctan2(R[2, 1], R[2, 2])
    pitch = np.arctan2(-R[2, 0], np.hypot(R[2, 1], R[2, 2]))
    yaw = np.arctan2(R[1, 0], R[0, 0])
    return np.array([roll, pitch, yaw])


def tilt(R: np.ndarray) -> float:
    """Angle between the deck normal R e_z and the world vertical (rad)."""
    return float(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))


def rotations_rpy(rpy: np.ndarray) -> np.ndarray:
    """(N,3,3) rotations of (N,3) roll/pitch/yaw rows."""
    return np.array([rotation_rpy(*a) for a in np.asarray(rpy, float)])
