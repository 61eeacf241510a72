"""Landing windows and their window-time precision / recall."""
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pipeline.vision.windows import landing_mask, precision_recall, safe_frames, windows


def test_windows_need_the_minimum_duration():
    t = np.arange(20) * 0.1
    safe = np.zeros(20, bool)
    safe[2:5] = True          # 0.3 s
    safe[8:16] = True         # 0.8 s
    assert windows(t, safe, 0.5) == [(8, 16)]
    assert windows(t, safe, 0.3) == [(2, 5), (8, 16)]


def test_safe_frames_threshold_and_nan():
    roll = np.radians([1, 6, -2, np.nan])
    pitch = np.radians([1, 1, -4.9, 0])
    assert safe_frames(roll, pitch, np.radians(5)).tolist() == [True, False, True, False]


def test_landing_mask_on_a_sine():
    t = np.arange(0, 20, 0.1)
    roll = np.radians(20 * np.sin(2 * np.pi * t / 10))
    mask = landing_mask(t, roll, np.zeros_like(t), np.radians(5), 0.5)
    assert mask.any() and not mask.all()
    assert np.all(np.abs(np.degrees(roll[mask])) < 5)


@given(st.lists(st.booleans(), min_size=1, max_size=50))
def test_perfect_estimate_scores_one(bits):
    m = np.array(bits)
    assert precision_recall(m, m) == (1.0, 1.0)


def test_precision_recall_values():
    true = np.array([1, 1, 1, 1, 0, 0], bool)
    est = np.array([0, 1, 1, 1, 1, 0], bool)
    assert precision_recall(est, true) == pytest.approx((0.75, 0.75))
    assert precision_recall(np.zeros(6, bool), true) == (1.0, 0.0)
