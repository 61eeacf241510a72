"""Shared twin fixtures: the D0 rig, its platform model, a short periodic reference and a model tension profile."""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from pipeline.control.factory import make_controller
from pipeline.control.plant import Plant, PlatformModel
from pipeline.motion.params import from_params
from pipeline.sensing.desired import model_profile
from pipeline.sensing.dynamics import TwinDynamics
from pipeline.sensing.loadcell_model import LoadCellArray, noise_grams
from pipeline.sensing.params import twin_params
from pipeline.sensing.config import Dropouts
from tests.control.conftest import params as controller_params
from tests.motion.conftest import load_preset
from tests.rigs import preset

CONF = Path(__file__).resolve().parents[2] / "conf" / "sensors" / "hardware.yaml"


def shipped_sensors() -> dict:
    """conf/sensors/hardware.yaml as a plain dict (its defaults list dropped): the one source of the twin's values."""
    raw = OmegaConf.load(CONF)
    raw.pop("defaults")
    return OmegaConf.to_container(raw, resolve=True)


SIGMA = shipped_sensors()["loadcell"]["noise_sigma"]


@pytest.fixture(scope="session")
def rig():
    return preset("d0")


@pytest.fixture(scope="session")
def model(rig):
    return PlatformModel(rig)


@pytest.fixture(scope="session")
def reference(rig):
    traj = from_params(load_preset("periodic", duration_s=2.0, rest_s=0.3, ramp_s=0.8))
    home = np.r_[rig.home, 0.0, 0.0, 0.0]
    return traj.t, np.hstack([traj.pose + home, traj.vel, traj.acc])


@pytest.fixture(scope="session")
def profile(rig, model, reference):
    t, ref = reference
    ctrl = make_controller(controller_params("pd_tension_distribution"), rig, model)
    return model_profile(Plant(model, 0.001), ctrl, t, ref)[0]


@pytest.fixture(scope="session")
def loadcells():
    a = np.array([-146.4, -79.2, -85.7, -134.2, -139.9, -81.5, -86.7, -79.1])
    b = np.array([1443782, 587084, 476585, 1495753, 890682, 220441, 857388, 787862], dtype=float)
    return LoadCellArray(a, b, noise_grams(SIGMA, "kgf"))


@pytest.fixture(scope="session")
def params(rig):
    """The shipped twin (10 Hz updates, kinematic feed-forward, load-cell feedback) without radio faults."""
    p = twin_params(shipped_sensors(), {"youngs_modulus_pa": rig.youngs_modulus, "diameter": rig.cable_diameter})
    return replace(p, dropouts=Dropouts(packet_loss=0.0, nan_prob=0.0, encoder_loss=0.0, outage_start_s=0.0,
                                        outage_s=0.0))


@pytest.fixture(scope="session")
def dynamics(rig, model, params):
    return TwinDynamics(rig, model, params.sim_dt, int(round(params.tick / params.sim_dt)))
