"""A tension controller on the identified hardware twin, fed what the rig measures (issue 27).

The twin (pipeline/sensing/hardware.py ``run_plant``) calls ``desired(t, x, reading)`` at its interface rate
``update_hz``; here that call steps the controller on

* ``encoder``: the pose q̂ of the encoder counts, eq. (1.2) forward kinematics corrected to elastic equilibrium
  (pipeline/sensing/fk_estimate.py ``ElasticFk.estimate``: F(q) = J K (L(q) − L_u) − w = 0 with the nominal cable
  stiffness and the wrench w of the reference at the controller's model mass), and the velocity by backward
  difference between updates, q̇̂_k = (q̂_k − q̂_{k−1}) / (t_k − t_{k−1}) (Euler rates, angles wrapped);
* ``mocap``: a motion-capture system (pipeline/control/mocap.py ``Mocap``, fed the true pose at every tick by
  :meth:`RigFeedback.observe`): its newest delivered frame, the velocity by a line fit over its last frames;
* ``truth``: the twin's true state (what no estimator can beat).

At t = 0 the rig starts homed at rest at the reference's first state: the controller is given that state (and,
before the first mocap frame arrives, the reference's state at that time).

``loadcell_gain`` L > 0 (an MPC predicting through its actuators): before each step the newest arrived load-cell
sample (``reading.loadcell``, taken at t_s = ⌊(t − latency) f_s⌋ / f_s) corrects the MPC's tension state
(``Mpc.correct_actuators``); 0 leaves it open loop from its own commands.

``preview_s`` = d > 0 gives the controller the reference advanced by d, the actuators' identified delay plus lag
(pipeline/control/cases.py): it is stepped at t + d on the reference there and the state x̂ + (r(t + d) − r(t)) —
the present error carried to the reference it will meet (the fair preview baseline of issue 27, for every controller
alike).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pipeline.control.base import TensionController, pose_error
from pipeline.control.mocap import Mocap
from pipeline.control.mpc import Mpc
from pipeline.control.plant import PlatformModel
from pipeline.control.simulate import Reference
from pipeline.rig.geometry import Rig
from pipeline.sensing.fk_estimate import ElasticFk
from pipeline.sensing.hardware import Reading

FK_EVERY_S = 0.05
"""Between updates further apart than this the estimate restarts from the rig's FK; closer, the elastic Newton
correction warm-starts from the last estimate (fk_estimate.ElasticFk.estimate ``use_fk``)."""


@dataclass
class RigFeedback:
    """``desired(t, x, reading)`` for run_plant (R = 1): the controller stepped on the state the rig measures."""

    controller: TensionController
    model: PlatformModel
    ref: Reference
    source: str
    preview_s: float = 0.0
    mocap: Mocap | None = None
    loadcell_gain: float = 0.0
    t: list[float] = field(default_factory=list)
    estimate: list[np.ndarray] = field(default_factory=list)
    truth: list[np.ndarray] = field(default_factory=list)
    solve_us: list[float] = field(default_factory=list)
    ok: list[bool] = field(default_factory=list)
    fk_failures: int = 0                    # encoder updates whose estimate is not ok (fk_estimate: FK or Newton)

    def __post_init__(self) -> None:
        self.rig: Rig = self.model.rig
        self.fk = ElasticFk(self.rig) if self.source == "encoder" else None
        self._stacked = self.ref.stacked
        if (self.source == "mocap") != (self.mocap is not None):
            raise ValueError("RigFeedback: state_source mocap needs its Mocap (and only it)")

    def at(self, t: float) -> np.ndarray:
        """The reference [q_d, q̇_d, q̈_d] (18,) at t (linear between its samples, held after its end)."""
        return np.array([np.interp(t, self.ref.t, self._stacked[:, j]) for j in range(18)])

    def observe(self, t: float, pose: np.ndarray) -> None:
        """run_plant's per-tick hook: the true pose (1, 6) to the motion capture."""
        if self.mocap is not None:
            self.mocap.observe(t, pose)

    def _state(self, t: float, x: np.ndarray, reading: Reading, r: np.ndarray) -> np.ndarray:
        if self.source == "truth":
            return np.array(x[0], dtype=float)
        if self.mocap is not None:
            frame = self.mocap.read(t)
            return r[:12].copy() if frame is None else frame
        if not self.t:
            return r[:12].copy()                                  # homed at rest at the first reference state
        last = self.estimate[-1]
        lu, k = reading.lengths_u[0], reading.stiffness[0]
        w = np.asarray(self.model.inverse_dynamics(r[:6], r[6:12], r[12:18], self.controller.model_mass)).ravel()
        dt = t - self.t[-1]
        assert self.fk is not None
        est = self.fk.estimate(lu, k, w, last[:3], last[3:6], use_fk=dt > FK_EVERY_S)
        self.fk_failures += not est.ok
        return np.r_[est.pose, pose_error(est.pose, last[:6]) / dt]

    def __call__(self, t: float, x: np.ndarray, reading: Reading) -> np.ndarray:
        r = self.at(t)
        xs = self._state(t, x, reading, r)
        self.t.append(float(t))
        self.estimate.append(xs)
        self.truth.append(np.array(x[0], dtype=float))
        tc = min(t + self.preview_s, float(self.ref.t[-1]))
        rc = self.at(tc) if self.preview_s > 0 else r
        xc = xs + (rc[:12] - r[:12]) if self.preview_s > 0 else xs
        if self.loadcell_gain > 0:
            assert isinstance(self.controller, Mpc), "the load-cell correction is the MPC's actuator state's"
            self.controller.correct_actuators(t, reading.loadcell_t[0], reading.loadcell[0], self.loadcell_gain)
        tau = self.controller.step(tc, xc, rc)
        self.solve_us.append(float(self.controller.last.solve_us))
        self.ok.append(bool(self.controller.last.ok))
        return np.asarray(tau, dtype=float)[None, :]
