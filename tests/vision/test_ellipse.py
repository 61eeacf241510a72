"""Conic fit (5.3), ellipse parameters (5.4), corrected image (5.7)."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.vision.ellipse import Ellipse, conic_from_ellipse, corrected_points, ellipse_from_conic, fit_ellipse
from pipeline.vision.invalid import InvalidFrame


def points_on(el: Ellipse, n: int = 8, phase: float = 0.1) -> np.ndarray:
    a = phase + 2 * np.pi * np.arange(n) / n
    return el.centre + np.outer(el.p * np.cos(a), el.major_dir) + np.outer(el.q * np.sin(a), el.minor_dir)


@settings(max_examples=100, deadline=None)
@given(st.floats(-2, 2), st.floats(-2, 2), st.floats(0.05, 3), st.floats(0.05, 0.999), st.floats(-1.5, 1.5),
       st.integers(5, 12))
def test_fit_recovers_the_ellipse(m, n, p, ratio, phi, count):
    el = Ellipse(np.array([m, n]), p, p * ratio, phi)
    fit = fit_ellipse(points_on(el, count))
    assert np.allclose(fit.centre, el.centre, atol=1e-8 * p)
    assert fit.p == pytest.approx(el.p, rel=1e-8) and fit.q == pytest.approx(el.q, rel=1e-8)
    d = (fit.phi - el.phi + np.pi / 2) % np.pi - np.pi / 2     # axis direction, modulo pi
    assert abs(d) < 1e-6 / max(1 - ratio, 1e-3)
    assert -np.pi / 2 < fit.phi <= np.pi / 2


def test_theta_is_the_minor_axis_angle_of_the_seed():
    el = Ellipse(np.zeros(2), 2.0, 1.0, 0.3)
    assert el.theta == pytest.approx(0.3 + np.pi / 2 - np.pi)
    assert np.sign(el.theta) * (np.pi / 2 - abs(el.theta)) == pytest.approx(-el.phi)  # the seed's relation mirrors


def test_seed_closed_forms_match_the_matrix_form():
    el = Ellipse(np.array([0.2, -0.1]), 1.3, 0.4, -0.7)
    k = conic_from_ellipse(el)
    M = np.array([[k.a, k.b / 2], [k.b / 2, k.c]])
    centre = np.linalg.solve(M, -0.5 * np.array([k.d, k.e]))
    back = ellipse_from_conic(k)
    assert np.allclose(back.centre, centre) and np.allclose(back.centre, el.centre)
    assert back.p == pytest.approx(1.3) and back.q == pytest.approx(0.4) and back.phi == pytest.approx(-0.7)
    assert ellipse_from_conic(type(k)(*(-np.array([k.a, k.b, k.c, k.d, k.e, k.f])))).p == pytest.approx(1.3)


@pytest.mark.parametrize("pts, reason", [
    (np.column_stack([np.linspace(0, 1, 6), np.linspace(0, 2, 6)]), "degenerate_conic"),   # collinear
    (np.array([[1, 0], [-1, 0], [2, 1.732], [2, -1.732], [-2, 1.732], [3, 2.828]]), "not_an_ellipse"),  # hyperbola
    (np.zeros((6, 2)), "degenerate_conic"),
    (np.ones((4, 2)), "too_few_markers"),
])
def test_bad_point_sets_are_invalid(pts, reason):
    with pytest.raises(InvalidFrame) as exc:
        fit_ellipse(pts)
    assert exc.value.reason == reason


def test_corrected_points_centred_closed_form():
    """Camera over the centre: each pair gives radius 2 h d1 d2/(d1+d2), height h (d1-d2)/(d1+d2)."""
    h, r, beta = 5.0, 0.5, np.radians(25)
    ring = np.array([[r * np.cos(a), r * np.sin(a) * np.cos(beta), r * np.sin(a) * np.sin(beta)]
                     for a in 2 * np.pi * np.arange(8) / 8])
    pts = np.vstack([np.zeros(3), ring])
    rays = np.column_stack([pts[:, :2] / (h - pts[:, 2:3]), -np.ones(9)])     # world rays, unit depth
    Q = corrected_points(rays, h, [(k, k + 4) for k in range(1, 5)])
    assert np.allclose(Q, pts, atol=1e-13)
    d1, d2 = np.linalg.norm(rays[3, :2]), np.linalg.norm(rays[7, :2])
    assert 2 * h * d1 * d2 / (d1 + d2) == pytest.approx(np.linalg.norm(pts[3, :2]))
    assert h * (d1 - d2) / (d1 + d2) == pytest.approx(pts[3, 2])
    # unpaired markers go on the plane of the paired ones
    rays_missing = rays.copy()
    rays_missing[6] = np.nan
    Q2 = corrected_points(rays_missing, h, [(1, 5), (3, 7), (4, 8)])
    assert np.allclose(Q2[2], pts[2], atol=1e-13)
    with pytest.raises(InvalidFrame, match="no_opposite_pairs"):
        corrected_points(rays_missing, h, [(1, 5)])
