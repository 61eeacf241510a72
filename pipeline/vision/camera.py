"""Pinhole camera of a nadir-looking quadrotor, eqs. (5.5)-(5.6).

World frame: z up, deck centre at the origin. The camera sits at ``C`` and looks straight down. The
camera axes follow the seed's ``T`` (5.5): camera x = world y, camera y = world x, camera z = -world z,
so a point ``P`` has camera coordinates ``T (P - C)`` with depth ``h - P_z`` for a camera at height h
(the seed writes ``P_z + h`` with its z-axis pointing down). Pixels ``(u, v)`` have their origin at the
top-left corner; (5.6) shifts them to the image centre with y up: ``X_p = u - c_x``, ``Y_p = c_y - v``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

T = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
"""World -> camera axes, the seed's T in (5.5) (a proper rotation, det +1)."""


@dataclass(frozen=True)
class Camera:
    """Intrinsics K of (5.5): focal lengths and principal point in pixels."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def scaled(self, factor: float) -> Camera:
        """The same camera with its image resized by ``factor`` (pixel-centre convention)."""
        return Camera(round(self.width * factor), round(self.height * factor), self.fx * factor,
                      self.fy * factor, (self.cx + 0.5) * factor - 0.5, (self.cy + 0.5) * factor - 0.5)


def camera_from_fov(width: int, height: int, fov_h: float, fov_v: float) -> Camera:
    """K from resolution and full focal angles (rad): ``f_x = (W/2) / tan(fov_h/2)``, centre at the middle.

    The principal point is the image centre in the pixel-centre convention, ``c = (W - 1)/2``.
    """
    if width <= 0 or height <= 0:
        raise ValueError(f"resolution must be positive, got {width}x{height}")
    if not (0 < fov_h < np.pi and 0 < fov_v < np.pi):
        raise ValueError(f"focal angles must be in (0, pi), got {fov_h}, {fov_v}")
    return Camera(int(width), int(height), 0.5 * width / np.tan(0.5 * fov_h),
                  0.5 * height / np.tan(0.5 * fov_v), 0.5 * (width - 1), 0.5 * (height - 1))


def to_camera(points: np.ndarray, cam_pos: np.ndarray) -> np.ndarray:
    """Camera-frame coordinates ``T (P - C)`` of world points (N,3)."""
    return (np.asarray(points, float) - np.asarray(cam_pos, float)) @ T.T


def project(cam: Camera, points: np.ndarray, cam_pos: np.ndarray) -> np.ndarray:
    """Pixel coordinates (N,2) ``(u, v) = (X_c/Z_c, Y_c/Z_c)`` with ``[X_c, Y_c, Z_c] = K T (P - C)``, (5.5)."""
    pc = to_camera(points, cam_pos) @ cam.K.T
    if np.any(pc[:, 2] <= 0):
        raise ValueError("a point lies behind the camera")
    return pc[:, :2] / pc[:, 2:3]


def centred(cam: Camera, uv: np.ndarray) -> np.ndarray:
    """(5.6): ``X_p = u - c_x``, ``Y_p = c_y - v`` (image-centred pixels, y up)."""
    uv = np.asarray(uv, float)
    return np.column_stack([uv[:, 0] - cam.cx, cam.cy - uv[:, 1]])


def rays(cam: Camera, uv: np.ndarray) -> np.ndarray:
    """World-frame viewing rays (N,3) scaled to unit depth: ``T^T K^-1 [u, v, 1]``, so ``P = C + Z ray``."""
    uv = np.asarray(uv, float)
    xn = (uv[:, 0] - cam.cx) / cam.fx
    yn = (uv[:, 1] - cam.cy) / cam.fy
    return np.column_stack([xn, yn, np.ones_like(xn)]) @ T


def ground(cam: Camera, uv: np.ndarray, altitude: float) -> np.ndarray:
    """Central projection of pixels onto the horizontal plane ``altitude`` below the camera, (N,2) world x, y.

    This inverts (5.5)-(5.6) for points at depth ``altitude``: the image in metres, world-aligned, with the
    camera's nadir at the origin.
    """
    return altitude * rays(cam, uv)[:, :2]
