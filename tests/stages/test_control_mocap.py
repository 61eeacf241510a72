"""plant=twin with plant.state_source=mocap through the CLI's main() (its own file: the suite runs one file per worker,
beside test_control_plant.py's twin run): a twin run through the motion capture, and its bad inputs one line naming
the key."""
import numpy as np
import pytest

from tests.helpers import cli_error, metrics, run_once
from tests.stages.test_control import SHORT


@pytest.fixture(scope="module")
def mocap_run(tmp_path_factory):
    """es_clf_qp on the twin at 100 Hz through a motion capture with no latency, 1 mm position noise and none on the
    rotation: what it reads at each update is the true pose at that tick plus the noise alone."""
    return run_once(tmp_path_factory, "control", *SHORT, "plant=twin", "sensors=paper_hardware",
                    "plant.update_hz=[100]", "plant.preview=false", "plant.state_source=mocap",
                    "plant.mocap.latency_s=0", "plant.mocap.position_sigma_m=0.001", "plant.mocap.rotation_sigma_rad=0",
                    "~plant.compare.mpc", "~plant.compare.clf_qp_paper", "~plant.compare.pd_tension_distribution")


def test_a_twin_run_through_the_motion_capture(mocap_run):
    m = metrics(mocap_run.parent, "control")
    assert m["twin"]["state_source"] == "mocap"
    assert m["twin"]["mocap"] == {"rate_hz": 100.0, "latency_s": 0.0, "position_sigma_m": 0.001,
                                  "rotation_sigma_rad": 0.0, "velocity_frames": 5, "seed": 0}
    [case] = [c for c in m["cases"] if c["plant"] == "twin"]
    assert case["state_source"] == "mocap" and case["completed"] and case["interface_hz"] == 100.0
    est = case["state_estimate_rmse"]
    # the pose error is the noise alone: rotations exact, each position axis's RMS over its ~200 updates the σ
    assert max(est[d] for d in ("roll_deg", "pitch_deg", "yaw_deg")) < 1e-9
    for d in ("surge_m", "sway_m", "heave_m"):
        assert est[d] == pytest.approx(0.001, rel=4 / np.sqrt(2 * 200))


@pytest.mark.parametrize("override,key", [("plant.mocap.rate_hz=30", "plant.mocap.rate_hz"),
                                          ("plant.mocap.latency_s=0.3", "plant.mocap.latency_s")])
def test_bad_mocap_config_is_one_line_naming_the_key(tmp_path, override, key):
    """A frame rate that does not divide the twin's 100 Hz loop; a latency past the MPC's 0.25 s horizon."""
    message = cli_error(*SHORT, "plant=twin", "plant.state_source=mocap", override, cache_dir=tmp_path / "cache")
    assert message.startswith(key) and "\n" not in message
