"""3-1-3 Euler angles from the corrected ellipse (§5.2.3), quaternion, and roll/pitch/yaw.

The deck orientation is ``R = Rz(alpha) Rx(beta) Rz(gamma)`` (Fig. 5.5): Rz(gamma) turns the circle in its
own plane (only the bow moves), Rx(beta) tilts it about the x-axis, Rz(alpha) turns the tilted circle.
Seen orthographically (the corrected image of §5.2.2) the circle is an ellipse with semi-major axis r along
``alpha`` and semi-minor axis ``b = r cos(beta)``:

- first rotation ``alpha = phi``, the major-axis angle (5.4);
- second rotation ``beta = sign(Y''_z) arccos(b / r)`` (Fig. 5.8); the sign, ambiguous in an orthographic
  view (Fig. 5.4), comes from the shift of the distorted ellipse's centre toward the nearer half; below
  ``SMALL_BETA`` the triangle's other leg (the ring's height, first-order in the perspective) is used;
- third rotation ``gamma``: angle from the major axis OX' to the bow vector OX'' in the deck plane
  (Fig. 5.9), sign from the y-component of OX''. The seed's law-of-cosines form
  ``arccos((2r^2 - |OX' - OX''|^2) / 2r^2)`` loses half the digits near gamma = 0, so the same angle is
  taken as ``atan2`` of the de-rotated bow vector.
"""
from __future__ import annotations

import numpy as np

from pipeline.rig.rotation import elementary
from pipeline.vision.ellipse import Ellipse

SMALL_BETA = np.radians(2.0)
"""Below this tilt the seed's arccos(b/r) is ill-conditioned (d beta = d(b/r) / sin beta, and for exact data
half the digits are lost as beta -> 0); the other leg of the Fig. 5.8 triangle is used instead."""


def beta_sign(distorted_centre: np.ndarray, minor_dir: np.ndarray) -> float:
    """Sign of beta from the ellipse-centre shift (§5.2.2): +1 if the distorted ellipse's centre lies on the
    +minor-axis side of the centre marker (that half is nearer the camera, so it looks larger)."""
    return 1.0 if float(np.dot(distorted_centre, minor_dir)) >= 0.0 else -1.0


def angles_313(corrected: Ellipse, ring: np.ndarray, bow: np.ndarray, sign: float) -> np.ndarray:
    """(alpha, beta, gamma) from the corrected ellipse, the corrected ring (N,3) and bow vector OX'' (3,)
    (world axes, from the centre marker), and the sign of beta from the centre shift.

    Tilted (arccos(b/r) >= SMALL_BETA): the seed's alpha = phi, beta = sign arccos(b/r) with r = p.
    Nearly level: the ring's heights over the deck plane, least squares ``z = g . (x, y)``, give the
    steepest-ascent direction g/|g|, which is the +minor axis, and the vertical leg of Fig. 5.8:
    beta = atan|g| > 0, alpha = angle(g) - pi/2. Both branches are exact for exact data.
    """
    beta_axes = float(np.arccos(np.clip(corrected.q / corrected.p, -1.0, 1.0)))
    if beta_axes >= SMALL_BETA:
        alpha, beta = corrected.phi, sign * beta_axes
    else:
        ring = np.asarray(ring, float)
        g = np.linalg.lstsq(ring[:, :2], ring[:, 2], rcond=None)[0]
        slope = float(np.hypot(*g))
        alpha = float(np.arctan2(g[1], g[0]) - 0.5 * np.pi) if slope > 0 else 0.0
        beta = float(np.arctan(slope))
    v = elementary("x", -beta) @ elementary("z", -alpha) @ np.asarray(bow, float)
    gamma = float(np.arctan2(v[1], v[0]))
    return np.array([alpha, beta, gamma])


def matrix_313(angles: np.ndarray) -> np.ndarray:
    """R = Rz(alpha) Rx(beta) Rz(gamma)."""
    a, b, g = angles
    return elementary("z", a) @ elementary("x", b) @ elementary("z", g)


def quaternion_313(angles: np.ndarray) -> np.ndarray:
    """Unit quaternion [q0, q1, q2, q3] (scalar first) of ``Rz(alpha) Rx(beta) Rz(gamma)``.

    The seed's printed formula is this one with alpha and gamma exchanged (it is ``Rz(gamma) Rx(beta)
    Rz(alpha)``); we keep the order that matches the geometry of §5.2.3.
    """
    a, b, g = 0.5 * np.asarray(angles, float)
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    return np.array([ca * cb * cg - sa * cb * sg,
                     ca * sb * cg + sa * sb * sg,
                     sa * sb * cg - ca * sb * sg,
                     ca * cb * sg + sa * cb * cg])


def rpy_from_quaternion(q: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll) from [q0, q1, q2, q3].

    The seed's roll and yaw formulas; its pitch ``asin(2(q1 q3 - q0 q2))`` has the opposite sign of the pitch of
    this convention, so pitch is ``asin(2(q0 q2 - q1 q3))`` (clipped to [-1, 1]).
    """
    q0, q1, q2, q3 = q
    roll = np.arctan2(2 * (q0 * q1 + q2 * q3), 1 - 2 * (q1 * q1 + q2 * q2))
    pitch = np.arcsin(np.clip(2 * (q0 * q2 - q1 * q3), -1.0, 1.0))
    yaw = np.arctan2(2 * (q0 * q3 + q1 * q2), 1 - 2 * (q2 * q2 + q3 * q3))
    return np.array([roll, pitch, yaw])
