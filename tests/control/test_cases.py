"""The comparison's pieces (pipeline/control/cases.py, actuator.py, plant_config.py): scores recomputed by hand,
the actuator fit recovering a known lag + delay, the MPC re-gridded to an interface rate, the plant group's errors."""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from pipeline.control import actuator as A
from pipeline.control import cases as C
from pipeline.engine.config import compose_group, compose_typed
from pipeline.errors import ConfigError
from pipeline.rig.config import build
from tests.control.conftest import params


def test_scores_by_hand():
    """S = Σ (RMSE_j / s_j)² and the true-tension excess, for errors and tensions written out."""
    err = np.zeros((4, 6))
    err[:, 0] = [1e-3, -1e-3, 1e-3, -1e-3]          # RMSE 1 mm
    err[:, 3] = np.deg2rad([2.0, 0.0, 0.0, 0.0])    # RMSE 1°
    stick = np.array([1e-3, 1.0, 1.0, np.deg2rad(0.5), 1.0, 1.0])
    tau = np.full((4, 2), 10.0)
    tau[1, 0], tau[2, 1] = 1.5, 30.25                # 0.5 N below, 0.25 N above
    cmd = np.array([[10.0, 10.0], [12.0, 9.0], [12.0, 9.0]])
    s = C.scores(err, stick, tau, cmd, np.full(2, 2.0), np.full(2, 30.0), np.array([1.0, 2.0, 3.0]), 0, True)
    assert s["S"] == pytest.approx(1.0 + 4.0)
    assert s["rmse"]["surge_m"] == pytest.approx(1e-3) and s["rmse"]["roll_deg"] == pytest.approx(1.0)
    assert s["true_tension_violations"] == 2 and s["true_tension_within_pct"] == pytest.approx(75.0)
    assert s["true_tension_excess_max_n"] == pytest.approx(0.5)
    assert s["tension_tv_n"] == pytest.approx(3.0) and s["tension_step_max_n"] == pytest.approx(2.0)


def test_the_fit_recovers_a_known_lag_and_delay():
    """A synthetic step test of d = 0.07 s, T = 0.3 s, g = 0.4 (closed form, per cable, noise 0.002 of the step):
    the fit returns them; a large step clipped at a slew shows as linearity < 1."""
    rng = np.random.default_rng(1)
    t = np.arange(0.0, 3.0, 0.01)
    n = np.array([1.0, 0.9, 1.0, 0.9])
    y = A.first_order(t, 0.07, 0.3, 0.4)
    small = 15.0 + 3.0 * n * (y[:, None] + 0.002 * rng.standard_normal((len(t), 4)))
    rate, dt = 5.0, 1e-4                    # the large step: the same lag, its rate clipped at 5 N/s (Euler, 0.1 ms)
    fine = np.arange(0.0, 3.0, dt)
    x = np.zeros((len(fine), 4))
    for k in range(1, len(fine)):
        drive = (fine[k] >= 0.07) * (0.4 * 12.0 * n - x[k - 1]) / 0.3
        x[k] = x[k - 1] + dt * np.clip(drive, -rate, rate)
    big = 15.0 + x[::100][:len(t)]
    test = A.StepTest(t, np.zeros((2, len(t), 4)), np.stack([small, big]), np.array([3.0, 12.0]), n,
                      np.full((2, 4), 15.0))
    model = A.identify(test)
    np.testing.assert_allclose(model.delay_s, 0.07, atol=0.01)
    np.testing.assert_allclose(model.time_constant_s, 0.3, rtol=0.05)
    np.testing.assert_allclose(model.gain, 0.4, rtol=0.02)
    np.testing.assert_allclose(model.slew_n_s, rate, rtol=0.01)
    w = A.SLEW_WINDOW_S                       # the unclipped response's largest rate over one window, its first
    free = 0.4 * 12.0 * n * (1 - np.exp(-w / 0.3)) / w
    np.testing.assert_allclose(model.linearity, rate / free, rtol=0.03)
    assert A.lag_of(model) == pytest.approx(np.median(model.delay_s) + np.median(model.time_constant_s))


def test_a_record_of_the_fit_span_is_enough():
    """plant.step_duration_s >= FIT_S is what the fit needs: a synthetic step test recorded exactly FIT_S (2 s) at
    10 ms recovers d = 0.05 s, T = 0.2 s, g = 0.5 (closed form, noise-free); the config refuses less."""
    t = np.arange(0.0, A.FIT_S + 1e-9, 0.01)
    n = np.array([1.0, 0.8])
    y = A.first_order(t, 0.05, 0.2, 0.5)
    tension = np.stack([10.0 + a * n * y[:, None] for a in (2.0, 8.0)])
    model = A.identify(A.StepTest(t, np.zeros_like(tension), tension, np.array([2.0, 8.0]), n, np.full((2, 2), 10.0)))
    np.testing.assert_allclose(model.delay_s, 0.05, atol=1e-3)
    np.testing.assert_allclose(model.time_constant_s, 0.2, rtol=1e-3)
    np.testing.assert_allclose(model.gain, 0.5, rtol=1e-3)
    assert compose_typed("plant", "twin", f"step_duration_s={A.FIT_S}").step_duration_s == A.FIT_S


def _twin(sensors):
    """The twin of ``sensors`` on D0 with load cells of a made-up calibration line (-146.7 counts/g, as the seed's)."""
    from pipeline.control.plant import PlatformModel
    from pipeline.sensing.setup import twin_plant

    rigcfg = compose_group("rig", "d0")
    rig = build(rigcfg)
    model = PlatformModel(rig)
    cal = {"sensors": [{"id": i, "a": -146.7, "b": 2.9e5} for i in sensors.loadcell.sensor_ids]}
    return rig, model, twin_plant(rig, model, sensors, rigcfg["cable"], cal, Path("metrics.json"), "plant.kind: twin",
                                  "x")


def test_the_identification_steps_stay_within_the_tension_range_and_above_the_noise():
    """The default step test's desired tensions, as the twin recorded them, stay within [τ_min, τ_max] = [2, 30] N
    (the 4× step had reached 32.66 N); from that record (τ₀ + a n and τ₀ + 3 a n) the largest amplitude whose
    large step stays within 30 N, and from the configured load-cell σ (kgf) the least that moves every cable by 3 σ:
    the config accepts just inside both and refuses just outside, naming plant.step_amplitude_n (50 N: a true
    tension of 74.7 N had been 'identified'; 1e-9 N: a division by ~0)."""
    sensors, twin = compose_typed("sensors", "paper_hardware"), compose_typed("plant", "twin")
    rig, model, plant = _twin(sensors)
    a = twin.step_amplitude_n
    test = A.step_test(rig, model, plant.dyn, plant.base, plant.loadcells, a, twin.step_duration_s, 0)
    assert test.desired.max() <= 30.0 and test.desired.min() >= 2.0
    small, large = test.desired[0, -1], test.desired[1, -1]
    k = test.amplitudes[1] / a
    n_a = (large - small) / (k - 1.0)                 # a n per cable
    tau0 = small - n_a
    most = float(np.min((30.0 - tau0) / (k * n_a / a)))
    sigma = np.asarray(sensors.loadcell.noise_sigma) * 9.80665          # kgf -> N
    least = float(np.max(3.0 * sigma / (n_a / a)))
    assert 0.5 < least < a < most < 5.0
    for amp in (0.99 * most, 1.01 * least):
        replace(twin, step_amplitude_n=amp).check_twin(sensors, rig)
    for amp in (1.01 * most, 50.0, 0.99 * least, 1e-9):
        with pytest.raises(ConfigError, match=r"^plant.step_amplitude_n: ") as exc:
            replace(twin, step_amplitude_n=amp).check_twin(sensors, rig)
        assert "\n" not in str(exc.value)


def test_a_pid_restarted_per_update_is_refused_on_the_twin():
    """sensors.pid.reset_on_update=true: the step test (a setpoint every tick) restarts the PID integral at 100 Hz and
    the identification collapsed silently (gain 0, linearity NaN, preview 8.65 s); the twin refuses it, naming the
    key, in one line."""
    sensors, twin = compose_typed("sensors", "paper_hardware"), compose_typed("plant", "twin")
    d0 = build(compose_group("rig", "d0"))
    twin.check_twin(sensors, d0)
    with pytest.raises(ConfigError, match=r"^sensors.pid.reset_on_update: ") as exc:
        twin.check_twin(replace(sensors, pid=replace(sensors.pid, reset_on_update=True)), d0)
    assert "\n" not in str(exc.value)


def test_the_plant_and_the_bound_share_one_yardstick():
    """S/S* divides the control stage's S (plant.yardstick_*) by the bound's S* (bound.yardstick_*): a plant
    yardstick other than the bound's is refused, naming the plant's key; the same file by another spelling is one."""
    from pipeline.control.yardstick import PROJECT

    plant, bound = compose_typed("plant", "ideal"), compose_typed("bound", "default")
    plant.check_bound(bound)
    replace(plant, yardstick_file=str(PROJECT / "data/paper/control.csv")).check_bound(bound)
    for key, value in (("yardstick_trajectory", "perry_ss6_paper"), ("yardstick_file", "data/paper/other.csv")):
        with pytest.raises(ConfigError, match=rf"^plant.{key}: '{value}' differs from bound.{key} = ") as exc:
            replace(plant, **{key: value}).check_bound(bound)
        assert "\n" not in str(exc.value)
    ship = replace(bound, yardstick_trajectory="perry_ss6_paper")
    replace(plant, yardstick_trajectory="perry_ss6_paper").check_bound(ship)


def test_an_mpc_at_a_slower_interface_keeps_whole_periods():
    mpc = params("mpc")
    at10 = C.at_rate(mpc, 10.0)
    assert at10.rate_hz == 10.0 and at10.node_dt_s == pytest.approx(0.1) and at10.horizon_s == pytest.approx(0.3)
    at1 = C.at_rate(mpc, 1.0)
    assert at1.node_dt_s == pytest.approx(1.0) and at1.horizon_s == pytest.approx(2.0)
    assert C.at_rate(mpc, mpc.rate_hz) is mpc
    assert C.at_rate(params("es_clf_qp"), 10.0).rate_hz == 10.0


def test_the_plant_options_and_their_errors():
    ideal = compose_typed("plant", "ideal")
    assert ideal.kind == "ideal" and list(ideal.compare) == ["es_clf_qp", "mpc"]
    assert ideal.compare["mpc"] == params("mpc")                  # the shipped controller option, unchanged
    twin = compose_typed("plant", "twin")
    assert twin.kind == "twin" and list(twin.update_hz) == [1.0, 10.0, 100.0]
    sensors, d0 = compose_typed("sensors", "paper_hardware"), build(compose_group("rig", "d0"))
    twin.check_twin(sensors, d0)
    with pytest.raises(ConfigError, match=r"^plant.update_hz: 30 Hz does not divide the twin's loop rate"):
        replace(twin, update_hz=[30.0]).check_twin(sensors, d0)
    with pytest.raises(ConfigError, match=r"^plant.kind: twin needs the seed's hardware, one load cell per cable"):
        twin.check_twin(sensors, build(compose_group("rig", "ipanema_2")))
    for override, key in (("kind=real", "plant.kind"), ("state_source=vicon", "plant.state_source"),
                          ("update_hz=[0]", "plant.update_hz"), ("loadcell_gains=[1.5]", "plant.loadcell_gains"),
                          ("loadcell_gains=[]", "plant.loadcell_gains"),
                          ("compare.mpc.horizon_s=-1", "plant.compare.mpc.horizon_s"),
                          ("compare.es_clf_qp.kind=nope", "plant.compare.es_clf_qp.kind"),
                          ("step_duration_s=0.03", "plant.step_duration_s"),     # was: ValueError, zero-size array
                          ("step_duration_s=0.005", "plant.step_duration_s"),    # was: IndexError
                          ("step_duration_s=1.99", "plant.step_duration_s")):    # was: fitted on 1.99 s silently
        with pytest.raises(ConfigError) as exc:
            compose_typed("plant", "twin", override)
        assert str(exc.value).startswith(f"{key}: ") and "\n" not in str(exc.value)


class _Recorder:
    """A controller stub: records (t, x, ref) and returns fixed tensions."""

    def __init__(self):
        self.calls, self.model_mass = [], 1.0
        self.last = type("Info", (), {"solve_us": 7.0, "ok": True})()

    def step(self, t, x, ref):
        self.calls.append((t, np.array(x), np.array(ref)))
        return np.full(8, 10.0)


def test_the_preview_carries_the_present_error_to_the_reference_ahead():
    """truth source, preview d: the controller is stepped at t + d on r(t + d) and x + (r(t + d) − r(t)); without
    preview at t on x and r(t). The reference here is linear in t, so r at any time is known in closed form."""
    from pipeline.control.simulate import Reference
    from pipeline.control.twin_loop import RigFeedback

    t = np.linspace(0.0, 2.0, 2001)
    slope = np.arange(1.0, 7.0) * 1e-2
    pose = 0.1 + t[:, None] * slope
    ref = Reference(t, pose, np.tile(slope, (len(t), 1)), np.zeros((len(t), 6)))
    x = np.r_[pose[500] + 1e-3, slope + 2e-3][None, :]            # at t = 0.5: a 1 mm / 2 mm/s error
    for d in (0.0, 0.3):
        rec = _Recorder()
        fb = RigFeedback(rec, type("M", (), {"rig": None})(), ref, "truth", d)  # type: ignore[arg-type]
        tau = fb(0.5, x, None)                                  # type: ignore[arg-type]
        tc, xc, rc = rec.calls[0]
        assert tau.shape == (1, 8) and tc == pytest.approx(0.5 + d)
        np.testing.assert_allclose(rc[:6], 0.1 + (0.5 + d) * slope, atol=1e-12)
        np.testing.assert_allclose(xc[:6] - rc[:6], 1e-3, atol=1e-12)
        np.testing.assert_allclose(xc[6:] - rc[6:12], 2e-3, atol=1e-12)
        assert fb.solve_us == [7.0] and fb.ok == [True]



def test_an_encoder_estimate_that_fails_is_counted():
    """encoder source: lengths the rig's FK cannot fit (one cable 0.2 m longer than the pose's) keep the last
    estimate (zero velocity) and count one FK failure (metrics cases[].fk_failures); lengths of a pose do not."""
    from pipeline.control.plant import PlatformModel
    from pipeline.control.twin_loop import RigFeedback
    from pipeline.rig.kinematics import cable_lengths, rotation_rpy
    from pipeline.sensing.hardware import Reading
    from tests.control.conftest import D0, sinusoid

    ref = sinusoid(1.0)
    rec = _Recorder()
    fb = RigFeedback(rec, PlatformModel(D0), ref, "encoder")      # type: ignore[arg-type]
    start = fb.at(0.0)
    fb.t.append(0.0), fb.estimate.append(start[:12].copy()), fb.truth.append(start[:12].copy())
    L = cable_lengths(D0, start[:3], rotation_rpy(start[3:6]))[0]
    nan = np.full((1, D0.m), np.nan)
    for lu, failures in ((L, 0), (L + np.r_[0.2, np.zeros(D0.m - 1)], 1)):
        reading = Reading(np.zeros((1, D0.m)), lu[None], np.full((1, D0.m), 5e4), nan, nan,
                          np.full((1, D0.m), -np.inf))
        x = fb._state(0.1, None, reading, fb.at(0.1))            # type: ignore[arg-type]
        assert fb.fk_failures == failures
    np.testing.assert_allclose(x[:6], start[:6], atol=1e-12)
    np.testing.assert_array_equal(x[6:], 0.0)

def test_the_speed_bound_between_free_and_pinned():
    """actuator.speed_bound on a 2 s sinusoid: with the reference's own peak cable speed allowed it is followed
    exactly (S = 0); below it S grows as the allowed speed falls, and stays below the motionless platform's (which
    meets every speed limit). Measured: 10.5, 1.23, 0.054 at 0.25, 0.5, 0.75 × the peak, at rest 75.1; below ~0.05 ×
    the peak the linearised length rows are inconsistent (8 cables, 6 DOF) and the QP reports no solution."""
    from pipeline.control.yardstick import PROJECT, yardstick_si
    from pipeline.rig.kinematics import cable_lengths, rotation_rpy
    from tests.control.conftest import D0, sinusoid

    ref = sinusoid(2.0)
    stick = yardstick_si(PROJECT / "data/paper/control.csv", "periodic")
    L = cable_lengths(D0, ref.pose[:, :3], rotation_rpy(ref.pose[:, 3:6]))
    peak = float(np.abs(np.diff(L[::50], axis=0)).max() / 0.05)       # on the bound's 0.05 s grid
    free = A.speed_bound(D0, ref.pose, ref.t, stick, peak * 1.0001, 0.05)
    assert free["solved"] and free["S"] < 1e-12
    runs = [A.speed_bound(D0, ref.pose, ref.t, stick, f * peak, 0.05) for f in (0.25, 0.5, 0.75)]
    assert all(r["solved"] for r in runs)
    assert free["S_at_rest_same_grid"] > runs[0]["S"] > runs[1]["S"] > runs[2]["S"] > 1e3 * free["S"]
