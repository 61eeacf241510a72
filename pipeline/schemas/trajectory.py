"""Trajectory group: the periodic motion of Table 4.1 or the spectral ship-motion model (seed Ch. 4.1).

The dataclasses give the types only (every value is ``???``): the values, Table 4.1 and the physically
defaulted FFG-7 / sea state 6 model, and the meaning of every key are in conf/trajectory/*.yaml. The checks live with the physics (:func:`pipeline.motion.check`), so
that a plain dict handed to :func:`pipeline.motion.from_params` is validated the same way.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

from omegaconf import MISSING, DictConfig, OmegaConf

from pipeline.motion.check import check

GROUP = "trajectory"


@dataclass
class TranslationDof:
    range_m: list[float] = MISSING
    period_s: float = MISSING
    phase_deg: float = MISSING


@dataclass
class RotationDof:
    range_deg: list[float] = MISSING
    period_s: float = MISSING
    phase_deg: float = MISSING


@dataclass
class Periodic:
    surge: TranslationDof = field(default_factory=TranslationDof)
    sway: TranslationDof = field(default_factory=TranslationDof)
    heave: TranslationDof = field(default_factory=TranslationDof)
    roll: RotationDof = field(default_factory=RotationDof)
    pitch: RotationDof = field(default_factory=RotationDof)
    yaw: RotationDof = field(default_factory=RotationDof)


@dataclass
class Vessel:
    length_m: float = MISSING
    beam_m: float = MISSING
    draft_m: float = MISSING
    speed_mps: float = MISSING


@dataclass
class Sea:
    spectrum: str = MISSING
    hs_m: float = MISSING
    modal_period_s: float = MISSING
    gamma: float = MISSING
    heading_deg: float = MISSING
    spreading_s: Optional[float] = MISSING


@dataclass
class Mode:
    natural_period_s: Optional[float] = MISSING
    damping: float = MISSING


@dataclass
class Rao:
    surge: Mode = field(default_factory=Mode)
    sway: Mode = field(default_factory=Mode)
    heave: Mode = field(default_factory=Mode)
    roll: Mode = field(default_factory=Mode)
    pitch: Mode = field(default_factory=Mode)
    yaw: Mode = field(default_factory=Mode)


@dataclass
class Range:
    surge_m: float = MISSING
    sway_m: float = MISSING
    heave_m: float = MISSING
    roll_deg: float = MISSING
    pitch_deg: float = MISSING
    yaw_deg: float = MISSING


@dataclass
class Ship:
    vessel: Vessel = field(default_factory=Vessel)
    sea: Sea = field(default_factory=Sea)
    rao: Rao = field(default_factory=Rao)
    components: int = MISSING
    jitter: bool = MISSING
    translation_scale: float = MISSING
    rotation_scale: float = MISSING
    target_range: Optional[Range] = MISSING


@dataclass
class Schema:
    name: str = MISSING
    kind: str = MISSING
    seed: int = MISSING
    duration_s: float = MISSING
    rest_s: float = MISSING
    dt_s: float = MISSING
    ramp_s: float = MISSING
    scale: float = MISSING
    periodic: Optional[Periodic] = MISSING   # null for kind: ship
    ship: Optional[Ship] = MISSING           # null for kind: periodic


def validate(cfg: DictConfig) -> None:
    check(OmegaConf.to_container(cfg, resolve=True), GROUP)  # type: ignore[arg-type]
