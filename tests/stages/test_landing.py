"""The landing stage through the CLI's main(), in-process, on a tiny configuration: 2 seas of perry_ss6_paper (no
hydro stage), a 4 s wait, a quarter-resolution camera, one process."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from pipeline.landing.pool import pooled
from tests.helpers import cli_error, metrics, read_mcap, run_in_process, run_once

TINY = ("experiment=drone_landing", "trajectory=perry_ss6_paper", "landing.landings=2", "landing.processes=1",
        "landing.hover.max_wait_s=4", "landing.forecast.compare_seas=1", "landing.forecast.model=spectral",
        "camera.resolution=[820,616]", "landing.output.mcap_frames=2")


@pytest.fixture(scope="module")
def landing_run(tmp_path_factory):
    return run_once(tmp_path_factory, "landing", *TINY)


def test_metrics_contract(landing_run):
    m = metrics(landing_run.parent, "landing")
    assert set(m["policies"]) == {"immediate", "threshold", "predictive", "oracle"}
    for p in m["policies"].values():
        assert p["landings"] == 2
        assert set(p["failures_by_cause"]) == {"estimation", "forecast", "tracking", "other"}
        assert sum(p["failures_by_cause"].values()) == p["landings"] - p["successes"]
        assert 0 <= p["timeouts"] <= p["landings"] - p["successes"]
        if p["timeouts"] == 0 and p["wait_mean_s"] is not None:    # every landing touched down: the same mean
            assert p["wait_mean_censored_s"] == pytest.approx(p["wait_mean_s"])
        lo, hi = p["success_ci95_pct"]
        assert lo <= p["success_pct"] <= hi
    # limits: STANAG 4154's 5° / 3° (rotations unscaled) and 14 CFR 29.725's 2 m/s x the 1/100 translation scale
    assert m["limits"]["roll_deg"] == pytest.approx(5.0) and m["limits"]["pitch_deg"] == pytest.approx(3.0)
    assert m["limits"]["vz_m_s"] == pytest.approx(0.02) and m["limits"]["lateral_m"] == pytest.approx(0.01)
    assert m["payload"] == "rigid" and m["plant"] == "ideal"
    deck = m["deck"]          # the ideal plant tracks the ship: its error a small fraction of the deck's motion
    assert deck["reference"]["roll_rms_deg"] > 1.0
    assert deck["tracking_error"]["roll_rms_deg"] < 0.05 * deck["reference"]["roll_rms_deg"]
    assert m["forecast"]["used"] == "spectral"
    cal = m["forecast"]["calibration"]           # seas 2000-2007 scale the covariance; held out: the compare sea
    assert cal["seeds"] == list(range(2000, 2008)) and cal["held_out_seeds"] == [0]
    # fitted on seas 2000-2007, the scale brings the held-out sea's normalised errors towards RMS 1, per angle
    for before, after in zip(cal["held_out_normalised_rms_before"], cal["held_out_normalised_rms_after"], strict=True):
        assert abs(after - 1.0) < abs(before - 1.0)
    est = m["estimation"]                       # the Chapter 5 estimator and SQPnP on the same rendered frames
    assert est["common_frames"] > 0 and est["common_frames"] <= est["frames"]
    for name in ("paper", "sqpnp"):
        assert 0.0 < est[name]["roll_rms_deg"] < 1.0 and 0.0 < est[name]["pitch_rms_deg"] < 1.0


def test_oracle_is_never_worse_on_the_same_seas(landing_run):
    df = pd.read_parquet(landing_run / "landings.parquet")
    for seed, sea in df.groupby("seed"):
        oracle = sea[sea.policy == "oracle"].iloc[0]
        others = sea[(sea.policy != "oracle") & sea.success]
        if len(others):
            assert oracle.success, seed
            assert oracle.wait_s <= others.wait_s.min() + 0.1 + 1e-9, seed   # decisions on the same 0.1 s frames


def test_successes_are_within_the_limits_in_truth(landing_run):
    df = pd.read_parquet(landing_run / "landings.parquet")
    ok = df[df.success]
    assert (np.abs(ok.roll) <= np.radians(5.0) + 1e-12).all() and (np.abs(ok.pitch) <= np.radians(3.0) + 1e-12).all()
    assert (np.abs(ok.vz_rel) <= 0.02).all() and (ok.lateral <= 0.01).all() and (ok.qp_failures == 0).all()
    assert (df[~df.success].failed != "").all()


@pytest.mark.slow
def test_a_landing_seed_reproduces_it(landing_run, tmp_path_factory):
    df = pd.read_parquet(landing_run / "landings.parquet")
    again = run_once(tmp_path_factory, "landing", *TINY, "landing.landings=1", "landing.seed=1")
    one = pd.read_parquet(again / "landings.parquet")
    pd.testing.assert_frame_equal(df[df.seed == 1].reset_index(drop=True), one.reset_index(drop=True))


def test_mcap_scene_and_frames(landing_run):
    topics = {t for t, _, _ in read_mcap(landing_run / "landing.mcap")}
    assert {"/landing/scene", "/landing/drone_pose", "/landing/platform_pose", "/landing/camera/image"} <= topics


@pytest.mark.parametrize("override, key", [
    ("landing.policies=[immediate,hover]", "landing.policies"),
    ("landing.full_scale.roll_deg=0", "landing.full_scale.roll_deg"),
    ("landing.hover.altitude_m=0.05", "landing.hover.altitude_m"),
    ("landing.hover.max_wait_s=60", "landing.descent.time_s"),
    ("landing.plant=bogus", "landing.plant"),
    ("landing.plant=twin sensors.feedback=fused", "sensors.feedback"),      # the twin's loop is the load cell's PID
    ("landing.plant=twin landing.twin_update_hz=30", "landing.twin_update_hz"),   # does not divide the 100 Hz loop
    ("landing.forecast.calibration_seed=1", "landing.forecast.calibration_seed"),
    ("landing.forecast.model=ar", "landing.forecast.ar_min_frames"),       # 41 frames in the 4 s wait, 100 needed
    ("landing.forecast.model=ar landing.forecast.calibration_seas=0", "landing.forecast.ar_min_frames"),
    ("landing.forecast.model=ar landing.forecast.order=20 landing.forecast.ar_min_frames=42",
     "landing.forecast.ar_min_frames"),
])
def test_bad_input_is_one_line_naming_the_key(override, key, tmp_path):
    line = cli_error(*TINY, *override.split(), cache_dir=tmp_path / "cache")
    assert line.startswith(f"{key}:"), line


def test_an_ar_wait_shorter_than_its_history_is_refused_with_the_frame_count(tmp_path):
    """A 4 s wait at 10 Hz is frames 0 … 40 (41, the last at exactly 4 s): ar_min_frames 42 is one too many."""
    line = cli_error(*TINY, "landing.forecast.model=ar", "landing.forecast.order=20",
                     "landing.forecast.ar_min_frames=42", cache_dir=tmp_path / "cache")
    assert "only 41 camera frames" in line and "<= 41" in line, line


def test_a_touchdown_speed_that_climbs_is_refused_for_it(tmp_path):
    """vT = 1.0 m/s x 1 s > 3 x 0.29 m: the cubic starts upwards (tests/landing/test_stats_contact.py); it never
    dips below the flare height, which the message said."""
    line = cli_error(*TINY, "landing.descent.touchdown_speed_m_s=1.0", cache_dir=tmp_path / "cache")
    assert line.startswith("landing.descent.touchdown_speed_m_s:") and "climbs above the hover height" in line, line


@pytest.mark.slow
def test_the_landing_on_the_hardware_twin(landing_run, tmp_path_factory):
    """landing.plant=twin (sensors=paper_hardware): the same seas, the deck the twin's (not the ideal plant's), the
    verdict's checks on the twin's true tensions."""
    run = run_once(tmp_path_factory, "landing", *TINY, "landing.plant=twin", "sensors=paper_hardware")
    m = metrics(run.parent, "landing")
    assert m["plant"] == "twin" and m["twin"] == {"sensors": "paper_hardware", "update_hz": 10.0,
                                                  "state_source": "encoder"}
    df, ideal = pd.read_parquet(run / "landings.parquet"), pd.read_parquet(landing_run / "landings.parquet")
    assert list(df.seed) == list(ideal.seed) and list(df.policy) == list(ideal.policy)
    assert not np.allclose(df.roll, ideal.roll)
    ok = df[df.success]
    assert (ok.min_tension >= 2.0).all() and (ok.peak_tension <= 30.0).all() and (ok.qp_failures == 0).all()


@pytest.mark.slow
def test_a_multirun_over_the_seed_pools_to_the_single_run(landing_run, tmp_path_factory):
    """-m landing.seed=0,1 landing.landings=1: two jobs of one sea each; the sweep report's pooled landings are the
    single two-sea run's metrics (every sea reproduced by its seed)."""
    base = tmp_path_factory.mktemp("landing_sweep")
    run_in_process(*TINY, "landing.landings=1", "landing.seed=0,1", cache_dir=base / "cache", run_dir=base / "sweep",
                   multirun=True, check=True)
    pool = pooled([base / "sweep" / str(job) / "landing" for job in (0, 1)])
    assert pool["seas"] == 2 and pool["jobs"] == 2 and pool["duplicate_seas"] == []
    single = metrics(landing_run.parent, "landing")["policies"]
    assert json.loads(json.dumps(pool["policies"])) == single        # as metrics.json holds them
    assert "Landings pooled over the jobs" in (base / "sweep" / "report" / "report.md").read_text()
