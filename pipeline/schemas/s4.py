"""S4 group: Model S4 pipe robot (seed Ch. 6) — Table 6.4 statics, Table 6.2 spring, SEA rigs, motors."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

from omegaconf import DictConfig, OmegaConf

from pipeline.errors import ConfigError, finite, in_range, non_negative, positive, require
from pipeline.s4.geometry import arm_angle_for_pipe, params_from_dict

GROUP = "s4"


@dataclass
class Geometry:
    drive_wheel_radius_m: float = 0.050
    control_wheel_radius_m: float = 0.035
    arm_length_m: float = 0.09218
    body_length_m: float = 0.1355
    sea_offset_x_m: float = 0.02292
    sea_offset_z_m: float = 0.01609
    arm_angle_deg: Optional[float] = 0.63
    control_wheel_angle_deg: float = 75.0
    d1_m: float = 0.01387
    d2_m: float = 0.05393
    d3_m: float = 0.01532
    d4_m: float = 0.00296


@dataclass
class Pipe:
    diameter_m: float = 0.1016
    contact_tolerance_m: float = 0.002


@dataclass
class Sweep:
    theta_max_deg: float = 90.0
    phi_max_deg: float = 180.0
    step_deg: float = 1.0
    mcap_step_deg: float = 2.0


@dataclass
class Spring:
    youngs_modulus_pa: float = 2.0684e11
    wire_diameter_m: float = 0.0029
    mean_diameter_m: float = 0.0219
    coils: float = 5.25
    leg_length_m: float = 0.1016
    paper_rate_Nm_per_rad: float = 1.2005


@dataclass
class SeaRig:
    arm_length_m: float = 0.09218
    initial_arm_angle_deg: float = 0.0
    paper_rmse_Nm: float = 0.0797


@dataclass
class ForceSensor:
    a: float = 1.0675e5
    b: float = -0.6662e5
    rmse_kg: float = 2.064e-4


@dataclass
class Sea:
    rate: str = "paper"
    stall_torque_Nm: float = 1.7037
    deflection_max_deg: float = 35.0
    fit_range_deg: float = 30.0
    type_a: SeaRig = field(default_factory=SeaRig)
    type_b: SeaRig = field(default_factory=lambda: SeaRig(paper_rmse_Nm=0.0897))
    force_sensor: ForceSensor = field(default_factory=ForceSensor)


@dataclass
class Motors:
    drive_rated_mNm: float = 980.67
    control_rated_mNm: float = 196.13
    servo_max_mNm: float = 3922.66
    spring_max_mNm: float = 3163.58


@dataclass
class Distribution:
    arm_frac: float = 0.03
    drive_frac: float = 0.15
    control_frac: float = 0.08
    body_width_m: float = 0.05
    body_height_m: float = 0.04


@dataclass
class Schema:
    mass: float = 0.95
    paper_mass: float = 0.90
    gravity: float = 9.81
    geometry: Geometry = field(default_factory=Geometry)
    pipe: Pipe = field(default_factory=Pipe)
    sweep: Sweep = field(default_factory=Sweep)
    spring: Spring = field(default_factory=Spring)
    sea: Sea = field(default_factory=Sea)
    motors: Motors = field(default_factory=Motors)
    distribution: Distribution = field(default_factory=Distribution)


_LENGTHS = ("drive_wheel_radius_m", "control_wheel_radius_m", "arm_length_m", "body_length_m",
            "sea_offset_x_m", "sea_offset_z_m", "d1_m", "d2_m", "d3_m", "d4_m")


def _open_closed(cfg: DictConfig, key: str, lo: float, hi: float) -> None:
    """``s4.key`` must be a finite number in (lo, hi]."""
    finite(cfg, GROUP, key)
    value = OmegaConf.select(cfg, key)
    require(lo < value <= hi, f"{GROUP}.{key}", f"must be in ({lo}, {hi}], got {value!r}")


def _reach(cfg: DictConfig) -> None:
    """The arm must reach the wall of the pipe; with a fixed α the wheels must touch it within tolerance."""
    s4 = OmegaConf.to_container(cfg, resolve=True)
    diameter = cfg.pipe.diameter_m
    p = params_from_dict({**s4, "geometry": {**s4["geometry"], "arm_angle_deg": 0.0}})
    try:
        alpha = arm_angle_for_pipe(p, diameter)
    except ValueError as exc:
        raise ConfigError(f"s4.pipe.diameter_m: {exc}; use a pipe the arms can span or change the "
                          "s4.geometry arm and wheel sizes") from None
    require(p.c4 > p.c5, "s4.geometry.arm_length_m",
            f"the driving contact ({p.c4 * 1e3:.1f} mm from the centre) must lie outside the control contact "
            f"({p.c5 * 1e3:.1f} mm); lengthen the arm or the SEA offset")
    if cfg.geometry.arm_angle_deg is None:
        return
    gap = diameter - params_from_dict(s4).span
    require(abs(gap) <= cfg.pipe.contact_tolerance_m, "s4.geometry.arm_angle_deg",
            f"at {cfg.geometry.arm_angle_deg}° the wheels are {abs(gap) * 1e3:.2f} mm "
            f"{'off' if gap > 0 else 'into'} the wall of a {diameter * 1e3:.1f} mm pipe "
            f"(s4.pipe.contact_tolerance_m = {cfg.pipe.contact_tolerance_m}); use about "
            f"{math.degrees(alpha):.2f}° or null to derive it from the pipe")


def validate(cfg: DictConfig) -> None:
    """Positive sizes and masses, angles in range, mass fractions that leave a body, an arm that reaches."""
    positive(cfg, GROUP, "mass", "paper_mass", "gravity", *(f"geometry.{k}" for k in _LENGTHS),
             "pipe.diameter_m", "sweep.step_deg", "sweep.mcap_step_deg",
             "spring.youngs_modulus_pa", "spring.wire_diameter_m", "spring.mean_diameter_m", "spring.coils",
             "spring.leg_length_m", "spring.paper_rate_Nm_per_rad", "sea.stall_torque_Nm",
             "sea.type_a.arm_length_m", "sea.type_b.arm_length_m", "sea.force_sensor.rmse_kg",
             "motors.drive_rated_mNm", "motors.control_rated_mNm", "motors.servo_max_mNm", "motors.spring_max_mNm",
             "distribution.body_width_m", "distribution.body_height_m")
    non_negative(cfg, GROUP, "pipe.contact_tolerance_m", "sea.type_a.paper_rmse_Nm", "sea.type_b.paper_rmse_Nm",
                 "distribution.arm_frac", "distribution.drive_frac", "distribution.control_frac")
    _open_closed(cfg, "geometry.control_wheel_angle_deg", 0.0, 90.0)
    if cfg.geometry.arm_angle_deg is not None:
        in_range(cfg, GROUP, "geometry.arm_angle_deg", -89.0, 89.0)
    _open_closed(cfg, "sweep.theta_max_deg", 0.0, 90.0)
    _open_closed(cfg, "sweep.phi_max_deg", 0.0, 180.0)
    _open_closed(cfg, "sea.deflection_max_deg", 0.0, 180.0)
    _open_closed(cfg, "sea.fit_range_deg", 0.0, cfg.sea.deflection_max_deg)
    for rig in ("type_a", "type_b"):
        in_range(cfg, GROUP, f"sea.{rig}.initial_arm_angle_deg", -89.0, 89.0)
    require(cfg.sea.rate in ("paper", "formula"), "s4.sea.rate",
            f"must be 'paper' (spring.paper_rate_Nm_per_rad) or 'formula' ((6.2)), got {cfg.sea.rate!r}")
    finite(cfg, GROUP, "sea.force_sensor.a", "sea.force_sensor.b")
    require(cfg.sea.force_sensor.a != 0, "s4.sea.force_sensor.a", "must be non-zero (the load cell's slope)")
    frac = cfg.distribution.arm_frac + cfg.distribution.drive_frac + cfg.distribution.control_frac
    require(2 * frac < 1, "s4.distribution.arm_frac",
            f"2 × (arm_frac + drive_frac + control_frac) = {2 * frac:.3f} leaves no mass for the body; keep it < 1")
    _reach(cfg)
