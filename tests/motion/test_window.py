import numpy as np
import pytest

from pipeline.motion.window import apply, fade


def test_fade_levels_and_support():
    t = np.array([-1.0, 0.0, 0.5, 1.0, 5.0, 9.0, 9.5, 10.0, 10.5])
    w, dw, ddw = fade(t, 10.0, 1.0)
    assert np.allclose(w, [0, 0, 0.5, 1, 1, 1, 0.5, 0, 0])
    assert np.allclose(dw[[0, 1, 3, 4, 5, 7, 8]], 0) and np.allclose(ddw[[0, 1, 3, 4, 5, 7, 8]], 0)


def test_fade_derivatives_match_finite_differences():
    dt = 1e-4
    t = np.arange(-0.5, 10.5, dt)
    w, dw, ddw = fade(t, 10.0, 2.0)
    assert np.allclose(np.gradient(w, dt), dw, atol=1e-6)
    # w''' jumps at the joints (C², not C³): the central difference of w' is off by O(dt) there only
    assert np.allclose(np.gradient(dw, dt), ddw, atol=5e-4)
    assert np.abs(np.diff(ddw)).max() < 1e-2


def test_product_rule():
    dt = 1e-4
    t = np.arange(0, 4, dt)
    f = np.sin(3 * t)[:, None]
    q, dq, ddq = apply(fade(t, 4.0, 1.0), f, 3 * np.cos(3 * t)[:, None], -9 * np.sin(3 * t)[:, None])
    inner = slice(1, -1)  # np.gradient is one-sided at the ends
    assert np.allclose(np.gradient(q[:, 0], dt)[inner], dq[inner, 0], atol=1e-5)
    assert np.allclose(np.gradient(dq[:, 0], dt)[inner], ddq[inner, 0], atol=1e-3)


def test_zero_ramp_is_rectangular_and_bad_ramp_refused():
    w, _, _ = fade(np.array([0.0, 5.0, 10.0, 10.1]), 10.0, 0.0)
    assert np.array_equal(w, [1, 1, 1, 0])
    with pytest.raises(ValueError, match="ramp"):
        fade(np.zeros(2), 1.0, 0.6)
