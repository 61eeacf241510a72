"""Bound group: the least tracking error any controller can reach on the reference (pipeline/control/bound.py)."""
from __future__ import annotations

from dataclasses import dataclass, field

from omegaconf import DictConfig

from pipeline.errors import non_negative, positive

GROUP = "bound"


@dataclass
class Yardstick:
    """RMSE per DOF the bound is measured against (m, deg)."""

    surge_m: float = 0.0034
    sway_m: float = 0.0034
    heave_m: float = 0.0034
    roll_deg: float = 1.3704
    pitch_deg: float = 1.3650
    yaw_deg: float = 0.3387


@dataclass
class Schema:
    pad_s: float = 0.75              # the window reaches this far beyond the wrench-infeasible spans
    substeps: int = 2                # RK4 steps per control period in the optimisation
    max_iter: int = 3000             # IPOPT iterations
    max_intervals: int = 1000        # window length × controller rate above this: skipped (IPOPT time grows fast)
    minimax_iterations: int = 0      # reweighted solves bracketing the worst DOF's least r_j / s_j (0: off)
    yardstick_rmse: Yardstick = field(default_factory=Yardstick)


def validate(cfg: DictConfig) -> None:
    """Positive yardstick, iteration and size limits; non-negative padding."""
    non_negative(cfg, GROUP, "pad_s", "minimax_iterations")
    positive(cfg, GROUP, "substeps", "max_iter", "max_intervals",
             *(f"yardstick_rmse.{key}" for key in Yardstick.__dataclass_fields__))
