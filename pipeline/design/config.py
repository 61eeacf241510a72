"""The ``design`` group's typed config: the design search of issue 17 (pipeline/design/): ranges, patterns,
objectives, budget, storage. Values in conf/design/*.yaml; the checks against the base rig (ranges inside the
frame, pulley travel along a member) are :func:`pipeline.design.study.check`, which has the rig."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

from omegaconf import MISSING

from pipeline.errors import finite, in_range, non_negative, positive, require

GROUP = "design"

PATTERNS = ("cross", "straight", "tiers", "per_cable")
OBJECTIVES = ("worst_case_pct", "reference_infeasible_pct", "wrench_worst_case_pct", "lead_over_seven_pp")
REQUIRED = OBJECTIVES[:2]


@dataclass
class Ranges:
    width_m: list[float] = MISSING             # [low, high] platform width w
    height_m: list[float] = MISSING            # [low, high] platform height h
    attach_offset_frac: list[float] = MISSING  # [low, high] c / (w/2)

    def pair(self, key: str) -> tuple[float, float]:
        """The range ``key`` as (low, high)."""
        low, high = getattr(self, key)
        return float(low), float(high)


@dataclass
class Reference:
    rotation_scale: float = MISSING   # factor on the trajectory's roll, pitch and yaw
    tension_min: float = MISSING      # N: the margin-tightened limits of the reference check
    tension_max: float = MISSING
    stride: int = MISSING             # search: every stride-th sample of the reference
    final_stride: int = MISSING       # finalists and the paper's designs


@dataclass
class Constraints:
    worst_case_pct_min: float = MISSING
    reference_infeasible_pct_max: float = MISSING


@dataclass
class DesignConfig:
    """The search space, the budget, the reference check, the constraints and the finalists' re-evaluation."""

    seed: int = MISSING
    n_trials: int = MISSING
    startup_trials: int = MISSING
    workers: int = MISSING
    storage: str = MISSING
    grid_step_m: float = MISSING
    final_grid_step_m: float = MISSING
    finalists_max: int = MISSING
    pulley_travel_m: float = MISSING
    patterns: list[str] = MISSING
    objectives: list[str] = MISSING
    ranges: Ranges = field(default_factory=Ranges)
    reference: Reference = field(default_factory=Reference)
    constraints: Constraints = field(default_factory=Constraints)
    held_out_orientations: int = MISSING  # finalists also scored on this many seeded orientations in Table 4.1's ranges
    deck_thickness_m: float = MISSING     # candidates' deck plate (mass_model parts), the base rig's deck material
    mass_model: str = MISSING   # candidates' platform: parts (the base rig's rig.platform parts) | fixed (cuboid)

    def __post_init__(self) -> None:
        _check(asdict(self))



def _integer(cfg: dict, key: str, lo: int, fix: str) -> None:
    value = cfg[key]
    require(isinstance(value, int) and not isinstance(value, bool) and value >= lo, f"design.{key}",
            f"must be an integer >= {lo}, got {value!r}; {fix}")


def _range(cfg: dict, key: str, positive_low: bool, hi: float | None = None) -> None:
    """``design.ranges.<key>`` = [low, high]: numbers, low < high, low > 0 (or >= 0), high <= hi."""
    value = cfg["ranges"][key]
    ok = isinstance(value, list) and len(value) == 2 and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    require(ok, f"design.ranges.{key}", f"must be [low, high], got {value!r}")
    finite(cfg["ranges"], "design.ranges", f"{key}.0", f"{key}.1")
    a, b = value
    require(a < b, f"design.ranges.{key}", f"[{a}, {b}] is empty or inverted; give [low, high] with low < high")
    require(a > 0 if positive_low else a >= 0, f"design.ranges.{key}",
            f"low end must be {'>' if positive_low else '>='} 0, got {a}")
    require(hi is None or b <= hi, f"design.ranges.{key}", f"high end must be <= {hi}, got {b}")


def _names(cfg: dict, key: str, known: tuple[str, ...]) -> None:
    value = cfg[key]
    ok = isinstance(value, list) and len(value) > 0 and all(v in known for v in value) and \
        len(set(value)) == len(value)
    require(ok, f"design.{key}", f"must be a non-empty list of distinct names from {', '.join(known)}; got {value!r}")


def _check(cfg: dict) -> None:
    """Meaning of the design subtree (values: conf/design/default.yaml)."""
    _integer(cfg, "seed", 0, "seed the sampler with a non-negative integer")
    _integer(cfg, "n_trials", 1, "the search needs a budget of at least one trial")
    _integer(cfg, "startup_trials", 0, "random trials before TPE models the front")
    _integer(cfg, "workers", 1, "trials evaluated in parallel (processes)")
    _integer(cfg, "finalists_max", 1, "at least one finalist is re-evaluated")
    require(isinstance(cfg["storage"], str) and cfg["storage"] != "", "design.storage",
            "must name the Optuna journal file, e.g. data/design/optuna.journal")
    positive(cfg, GROUP, "grid_step_m", "final_grid_step_m")
    non_negative(cfg, GROUP, "pulley_travel_m")
    _names(cfg, "patterns", PATTERNS)
    _names(cfg, "objectives", OBJECTIVES)
    require(list(cfg["objectives"][:2]) == list(REQUIRED), "design.objectives",
            f"must start with {', '.join(REQUIRED)} (the issue's targets), optionally followed by "
            f"{' and/or '.join(OBJECTIVES[2:])}; "
            f"got {list(cfg['objectives'])}")
    _integer(cfg, "held_out_orientations", 1, "e.g. 16")
    positive(cfg, "design", "deck_thickness_m")
    require(cfg["mass_model"] in ("parts", "fixed"), "design.mass_model",
            f"must be parts or fixed; got {cfg['mass_model']!r}")
    _range(cfg, "width_m", True)
    _range(cfg, "height_m", True)
    _range(cfg, "attach_offset_frac", False, 1.0)
    positive(cfg, GROUP, "reference.rotation_scale", "reference.tension_max")
    non_negative(cfg, GROUP, "reference.tension_min")
    ref = cfg["reference"]
    require(ref["tension_min"] < ref["tension_max"], "design.reference.tension_min",
            f"must be below design.reference.tension_max ({ref['tension_max']}); got {ref['tension_min']}")
    for key in ("stride", "final_stride"):
        value = cfg["reference"][key]
        require(isinstance(value, int) and not isinstance(value, bool) and value >= 1, f"design.reference.{key}",
                f"must be an integer >= 1, got {value!r}")
    in_range(cfg, GROUP, "constraints.worst_case_pct_min", 0.0, 100.0)
    in_range(cfg, GROUP, "constraints.reference_infeasible_pct_max", 0.0, 100.0)


Schema = DesignConfig
