import numpy as np
import pytest

from pipeline.sensing.complementary import Complementary, LowPass, lowpass_alpha


def test_lowpass_step_and_nan():
    a = lowpass_alpha(2.0, 0.1)
    assert a == pytest.approx(1 - np.exp(-2 * np.pi * 0.2))
    f = LowPass(2, a)
    f.update(np.array([0.0, 0.0]))
    y = f.update(np.array([1.0, np.nan]))
    assert y.tolist() == pytest.approx([a, 0.0])
    with pytest.raises(ValueError):
        LowPass(2, 0.0)


def test_complementary_removes_a_bias_and_undoes_the_latency():
    """Encoder = truth + 2 N bias every tick; load cell = truth 3 ticks late, every 10 ticks."""
    rng = np.random.default_rng(0)
    t = np.arange(3000) * 0.01
    truth = 10 + 3 * np.sin(2 * np.pi * 0.5 * t)
    f = Complementary(1, crossover_hz=0.3, sample_dt=0.1, delay_ticks=3)
    est = np.empty_like(t)
    for k in range(len(t)):
        est[k] = f.encoder(np.array([truth[k] + 2.0]))[0]
        if k % 10 == 3:
            f.loadcell(np.array([truth[k - 3] + 0.1 * rng.standard_normal()]))
    late = t > 10
    assert np.sqrt(np.mean((est[late] - truth[late]) ** 2)) < 0.05
    f.loadcell(np.array([np.nan]))   # a NaN sample changes nothing
    assert f.offset[0] == pytest.approx(-2.0, abs=0.05)
