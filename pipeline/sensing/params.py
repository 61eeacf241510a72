"""The twin's parameters from the ``sensors`` config (a plain dict) and the rig's cable: the one place they are built.

Every value comes from the config (conf/sensors/*.yaml); the dataclasses of twin.py hold no defaults. The config's
own sub-dataclasses (pipeline.sensing.config ``Pid``, ``Fusion``, ``Dropouts``) are built by keyword from it;
the motor converts the datasheet's units (rpm → rad/s).
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pipeline.sensing.config import Dropouts, Fusion, Pid
from pipeline.sensing.motor import RPM, GearMotor
from pipeline.sensing.twin import CableModel, TwinParams


def gear_motor(m: Mapping[str, Any]) -> GearMotor:
    """``sensors.motor`` (datasheet units: N·m, rpm, A, V, counts, kg·m², m, V) → GearMotor (SI)."""
    return GearMotor(stall_torque=m["stall_torque_nm"], no_load_speed=m["no_load_speed_rpm"] * RPM,
                     stall_current=m["stall_current_a"], supply_voltage=m["supply_voltage_v"],
                     gear_ratio=m["gear_ratio"], encoder_cpr=m["encoder_cpr"], rotor_inertia=m["rotor_inertia_kgm2"],
                     roller_radius=m["roller_radius_m"], deadband_v=m["deadband_v"],
                     supply_resistance=m["supply_resistance_ohm"])


def cable_model(sensors_cable: Mapping[str, Any], rig_cable: Mapping[str, Any]) -> CableModel:
    """E and d from ``rig.cable``, series compliance and damping from ``sensors.cable``."""
    return CableModel(youngs_modulus=rig_cable["youngs_modulus_pa"], diameter=rig_cable["diameter"],
                      series_compliance=sensors_cable["series_compliance_m_per_n"],
                      damping=sensors_cable["damping_n_s_per_m"], friction_n=sensors_cable["friction_n"],
                      friction_coef=sensors_cable["friction_coef"],
                      friction_speed=sensors_cable["friction_speed_m_per_s"])


def twin_params(s: Mapping[str, Any], rig_cable: Mapping[str, Any]) -> TwinParams:
    """The configured run of the twin (``sensors`` as a plain dict, ``rig.cable`` for the cable's E and d)."""
    c, lc = s["cable"], s["loadcell"]
    return TwinParams(
        motor=gear_motor(s["motor"]), cable=cable_model(c, rig_cable), pid=Pid(**s["pid"]),
        fusion=Fusion(**s["fusion"]), dropouts=Dropouts(**s["dropouts"]),
        sim_dt=s["sim_dt_s"], loop_hz=s["loop_hz"], sensor_hz=lc["rate_hz"], update_hz=s["update_hz"],
        latency_s=lc["latency_s"], lowpass_hz=lc["lowpass_hz"], homing_error_m=c["homing_error_m"],
        stiffness_error=c["stiffness_error"], feedback=s["feedback"], feedforward=s["feedforward"])
