"""The motion capture (pipeline/control/mocap.py) against its config, in closed form: a delayed sample-and-hold of the
true pose (the newest frame exposed at t_j = j / f with t_j + latency <= t), white noise of the configured σ on the
position and on the body rotation vector, the velocity the slope of the least-squares line through the last n frames
(exact on a linear motion, variance 12 σ² f² / (n (n² − 1)) on a still one); the plant group's mocap bad inputs."""
from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pipeline.control.mocap import Mocap
from pipeline.engine.config import compose_group, compose_typed
from pipeline.errors import ConfigError
from pipeline.rig.config import build
from pipeline.rig.rotation import rotation_rpy

LOOP_HZ = 200.0                       # the ticks the twin calls observe at
SLOPE = np.array([0.01, -0.02, 0.03, 0.1, -0.05, 0.2])      # m/s, rad/s


def _cfg(**kw):
    base = compose_typed("plant", "twin").mocap
    return replace(base, **{"rate_hz": 50.0, "latency_s": 0.013, "velocity_frames": 5, **kw})


def _pose(t):
    """A pose linear in t (rates SLOPE), rpy about a tilted attitude."""
    return np.r_[0.2, 0.2, 0.3, 0.1, -0.2, 0.3] + SLOPE * t


def _fed(cfg, seconds, seed=0):
    cap = Mocap(cfg, np.random.default_rng(seed))
    ticks = np.arange(int(round(seconds * LOOP_HZ)) + 1) / LOOP_HZ
    for t in ticks:
        cap.observe(float(t), _pose(t)[None, :])
    return cap, ticks


def test_rate_and_latency_are_a_delayed_sample_and_hold_of_the_true_pose():
    cfg = _cfg(position_sigma_m=0.0, rotation_sigma_rad=0.0)
    cap, ticks = _fed(cfg, 2.0)
    assert np.allclose(np.diff(cap.t), 1.0 / cfg.rate_hz, atol=1e-12) and len(cap.t) == 101   # every 4th tick
    assert cap.read(cfg.latency_s - 1e-4) is None                                      # nothing delivered yet
    times = np.random.default_rng(1).uniform(0.2, 2.0, 500)
    ages = []
    for t in times:
        j = np.floor((t - cfg.latency_s) * cfg.rate_hz + 1e-9)                         # the newest delivered frame
        got = cap.read(t)
        assert got[:6] == pytest.approx(_pose(j / cfg.rate_hz), abs=1e-12)
        assert got[6:] == pytest.approx(SLOPE, abs=1e-9)                                 # a line's slope is exact
        ages.append(t - j / cfg.rate_hz)
    ages = np.asarray(ages)   # the age of what the controller sees: uniform on [latency, latency + 1/f)
    assert ages.min() >= cfg.latency_s - 1e-12 and ages.max() < cfg.latency_s + 1.0 / cfg.rate_hz
    assert ages.mean() == pytest.approx(cfg.latency_s + 0.5 / cfg.rate_hz, abs=4 * (1 / cfg.rate_hz) / np.sqrt(
        12 * len(ages)))


def test_the_noise_has_the_configured_sigma_and_is_seeded():
    cfg = _cfg(position_sigma_m=2e-4, rotation_sigma_rad=4e-3, latency_s=0.0)
    cap, _ = _fed(cfg, 200.0)
    t = np.asarray(cap.t)
    meas, true = np.asarray(cap.pose), np.array([_pose(x) for x in t])
    n = len(t)                                                                         # 10001 frames
    dp = meas[:, :3] - true[:, :3]
    tol = 4 * np.sqrt(2 / n)                                                           # 4 σ of a sample std's ratio
    assert dp.std(axis=0) / cfg.position_sigma_m == pytest.approx(np.ones(3), abs=tol)
    assert np.abs(dp.mean(axis=0)).max() < 4 * cfg.position_sigma_m / np.sqrt(n)
    rel = np.einsum("nji,njk->nik", rotation_rpy(true[:, 3:]), rotation_rpy(meas[:, 3:]))   # R^T R̃ = exp([n_r]x)
    rv = Rotation.from_matrix(rel).as_rotvec()
    assert rv.std(axis=0) / cfg.rotation_sigma_rad == pytest.approx(np.ones(3), abs=tol)
    assert np.abs(np.corrcoef(np.c_[dp, rv].T) - np.eye(6)).max() < 4 / np.sqrt(n)   # independent axes
    again, _ = _fed(cfg, 1.0)
    other, _ = _fed(cfg, 1.0, seed=1)
    assert np.array_equal(again.pose[3], cap.pose[3]) and not np.allclose(other.pose[3], cap.pose[3])


def test_the_velocity_noise_of_the_line_fit():
    """A still platform: the slope's variance σ² / Σ (t_j − t̄)² = 12 σ² f² / (n (n² − 1))."""
    cfg = _cfg(position_sigma_m=1e-3, rotation_sigma_rad=0.0, latency_s=0.0, velocity_frames=6)
    cap = Mocap(cfg, np.random.default_rng(3))
    still = np.r_[0.2, 0.2, 0.3, 0.0, 0.0, 0.0]
    frames = 12000
    for j in range(frames):
        cap.observe(j / cfg.rate_hz, still)
    n = cfg.velocity_frames
    v = np.array([cap.read(j / cfg.rate_hz)[6:9] for j in range(n, frames, n)])       # disjoint windows
    expected = np.sqrt(12 * cfg.position_sigma_m ** 2 * cfg.rate_hz ** 2 / (n * (n ** 2 - 1)))
    assert v.std(axis=0) / expected == pytest.approx(np.ones(3), abs=4 * np.sqrt(2 / len(v)))
    assert np.array_equal(cap.read(0.0)[6:], np.zeros(6))                             # one frame: at rest


def test_mocap_bad_inputs_are_one_line_naming_the_key():
    twin = compose_typed("plant", "twin", "state_source=mocap")
    sensors, d0 = compose_typed("sensors", "paper_hardware"), build(compose_group("rig", "d0"))
    twin.check_twin(sensors, d0)                                   # its 100 Hz loop
    with pytest.raises(ConfigError, match=r"^plant.mocap.rate_hz: 30 Hz does not divide the twin's loop rate"):
        replace(twin, mocap=replace(twin.mocap, rate_hz=30.0)).check_twin(sensors, d0)
    compose_typed("plant", "twin", "mocap.latency_s=0.5")          # not read: the encoder is the state source
    for override, key in (("mocap.latency_s=0.25", "plant.mocap.latency_s"),     # = the MPC's 0.25 s horizon
                          ("mocap.latency_s=-0.01", "plant.mocap.latency_s"),
                          ("mocap.rate_hz=0", "plant.mocap.rate_hz"),
                          ("mocap.velocity_frames=1", "plant.mocap.velocity_frames"),
                          ("mocap.position_sigma_m=-1", "plant.mocap.position_sigma_m")):
        with pytest.raises(ConfigError) as exc:
            compose_typed("plant", "twin", "state_source=mocap", override)
        assert str(exc.value).startswith(f"{key}: ") and "\n" not in str(exc.value)
