import numpy as np
import pytest

from pipeline.sensing.pid import Pid, PidGains, simc_pi


def test_proportional_integral_and_limit():
    pid = Pid(PidGains(2.0, 1.0, 0.0, 0.05, 5.0), 2, 0.1)
    u = pid.step(np.array([1.0, 10.0]))
    assert u.tolist() == pytest.approx([2.0 + 0.1, 5.0])
    assert pid.integral[1] == 0.0          # saturated in the error's direction: integral frozen
    pid.reset()
    assert np.all(pid.integral == 0)


def test_preload_starts_settled():
    pid = Pid(PidGains(np.array([1.0, 2.0]), np.array([0.5, 0.0]), 0.0, 0.05, 24.0), 2, 0.01)
    pid.preload(np.array([1.5, 1.5]))
    assert pid.step(np.zeros(2)).tolist() == pytest.approx([1.5, 0.0])


def test_simc_rule():
    kp, ki = simc_pi(np.array([20.0, 40.0]), delay=0.2)
    assert kp.tolist() == pytest.approx([1 / (20 * 0.4), 1 / (40 * 0.4)])
    assert (kp / ki).tolist() == pytest.approx([1.6, 1.6])
    with pytest.raises(ValueError):
        simc_pi(np.array([20.0]), delay=0.0)


def test_negative_gain_refused():
    with pytest.raises(ValueError, match="kp"):
        PidGains(-1.0, 0.0, 0.0, 0.05, 24.0)
