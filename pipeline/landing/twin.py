"""The drone-landing experiment on the identified hardware twin (``landing.plant: twin``).

The deck is the ship reference tracked by the rig through the ``sensors`` group's twin
(pipeline/sensing/hardware.py ``run_plant``: PID on the low-passed load cell, motors with dead band and supply sag,
compliant cables, pulley friction, radio latency), the controller stepped at ``landing.twin_update_hz`` on what the
rig measures (``plant.state_source``: the elastic FK of the encoder counts, the motion capture of ``plant.mocap``,
or the truth; pipeline/control/twin_loop.py ``RigFeedback``), homed at rest at the reference's first state (the sea's
fade-in starts at rest).

Touchdown: the same plastic impact as on the ideal plant (pipeline/landing/contact.py ``plastic_jump``: momentum and
angular momentum about the combined CoM conserved) applied to the twin's platform state at its first tick at or after
the plant-grid instant following the contact (the twin's tick is 1/``sensors.loop_hz``, 10 ms: the impact is applied
up to one tick late, on the platform state there, with the drone's velocity at the contact); from that tick the twin
runs on its tick compiled on the loaded rig (the drone's mass, CoM and inertia, pipeline.rig.parts.loaded; same
cables). The controller is not told (its model keeps the empty platform's mass): it sees the drone only through the
encoders / motion capture and the load cells. The twin cannot restart from a mid-run state (PID, filters, load-cell
packets in flight, the winches), so each touchdown re-runs the twin from t = 0 with the same draws — identical to the
tracking run up to the impact tick — and on for ``landing.after_s``.

Draws: the twin's noise from the sea's stream 5, the motion capture's from stream 6 (streams 1–4 are the hover error,
the camera and predictive's sample paths), so a landing's seed reproduces it.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.control.cases import at_rate
from pipeline.control.factory import make_controller
from pipeline.control.mocap import Mocap
from pipeline.control.plant import PlatformModel
from pipeline.control.plant_config import MocapConfig
from pipeline.control.simulate import Reference, SimResult
from pipeline.control.twin_loop import RigFeedback
from pipeline.sensing.dynamics import TwinDynamics
from pipeline.sensing.hardware import Payload, PlantRun, run_plant
from pipeline.sensing.loadcell_model import LoadCellArray, calibrated_loadcells
from pipeline.sensing.params import twin_params
from pipeline.sensing.twin import TwinParams

TWIN_STREAM, MOCAP_STREAM = 5, 6
"""The sea's random streams of the twin's noise and of the motion capture's."""


@dataclass(frozen=True)
class TwinSpec:
    """What a worker needs to build the twin (picklable): its parameters (at the landing's interface rate), the
    calibrated load cells, the controller's state source and the motion capture (state_source mocap)."""

    base: TwinParams
    loadcells: LoadCellArray
    state_source: str
    mocap: MocapConfig | None


def spec(sensors: Mapping[str, Any], rig_cable: Mapping[str, Any], calibration: dict[str, Any],
         calibration_file: Path, state_source: str, mocap: MocapConfig, update_hz: float) -> TwinSpec:
    """The :class:`TwinSpec` of the ``sensors`` group (plain dict) from the calibration stage's metrics."""
    loadcells = calibrated_loadcells(calibration, calibration_file, sensors["loadcell"])
    base = replace(twin_params(sensors, rig_cable), update_hz=float(update_hz))
    return TwinSpec(base, loadcells, state_source, mocap if state_source == "mocap" else None)


@dataclass(frozen=True)
class After:
    """A run after touchdown on the twin: ``post`` (the twin's ticks from the impact on: t, x = [pose, Euler rates],
    tau the TRUE tensions per tick, idx every tick, ok per tick whether the last controller update solved), the
    reference pose at those ticks, the controller's failed updates after the impact, the whole run (the tracking
    before the impact included)."""

    post: SimResult
    ref_pose: np.ndarray
    qp_failures: int
    run: PlantRun


class TwinRig:
    """One worker's twin: the tick compiled on the free and on the loaded rig (lazily, ~1 s each), runs by sea."""

    def __init__(self, tw: TwinSpec, rig: Any, loaded: Any, model: PlatformModel, controller: Any) -> None:
        self.tw, self.rig, self.loaded, self.model = tw, rig, loaded, model
        self.controller = at_rate(controller, tw.base.update_hz)
        self._dyn: tuple[TwinDynamics, TwinDynamics] | None = None
        self._after: dict[tuple, After] = {}

    @property
    def dyn(self) -> tuple[TwinDynamics, TwinDynamics]:
        if self._dyn is None:
            b = self.tw.base
            n_sub = int(round(b.tick / b.sim_dt))
            self._dyn = (TwinDynamics(self.rig, self.model, b.sim_dt, n_sub),
                         TwinDynamics(self.loaded, PlatformModel(self.loaded), b.sim_dt, n_sub))
        return self._dyn

    def run(self, ref: Reference, seed: int, payload: tuple[float, Any] | None = None) -> tuple[PlantRun, RigFeedback]:
        """The twin along ``ref`` on sea ``seed``'s draws; ``payload`` (t, impact): the drone lands at t."""
        controller = make_controller(self.controller, self.rig, self.model)
        controller.reset()
        controller.preview(ref)
        mocap = Mocap(self.tw.mocap, np.random.default_rng([seed, MOCAP_STREAM])) if self.tw.mocap else None
        fb = RigFeedback(controller, self.model, ref, self.tw.state_source, 0.0, mocap)
        free, loaded = self.dyn
        load = None if payload is None else Payload(payload[0], loaded, float(self.loaded.mass), payload[1])
        res = run_plant(self.rig, self.model, free, [self.tw.base], [self.tw.loadcells], fb, ref.t, ref.stacked,
                        [np.random.default_rng([seed, TWIN_STREAM])], observe=fb.observe if mocap else None,
                        payload=load)
        return res, fb

    def deck(self, ref: Reference, seed: int) -> tuple[np.ndarray, np.ndarray, PlantRun]:
        """The tracked deck on the reference's grid: platform states (N, 12) (linear between the twin's ticks,
        held after the last) and the true tensions (N, m) of the tick at or before each instant."""
        res, _ = self.run(ref, seed)
        if not res.completed[0]:
            raise RuntimeError(f"sea {seed}: the platform left the frame on the twin")
        return on_grid(res, ref.t), res.tension[0][tick_before(res.t, ref.t)], res

    def after(self, ref: Reference, seed: int, t_land: float, impact: Any, key: tuple = ()) -> After:
        """The twin re-run to the end of ``ref`` with the drone landing at ``t_land`` (module docstring). ``key``
        (non-empty): what else the impact depends on; the run is kept per sea under it (policies that descend at
        the same frame share it: the run is deterministic)."""
        memo = (seed, len(ref.t), t_land, *key)
        if key and memo in self._after:
            return self._after[memo]
        if key and self._after and next(iter(self._after))[0] != seed:
            self._after.clear()
        res, fb = self.run(ref, seed, (t_land, impact))
        k0 = res.landed if res.landed >= 0 else len(res.t) - 1
        t = res.t[k0:]
        x = np.hstack([res.pose[0, k0:], res.velocity[0, k0:]])
        ft, ok = np.asarray(fb.t), np.asarray(fb.ok, dtype=bool)
        last = np.clip(np.searchsorted(ft, t + 1e-9) - 1, 0, len(ft) - 1)
        nan = np.full(len(t), np.nan)
        post = SimResult(t, x, np.full(len(t), float(self.loaded.mass)), np.arange(len(t)), res.tension[0, k0:],
                         ok[last], nan, nan, nan, nan, bool(res.completed[0]), float(t[-1]))
        out = After(post, res.pose_ref[k0:], int((~ok[ft >= t[0] - 1e-9]).sum()), res)
        if key:
            self._after[memo] = out
        return out


def tick_before(t: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Index of the tick at or before each instant of ``at`` (clipped to the run)."""
    return np.clip(np.searchsorted(t, at + 1e-9) - 1, 0, len(t) - 1)


def on_grid(res: PlantRun, at: np.ndarray) -> np.ndarray:
    """Run 0's platform states [pose, Euler rates] (len(at), 12), linear between ticks."""
    x = np.hstack([res.pose[0], res.velocity[0]])
    return np.column_stack([np.interp(at, res.t, x[:, i]) for i in range(12)])
