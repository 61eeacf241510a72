"""Calibration group: the load-cell raw-data file and the outlier rule."""
from __future__ import annotations

from dataclasses import dataclass

from omegaconf import DictConfig

from pipeline.errors import positive, require

GROUP = "calibration"


@dataclass
class Schema:
    data: str = "data/loadcell_calibration.csv"
    outlier_z: float = 3.5
    gravity: float = 9.80665


def validate(cfg: DictConfig) -> None:
    require(bool(cfg.data), "calibration.data", "must name the raw-data CSV")
    positive(cfg, GROUP, "outlier_z", "gravity")
