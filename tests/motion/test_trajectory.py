import numpy as np
import pandas as pd
import pytest

from pipeline.motion.trajectory import COLUMNS, Trajectory, time_grid


def _traj(n: int = 5) -> Trajectory:
    rng = np.random.default_rng(0)
    return Trajectory(np.arange(n) * 0.1, rng.normal(size=(n, 6)), rng.normal(size=(n, 6)),
                      rng.normal(size=(n, 6)), "x")


def test_frame_has_the_contract_columns_and_round_trips():
    traj = _traj()
    df = traj.to_frame()
    assert list(df.columns) == ["t", "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "vroll", "vpitch",
                                "vyaw", "ax", "ay", "az", "aroll", "apitch", "ayaw"] == list(COLUMNS)
    back = Trajectory.from_frame(df, "x")
    for field in ("t", "pose", "vel", "acc"):
        assert np.array_equal(getattr(back, field), getattr(traj, field))


def test_from_frame_names_a_missing_column():
    df = _traj().to_frame().drop(columns=["apitch"])
    with pytest.raises(KeyError, match="apitch"):
        Trajectory.from_frame(df)


def test_shape_mismatch_is_refused():
    with pytest.raises(ValueError, match="vel"):
        Trajectory(np.zeros(3), np.zeros((3, 6)), np.zeros((2, 6)), np.zeros((3, 6)))


def test_peak_to_peak_and_time_grid():
    traj = _traj()
    assert np.allclose(traj.peak_to_peak(), traj.pose.max(0) - traj.pose.min(0))
    t = time_grid(10.0, 1.0, 0.001)
    assert t.size == 11001 and t[0] == 0.0 and t[-1] == pytest.approx(11.0, abs=1e-12)
    assert isinstance(traj.to_frame(), pd.DataFrame)


def test_intervals_of_true_runs():
    from pipeline.motion.trajectory import intervals

    t = np.arange(10) * 0.5
    mask = np.array([1, 1, 0, 0, 1, 0, 0, 1, 1, 1], dtype=bool)
    assert intervals(t, mask) == [(0.0, 0.5), (2.0, 2.0), (3.5, 4.5)]
    assert intervals(t, np.zeros(10, dtype=bool)) == []
