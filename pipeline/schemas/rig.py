"""Rig group: the 8-cable CDPR design (frame, platform, cable, tension limits), seed Ch. 1 and §3.2."""
from __future__ import annotations

from dataclasses import dataclass, field

from omegaconf import DictConfig

from pipeline.errors import non_negative, positive, require

GROUP = "rig"

MIN_CLEARANCE = 0.1
"""The platform's largest extent (its diagonal) must leave at least this fraction of the frame edge free."""


@dataclass
class Frame:
    size: float = 0.45


@dataclass
class Platform:
    width: float = 0.10
    height: float = 0.025
    attach_offset: float = 0.025
    mass: float = 0.858


@dataclass
class Cable:
    diameter: float = 0.001
    youngs_modulus_pa: float = 76e9


@dataclass
class Tension:
    min: float = 2.0
    max: float = 30.0


@dataclass
class Schema:
    name: str = "d0"
    frame: Frame = field(default_factory=Frame)
    platform: Platform = field(default_factory=Platform)
    cable: Cable = field(default_factory=Cable)
    tension: Tension = field(default_factory=Tension)


def validate(cfg: DictConfig) -> None:
    """Meaning of the rig subtree: positive sizes, ordered tension limits, a platform that fits the frame."""
    require(bool(cfg.name), "rig.name", "must name the design, e.g. d0")
    positive(cfg, GROUP, "frame.size", "platform.width", "platform.height", "platform.mass",
             "cable.diameter", "cable.youngs_modulus_pa", "tension.max")
    non_negative(cfg, GROUP, "tension.min", "platform.attach_offset")
    t_min, t_max = cfg.tension.min, cfg.tension.max
    require(t_min < t_max, "rig.tension.min",
            f"must be below rig.tension.max ({t_max}); got {t_min} — lower tension.min or raise tension.max")
    size, width, height = cfg.frame.size, cfg.platform.width, cfg.platform.height
    require(width < size, "rig.platform.width",
            f"must be smaller than rig.frame.size ({size}); got {width} — the platform must fit the frame")
    require(height < size, "rig.platform.height",
            f"must be smaller than rig.frame.size ({size}); got {height} — the platform must fit the frame")
    diagonal = (2.0 * width**2 + height**2) ** 0.5
    require(diagonal <= (1.0 - MIN_CLEARANCE) * size, "rig.platform.width",
            f"platform diagonal {diagonal:.4g} m leaves less than {MIN_CLEARANCE:.0%} of rig.frame.size ({size}) "
            "free; use a smaller platform or a larger frame")
    require(cfg.platform.attach_offset <= width / 2.0, "rig.platform.attach_offset",
            f"must be in [0, rig.platform.width/2 = {width / 2.0}]; got {cfg.platform.attach_offset} — the "
            "attachment must lie on the platform edge")
    require(cfg.cable.diameter < width, "rig.cable.diameter",
            f"must be smaller than rig.platform.width ({width}); got {cfg.cable.diameter}")
