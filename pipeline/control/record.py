"""What the control stage records of its own run (the ``controller`` group's option on the ideal plant): the metrics of
Table 4.2 with the QP record, the CLF check on the plant and the landing response (:func:`run_record`), the states
and steps tables, Figs 4.4–4.6-style plots and the MCAP log (poses, tensions, V, V̇, a Foxglove scene at
``LOG_RATE_HZ``)."""
from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from pipeline.control import config
from pipeline.control import metrics as M
from pipeline.control.base import TensionController
from pipeline.control.figures import errors_figure, lyapunov_figure, tensions_figure
from pipeline.control.landing import Landing
from pipeline.control.plant import PlatformModel
from pipeline.control.simulate import Reference, SimResult, plant_mass
from pipeline.mcap_log import McapLog, stamp
from pipeline.mcap_log import pose as fox_pose
from pipeline.motion.sampling import decimation
from pipeline.rig import Rig
from pipeline.rig.kinematics import rotation_rpy
from pipeline.rig.scene import entity, rig_primitives

log = logging.getLogger(__name__)
LOG_RATE_HZ = 20.0
STATE_COLS = ["t", "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "vroll", "vpitch", "vyaw", "x_d", "y_d",
              "z_d", "roll_d", "pitch_d", "yaw_d", "e_x", "e_y", "e_z", "e_roll", "e_pitch", "e_yaw"]


@dataclass(frozen=True)
class RunRecord:
    """The run's metrics, its pose errors (N, 6), the wrench-infeasible spans of the reference, the CLF check on
    the plant, and the landing if it lies within the run (else None)."""

    metrics: dict[str, Any]
    err: np.ndarray
    spans: list[list[float]]
    chk: M.ClfCheck
    landing: Landing | None


def run_record(sim: SimResult, ref: Reference, controller: TensionController, params: config.Controller,
               model: PlatformModel, dt: float, landing: Landing | None, trajectory: str, payload: str) -> RunRecord:
    """The metrics of the run (module docstring; ``dt`` the plant step), warnings logged for a stop, an infeasible
    reference, QP failures."""
    rig = model.rig
    err = M.tracking_error(sim, ref)
    landed = (PlatformModel(landing.loaded), landing.time_s) if landing and landing.loaded else None
    bad_ref = M.infeasible_reference(model, ref, plant_mass(rig.mass, ref.t, landing), landed=landed)
    spans = M.ranges(ref.t, bad_ref, 2.0 * dt * 10)
    chk = M.clf_check(sim, ref, controller)
    failures = M.ranges(sim.t[sim.idx], ~sim.ok, 1.5 / controller.rate_hz)
    delta = np.nan_to_num(sim.delta, nan=np.inf)
    feasible = ~bad_ref[:len(sim.t)]
    metrics = {
        "controller": params.name, "kind": params.kind, "trajectory": trajectory, "rate_hz": params.rate_hz,
        "plant_dt_s": dt, "solver": params.solver,
        "landing_announced": bool(landing.announced) if landing else False,
        "landing_mass_kg": landing.mass_kg if landing else 0.0, "landing_payload": payload,
        **M.tracking(err, ref),
        "rmse_reference_feasible": M.tracking(err, ref, feasible)["rmse"] if feasible.any() else None,
        **M.tensions(sim, rig.cable_groups(), rig.tension_min, rig.tension_max),
        "qp_failures": int((~sim.ok).sum()), "qp_failure_ranges_s": failures[:50],
        **M.chatter(sim, params.rate_hz),
        "control_steps": int(len(sim.idx)),
        "V_max": float(np.max(sim.V)), "Vdot_max": float(np.max(sim.Vdot)),
        "V_plant_max": float(np.max(chk.V0)) if len(chk.V0) else 0.0,
        "Vdot_plant_max": float(np.max(chk.Vdot)) if len(chk.Vdot) else 0.0,
        "solve_us": {"median": float(np.median(sim.solve_us)), "p99": float(np.percentile(sim.solve_us, 99))},
        "delta_zero_pct": float(100.0 * np.mean(np.abs(delta) <= M.DELTA_TOL)),
        "clf_check": M.clf_summary(chk, sim),
        "reference_infeasible_s": spans[:50],
        "reference_infeasible_pct": float(100.0 * bad_ref.mean()),
        "completed": sim.completed, "stop_time_s": sim.stop_time,
    }
    if not spans:
        metrics.pop("rmse_reference_feasible")
    if landing is not None and landing.time_s > sim.t[-1]:
        landing = None   # not within this run (e.g. a shortened trajectory)
    if landing is not None:
        metrics["landing"] = M.landing_response(err, sim.t, landing)
    if not sim.completed:
        log.warning("[control] the platform left the frame at t = %.3f s; metrics cover the run until then",
                    sim.stop_time)
    if spans:
        log.warning("[control] the reference is not wrench-feasible within the tension limits in %s",
                    ", ".join(f"{a:.2f}–{b:.2f} s" for a, b in spans[:5]))
    if metrics["qp_failures"]:
        log.warning("[control] %d QP failures (last feasible tensions held) in %s", metrics["qp_failures"],
                    ", ".join(f"{a:.2f}–{b:.2f} s" for a, b in failures[:5]))
    return RunRecord(metrics, err, spans, chk, landing)


def states_table(sim: SimResult, ref: Reference, err: np.ndarray) -> pd.DataFrame:
    """The plant grid: t, state (12), desired pose (6), pose error (6)."""
    return pd.DataFrame(np.column_stack([sim.t, sim.x, ref.pose[:len(sim.t)], err]), columns=STATE_COLS)


def steps_table(sim: SimResult) -> pd.DataFrame:
    """The control steps: t, tensions (m), V, V̇, δ, QP ok, solve time (µs)."""
    m = sim.tau.shape[1]
    return pd.DataFrame(np.column_stack([sim.t[sim.idx], sim.tau, sim.V, sim.Vdot, sim.delta, sim.ok, sim.solve_us]),
                        columns=["t", *[f"tau_{i + 1}" for i in range(m)], "V", "Vdot", "delta", "qp_ok", "solve_us"])


def run_figures(sim: SimResult, rec: RunRecord, rig: Rig, params: config.Controller,
                trajectory: str) -> list[tuple[str, Figure, str]]:
    """Figs 4.4–4.6 of the run: (name, figure, caption)."""
    landing, spans = rec.landing, rec.spans
    what = f"{params.name} at {params.rate_hz:g} Hz on '{trajectory}'"
    land = (f"; dashed: {landing.mass_kg:g} kg landing at {landing.time_s:g} s "
            f"({'announced' if landing.announced else 'unannounced'})") if landing else ""
    red = "; red: reference outside the wrench-feasible set" if spans else ""
    return [("fig_4_4", errors_figure(sim, rec.err, landing, spans, f"Tracking error, {what}"),
             f"Tracking errors, {what} (cf. Fig. 4.4){land}{red}"),
            ("fig_4_5", tensions_figure(sim, rig, landing, spans, f"Cable tensions, {what}"),
             f"Cable tensions with the limits (dotted), {what} (cf. Fig. 4.5){land}{red}"),
            ("fig_4_6", lyapunov_figure(sim, rec.chk, landing, f"CLF, {what}"),
             f"The controller's V and V̇ at each control step and on the plant (cf. Fig. 4.6), {what}{land}")]


def write_mcap(out: McapLog, sim: SimResult, ref: Reference, rig: Rig) -> None:
    """Poses, desired poses, tensions, V / V̇ and the rig scene at ~LOG_RATE_HZ."""
    step = decimation(LOG_RATE_HZ, sim.t[1] - sim.t[0])
    idx = np.arange(0, len(sim.t), step)
    k_of = np.searchsorted(sim.idx, idx, side="right") - 1
    R = rotation_rpy(sim.x[idx, 3:6])
    Rd = rotation_rpy(ref.pose[idx, 3:])
    for n, (j, k) in enumerate(zip(idx, k_of, strict=True)):
        t = float(sim.t[j])
        ts = stamp(t)
        out.write("/control/pose", "foxglove.PoseInFrame",
                  {"timestamp": ts, "frame_id": "world", "pose": fox_pose(sim.x[j, :3], R[n])}, t)
        out.write("/control/desired_pose", "foxglove.PoseInFrame",
                  {"timestamp": ts, "frame_id": "world", "pose": fox_pose(ref.pose[j, :3], Rd[n])}, t)
        out.write("/control/tensions", "cdpr.Tensions",
                  {"t": t, "tension_n": [float(v) for v in sim.tau[k]],
                   "min_n": rig.tension_min.tolist(), "max_n": rig.tension_max.tolist()}, t)
        out.write("/control/lyapunov", "cdpr.Lyapunov",
                  {"t": t, "V": float(sim.V[k]), "Vdot": float(sim.Vdot[k]),
                   "delta": float(np.nan_to_num(sim.delta[k])), "qp_ok": bool(sim.ok[k])}, t)
        shown = rig_primitives(rig, sim.x[j, :3], R[n], frame_thickness=0.004, cable_thickness=0.002)
        out.write("/control/scene", "foxglove.SceneUpdate", {"deletions": [], "entities": [
            entity("rig", ts, cubes=[shown["platform"]], lines=[shown["frame"], shown["cables"]])]}, t)
