"""The fusion stage through the CLI's main(), in-process (tests/helpers.py): metrics contract, artifacts, drop-outs,
the loop-regime ablation, one-line config and data errors (one config error through the real CLI).

One run serves every test: short (2 s), with drop-outs, the ablation on and the NIS over three seeds (the ablation's
runs and the extra seeds are independent runs of the same twin; the regime checks hold with drop-outs too)."""
import pytest

from tests.reliability import harness
from tests.helpers import cli_error, metrics, one_error_line, read_mcap, run_in_process, run_once, run_pipeline

SHORT = ("stages=[fusion]", "trajectory.duration_s=2", "trajectory.rest_s=0.3", "trajectory.ramp_s=0.8",
         "sensors.ablation=false")
FAULTS = ("sensors.dropouts.packet_loss=0.1", "sensors.dropouts.nan_prob=0.05", "sensors.dropouts.outage_start_s=1.0",
          "sensors.dropouts.outage_s=0.4")


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    return run_once(tmp_path_factory, "fusion", *SHORT[:-1], "sensors.ablation=true", *FAULTS)


@pytest.mark.slow
def test_metrics_contract(short_run):
    m = metrics(short_run.parent, "fusion")
    assert m["update_hz"] == 10 and m["feedback"] == "loadcell"
    assert {"loadcell", "encoder", "complementary", "kalman"} <= set(m["tension_rmse_n"])
    assert set(m["tracking_rmse_n"]) == {"lower", "upper"}
    assert set(m["state_rmse"]) == {"surge_m", "sway_m", "heave_m", "roll_deg", "pitch_deg", "yaw_deg"}
    assert {"hz1_loadcell", "hz10_loadcell", "hz10_fused", "hz1_fused"} <= set(m["runs"])
    assert m["tension_rmse_n"]["kalman"] < min(m["tension_rmse_n"]["loadcell"], m["tension_rmse_n"]["encoder"])
    assert set(m["raw_vs_fused_10hz"]["reduction_pct"]) == {"lower", "upper", "all"}
    c = m["consistency"]
    for name in ("per_cable", "joint"):
        for rate in ("hz1", "hz10"):
            f = c[name][rate]
            assert f["seeds"] == [0, 1, 2]
            assert f["passed"] is (f["anis_bounds"][0] <= f["anis"] <= f["anis_bounds"][1]
                                   and f["nees_bounds"][0] <= f["nees"] <= f["nees_bounds"][1]
                                   and f["whiteness_max"] <= f["whiteness_family_bound"])
    # the seed's eight numbers at both rates, beside the paper's (data/paper/fusion.csv)
    assert m["hardware"]["fitted_on"] == m["fitted_on"] == "none"
    for hz, paper_roll in (("hz1", 4.41), ("hz10", 13.82)):
        assert m["hardware"][hz]["roll_deg"]["paper"] == paper_roll
        q = m["hardware"][hz]["tension_lower_n"]
        assert q["rel_err"] == pytest.approx(q["ours"] / q["paper"] - 1.0)


@pytest.mark.slow
def test_dropouts_counted_not_hidden(short_run):
    m = metrics(short_run.parent, "fusion")
    g = m["gaps"]
    assert g["packets_lost"] >= 4 and g["nan_values"] >= 1 and g["longest_gap_s"] >= 0.4 - 1e-9
    assert all(r["completed"] for r in m["runs"].values())


@pytest.mark.slow
def test_artifacts(short_run):
    for name in ("twin.parquet", "runs.csv", "fig_4_13.png", "fig_4_15.png", "fusion_estimators.png",
                 "fusion_feedback.png", "fusion.mcap", "hardware_tests.png"):
        assert (short_run / name).exists(), name
    topics = {topic for topic, _, _ in read_mcap(short_run / "fusion.mcap")}
    assert {"/tension", "/platform/pose", "/platform/pose_fk", "/platform/pose_desired", "/loadcell/sample"} <= topics


@pytest.mark.parametrize("override,key", [
    ("sensors.update_hz=0", "sensors.update_hz"),
    ("sensors.update_hz=3", "sensors.update_hz"),
    ("sensors.feedback=camera", "sensors.feedback"),
    ("sensors.loadcell.noise_sigma=[0.01,0.01,0.01,0.01,0.01,0.01,0.01,-0.01]", "sensors.loadcell.noise_sigma[7]"),
    ("sensors.cable.series_compliance_m_per_n=-1e-4", "sensors.cable.series_compliance_m_per_n"),
    ("sensors.loadcell.rate_hz=-10", "sensors.loadcell.rate_hz"),
    ("sensors.dropouts.packet_loss=1.5", "sensors.dropouts.packet_loss"),
])
def test_config_errors_name_the_key(override, key):
    """In-process through the reliability harness (the CLI's own compose-and-validate path)."""
    message = harness.outcome({}, [override])
    assert message is not None and message.startswith(f"{key}:"), message


def test_config_error_through_the_cli(tmp_path):
    """One CLI smoke test of the kind: exit 2, one line naming the key."""
    proc = run_pipeline(*SHORT, "sensors.update_hz=0", cache_dir=tmp_path / "cache")
    assert one_error_line(proc).startswith("sensors.update_hz:")


@pytest.mark.slow
def test_missing_calibration_for_a_cable(short_run):
    base = short_run.parents[1]   # the upstream stages come from the fixture's cache
    proc = run_in_process(*SHORT, "sensors.loadcell.sensor_ids=[1,2,3,4,5,6,7,9]", cache_dir=base / "cache",
                          run_dir=base / "bad")
    assert proc.returncode != 0
    line = proc.stderr.strip().splitlines()[-1]
    assert "calibration" in line and "metrics.json" in line and "sensor 9" in line


@pytest.mark.slow
def test_paper_rows_resolve(short_run):
    from pipeline.engine.artifacts import ROOT
    from pipeline.report.paper import comparisons, load_paper

    m = metrics(short_run.parent, "fusion")
    rows = load_paper(ROOT / "data" / "paper" / "fusion.csv")
    used, skipped = comparisons(rows, m)
    hardware = sum(r.match.get("fitted_on") == "hz1" for r in rows)  # sensors=paper_hardware rows: not this run's
    assert hardware == 31       # its 8 fitted 1 Hz and 8 predicted 10 Hz numbers, the seed's 15 NRMSEs (no 1 Hz roll)
    assert len(used) == 10 and skipped == 10 + hardware  # the 10 Hz rows apply to this run, the 1 Hz rows do not
    assert all(c.status != "not computed" for c in used), [c.row.item for c in used if c.status == "not computed"]


@pytest.mark.slow
def test_regimes_and_oracle(short_run):
    regimes_run = short_run
    m = metrics(regimes_run.parent, "fusion")
    assert set(m["mechanism"]) == {"configured", "closed_loop", "pid_past_margin"}
    run = m["runs"]["closed_loop_hz10_oracle"]
    assert run["desired_source"] == "twin" and run["pid_tau_c_factor"] == 4.0 and run["feedback"] == "oracle"
    for regime in m["mechanism"].values():
        assert set(regime["tracking_rmse_n"]) == {"hz1_loadcell", "hz10_loadcell", "hz10_fused", "hz10_oracle"}
    cfg = m["mechanism"]["configured"]
    assert abs(cfg["fused_reduction_pct"]["all"] - cfg["oracle_reduction_pct"]["all"]) < 15.0   # fusion ≈ perfect sensing
    assert m["raw_vs_fused_10hz"]["target_reachable"] == (m["raw_vs_fused_10hz"]["oracle_reduction_pct"]["all"] >= 30)
    assert (regimes_run / "fusion_mechanism.png").stat().st_size > 0


def test_unknown_regime_source_is_one_error_line(tmp_path):
    line = cli_error(*SHORT, "sensors.regimes=[{name: a, desired_source: camera, tau_c_factor: 1.0}]",
                     cache_dir=tmp_path / "cache")
    assert line.startswith("sensors.regimes[0].desired_source:")


@pytest.mark.slow
def test_paper_hardware_rows_are_fitted_and_predicted(tmp_path_factory):
    """sensors=paper_hardware: the 1 Hz rows read "fitted" whatever their difference, the 10 Hz rows are compared."""
    from pipeline.engine.artifacts import ROOT
    from pipeline.report.paper import comparisons, load_paper

    out = run_once(tmp_path_factory, "fusion", *SHORT[:-1], "sensors=paper_hardware", "sensors.nis_seeds=[0]",
                   "sensors.hardware_seeds=[0]")
    m = metrics(out.parent, "fusion")
    assert m["fitted_on"] == "hz1" and m["hardware"]["fitted_on"] == "hz1"
    used, _ = comparisons(load_paper(ROOT / "data" / "paper" / "fusion.csv"), m)
    assert len(used) == 31
    fitted = [c for c in used if c.row.metric.startswith("hardware.hz1.") and ".nrmse_pct." not in c.row.metric]
    assert len(fitted) == 8 and all(c.status == "fitted" for c in fitted)
    # the 10 Hz numbers and every NRMSE (the identification never saw one) are predictions, compared
    assert all(c.status in ("matches", "differs") for c in used if c not in fitted)
    assert sum(".nrmse_pct." in c.row.metric for c in used) == 15
    assert set(m["consistency"]) == {"per_cable", "joint"} and set(m["consistency"]["joint"]) == {"hz1", "hz10"}
