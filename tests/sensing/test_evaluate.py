import numpy as np
import pytest

from pipeline.sensing.evaluate import group_scores, nis_share, rmse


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


def test_nis_share_counts_coasting_steps_apart():
    nis = np.array([1.0, 20.0, np.nan, 0.5])
    dof = np.array([1, 1, 0, 2])
    s = nis_share(nis, dof)
    assert s["steps"] == 3 and s["coasting_steps"] == 1
    assert s["within_share"] == pytest.approx(2 / 3) and s["above_share"] == pytest.approx(1 / 3)
