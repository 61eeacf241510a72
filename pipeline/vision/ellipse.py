"""Ellipse from marker positions: conic fit with 5 unknowns (5.3) and centre, semi-axes, tilt (5.4).

Conic (5.2): ``a x^2 + b xy + c y^2 + d x + e y + f = 0``. The seed's closed forms (5.4) are the standard
ones for the half-coefficient form ``A x^2 + 2B xy + C y^2 + 2D x + 2F y + G = 0``; as printed they mix the
two conventions (``m`` uses the constant ``f`` where the y-coefficient belongs, and a parenthesis of the
axis denominators is misplaced). We apply them with ``A = a, B = b/2, C = c, D = d/2, F = e/2, G = f``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.vision.invalid import InvalidFrame


@dataclass(frozen=True)
class Conic:
    """Coefficients (a, b, c, d, e, f) of (5.2)."""

    a: float
    b: float
    c: float
    d: float
    e: float
    f: float

    def __call__(self, p: np.ndarray) -> np.ndarray:
        x, y = np.asarray(p, float).T
        return self.a * x * x + self.b * x * y + self.c * y * y + self.d * x + self.e * y + self.f


@dataclass(frozen=True)
class Ellipse:
    """Centre (m, n), semi-major p >= semi-minor q, major-axis angle phi in (-pi/2, pi/2] from the x-axis."""

    centre: np.ndarray
    p: float
    q: float
    phi: float

    @property
    def theta(self) -> float:
        """Minor-axis angle from the x-axis, (-pi/2, pi/2] (the seed's theta). The seed's ``phi = sign(theta)
        (pi/2 - |theta|)`` mirrors the axis (it gives -phi); the major-axis angle is kept directly as ``phi``."""
        t = self.phi + 0.5 * np.pi
        return float(t - np.pi if t > 0.5 * np.pi else t)

    @property
    def major_dir(self) -> np.ndarray:
        return np.array([np.cos(self.phi), np.sin(self.phi)])

    @property
    def minor_dir(self) -> np.ndarray:
        return np.array([-np.sin(self.phi), np.cos(self.phi)])


def fit_conic(points: np.ndarray) -> Conic:
    """Least-squares solution of (5.3): ``[xy, y^2, x, y, 1] [b', c', d', e', f']^T = -x^2`` with a = 1.

    Needs at least 5 points not on a degenerate conic. The points are scaled to unit RMS radius before the
    solve (and the coefficients scaled back), which changes nothing in exact arithmetic.
    """
    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 5:
        raise InvalidFrame("too_few_markers", f"conic (5.3) needs >= 5 points, got {len(pts)}")
    s = float(np.sqrt(np.mean(np.sum(pts * pts, axis=1))))
    if not np.isfinite(s) or s == 0.0:
        raise InvalidFrame("degenerate_conic", "all points coincide")
    x, y = (pts / s).T
    M = np.column_stack([x * y, y * y, x, y, np.ones_like(x)])
    sv = np.linalg.svd(M, compute_uv=False)
    if sv[-1] <= 1e-10 * sv[0]:
        raise InvalidFrame("degenerate_conic", f"(5.3) is rank deficient (condition {sv[0] / max(sv[-1], 1e-300):.1e})")
    b, c, d, e, f = np.linalg.lstsq(M, -x * x, rcond=None)[0]
    return Conic(1.0, b, c, d * s, e * s, f * s * s)


def ellipse_from_conic(k: Conic) -> Ellipse:
    """Centre, semi-axes (5.4) and major-axis angle of a conic; InvalidFrame unless it is a real ellipse.

    Tilt: ``phi = atan2(2B, A - C)/2 + pi/2`` (mod pi) with trace A + C > 0, which is the seed's case-wise
    ``cot^-1`` form of (5.4) written without its branches.
    """
    sgn = 1.0 if k.a + k.c >= 0 else -1.0
    A, B, C, D, F, G = (sgn * v for v in (k.a, 0.5 * k.b, k.c, 0.5 * k.d, 0.5 * k.e, k.f))
    disc = B * B - A * C
    if not disc < 0:
        raise InvalidFrame("not_an_ellipse", f"b^2 - 4ac = {4 * disc:.3e} >= 0")
    m = (C * D - B * F) / disc
    n = (A * F - B * D) / disc
    num = 2.0 * (A * F * F + C * D * D + G * B * B - 2.0 * B * D * F - A * C * G)
    root = np.sqrt((A - C) ** 2 + 4.0 * B * B)
    s1 = num / (disc * (root - (A + C)))
    s2 = num / (disc * (-root - (A + C)))
    if not (s1 > 0 and s2 > 0 and np.isfinite(s1) and np.isfinite(s2)):
        raise InvalidFrame("not_an_ellipse", "imaginary or degenerate ellipse")
    p, q = np.sqrt(max(s1, s2)), np.sqrt(min(s1, s2))
    phi = 0.5 * np.arctan2(2.0 * B, A - C) + 0.5 * np.pi
    if phi > 0.5 * np.pi:
        phi -= np.pi
    return Ellipse(np.array([m, n]), float(p), float(q), float(phi))


def fit_ellipse(points: np.ndarray) -> Ellipse:
    """(5.3) then (5.4): the seed's ellipse from >= 5 points."""
    return ellipse_from_conic(fit_conic(points))


def conic_from_ellipse(el: Ellipse) -> Conic:
    """Conic coefficients (5.2) of an ellipse (inverse of ``ellipse_from_conic``, a = ... unnormalised)."""
    cp, sp = np.cos(el.phi), np.sin(el.phi)
    ip, iq = 1.0 / el.p ** 2, 1.0 / el.q ** 2
    A = cp * cp * ip + sp * sp * iq
    C = sp * sp * ip + cp * cp * iq
    B = cp * sp * (ip - iq)
    m, n = el.centre
    return Conic(A, 2 * B, C, -2 * (A * m + B * n), -2 * (B * m + C * n), A * m * m + 2 * B * m * n + C * n * n - 1.0)


def corrected_points(rays: np.ndarray, altitude: float, pairs: list[tuple[int, int]]) -> np.ndarray:
    """Corrected image (5.7): 3-D marker positions relative to the centre marker, world axes, (N,3).

    ``rays`` (N,3): viewing rays of the markers scaled to unit depth (row 0 the centre marker, NaN rows for
    missing markers), so a marker is at ``C + Z_i ray_i``; the altimeter gives the centre marker's depth
    ``Z_0 = h``. Opposite markers i, j are symmetric about the centre: ``Z_i ray_i + Z_j ray_j = 2 h ray_0``
    (three equations, two unknowns; least squares). For a camera over the centre this is the seed's (5.7) in
    corrected form: with image distances d_1, d_2 of the pair from the centre marker (normalised units),
    horizontal radius ``2 h d_1 d_2 / (d_1 + d_2)`` and height of marker 1 above the centre
    ``h (d_1 - d_2)/(d_1 + d_2)`` (the seed prints d_1 - d_2 in the denominator, which is singular for an
    untilted deck). Markers without their
    opposite partner are put on the plane through the centre fitted to the paired ones (needs two pairs).
    """
    rays = np.asarray(rays, float)
    c0 = altitude * rays[0]
    out = np.full_like(rays, np.nan)
    out[0] = 0.0
    done = []
    for i, j in pairs:
        A = np.column_stack([rays[i], rays[j]])
        zi, zj = np.linalg.lstsq(A, 2.0 * c0, rcond=None)[0]
        out[i], out[j] = zi * rays[i] - c0, zj * rays[j] - c0
        done += [i, j]
    rest = [k for k in range(1, len(rays)) if k not in done and np.all(np.isfinite(rays[k]))]
    if rest:
        if len(pairs) < 2:
            raise InvalidFrame("no_opposite_pairs", "unpaired markers need two opposite pairs for the plane")
        normal = np.linalg.svd(out[done])[2][-1]
        for k in rest:
            den = float(normal @ rays[k])
            if abs(den) < 1e-12:
                raise InvalidFrame("degenerate_conic", "viewing ray parallel to the deck plane")
            out[k] = (normal @ c0) / den * rays[k] - c0
    return out
