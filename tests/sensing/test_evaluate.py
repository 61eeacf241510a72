import numpy as np
import pytest
from scipy.stats import chi2

from pipeline.sensing.evaluate import (
    averaged_nees,
    averaged_nis,
    group_scores,
    hardware_scores,
    hardware_spans,
    motion_rms,
    rmse,
    still_nrmse_pct,
    whiteness,
)


def test_rmse_ignores_missing_pairs():
    assert rmse(np.array([1.0, np.nan, 3.0]), np.array([0.0, 0.0, 3.0])) == pytest.approx(np.sqrt(0.5))
    assert np.isnan(rmse(np.array([np.nan]), np.array([1.0])))


def test_group_scores_split_lower_and_upper():
    upper = np.arange(8) < 4
    ref = np.tile(np.linspace(0.0, 10.0, 5)[:, None], (1, 8))
    val = ref + np.where(upper, 1.0, 2.0)
    s = group_scores(val, ref, upper)
    assert s["rmse_n"] == pytest.approx({"lower": 2.0, "upper": 1.0})
    assert s["nrmse_pct"] == pytest.approx({"lower": 20.0, "upper": 10.0})


def test_a_still_platform_under_a_sine_has_nrmse_one_over_two_root_two():
    """A sine q = h + A sin(ωt) over whole periods: RMS about h is A/√2, its range 2A, so a platform that stays at h
    has NRMSE (A/√2)/(2A) = 1/(2√2), whatever A (here per DOF with different amplitudes and periods)."""
    t = np.arange(0.0, 10.0, 1e-3)
    home = np.array([0.1, -0.2, 0.5, 0.0, 0.01, -0.02])
    amp = np.array([0.02, 0.05, 0.001, 0.1, 0.3, 0.05])
    period = np.array([5.0, 10.0, 2.5, 5.0, 10.0, 1.0])
    ref = home + amp * np.sin(2 * np.pi * t[:, None] / period)
    expect = 100.0 / (2.0 * np.sqrt(2.0))
    np.testing.assert_allclose(still_nrmse_pct(ref, home), expect, rtol=1e-4)
    # the same through the seed-test scores: a still pose's RMSE over the reference's span
    still = np.tile(home, (1, len(t), 1))
    nothing = np.ones((1, 3, 8))                                # tensions: not under test here
    nrmse = 100.0 * hardware_scores(nothing, nothing, still, ref, np.arange(8) < 4)[0, 2:] / hardware_spans(
        nothing, nothing, ref, np.arange(8) < 4)[0, 2:]
    np.testing.assert_allclose(nrmse, expect, rtol=1e-4)
    # a platform following the reference at 0.3 of its motion: motion ratio 0.3
    follow = home + 0.3 * (ref - home)
    np.testing.assert_allclose(motion_rms(follow, home) / motion_rms(ref, home), 0.3, rtol=1e-9)


def test_hardware_spans_are_the_desired_ranges_where_a_sample_arrived():
    upper = np.arange(8) < 4
    desired = np.zeros((1, 4, 8))
    desired[0, :, :4] = [[10.0], [12.0], [30.0], [11.0]]        # upper: range 2 N over the arrived samples
    desired[0, :, 4:] = [[20.0], [25.0], [21.0], [26.0]]        # lower: 6 N
    samples = desired + 1.0
    samples[0, 2, :4] = np.nan                                  # the 30 N sample was lost
    ref = np.column_stack([np.linspace(0, 1, 5), np.zeros(5), np.zeros(5), np.radians(np.linspace(-2, 3, 5)),
                           np.zeros(5), np.zeros(5)])
    got = hardware_spans(samples, desired, ref, upper)[0]
    np.testing.assert_allclose(got[:2], [6.0, 2.0])
    np.testing.assert_allclose(got[2:], [1.0, 0.0, 0.0, 5.0, 0.0, 0.0], atol=1e-12)


def test_averaged_nis_pools_the_steps_with_a_measurement():
    nis = np.array([1.0, 20.0, np.nan, 0.5])
    dof = np.array([1, 1, 0, 2])
    s = averaged_nis(nis, dof)
    assert s["steps"] == 3 and s["coasting_steps"] == 1 and s["dof"] == 4
    assert s["value"] == pytest.approx(21.5 / 4)
    assert s["bounds"] == pytest.approx([chi2.ppf(0.025, 4) / 4, chi2.ppf(0.975, 4) / 4])
    assert not s["passed"]


def test_averaged_nees_of_a_known_error():
    e = np.array([[1.0, 0.0], [0.0, 2.0]])
    P = np.array([np.diag([1.0, 4.0]), [[2.0, 0.0], [0.0, 2.0]]])
    s = averaged_nees(e, P)
    assert s["value"] == pytest.approx((1.0 + 4.0 / 2.0) / 4)


def test_whiteness_accepts_white_noise_and_rejects_ar1():
    rng = np.random.default_rng(0)
    white = [rng.standard_normal(2000) for _ in range(4)]
    assert whiteness(white)["passed"]
    assert whiteness(white)["bound"] == pytest.approx(1.96 / np.sqrt(8000))
    assert whiteness(white)["family_bound"] == pytest.approx(2.807 / np.sqrt(8000), rel=1e-3)
    ar = []
    for w in white:
        x = np.zeros_like(w)
        for k in range(1, len(w)):
            x[k] = 0.5 * x[k - 1] + w[k]
        ar.append(x)
    res = whiteness(ar)
    assert not res["passed"] and res["rho"][0] == pytest.approx(0.5, abs=0.03)
