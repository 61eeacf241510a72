"""Controller group: which tension controller closes the loop, its rate, QP solver and gains (seed Ch. 2, §4.1)."""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import List

from omegaconf import MISSING, DictConfig, OmegaConf

from pipeline.control.base import KINDS
from pipeline.control.qp import PLUGINS
from pipeline.control.yardstick import TRAJECTORIES
from pipeline.errors import non_negative, positive, require

GROUP = "controller"


@dataclass
class Schema:
    """Types only: every value is in conf/controller/<option>.yaml. An option sets the keys of its kind
    (``COMMON`` + ``USES[kind]``); the keys of the other kinds stay ``???``."""

    name: str = MISSING
    kind: str = MISSING                # es_clf_qp | clf_qp_paper | pd_tension_distribution | mpc
    rate_hz: float = MISSING           # controller rate; must divide the plant rate 1/plant_dt_s
    plant_dt_s: float = MISSING        # fixed RK4 step of the plant
    solver: str = MISSING              # daqp (DAQP's package) or a CasADi conic plugin
    penalty: float = MISSING           # p, weight of δ² (eq. 2.7)
    decay_rate: float = MISSING        # λ of the CLF row of eq. (2.7) (clf_qp_paper)
    q_pos: float = MISSING             # CARE weights (es_clf_qp)
    q_vel: float = MISSING
    r_input: float = MISSING
    epsilon: float = MISSING           # RES-CLF time scale ε (es_clf_qp)
    margin_weight: float = MISSING     # pull toward mid-range tension (es_clf_qp, mpc)
    tracking_weights: List[float] = MISSING
    disturbance_observer: bool = MISSING
    observer_bandwidth_rad_s: float = MISSING
    observer_rotations: bool = MISSING  # also estimate rotational disturbances
    observer_mass: bool = MISSING      # also estimate the platform mass (a landed payload)
    kp: float = MISSING                # PD gains (pd_tension_distribution)
    kd: float = MISSING
    horizon_s: float = MISSING         # mpc: prediction horizon, a multiple of the period
    node_dt_s: float = MISSING         # mpc: plan node spacing (linear between nodes), a multiple of the period
    tension_rate_max: float = MISSING  # mpc: N/s per cable
    rate_weight: float = MISSING       # mpc: weight of the normalised tension rate
    velocity_weight: float = MISSING   # mpc: weight (s²) of the velocity error
    terminal_weight: float = MISSING   # mpc: scale of the DARE cost-to-go on the last predicted state
    prestabilise_weight: float = MISSING  # mpc: input weight of the pre-stabilising LQR gain of the prediction
    drop_late_solves: bool = MISSING   # mpc: a solve longer than the period is discarded like a failed one
    yardstick_file: str = MISSING      # mpc: cost scales s_j, Table 4.2's RMSEs (as the bound's)
    yardstick_trajectory: str = MISSING  # mpc: which Table 4.2 rows (periodic | perry_ss6_paper)


COMMON = ("name", "kind", "rate_hz", "plant_dt_s", "solver")
_OBSERVER = ("disturbance_observer", "observer_bandwidth_rad_s", "observer_rotations", "observer_mass")
USES: dict[str, tuple[str, ...]] = {
    "es_clf_qp": ("penalty", "q_pos", "q_vel", "r_input", "epsilon", "margin_weight", "tracking_weights", *_OBSERVER),
    "clf_qp_paper": ("penalty", "decay_rate"),
    "pd_tension_distribution": ("kp", "kd"),
    "mpc": ("margin_weight", *_OBSERVER, "horizon_s", "node_dt_s", "tension_rate_max", "rate_weight",
            "velocity_weight", "terminal_weight", "prestabilise_weight", "drop_late_solves", "yardstick_file",
            "yardstick_trajectory"),
}
"""The keys each kind reads besides ``COMMON``."""


def unused(cfg: DictConfig) -> set[str]:
    """The keys the option's kind does not read: they may stay ``???``."""
    return {f.name for f in fields(Schema)} - set(COMMON) - set(USES.get(cfg.get("kind"), ()))


def validate(cfg: DictConfig) -> None:
    """Known kind and solver, positive rates / gains / weights, a controller rate dividing the plant rate."""
    require(cfg.kind in KINDS, "controller.kind", f"must be one of {', '.join(KINDS)}; got {cfg.kind!r}")
    require(cfg.solver in PLUGINS, "controller.solver",
            f"must be one of {', '.join(PLUGINS)} (DAQP's package, then CasADi conic plugins); got {cfg.solver!r}")
    uses = set(USES[cfg.kind])
    for key in sorted(unused(cfg)):
        require(OmegaConf.is_missing(cfg, key), f"controller.{key}",
                f"is not read by kind {cfg.kind} (it reads {', '.join(USES[cfg.kind])}); remove it, or choose the "
                "controller option whose kind reads it")
    positive(cfg, GROUP, "rate_hz", "plant_dt_s")
    positive(cfg, GROUP, *[k for k in ("penalty", "decay_rate", "q_pos", "q_vel", "r_input", "epsilon",
                                       "observer_bandwidth_rad_s", "kp", "kd") if k in uses])
    if "margin_weight" in uses:
        non_negative(cfg, GROUP, "margin_weight")
    if "tracking_weights" in uses:
        weights = list(cfg.tracking_weights)
        require(len(weights) == 6 and all(isinstance(w, (int, float)) and w > 0 for w in weights),
                "controller.tracking_weights", f"must be 6 positive numbers (surge..yaw); got {weights}")
    if cfg.kind == "mpc":
        positive(cfg, GROUP, "horizon_s", "node_dt_s", "tension_rate_max", "margin_weight", "rate_weight",
                 "prestabilise_weight")
        non_negative(cfg, GROUP, "velocity_weight", "terminal_weight")
        period = 1.0 / cfg.rate_hz
        for key in ("node_dt_s", "horizon_s"):
            r = cfg[key] / period
            require(round(r) >= 1 and abs(r - round(r)) < 1e-6, f"controller.{key}",
                    f"must be a multiple of the control period 1/controller.rate_hz = {period:g} s; got {cfg[key]}")
        require(cfg.horizon_s >= 2 * period, "controller.horizon_s", f"must span at least two periods ({2 * period:g} s)")
        require(isinstance(cfg.drop_late_solves, bool), "controller.drop_late_solves", "must be true or false")
        require(cfg.yardstick_trajectory in TRAJECTORIES, "controller.yardstick_trajectory",
                f"must be one of {', '.join(TRAJECTORIES)} (the Table 4.2 rows); got {cfg.yardstick_trajectory!r}")
    ratio = 1.0 / (cfg.rate_hz * cfg.plant_dt_s)
    require(round(ratio) >= 1 and abs(ratio - round(ratio)) < 1e-9, "controller.rate_hz",
            f"must divide the plant rate 1/controller.plant_dt_s = {1.0 / cfg.plant_dt_s:g} Hz; got {cfg.rate_hz} "
            "(e.g. 10, 100 or 1000 Hz with a 1 ms plant step)")
