"""Report group: where generated reports go."""
from __future__ import annotations

from dataclasses import dataclass

from omegaconf import DictConfig

from pipeline.errors import require

GROUP = "report"


@dataclass
class Schema:
    dir: str = "reports"   # reports/<run-name>/index.html and report.md; relative to the project root


def validate(cfg: DictConfig) -> None:
    require(bool(cfg.dir), "report.dir", "must name a directory")
