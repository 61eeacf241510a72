"""The ``controller`` group's typed configs, one dataclass per kind (seed Ch. 2, §4.1).

An option file ``conf/controller/<option>.yaml`` picks its kind's dataclass in its defaults list
(``- mpc_schema``); its values are all in the YAML, the dataclass holds the type, the one-line meaning and the
check (``__post_init__``, run when the engine turns the composed node into the object). A light module: the
controllers (CasADi) import it, never the other way round.
"""
from __future__ import annotations

from dataclasses import dataclass

from omegaconf import MISSING

from pipeline.errors import non_negative, positive, require

GROUP = "controller"
TAG = "kind"
PLUGINS = ("daqp", "qpoases", "osqp", "proxqp", "qrqp", "highs")
"""QP solvers: DAQP's package, then the conic plugins of CasADi that solve these problems (pipeline/control/qp.py)."""
TRAJECTORIES = ("periodic", "perry_ss6_paper")
"""The references with Table 4.2 rows (the yardstick of the MPC's cost and of the bound)."""


def _multiple(value: float, period: float, key: str) -> None:
    r = value / period
    require(round(r) >= 1 and abs(r - round(r)) < 1e-6, key,
            f"must be a multiple of the control period 1/controller.rate_hz = {period:g} s; got {value}")


@dataclass
class Controller:
    """What every kind has."""

    name: str = MISSING                # the option's name, shown in metrics and the report
    kind: str = MISSING                # the tag: es_clf_qp | clf_qp_paper | pd_tension_distribution | mpc
    rate_hz: float = MISSING           # controller rate; must divide the plant rate 1/plant_dt_s
    plant_dt_s: float = MISSING        # fixed RK4 step of the plant (s)
    solver: str = MISSING              # daqp (DAQP's package) or a CasADi conic plugin

    def __post_init__(self) -> None:
        own = next(k for k, cls in KINDS.items() if cls is type(self))
        require(self.kind == own, "controller.kind",
                f"must be {own} for an option built on {own}_schema; got {self.kind!r} — choose the controller "
                f"option of kind {self.kind!r} instead (controller=<option>)")
        require(self.solver in PLUGINS, "controller.solver",
                f"must be one of {', '.join(PLUGINS)} (DAQP's package, then CasADi conic plugins); got {self.solver!r}")
        positive(vars(self), GROUP, "rate_hz", "plant_dt_s")
        ratio = 1.0 / (self.rate_hz * self.plant_dt_s)
        require(round(ratio) >= 1 and abs(ratio - round(ratio)) < 1e-9, "controller.rate_hz",
                f"must divide the plant rate 1/controller.plant_dt_s = {1.0 / self.plant_dt_s:g} Hz; "
                f"got {self.rate_hz} "
                "(e.g. 10, 100 or 1000 Hz with a 1 ms plant step)")


@dataclass
class Observed(Controller):
    """A kind with the disturbance observer of pipeline/control/observer.py."""

    margin_weight: float = MISSING     # pull of the tensions toward mid-range
    disturbance_observer: bool = MISSING  # estimate and cancel a constant wrench disturbance
    observer_bandwidth_rad_s: float = MISSING  # the observer's bandwidth
    observer_rotations: bool = MISSING  # also estimate rotational disturbances
    observer_mass: bool = MISSING      # also estimate the platform mass (a landed payload)

    def __post_init__(self) -> None:
        super().__post_init__()
        non_negative(vars(self), GROUP, "margin_weight")
        positive(vars(self), GROUP, "observer_bandwidth_rad_s")


@dataclass
class EsClfQp(Observed):
    """Rapidly exponentially stabilising CLF-QP (pipeline/control/es_clf_qp.py)."""

    penalty: float = MISSING           # p, weight of δ² (eq. 2.7)
    q_pos: float = MISSING             # CARE weight on the position error
    q_vel: float = MISSING             # CARE weight on the velocity error
    r_input: float = MISSING           # CARE weight on the virtual input μ
    epsilon: float = MISSING           # RES-CLF time scale ε: gains ×1/ε², decay ×1/ε
    tracking_weights: list[float] = MISSING  # W on μ − μ* per DOF (surge..yaw): which DOF gives way when infeasible

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(vars(self), GROUP, "penalty", "q_pos", "q_vel", "r_input", "epsilon")
        weights = list(self.tracking_weights)
        require(len(weights) == 6 and all(isinstance(w, (int, float)) and w > 0 for w in weights),
                "controller.tracking_weights", f"must be 6 positive numbers (surge..yaw); got {weights}")


@dataclass
class ClfQpPaper(Controller):
    """The seed's CLF-QP, eq. (2.7) as printed (pipeline/control/clf_qp_paper.py)."""

    penalty: float = MISSING           # p, weight of δ² (eq. 2.7)
    decay_rate: float = MISSING        # λ of the CLF row of eq. (2.7)

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(vars(self), GROUP, "penalty", "decay_rate")


@dataclass
class PdTensionDistribution(Controller):
    """Computed-torque PD wrench, then the tension distribution closest to mid-range (pipeline/control/baseline.py)."""

    kp: float = MISSING                # proportional gain (1/s²)
    kd: float = MISSING                # derivative gain (1/s)

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(vars(self), GROUP, "kp", "kd")


@dataclass
class Mpc(Observed):
    """Real-time-iteration MPC (pipeline/control/mpc.py)."""

    horizon_s: float = MISSING         # prediction horizon, a multiple of the period
    node_dt_s: float = MISSING         # plan node spacing (linear between nodes), a multiple of the period
    tension_rate_max: float = MISSING  # N/s per cable
    rate_weight: float = MISSING       # weight of the tension rate normalised by the rate limit
    velocity_weight: float = MISSING   # weight (s²) of the velocity error beside the pose error
    terminal_weight: float = MISSING   # scale of the DARE cost-to-go on the last predicted state
    prestabilise_weight: float = MISSING  # input weight of the pre-stabilising LQR gain of the prediction
    drop_late_solves: bool = MISSING   # a solve longer than the period is discarded like a failed one
    yardstick_file: str = MISSING      # paper table with Table 4.2's RMSEs: the cost scales s_j (as the bound's)
    yardstick_trajectory: str = MISSING  # which of its Table 4.2 rows: periodic | perry_ss6_paper

    def __post_init__(self) -> None:
        super().__post_init__()
        positive(vars(self), GROUP, "horizon_s", "node_dt_s", "tension_rate_max", "margin_weight", "rate_weight",
                 "prestabilise_weight")
        non_negative(vars(self), GROUP, "velocity_weight", "terminal_weight")
        period = 1.0 / self.rate_hz
        _multiple(self.node_dt_s, period, "controller.node_dt_s")
        _multiple(self.horizon_s, period, "controller.horizon_s")
        require(self.horizon_s >= 2 * period, "controller.horizon_s",
                f"must span at least two periods ({2 * period:g} s)")
        require(self.yardstick_trajectory in TRAJECTORIES, "controller.yardstick_trajectory",
                f"must be one of {', '.join(TRAJECTORIES)} (the Table 4.2 rows); got {self.yardstick_trajectory!r}")


KINDS: dict[str, type[Controller]] = {"es_clf_qp": EsClfQp, "clf_qp_paper": ClfQpPaper,
                                      "pd_tension_distribution": PdTensionDistribution, "mpc": Mpc}
"""The tagged union: ``kind`` -> its dataclass (stored in Hydra's ConfigStore as ``controller/<kind>_schema``)."""
