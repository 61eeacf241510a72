"""What the fusion, identify and control stages build before any twin runs: the twin of the sensors group on the rig
(:func:`twin_plant`, the one check that the rig has the seed's load cells: its parameters, the calibrated load
cells, the compiled tick) and, for fusion and identify (:func:`twin_setup`), the rig's model, the
reference (the trajectory about home, scaled by ``sensors.motion_scale``), the configured twin's parameters and its
compiled tick and elastic kinematics. Bad input raises the one-line ConfigError / DataError naming the key or file.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline.control.plant import PlatformModel
from pipeline.errors import ConfigError, DataError
from pipeline.motion.trajectory import Trajectory
from pipeline.rig import Rig
from pipeline.rig.kinematics import cable_lengths, rotation_rpy
from pipeline.sensing.cable import stiffness
from pipeline.sensing.config import Schema as SensorsConfig
from pipeline.sensing.dynamics import TwinDynamics
from pipeline.sensing.fk_estimate import ElasticFk
from pipeline.sensing.hardware import scaled_reference
from pipeline.sensing.loadcell_model import LoadCellArray, calibrated_loadcells
from pipeline.sensing.params import twin_params
from pipeline.sensing.twin import TwinParams


@dataclass(frozen=True)
class TwinPlant:
    """The configured twin of the ``sensors`` group on a rig: its parameters ``base``, the calibrated load cells and
    the compiled tick (pipeline/sensing/dynamics.py)."""

    base: TwinParams
    loadcells: LoadCellArray
    dyn: TwinDynamics


def twin_plant(rig: Rig, model: PlatformModel, sensors: SensorsConfig, rig_cable: Mapping[str, Any],
               calibration: dict[str, Any], calibration_file: Path, caller: str, fix: str) -> TwinPlant:
    """The :class:`TwinPlant` of ``sensors`` on ``rig`` (``model`` its platform) from the calibration stage's metrics
    (its file named in errors); ``rig_cable`` the rig config's cable (E, d). A rig without one load cell per cable
    in the seed's upper/lower groups: ConfigError starting with ``caller`` (the caller's key and what needs the
    twin, e.g. ``plant.kind: twin``), ending with ``fix``."""
    sensors.check_rig(rig, caller, fix)
    s = sensors.as_dict()
    loadcells = calibrated_loadcells(calibration, calibration_file, s["loadcell"])
    base = twin_params(s, rig_cable)
    return TwinPlant(base, loadcells, TwinDynamics(rig, model, base.sim_dt, int(round(base.tick / base.sim_dt))))


@dataclass(frozen=True)
class TwinSetup:
    """The rig and its model, load cells, the trajectory, home (6,), the reference at scale 1 and at the configured
    scale ((N, 18) = [q, q̇, q̈], absolute), the configured twin ``base`` with its compiled tick and elastic FK."""

    rig: Rig
    model: PlatformModel
    loadcells: LoadCellArray
    traj: Trajectory
    home: np.ndarray
    ref1: np.ndarray
    ref: np.ndarray
    base: TwinParams
    dyn: TwinDynamics
    fk: ElasticFk


def twin_setup(rig: Rig, sensors: SensorsConfig, rig_cable: Mapping[str, Any], calibration: dict[str, Any],
               calibration_file: Path, trajectory: pd.DataFrame, trajectory_file: Path) -> TwinSetup:
    """Build the :class:`TwinSetup` of ``sensors`` on ``rig`` (the fusion and identify stages) from the calibration
    stage's metrics and the trajectory stage's table (their files named in errors)."""
    model = PlatformModel(rig)
    plant = twin_plant(rig, model, sensors, rig_cable, calibration, calibration_file,
                       f"rig: the fusion experiment (sensors={sensors.name})", "run fusion on a cube-family rig "
                       "(rig=d0 ...)")
    try:
        traj = Trajectory.from_frame(trajectory)
    except (KeyError, ValueError) as exc:
        raise DataError(f"{trajectory_file}: {exc}") from None
    home = np.r_[rig.home, rig.home_rpy]
    ref1 = np.hstack([traj.pose + home, traj.vel, traj.acc])
    scale = sensors.motion_scale
    ref = scaled_reference(ref1, home, float(scale.translation), float(scale.rotation))
    if not np.all(np.isfinite(ref)):
        raise DataError(f"{trajectory_file}: non-finite samples")
    base = plant.base
    k = stiffness(cable_lengths(rig, ref[:, :3], rotation_rpy(ref[:, 3:6])), base.cable.youngs_modulus,
                  base.cable.diameter, base.cable.series_compliance)
    if not np.all(np.isfinite(k)) or np.any(k <= 0):
        raise ConfigError(f"sensors.cable.series_compliance_m_per_n: gives a non-positive cable stiffness {k}; "
                          "check rig.cable.youngs_modulus_pa and rig.cable.diameter")
    return TwinSetup(rig, model, plant.loadcells, traj, home, ref1, ref, base, plant.dyn, ElasticFk(rig, slack=True))
