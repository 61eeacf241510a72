"""The control stage's comparison (plant group, issue 27 / issue 31 §5) through the CLI's main(), short runs: the
default compares es_clf_qp with the MPC on the ideal plant, plant=twin adds the identified twin and its actuator
model, and the plant group's bad inputs are one line naming the key."""
import numpy as np
import pandas as pd
import pytest

from pipeline.control.yardstick import yardstick_si
from tests.helpers import ROOT, cli_error, metrics, run_once
from tests.stages.test_control import SHORT

DOFS = ("x", "y", "z", "roll", "pitch", "yaw")


@pytest.fixture(scope="module")
def twin_run(tmp_path_factory):
    """The ideal cases (every plant's) and the twin at 10 Hz, with and without preview."""
    return run_once(tmp_path_factory, "control", *SHORT, "plant=twin", "sensors=paper_hardware", "plant.update_hz=[10]")


def test_both_controllers_on_the_ideal_plant(twin_run):
    """es_clf_qp and the MPC on the ideal plant; the run's own controller's case is its states.parquet: S recomputed
    from the table's errors and Table 4.2's RMSEs read here from data/paper/control.csv."""
    ideal_run = twin_run
    m = metrics(ideal_run.parent, "control")
    assert [c["case"] for c in m["cases"]][:2] == ["es_clf_qp ideal", "mpc ideal"]
    assert m["plant"] == "ideal" and m["state_source"] == "truth" and m["interface_hz"] == m["rate_hz"]
    states = pd.read_parquet(ideal_run / "states.parquet")
    err = states[[f"e_{d}" for d in DOFS]].to_numpy()
    s = yardstick_si(ROOT / "data/paper/control.csv", "periodic")
    stick = m["yardstick"]                  # the yardstick every S of the run is on, recorded
    assert (stick["file"], stick["trajectory"]) == ("data/paper/control.csv", "periodic")
    np.testing.assert_allclose(yardstick_si(ROOT / stick["file"], stick["trajectory"]), s, rtol=0)
    own = m["cases"][0]
    assert own["S"] == pytest.approx(float(np.sum(np.mean(err ** 2, axis=0) / s ** 2)), rel=1e-9)
    assert own["rmse"]["heave_m"] == pytest.approx(m["rmse"]["heave_m"], rel=1e-12)
    mpc = m["cases"][1]
    assert mpc["controller"] == "mpc" and mpc["completed"] and mpc["true_tension_violations"] == 0
    assert mpc["S"] != own["S"] and set(mpc["solve_us"]) == {"median", "p99"}
    assert (ideal_run / "cases.csv").exists() and (ideal_run / "cases_errors.png").exists()


def test_the_twin_cases_and_the_actuator_model(twin_run):
    m = metrics(twin_run.parent, "control")
    act = m["twin"]["actuator_model"]
    assert {"delay_s", "time_constant_s", "slew_n_s", "gain", "linearity", "preview_s"} <= set(act)
    assert 0 < act["delay_s"] < 1 and 0 < act["time_constant_s"] < 2 and act["fit_rmse"] < 0.05
    assert act["preview_s"] == pytest.approx(act["delay_s"] + act["time_constant_s"])
    twin = [c for c in m["cases"] if c["plant"] == "twin"]
    # 4 controller kinds × (without, with preview), and the MPC predicting through the identified actuator model
    assert len(twin) == 9 and {c["interface_hz"] for c in twin} == {10.0}
    assert {c["controller"] for c in twin} == {"es_clf_qp", "mpc", "clf_qp_paper", "pd_tension_distribution"}
    assert {c["preview_s"] for c in twin} == {0.0, act["preview_s"]}
    knows = [c for c in twin if c["actuator_model"]]
    assert [c["case"] for c in knows] == ["mpc twin 10 Hz actuators"] and knows[0]["preview_s"] == 0.0
    # the largest true-tension rate the fitted lag allows over the whole range, g Δ / T (no slew limit)
    span = 28.0
    assert act["realised_rate_max_n_s"] == pytest.approx(max(g * span / tc for g, tc in zip(
        act["per_cable"]["gain"], act["per_cable"]["time_constant_s"], strict=True)), rel=1e-12)
    ok = [c for c in twin if "error" not in c]
    assert ok and all(c["state_source"] == "encoder" and "state_estimate_rmse" in c for c in ok)
    for c in ok:   # the encoder FK estimate is far closer to the truth than the tracking error
        assert c["state_estimate_rmse"]["heave_m"] < 0.5 * c["rmse"]["heave_m"]
        if c["controller"] == "es_clf_qp":
            assert c["state_estimate_rmse"]["heave_m"] < 0.01 * c["rmse"]["heave_m"]
        assert 0.0 <= c["true_tension_within_pct"] <= 100.0 and c["true_tension_excess_max_n"] >= 0.0
    ideal = {c["controller"]: c["S"] for c in m["cases"] if c["plant"] == "ideal"}
    # the twin's actuators cost tracking (clf_qp_paper, eq. 2.7 as printed, is poor on the ideal plant already)
    assert all(c["S"] > ideal[c["controller"]] for c in ok if c["controller"] in ("es_clf_qp", "mpc"))
    assert (twin_run / "actuator_steps.png").exists()
    drive = m["twin"]["drive"]    # the motors' no-load speed alone would allow far better than any controller gets
    assert drive["speed_bound"]["solved"] and drive["speed_bound"]["S"] < 0.1 * min(c["S"] for c in ok)
    assert drive["deadband_v"] > max(kp * drive["tension_range_n"] for kp in drive["pid_kp_v_per_n"])
    assert drive["p_term_cable_speed_m_s"] == [0.0] * 8    # the whole tension range as error cannot pass the dead band


@pytest.mark.parametrize("override,key", [("plant.update_hz=[30]", "plant.update_hz"),
                                          ("plant.kind=real", "plant.kind"),
                                          ("plant.compare.mpc.horizon_s=0", "plant.compare.mpc.horizon_s"),
                                          ("plant.step_duration_s=0.03", "plant.step_duration_s"),
                                          ("plant.step_duration_s=1.5", "plant.step_duration_s"),
                                          ("plant.step_amplitude_n=50", "plant.step_amplitude_n"),
                                          ("plant.step_amplitude_n=1e-9", "plant.step_amplitude_n"),
                                          ("sensors.pid.reset_on_update=true", "sensors.pid.reset_on_update")])
def test_bad_plant_config_is_one_line_naming_the_key(tmp_path, override, key):
    message = cli_error(*SHORT, "plant=twin", override, cache_dir=tmp_path / "cache")
    assert message.startswith(key) and "\n" not in message


def test_a_plant_yardstick_other_than_the_bounds_is_refused_when_the_bound_runs(tmp_path):
    """The report's S/S* mixes the two yardsticks: refused (one line naming the plant's key) when the bound stage
    runs (named, or every stage), accepted with the control stage alone, or with both set alike."""
    from tests.reliability import harness

    ship = "plant.yardstick_trajectory=perry_ss6_paper"
    for stages in ("stages=[control,bound]", "stages=[]"):
        message = cli_error(stages, ship, cache_dir=tmp_path / "cache")
        assert message.startswith("plant.yardstick_trajectory: 'perry_ss6_paper' differs from "
                                  "bound.yardstick_trajectory = 'periodic'") and "\n" not in message
    assert harness.outcome_of("stages=[control]", ship) is None
    assert harness.outcome_of("stages=[control,bound]", ship, "bound.yardstick_trajectory=perry_ss6_paper") is None


def test_a_twin_needs_a_load_cell_per_cable(tmp_path):
    message = cli_error("stages=[control]", "rig=ipanema_2", "plant=twin", "trajectory.duration_s=2",
                        cache_dir=tmp_path / "cache")
    assert message.startswith("plant.kind: twin needs the seed's hardware") and "\n" not in message

