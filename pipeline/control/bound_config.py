"""The ``bound`` group's typed config: the least tracking error any controller can reach on the reference
(pipeline/control/bound.py, stages/bound.py). Values in conf/bound/default.yaml, which says why each."""
from __future__ import annotations

from dataclasses import dataclass

from omegaconf import MISSING

from pipeline.control.config import TRAJECTORIES
from pipeline.engine.fields import setting
from pipeline.errors import in_range, non_negative, positive, require

GROUP = "bound"
MU_STRATEGIES = ("adaptive", "monotone")


@dataclass
class BoundConfig:
    """The trajectory optimisation's window, discretisation, IPOPT options and yardstick."""

    pad_s: float = MISSING                # the window reaches this far beyond the wrench-infeasible spans
    substeps: int = MISSING               # RK4 steps per control period in the optimisation (cost: every plant step)
    jit: bool = MISSING                   # compile the RK4 step and its derivatives to C (needs a C compiler)
    jit_opt_level: int = MISSING          # the C compiler's -O level, 0-3
    max_iter: int = MISSING               # IPOPT iterations per start
    tol: float = MISSING                  # IPOPT's convergence tolerance
    mu_strategy: str = MISSING            # IPOPT's barrier update: adaptive | monotone
    processes: int = setting()            # the starts are solved in this many processes at once (keys nothing)
    max_intervals: int = MISSING          # window length × controller rate above this: skipped (IPOPT time grows fast)
    minimax_iterations: int = MISSING     # reweighted solves bracketing the worst DOF's least r_j / s_j (0: off)
    yardstick_file: str = MISSING         # paper table holding Table 4.2's RMSEs (rows rmse.<dof>)
    yardstick_trajectory: str = MISSING   # which of its Table 4.2 rows: periodic | perry_ss6_paper

    def __post_init__(self) -> None:
        c = vars(self)
        non_negative(c, GROUP, "pad_s", "minimax_iterations")
        positive(c, GROUP, "substeps", "max_iter", "max_intervals", "tol", "processes")
        in_range(c, GROUP, "jit_opt_level", 0, 3)
        require(self.mu_strategy in MU_STRATEGIES, "bound.mu_strategy",
                f"must be one of {', '.join(MU_STRATEGIES)} (IPOPT's barrier updates); got {self.mu_strategy!r}")
        require(self.yardstick_file != "", "bound.yardstick_file",
                "must be a paper table path, e.g. data/paper/control.csv")
        require(self.yardstick_trajectory in TRAJECTORIES, "bound.yardstick_trajectory",
                f"must be one of {', '.join(TRAJECTORIES)} (the Table 4.2 rows); got {self.yardstick_trajectory!r}")

    def ipopt_options(self) -> dict:
        """IPOPT's options."""
        return {"max_iter": int(self.max_iter), "tol": float(self.tol), "mu_strategy": str(self.mu_strategy)}

    def jit_flags(self) -> list[str] | None:
        """The C compiler's flags, or None for CasADi's virtual machine."""
        return [f"-O{self.jit_opt_level}"] if self.jit else None


Schema = BoundConfig
