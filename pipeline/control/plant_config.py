"""The ``plant`` group's typed config: which plants the control stage evaluates its controllers on (issue 27).

``ideal``: the rigid-body loop of pipeline/control/simulate.py (true state, exact tensions every period). ``twin``:
also the identified hardware twin of the ``sensors`` group (pipeline/sensing/hardware.py run_plant: PID on the
low-passed load cell, motors, cables, latency), the controller fed what the rig measures (pipeline/control/twin_loop.py)
at each interface rate of ``update_hz``. Every controller of ``compare`` runs on every plant; the
``controller`` group's option is the run's own (its figures, tables and top-level metrics), on the ideal plant.
Values in conf/plant/*.yaml.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Dict, List  # noqa: UP035 (tests/reliability/drawing.py keys on the typing names)

from omegaconf import MISSING, DictConfig, OmegaConf

from pipeline.control.config import TRAJECTORIES, Controller
from pipeline.errors import ConfigError, positive, require

if TYPE_CHECKING:
    from pipeline.rig import Rig
    from pipeline.sensing.config import Schema as SensorsConfig

GROUP = "plant"
TYPES_ITS_CHILDREN = True
"""``compare`` holds a dict of controller configs: pipeline.engine.config.typed hands them over untyped and
_controller types them, so that an error names plant.compare.<name>.<key> (NESTED, one field of another group, does
not cover a dict of them)."""
PLANTS = ("ideal", "twin")

TWIN_NEEDS = ("plant.kind: twin", "use plant=ideal or a cube-family rig (rig=d0 ...)")
"""The key that asks for the twin and the fix, for the twin's check that the rig has the seed's load cells."""
STATE_SOURCES = ("encoder", "truth")
"""encoder: the elastic FK pose of the encoder counts (pipeline/sensing/fk_estimate.py), velocity by differences;
truth: the twin's true state (the most any state estimate could give)."""


def _controller(name: str, node: Any) -> Controller:
    """A compared controller as its kind's typed config; its errors name plant.compare.<name>.<key>."""
    from pipeline.engine.config import typed

    if isinstance(node, Controller):
        return node
    require(isinstance(node, (dict, DictConfig)), f"plant.compare.{name}",
            f"must be a controller config (compose one with /controller@compare.{name}: <option>); got {node!r}")
    try:
        return typed("controller", node if isinstance(node, DictConfig) else OmegaConf.create(node))
    except ConfigError as exc:
        raise ConfigError(str(exc).replace("controller.", f"plant.compare.{name}.", 1)) from None


@dataclass
class PlantConfig:
    """Plants, interface rates and state source of the control stage's comparison."""

    name: str = MISSING                   # the option's name
    kind: str = MISSING                   # ideal | twin: the plants every controller of `controllers` runs on
    compare: Dict[str, Any] = MISSING  # noqa: UP006      name -> controller config (config.KINDS), compared
                                          #   side by side; the option's defaults: /controller@compare.<name>: <option>
    update_hz: List[float] = MISSING      # noqa: UP006 twin: interface rates (Hz); must divide sensors.loop_hz
    state_source: str = MISSING           # twin: what the controller sees, encoder | truth
    preview: bool = MISSING               # twin: also run each controller given the reference advanced by the
                                          #   identified actuator delay + lag (the fair preview baseline)
    step_amplitude_n: float = MISSING     # twin: the desired-tension step of the actuator identification (N)
    step_duration_s: float = MISSING      # twin: how long each step response is recorded (s)
    yardstick_file: str = MISSING         # paper table with Table 4.2's RMSEs: S = Σ (RMSE_j / s_j)² of each case
    yardstick_trajectory: str = MISSING   # which of its Table 4.2 rows: periodic | perry_ss6_paper

    def __post_init__(self) -> None:
        require(self.kind in PLANTS, "plant.kind", f"must be one of {', '.join(PLANTS)}; got {self.kind!r}")
        require(len(self.compare) >= 1, "plant.compare", "must hold at least one controller (its defaults list: "
                "- /controller@compare.<name>: <option>)")
        self.compare = {name: _controller(name, c) for name, c in self.compare.items()}
        require(self.state_source in STATE_SOURCES, "plant.state_source",
                f"must be one of {', '.join(STATE_SOURCES)}; got {self.state_source!r}")
        rates = list(self.update_hz)
        require(all(isinstance(r, (int, float)) and r > 0 for r in rates), "plant.update_hz",
                f"must be positive rates (Hz); got {rates}")
        require(self.kind == "ideal" or len(rates) >= 1, "plant.update_hz", "plant=twin needs at least one rate")
        positive(vars(self), GROUP, "step_amplitude_n", "step_duration_s")
        require(self.yardstick_trajectory in TRAJECTORIES, "plant.yardstick_trajectory",
                f"must be one of {', '.join(TRAJECTORIES)} (the Table 4.2 rows); got {self.yardstick_trajectory!r}")

    def check_twin(self, sensors: SensorsConfig, rig: Rig) -> None:
        """plant=twin across groups (before any stage): every interface rate divides the twin's loop rate
        (sensors.loop_hz), and the rig has the seed's load cells (:meth:`SensorsConfig.check_rig`)."""
        loop_hz = sensors.loop_hz
        sensors.check_rig(rig, *TWIN_NEEDS)
        for r in self.update_hz:
            n = loop_hz / r
            require(round(n) >= 1 and abs(n - round(n)) < 1e-9, "plant.update_hz",
                    f"{r:g} Hz does not divide the twin's loop rate sensors.loop_hz = {loop_hz:g} Hz (e.g. 1, 10, "
                    f"{loop_hz:g})")


Schema = PlantConfig
