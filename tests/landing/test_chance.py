"""The touchdown prediction against closed forms: the Kalman path covariance of an AR(1) process, the spline map
on a cubic, the samples' covariance, the contact on a deck at a fixed roll, the probability of a Gaussian roll
within the limit (scipy's normal CDF), and the pruned, chunked search against the plain search on the whole grid."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import norm

from pipeline.landing.chance import Limits, predict, sample_paths, spline_matrix
from pipeline.landing.contact import contacts, descent_height
from pipeline.landing.forecast import Kalman, ar_model
from pipeline.rig.rotation import rotation_rpy

FEET = np.array([[0.06, 0.06], [-0.06, 0.06], [-0.06, -0.06], [0.06, -0.06]])
H0, T, V, HF = 0.3, 1.0, 0.01, 0.01
WIDE = Limits(np.radians(30.0), np.radians(30.0), 1.0, 1.0)


def test_path_covariance_of_an_ar1():
    """y_{k+1} = a y_k + w: from a known y_k, E y_{k+j} = a^j y_k, Cov(y_{k+j}, y_{k+l}) = a^{l−j} q (1 − a^{2j}) /
    (1 − a²) for l ≥ j."""
    a, q = 0.8, 0.05
    f = Kalman(*ar_model(np.array([a]), q), 1e-14)
    f.update(2.0)
    mean, cov = f.path(6)
    j = np.arange(7)
    assert mean == pytest.approx(2.0 * a**j, rel=1e-9)
    lo, hi = np.minimum.outer(j, j), np.maximum.outer(j, j)
    exact = a ** (hi - lo) * q * (1 - a ** (2 * lo)) / (1 - a * a)
    assert np.allclose(cov, exact, atol=1e-12)


def test_spline_matrix_reproduces_a_cubic():
    tau = np.linspace(0.0, 2.0, 57)
    knots = np.arange(21) * 0.1
    cubic = lambda x: 0.3 - 1.2 * x + 0.7 * x**2 - 0.25 * x**3      # noqa: E731  (not-a-knot: cubics exact)
    assert spline_matrix(20, 0.1, tau) @ cubic(knots) == pytest.approx(cubic(tau), abs=1e-12)


def test_samples_have_the_covariance():
    rng = np.random.default_rng(0)
    B = rng.standard_normal((4, 4))
    cov = B @ B.T
    cov[:, 3] = cov[3, :] = 0.0                   # a degenerate direction: still sampled (zero variance there)
    y = sample_paths(np.arange(4.0), cov, rng.standard_normal((200_000, 4)))
    assert np.allclose(np.cov(y.T), cov, atol=0.03 * np.abs(cov).max())
    assert np.allclose(y[:, 3], 3.0)


def _grid(n_samples: int, roll: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.arange(0.0, 4.0, 0.005)
    h, _ = descent_height(t, H0, T, V, HF)
    rpy = np.zeros((n_samples, len(t), 3))
    rpy[..., 0] = roll
    return t, h, rpy


def test_contact_on_a_rolled_deck():
    """A deck at a fixed roll φ: the y = +0.06 feet meet it when h = 0.06 tan φ (plane height at y over the centre,
    n = (0, −sin φ, cos φ)), in the slow final approach: t = T + (h_f − 0.06 tan φ) / v, v_z,rel = −v."""
    phi = np.radians([1.0, 3.0, 4.5])
    t, h, rpy = _grid(3, phi[:, None])
    z = np.zeros(rpy.shape[:2])
    p = predict(t, h, rpy, np.zeros((*z.shape, 2)), z, FEET, np.zeros(3), WIDE)
    assert p.contact.t == pytest.approx(T + (HF - 0.06 * np.tan(phi)) / V, abs=1e-9)
    assert p.contact.vz_rel == pytest.approx(-V, rel=1e-9)
    assert p.roll == pytest.approx(phi, rel=1e-12) and p.ok.all()


def test_probability_of_a_gaussian_roll_within_the_limit():
    """Each sample's deck sits at its own roll φ ~ N(μ, σ): P(|φ| ≤ L) = Φ((L − μ)/σ) − Φ((−L − μ)/σ)."""
    mu, sd, L = np.radians(2.0), np.radians(2.5), np.radians(5.0)
    S = 4000
    phi = mu + sd * np.random.default_rng(1).standard_normal(S)
    phi = np.clip(phi, -np.radians(8.0), np.radians(8.0))     # contacts in the slow approach: 0.06 tan 8° < h_f
    t, h, rpy = _grid(S, phi[:, None])
    z = np.zeros(rpy.shape[:2])
    p = predict(t, h, rpy, np.zeros((*z.shape, 2)), z, FEET, np.zeros(3), Limits(L, L, 1.0, 1.0))
    exact = norm.cdf((L - mu) / sd) - norm.cdf((-L - mu) / sd)
    assert p.prob == pytest.approx(exact, abs=3 * np.sqrt(exact * (1 - exact) / S))


def test_pruned_search_equals_the_search_on_the_whole_grid():
    rng = np.random.default_rng(2)
    S = 64
    t = np.arange(0.0, 4.0, 0.01)
    h, _ = descent_height(t, H0, T, V, HF)
    w = rng.uniform(0.4, 0.8, (S, 1, 3))
    rpy = np.radians(6.0) * rng.uniform(0, 1, (S, 1, 3)) * np.sin(w * t[None, :, None] + rng.uniform(0, 6, (S, 1, 3)))
    off = 0.004 * np.sin(t[None, :, None] * rng.uniform(0.5, 2, (S, 1, 2)))
    dz = 0.004 * np.cos(t[None, :] * rng.uniform(0.5, 2, (S, 1)))
    p = predict(t, h, rpy, off, dz, FEET, np.zeros(3), WIDE)
    normal = rotation_rpy(rpy.reshape(-1, 3))[:, :, 2].reshape(S, len(t), 3)
    ref = contacts(t, h, normal, off, dz, FEET)
    assert (p.contact.found == ref.found).all() and ref.found.sum() > S // 2
    f = ref.found
    assert np.allclose(p.contact.t[f], ref.t[f], atol=1e-12)
    assert np.allclose(p.contact.vz_rel[f], ref.vz_rel[f], atol=1e-12)
    assert np.allclose(p.contact.lateral[f], ref.lateral[f], atol=1e-12)
