"""The forecasters against closed forms: Yule–Walker on a known AR(2) autocovariance, the Kalman h-step forecast
of an AR(1) process, the oscillator discretisation's stationary variance (the discrete Lyapunov equation)."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import solve_discrete_lyapunov

from pipeline.errors import ConfigError
from pipeline.landing.forecast import (Forecaster, Kalman, ar_model, bands, calibration, normalised_errors, oscillators,
                                       yule_walker)


def test_yule_walker_recovers_an_ar2():
    a1, a2, q = 1.5, -0.7, 0.3
    # AR(2) autocovariances in closed form (Box & Jenkins): rho1 = a1/(1 - a2), rho2 = a1 rho1 + a2, gamma0 from q
    rho1 = a1 / (1 - a2)
    rho2 = a1 * rho1 + a2
    g0 = q / (1 - a1 * rho1 - a2 * rho2)
    a, q_hat = yule_walker(np.array([g0, g0 * rho1, g0 * rho2]), 2)
    assert a == pytest.approx([a1, a2], rel=1e-12)
    assert q_hat == pytest.approx(q, rel=1e-12)


def test_kalman_forecast_of_an_ar1():
    a, q, r = 0.9, 0.04, 1e-12
    f = Kalman(*ar_model(np.array([a]), q), r)
    f.update(1.0)                                   # an almost exact measurement: the state is 1
    for h in (1, 5, 20):
        mean, std = f.predict(h)
        assert mean == pytest.approx(a**h, rel=1e-9)
        assert std**2 == pytest.approx(q * (1 - a ** (2 * h)) / (1 - a * a), rel=1e-6)


def test_oscillator_discretisation_keeps_the_band_variance():
    modes = [(0.55, 0.05, 0.04), (1.2, 0.2, 0.001)]
    A, Q, H = oscillators(modes, 0.1)
    P = solve_discrete_lyapunov(A, Q)
    for i, (_, _, var) in enumerate(modes):
        assert P[2 * i, 2 * i] == pytest.approx(var, rel=1e-8)


def test_bands_split_the_variance_equally():
    rng = np.random.default_rng(0)
    amp, w = rng.uniform(0.1, 1.0, 256), np.sort(rng.uniform(0.3, 1.5, 256))
    b = bands(amp, w, 8)
    assert sum(v for _, _, v in b) == pytest.approx(0.5 * np.sum(amp**2), rel=1e-12)
    assert max(v for _, _, v in b) < 2.0 * 0.5 * np.sum(amp**2) / 8


def test_spectral_forecast_beats_persistence_on_its_own_sea():
    """On a sea drawn from the same line spectrum, the 2 s forecast's error is well below the error of assuming the
    deck keeps its current angle, and within the filter's own predicted standard deviation on average."""
    rng = np.random.default_rng(1)
    w = np.sort(rng.uniform(0.4, 0.8, 200))
    amp = np.full(200, 0.02)
    t = np.arange(0, 120, 0.1)
    y = (amp[None] * np.cos(np.outer(t, w) + rng.uniform(0, 2 * np.pi, 200))).sum(1)
    f = Forecaster("spectral", 40, 1e-8, 100, (np.c_[amp, amp], w), 0.1)
    h, err, pers, sd = 20, [], [], []
    for k in range(len(t) - h):
        f.update(np.array([y[k], y[k], 0.0]))
        if k > 100:
            m, s = f.predict(h)
            err.append(m[0] - y[k + h])
            pers.append(y[k] - y[k + h])
            sd.append(s[0])
    rms = np.sqrt(np.mean(np.square(err)))
    assert rms < 0.5 * np.sqrt(np.mean(np.square(pers)))
    assert rms < np.mean(sd)


def _misspecified(a: float, q_model: float, scale: np.ndarray | None = None) -> Forecaster:
    """Roll and pitch forecasters of an AR(1) told the innovation variance q_model (no online fit: min_frames huge)."""
    fc = Forecaster("ar", 1, 1e-14, 10**9, (np.ones((1, 2)), np.ones(1)), 0.1, scale)
    fc.filters = [Kalman(*ar_model(np.array([a]), q_model), 1e-14) for _ in range(2)]
    return fc


def test_calibration_undoes_a_wrong_covariance():
    """An AR(1) (a = 0.9, q = 1) forecast by a Kalman filter told q = 4: every predicted variance ahead is 4× the
    true one (exact present, path covariance ∝ q), so the normalised errors' RMS is 1/2 at horizons ≥ 1 and the
    calibration's scale 1/2; on a held-out series the calibrated forecast's normalised errors have RMS 1 (5 %: the
    Monte Carlo error of ~4000 correlated frames)."""
    a, n = 0.9, 8

    def series(seed: int) -> np.ndarray:
        w = np.random.default_rng(seed).standard_normal((4000, 2))
        y = np.zeros_like(w)
        for k in range(1, len(w)):
            y[k] = a * y[k - 1] + w[k]
        return y

    scale = calibration(normalised_errors(_misspecified(a, 4.0), series(1), n))
    assert scale[:, 1:] == pytest.approx(0.5, rel=0.05)
    z = normalised_errors(_misspecified(a, 4.0, scale), series(2), n)
    assert np.sqrt(np.nanmean(z[:, :, 1:] ** 2, axis=(0, 2))) == pytest.approx([1.0, 1.0], rel=0.05)


def test_calibration_keeps_a_zero_sigma_horizon_at_scale_one():
    """A horizon whose σ is 0 on every frame has no normalised error (NaN): its scale is 1, the others the RMS."""
    z = np.array([[[np.nan, 1.0, 3.0], [np.nan, 2.0, 0.0]], [[np.nan, 1.0, 1.0], [np.nan, 2.0, 0.0]]])
    np.testing.assert_allclose(calibration(z), [[1.0, 1.0, np.sqrt(5.0)], [1.0, 2.0, 0.0]])
    with pytest.raises(ConfigError, match="^landing.forecast.ar_min_frames: .*no frame"):
        calibration(np.empty((0, 2, 3)))
