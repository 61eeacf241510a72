"""The ``plant`` group's typed config: which plants the control stage evaluates its controllers on (issue 27).

``ideal``: the rigid-body loop of pipeline/control/simulate.py (true state, exact tensions every period). ``twin``:
also the identified hardware twin of the ``sensors`` group (pipeline/sensing/hardware.py run_plant: PID on the
low-passed load cell, motors, cables, latency), the controller fed what the rig measures (pipeline/control/twin_loop.py)
at each interface rate of ``update_hz``. Every controller of ``compare`` runs on every plant; the
``controller`` group's option is the run's own (its figures, tables and top-level metrics), on the ideal plant.
Values in conf/plant/*.yaml.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Dict, List  # noqa: UP035 (tests/reliability/drawing.py keys on the typing names)

import numpy as np
from omegaconf import MISSING, DictConfig, OmegaConf

from pipeline.control.config import TRAJECTORIES, Controller, Mpc
from pipeline.control.step_plan import FIT_S
from pipeline.errors import ConfigError, non_negative, positive, require

if TYPE_CHECKING:
    from pipeline.control.bound_config import BoundConfig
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
STATE_SOURCES = ("encoder", "mocap", "truth")
"""encoder: the elastic FK pose of the encoder counts (pipeline/sensing/fk_estimate.py), velocity by differences;
mocap: a motion-capture system (``plant.mocap``, pipeline/control/mocap.py): the true pose sampled at its rate, with
its noise, delivered its latency later, velocity by a line fit over its last frames; truth: the twin's true state
(the most any state estimate could give)."""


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
class MocapConfig:
    """plant.state_source=mocap: the motion-capture system the controller reads (pipeline/control/mocap.py)."""

    rate_hz: float = MISSING              # frame rate (Hz); must divide sensors.loop_hz (frames fall on twin ticks)
    latency_s: float = MISSING            # exposure to delivery (s); must be shorter than every MPC's horizon
    position_sigma_m: float = MISSING     # white noise σ of the body position, each axis (m)
    rotation_sigma_rad: float = MISSING   # white noise σ of the body rotation, each body axis (rad, a rotation vector)
    velocity_frames: int = MISSING        # velocity: slope of the least-squares line through the last n frames (>= 2)
    seed: int = MISSING                   # its noise draws (the same in every case)


@dataclass
class PlantConfig:
    """Plants, interface rates and state source of the control stage's comparison."""

    name: str = MISSING                   # the option's name
    kind: str = MISSING                   # ideal | twin: the plants every controller of `controllers` runs on
    compare: Dict[str, Any] = MISSING  # noqa: UP006      name -> controller config (config.KINDS), compared
                                          #   side by side; the option's defaults: /controller@compare.<name>: <option>
    update_hz: List[float] = MISSING      # noqa: UP006 twin: interface rates (Hz); must divide sensors.loop_hz
    state_source: str = MISSING           # twin: what the controller sees, encoder | mocap | truth
    mocap: MocapConfig = field(default_factory=MocapConfig)  # twin, state_source=mocap: the motion capture
    preview: bool = MISSING               # twin: also run each controller given the reference advanced by the
                                          #   identified actuator delay + lag (the fair preview baseline)
    loadcell_gains: List[float] = MISSING  # noqa: UP006 twin: one MPC-with-actuators case per gain L in [0, 1]: its
                                          #   tension state corrected by the load cells (0: open loop from its commands)
    step_amplitude_n: float = MISSING     # twin: the desired-tension step of the actuator identification (N)
    step_duration_s: float = MISSING      # twin: how long each step response is recorded (s), >= step_plan.FIT_S
    yardstick_file: str = MISSING         # paper table with Table 4.2's RMSEs: S = Σ (RMSE_j / s_j)² of each case
    yardstick_trajectory: str = MISSING   # which of its Table 4.2 rows: periodic | perry_ss6_paper

    def __post_init__(self) -> None:
        require(self.kind in PLANTS, "plant.kind", f"must be one of {', '.join(PLANTS)}; got {self.kind!r}")
        require(len(self.compare) >= 1, "plant.compare", "must hold at least one controller (its defaults list: "
                "- /controller@compare.<name>: <option>)")
        self.compare = {name: _controller(name, c) for name, c in self.compare.items()}
        require(self.state_source in STATE_SOURCES, "plant.state_source",
                f"must be one of {', '.join(STATE_SOURCES)}; got {self.state_source!r}")
        self._check_mocap()
        rates = list(self.update_hz)
        require(all(isinstance(r, (int, float)) and r > 0 for r in rates), "plant.update_hz",
                f"must be positive rates (Hz); got {rates}")
        require(self.kind == "ideal" or len(rates) >= 1, "plant.update_hz", "plant=twin needs at least one rate")
        gains = list(self.loadcell_gains)
        require(len(gains) >= 1 and all(isinstance(g, (int, float)) and 0.0 <= g <= 1.0 for g in gains),
                "plant.loadcell_gains", f"must be observer gains in [0, 1] (0: open loop), at least one; got {gains}")
        positive(vars(self), GROUP, "step_amplitude_n", "step_duration_s")
        require(self.step_duration_s >= FIT_S, "plant.step_duration_s",
                f"must be >= {FIT_S:g} s, the span the actuator fit uses after the step (step_plan.FIT_S); got "
                f"{self.step_duration_s:g}")
        require(self.yardstick_trajectory in TRAJECTORIES, "plant.yardstick_trajectory",
                f"must be one of {', '.join(TRAJECTORIES)} (the Table 4.2 rows); got {self.yardstick_trajectory!r}")

    @property
    def mocap_used(self) -> bool:
        """The controller reads the motion capture (state_source mocap)."""
        return self.state_source == "mocap"

    def _check_mocap(self) -> None:
        """The motion capture's keys; with state_source=mocap its latency shorter than every compared MPC's
        horizon (a plan that ends before the last frame's instant has nothing to act on)."""
        m = self.mocap
        positive(vars(m), "plant.mocap", "rate_hz")
        non_negative(vars(m), "plant.mocap", "latency_s", "position_sigma_m", "rotation_sigma_rad")
        for key, least in (("velocity_frames", 2), ("seed", 0)):
            v = getattr(m, key)
            require(isinstance(v, int) and not isinstance(v, bool) and v >= least, f"plant.mocap.{key}",
                    f"must be an integer >= {least}, got {v!r}")
        if not self.mocap_used:
            return
        for name, c in self.compare.items():
            if isinstance(c, Mpc):
                require(m.latency_s < c.horizon_s, "plant.mocap.latency_s",
                        f"{m.latency_s:g} s is not shorter than the horizon plant.compare.{name}.horizon_s = "
                        f"{c.horizon_s:g} s: the controller would plan only for instants already past")

    def check_twin(self, sensors: SensorsConfig, rig: Rig) -> None:
        """plant=twin across groups (before any stage): every interface rate, and with state_source=mocap its frame
        rate, divides the twin's loop rate (sensors.loop_hz), the rig has the seed's load cells
        (:meth:`SensorsConfig.check_rig`), its PID is not restarted per update (sensors.pid.reset_on_update: the
        identified actuator would hold for no rate but the loop's), and the actuator identification's steps stay
        within the rig's tension range at home and above the configured load-cell noise (step_plan.check_amplitude;
        the step test checks again with the calibrated load cells' quantisation added)."""
        from pipeline.control import step_plan
        from pipeline.sensing.loadcell_model import LoadCellArray, noise_grams

        loop_hz = sensors.loop_hz
        sensors.check_rig(rig, *TWIN_NEEDS)
        require(not sensors.pid.reset_on_update, "sensors.pid.reset_on_update",
                "plant=twin identifies one actuator model (its step test, at the loop rate) for every plant.update_hz, "
                "but a PID restarted at every desired-tension update is another actuator at each rate (measured: gain "
                "1.24 / 1.11 / 0.46 at 100 / 10 / 1 Hz on sensors=hardware; on paper_hardware gain 0, the restart "
                "drops the holding voltage): use false (the sensors stages run the ablation)")
        lc = sensors.loadcell
        sigma = noise_grams(np.asarray(lc.noise_sigma, dtype=float), lc.noise_unit) * LoadCellArray.gravity / 1e3
        step_plan.check_amplitude(rig, self.step_amplitude_n, sigma, "sensors.loadcell.noise_sigma")
        rates = [("plant.update_hz", r) for r in self.update_hz]
        rates += [("plant.mocap.rate_hz", self.mocap.rate_hz)] if self.mocap_used else []
        for key, r in rates:
            n = loop_hz / r
            require(round(n) >= 1 and abs(n - round(n)) < 1e-9, key,
                    f"{r:g} Hz does not divide the twin's loop rate sensors.loop_hz = {loop_hz:g} Hz (e.g. 1, 10, "
                    f"{loop_hz:g})")

    def check_bound(self, bound: BoundConfig) -> None:
        """The bound stage runs beside the control stage (the report's S/S*: S of each case over the bound's S*):
        both on one yardstick, the plant's file and Table 4.2 row equal to the bound's."""
        from pipeline.control.yardstick import resolve

        for key, same in (("yardstick_file", resolve(self.yardstick_file) == resolve(bound.yardstick_file)),
                          ("yardstick_trajectory", self.yardstick_trajectory == bound.yardstick_trajectory)):
            require(same, f"plant.{key}", f"{getattr(self, key)!r} differs from bound.{key} = "
                    f"{getattr(bound, key)!r}: S/S* would divide S on one yardstick by S* on another; set both "
                    f"(plant.{key}=… bound.{key}=…), or run without the bound stage")


Schema = PlantConfig
