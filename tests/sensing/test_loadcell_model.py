import numpy as np
import pytest

from pipeline.sensing.loadcell_model import LoadCellArray, noise_grams

A = np.array([-146.4, -79.2, -85.7, -134.2, -139.9, -81.5, -86.7, -79.1])
B = np.array([1443782, 587084, 476585, 1495753, 890682, 220441, 857388, 787862], dtype=float)
SIGMA = [0.0132, 0.0163, 0.0214, 0.0119, 0.0149, 0.0158, 0.0150, 0.0130]


def test_noise_units():
    assert noise_grams(SIGMA, "kgf")[2] == pytest.approx(21.4)
    assert noise_grams(SIGMA, "N")[2] == pytest.approx(21.4 / 9.80665)
    with pytest.raises(ValueError, match="noise unit"):
        noise_grams(SIGMA, "lbf")


def test_counts_round_trip_within_one_count():
    cells = LoadCellArray(A, B, np.zeros(8))
    tau = np.linspace(2.0, 30.0, 8)
    back = cells.tension(cells.counts(tau, np.random.default_rng(0)))
    assert np.all(np.abs(back - tau) <= cells.resolution_n)


@pytest.mark.parametrize("unit", ["kgf", "N"])
def test_noise_matches_fig_4_11(unit):
    cells = LoadCellArray(A, B, noise_grams(SIGMA, unit))
    rng = np.random.default_rng(1)
    reads = np.array([cells.tension(cells.counts(np.full(8, 10.0), rng)) for _ in range(4000)])
    assert np.allclose(reads.std(axis=0), cells.noise_n, rtol=0.06)
    assert np.allclose(reads.mean(axis=0), 10.0, atol=4 * cells.noise_n / np.sqrt(4000) + cells.resolution_n)


def test_nan_stays_nan_and_bad_calibration_refused():
    cells = LoadCellArray(A, B, np.zeros(8))
    assert np.isnan(cells.tension(np.full(8, np.nan))).all()
    with pytest.raises(ValueError, match="zero slope"):
        LoadCellArray(np.r_[A[:7], 0.0], B, np.zeros(8))
    with pytest.raises(ValueError, match="non-finite"):
        LoadCellArray(A, np.r_[B[:7], np.nan], np.zeros(8))
