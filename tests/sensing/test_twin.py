"""The hardware twin on a 2.3 s periodic reference: tracking, estimators, drop-outs, feedback modes."""
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import chi2

from pipeline.sensing import evaluate as ev
from pipeline.sensing import experiment as ex
from pipeline.sensing.config import Dropouts
from pipeline.sensing.twin import simulate_twin, simulate_twins


@pytest.fixture(scope="module")
def runs(rig, model, profile, loadcells, params, reference, dynamics):
    t, ref = reference
    out = {}
    for name, p in (("raw", params), ("fused", replace(params, feedback="fused"))):
        out[name] = simulate_twin(rig, model, profile, loadcells, p, t, ref, np.random.default_rng(3), dynamics)
    return out


def test_runs_complete_and_follow_the_reference(runs):
    for res in runs.values():
        assert res.completed and res.stop_time == pytest.approx(2.3)
        state = ev.state_scores(res)["rmse"]
        assert state["heave_m"] < 0.01 and state["pitch_deg"] < 3.0


def test_estimators_beat_the_load_cell(runs):
    res = runs["raw"]
    err = {k: ev.rmse(v, res.tension) for k, v in res.estimates.items()}
    assert err["kalman_per_cable"] <= 0.6 * min(err["loadcell"], err["encoder"])
    assert err["complementary"] < err["loadcell"]
    assert ev.fk_pose_scores(res)["heave_mm"] < 0.5


def test_fused_feedback_gets_higher_gains_and_tracks_better(runs, rig):
    raw, fused = runs["raw"], runs["fused"]
    assert fused.loop_delay < raw.loop_delay
    assert np.all(np.asarray(fused.gains.kp) > np.asarray(raw.gains.kp))
    r = ev.group_scores(raw.tension, raw.desired, rig.groups["upper"])["rmse_n"]
    f = ev.group_scores(fused.tension, fused.desired, rig.groups["upper"])["rmse_n"]
    assert f["lower"] < r["lower"] and f["upper"] < r["upper"]


def test_dropouts_are_survived_and_counted(rig, model, profile, loadcells, params, reference, dynamics):
    t, ref = reference
    p = replace(params, dropouts=Dropouts(packet_loss=0.2, nan_prob=0.2, encoder_loss=0.2, outage_start_s=0.5,
                                          outage_s=0.6))
    res = simulate_twin(rig, model, profile, loadcells, p, t, ref, np.random.default_rng(4), dynamics)
    assert res.completed
    for name, est in res.estimates.items():
        assert np.all(np.isfinite(est)), name
    g = ev.gaps(res)
    assert g["packets_lost"] >= 6 and g["nan_values"] > 0 and g["longest_gap_s"] >= 0.6 - 1e-9
    assert g["encoder_ticks_lost"] > 0
    assert ev.averaged_nis(res.nis, res.dof)["coasting_steps"] > 0   # neither encoder nor load cell: prediction only
    assert ev.rmse(res.estimates["kalman_per_cable"], res.tension) < 1.0


@pytest.mark.parametrize("change,match", [({"sensor_hz": 7.0}, "sensor_hz"), ({"feedback": "camera"}, "feedback"),
                                          ({"sim_dt": 0.003}, "sim_dt"), ({"update_hz": 0.0}, "update_hz")])
def test_bad_twin_parameters_are_refused(params, change, match):
    with pytest.raises(ValueError, match=match):
        replace(params, **change)


@pytest.fixture(scope="module")
def by_seed(rig, model, profile, loadcells, params, reference, dynamics):
    t, ref = reference
    return {s: simulate_twin(rig, model, profile, loadcells, params, t, ref, np.random.default_rng(s), dynamics)
            for s in (0, 1, 2)}


def test_consistency_is_what_an_independent_computation_gives(by_seed):
    """ex.consistency's numbers recomputed by hand (loops, scipy's χ², numpy's corrcoef-free sums) on three seeds."""
    c = ex.consistency({"hz10": by_seed})
    for name, est in (("per_cable", "kalman_per_cable"), ("joint", "kalman_joint")):
        f = c[name]["hz10"]
        if name == "per_cable":
            nis = np.concatenate([r.nis.ravel() for r in by_seed.values()])
            dof = np.concatenate([r.dof.ravel() for r in by_seed.values()])
        else:
            nis = np.concatenate([r.nis_joint for r in by_seed.values()])
            dof = np.concatenate([r.dof_joint for r in by_seed.values()])
        n = dof[dof > 0].sum()
        assert f["anis"] == pytest.approx(np.nansum(nis[dof > 0]) / n)
        assert f["anis_bounds"] == pytest.approx([chi2.ppf(0.025, n) / n, chi2.ppf(0.975, n) / n])
        total, count = 0.0, 0
        for r in by_seed.values():
            for k in range(len(r.t)):
                e = r.estimates[est][k] - r.tension[k]
                total += e @ np.linalg.inv(r.tension_cov[est][k]) @ e
                count += len(e)
        assert f["nees"] == pytest.approx(total / count, rel=1e-9)
        lag1, weight = 0.0, 0
        for r in by_seed.values():
            for i in range(r.innovation[est].shape[1]):
                v = r.innovation[est][:, i]
                v = v[np.isfinite(v)]
                lag1 += len(v) * np.dot(v[:-1], v[1:]) / np.sqrt(np.dot(v[:-1], v[:-1]) * np.dot(v[1:], v[1:]))
                weight += len(v)
        assert f["whiteness_rho"][0] == pytest.approx(lag1 / weight)
        assert f["whiteness_bound"] == pytest.approx(1.96 / np.sqrt(weight))


def test_a_run_without_estimators_runs_the_same_loop(rig, model, profile, loadcells, params, reference, dynamics):
    """estimate=False skips the FK and filters but draws the same noise: a load-cell feedback loop is unchanged."""
    t, ref = reference
    full = simulate_twin(rig, model, profile, loadcells, params, t, ref, np.random.default_rng(9), dynamics)
    lean = simulate_twin(rig, model, profile, loadcells, params, t, ref, np.random.default_rng(9), dynamics,
                         estimate=False)
    np.testing.assert_array_equal(lean.tension, full.tension)
    np.testing.assert_array_equal(lean.pose, full.pose)
    assert np.isnan(lean.estimates["kalman_per_cable"]).all() and np.isnan(lean.pose_fk).all()


def test_a_lockstep_batch_gives_each_run_its_lone_result(rig, model, profile, loadcells, params, reference, dynamics):
    """simulate_twins runs differing in update rate, feedback, feed-forward, PID reset, estimators, drop-outs and seed
    side by side; each must equal the same run made alone, bit for bit (its own draws, its own arithmetic)."""
    t, ref = reference
    faults = Dropouts(packet_loss=0.2, nan_prob=0.2, encoder_loss=0.2, outage_start_s=0.5, outage_s=0.3)
    runs = [(params, True, 5), (replace(params, update_hz=1.0, feedback="fused"), True, 6),
            (replace(params, feedback="oracle", feedforward="none"), False, 7),
            (replace(params, dropouts=faults, pid=replace(params.pid, reset_on_update=True)), True, 8)]
    batch = simulate_twins(rig, model, [profile] * len(runs), [loadcells] * len(runs), [p for p, _, _ in runs], t, ref,
                           [np.random.default_rng(seed) for *_, seed in runs], dynamics, [e for _, e, _ in runs])
    for (p, est, seed), got in zip(runs, batch, strict=True):
        alone = simulate_twin(rig, model, profile, loadcells, p, t, ref, np.random.default_rng(seed), dynamics, est)
        for field in ("tension", "pose", "volts", "nis", "nis_joint", "pose_fk", "samples", "dof"):
            np.testing.assert_array_equal(getattr(got, field), getattr(alone, field), err_msg=field)
        for name in alone.estimates:
            np.testing.assert_array_equal(got.estimates[name], alone.estimates[name], err_msg=name)
        for name in alone.tension_cov:
            np.testing.assert_array_equal(got.tension_cov[name], alone.tension_cov[name], err_msg=name)
            np.testing.assert_array_equal(got.innovation[name], alone.innovation[name], err_msg=name)
    assert np.isnan(batch[2].estimates["kalman_joint"]).all() and batch[3].encoder_ok.mean() < 0.9
    with pytest.raises(ValueError, match="latency_s"):
        simulate_twins(rig, model, [profile] * 2, [loadcells] * 2, [params, replace(params, latency_s=0.05)], t, ref,
                       [np.random.default_rng(0)] * 2, dynamics)
