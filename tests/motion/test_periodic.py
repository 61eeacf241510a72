"""Table 4.1 as the shipped preset builds it, checked against the table stated here (the paper's numbers)."""
import numpy as np
import pytest

from pipeline.motion.params import from_params
from pipeline.motion.periodic import PeriodicDof, periodic
from tests.motion.conftest import load_preset

TABLE = np.array([[-0.025, 0.025], [-0.025, 0.025], [-0.050, 0.059],
                  np.deg2rad([-10, 10]), np.deg2rad([-20, 20]), np.deg2rad([-5, 5])])
PERIODS = (5.0, 5.0, 10.0, 5.0, 10.0, 10.0)


def _table(**kw):
    """periodic() on the table above (independent of conf/): 10 s, 1 s rest, 1 ms, 1 s fades unless overridden."""
    args = {"duration": 10.0, "rest": 1.0, "dt": 0.001, "ramp": 1.0, **kw}
    return periodic([PeriodicDof(lo, hi, T, 0.0) for (lo, hi), T in zip(TABLE, PERIODS)], **args)


def test_table_4_1_ranges_are_exact():
    traj = from_params(load_preset("periodic"))
    assert np.allclose(traj.pose.min(0), TABLE[:, 0], atol=1e-12)
    assert np.allclose(traj.pose.max(0), TABLE[:, 1], atol=1e-12)
    # the periods: surge has its maxima at T/4 and 5T/4 (T = 5 s), pitch at T/4 (T = 10 s)
    i = np.searchsorted(traj.t, [1.25, 6.25, 2.5])
    assert traj.pose[i[0], 0] == pytest.approx(0.025) and traj.pose[i[1], 0] == pytest.approx(0.025)
    assert traj.pose[i[2], 4] == pytest.approx(np.deg2rad(20))


def test_starts_and_ends_at_home_at_rest_then_rests():
    traj = from_params(load_preset("periodic"))
    assert traj.t.size == 11001 and traj.t[-1] == pytest.approx(11.0)
    for arr in (traj.pose, traj.vel, traj.acc):
        assert np.abs(arr[0]).max() == 0.0
        assert np.abs(arr[traj.t >= 10.0]).max() == 0.0


def test_velocity_and_acceleration_match_finite_differences():
    dt = 1e-4
    traj = _table(dt=dt)
    assert np.allclose(np.gradient(traj.pose, dt, axis=0), traj.vel, atol=2e-5)
    assert np.allclose(np.gradient(traj.vel, dt, axis=0), traj.acc, atol=2e-3)
    assert np.abs(traj.vel).max() > 0.1  # pitch: 20° · 2π/10 s ≈ 0.22 rad/s


def test_heave_mean_is_the_table_offset():
    heave = PeriodicDof(-0.050, 0.059, 10.0, 0.0)
    assert heave.offset == pytest.approx(0.0045) and heave.amplitude == pytest.approx(0.0545)
    traj = _table()
    mid = (traj.t >= 1.0) & (traj.t <= 9.0)      # symmetric about t = 5 s: the sinusoid averages to zero there
    assert np.mean(traj.pose[mid & (traj.t < 9.0), 2]) == pytest.approx(0.0045, abs=2e-5)


def test_preset_equals_table():
    traj = from_params(load_preset("periodic"))
    ref = _table()
    assert traj.name == "periodic"
    assert np.array_equal(traj.pose, ref.pose) and np.array_equal(traj.acc, ref.acc)


def test_bad_arguments():
    with pytest.raises(ValueError):
        periodic([PeriodicDof(0, 1, 1.0, 0.0)] * 5, 10.0, 1.0, 0.001, 1.0)
    with pytest.raises(ValueError):
        periodic([PeriodicDof(0, 1, 0.0, 0.0)] * 6, 10.0, 1.0, 0.001, 1.0)
