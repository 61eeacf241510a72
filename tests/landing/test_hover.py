"""The hover error's process and its conditioning (pipeline.landing.hover) against closed forms: the continuous
Gauss–Markov-through-a-lag process (stationary covariance σ² [[2, 1], [1, 1]], conditioned mean e^{−u} (e₂ + u e₁),
variance σ² (1 − e^{−2u} (1 + 2u + 2u²)), u = t/τ), scalar Gaussian conditioning, and the sampler's statistics
against those moments."""
from __future__ import annotations

import numpy as np
import pytest

from pipeline.landing.hover import GaussMarkov, hover_error

SIG, TC = 0.003, 1.0


def test_stationary_covariance_is_the_continuous_one():
    """dt/τ = 1e-3: the discrete stationary covariance within 0.1 % of σ² [[2, 1], [1, 1]]."""
    S = GaussMarkov(SIG, TC, 1e-3).stationary
    assert S == pytest.approx(SIG**2 * np.array([[2.0, 1.0], [1.0, 1.0]]), rel=1e-3)


def test_power_is_the_matrix_power():
    gm = GaussMarkov(SIG, TC, 0.01)
    assert gm.power(np.array([7]))[0] == pytest.approx(np.linalg.matrix_power(gm.F, 7), rel=1e-12)


def test_conditioned_moments_match_the_continuous_closed_form():
    """From a known x₀ (P = 0), dt/τ = 1e-3, u = t/τ up to 3: the mean and variance of e₂ within 0.2 % of σ²."""
    gm = GaussMarkov(SIG, TC, 1e-3)
    x0 = np.array([0.004, -0.002])
    n = np.array([0, 250, 1000, 2000, 3000])
    u = n * 1e-3 / TC
    mean, cov = gm.moments(n, x0, np.zeros((2, 2)))
    assert mean[:, 1] == pytest.approx(np.exp(-u) * (x0[1] + u * x0[0]), abs=2e-3 * SIG)
    assert mean[:, 0] == pytest.approx(np.exp(-u) * x0[0], abs=2e-3 * SIG)
    assert cov[:, 1, 1] == pytest.approx(SIG**2 * (1 - np.exp(-2 * u) * (1 + 2 * u + 2 * u * u)), abs=2e-3 * SIG**2)
    # unknown start (P = Σ): the stationary covariance at every step
    _, cov = gm.moments(n, np.zeros(2), gm.stationary)
    assert np.allclose(cov, gm.stationary, rtol=1e-9, atol=0.0)


def test_posterior_of_a_position_only_measurement():
    """A rate measurement of huge error: scalar conditioning on y = e₂ + v, E[e₂ | y] = E[e₁ | y] = σ²/(σ² + s²) y
    (Cov(e₁, e₂) = Var e₂ = σ²), Var(e₂ | y) = σ² s²/(σ² + s²)."""
    gm = GaussMarkov(SIG, TC, 1e-4)
    s = 0.001
    K, P = gm.posterior(s, 1e6)
    g = SIG**2 / (SIG**2 + s * s)
    assert K[:, 0] == pytest.approx([g, g], rel=1e-3)
    assert P[1, 1] == pytest.approx(SIG**2 * s * s / (SIG**2 + s * s), rel=1e-3)
    # exact measurements: the state itself
    x = np.array([0.002, 0.001])
    K, P = gm.posterior(1e-9, 1e-9)
    assert K @ gm.measure(x) == pytest.approx(x, rel=1e-6)
    assert np.abs(P).max() < 1e-12 * SIG**2


def test_sampled_paths_have_the_closed_form_moments():
    """40 000 paths from x₀ ~ N(μ, P) (P the posterior of a 0.5 mm / 2 mm/s estimate) on a 10 ms grid: the mean and
    variance of e₂ at 0.5, 1 and 2 s within 4 standard errors of GaussMarkov.moments."""
    gm = GaussMarkov(SIG, TC, 0.01)
    _, P = gm.posterior(0.0005, 0.002)
    mu = np.array([0.003, 0.002])
    rng = np.random.default_rng(5)
    M = 40_000
    x0 = mu + rng.standard_normal((M, 2)) @ np.linalg.cholesky(P).T
    x = gm.paths(rng.standard_normal((201, M)), x0)
    n = np.array([50, 100, 200])
    mean, cov = gm.moments(n, mu, P)
    var = cov[:, 1, 1]
    assert x[n, :, 1].mean(axis=1) == pytest.approx(mean[:, 1], abs=4 * np.sqrt(var / M).max())
    assert x[n, :, 1].var(axis=1) == pytest.approx(var, rel=4 * np.sqrt(2 / M))


def test_hover_error_starts_stationary():
    """The stationary start: e₂'s std is σ at the first step and after 3 τ (the old start e₂ = e₁ had σ√2)."""
    x = hover_error(np.random.default_rng(2), np.arange(0.0, 3.0, 0.01), SIG, TC, (20_000,))
    assert x[0, ..., 1].std() == pytest.approx(SIG, rel=0.02)
    assert x[-1, ..., 1].std() == pytest.approx(SIG, rel=0.02)


def test_paths_from_zero_plus_the_start_are_the_paths_from_the_start():
    """Linearity: the same noise from zero plus Fⁿ[1] x₀ (from_start) equals the recursion started at x₀."""
    gm = GaussMarkov(SIG, TC, 0.01)
    rng = np.random.default_rng(7)
    w = rng.standard_normal((150, 5, 3))
    x0 = 0.003 * rng.standard_normal((5, 3, 2))
    free = np.swapaxes(gm.paths(w, np.zeros((5, 3, 2)))[..., 1], 0, 1)
    direct = np.swapaxes(gm.paths(w, x0)[..., 1], 0, 1)
    assert gm.from_start(free, x0) == pytest.approx(direct, abs=1e-15)


def test_a_perfect_hover_has_zero_error():
    """landing.hover.noise_m = 0: the true hover error (hover_error, which took a Cholesky factor of Σ = 0) and the
    predictor's conditioned sample paths (the posterior of a 0.5 mm / 2 mm/s estimate, the paths from it: the pieces
    experiment.Touchdowns uses) are all zero."""
    from pipeline.landing.chance import sample_paths

    x = hover_error(np.random.default_rng(2), np.arange(0.0, 3.0, 0.01), 0.0, TC, (4,))
    assert x.shape == (300, 4, 3, 2) and not x.any()
    gm = GaussMarkov(0.0, TC, 0.01)
    K, P = gm.posterior(0.0005, 0.002)
    assert not K.any() and not P.any()
    rng = np.random.default_rng(3)
    x0 = sample_paths(np.zeros(2), P, rng.standard_normal((12, 2))).reshape(4, 3, 2)
    free = np.swapaxes(gm.paths(rng.standard_normal((100, 4, 3)), np.zeros((4, 3, 2)))[..., 1], 0, 1)
    assert not gm.from_start(free, x0).any()
