"""The control stage's comparison: every controller × plant × interface rate (issue 27, issue 31 §5).

A case's scores, the same on both plants: S = Σ_j (RMSE_j / s_j)² with the Table 4.2 yardstick s (the bound's cost,
RMSE over every plant sample: 1 ms ideal, one twin tick on the twin), per-DOF RMSE (m, deg), the cable tensions
outside the rig's limits [τ_min, τ_max] — on the twin its TRUE tensions, not the commanded or measured ones — and the
largest excess, the commanded tensions' total variation Σ_k Σ_i |τ_i(k+1) − τ_i(k)| and largest step, solve times.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from pipeline.control import actuator, config, yardstick
from pipeline.control.base import pose_error
from pipeline.control.factory import make_controller
from pipeline.control.figures import step_response_figure
from pipeline.control.lag_model import LagModel
from pipeline.control.landing import Landing
from pipeline.control.mocap import Mocap
from pipeline.control.mpc import Mpc
from pipeline.control.plant import Plant, PlatformModel
from pipeline.control.plant_config import PlantConfig
from pipeline.control.simulate import Reference, SimResult, simulate
from pipeline.control.twin_loop import RigFeedback
from pipeline.errors import ConfigError
from pipeline.motion.names import ERROR_COLS
from pipeline.rig.geometry import Rig
from pipeline.sensing.config import Schema as SensorsConfig
from pipeline.sensing.dynamics import TwinDynamics
from pipeline.sensing.hardware import PlantRun, run_plant
from pipeline.sensing.loadcell_model import LoadCellArray
from pipeline.sensing.setup import TwinPlant
from pipeline.sensing.twin import TwinParams

SPEED_BOUND_GRID_S = 0.05
"""The grid of the motor-speed bound (actuator.speed_bound): S* 0.00832 at 0.05 s, 0.00834 at 0.1 s on periodic."""
MOCAP_STREAM = 1
"""The motion capture draws from stream 1 of plant.mocap.seed (engine rng(seed, stream)): apart from the twin's draws
of sensors.seed even when the two seeds are equal."""
DOFS = ("surge_m", "sway_m", "heave_m", "roll_deg", "pitch_deg", "yaw_deg")


def at_rate(params: config.Controller, hz: float) -> config.Controller:
    """The controller config stepped at ``hz``; the MPC's node spacing and horizon rounded up to whole periods
    (node ≥ 1 period, horizon ≥ 2), since its plan lives on the control grid."""
    if abs(params.rate_hz - hz) < 1e-12:
        return params
    if isinstance(params, config.Mpc):
        period = 1.0 / hz
        node = max(1, int(np.ceil(params.node_dt_s / period - 1e-9))) * period
        horizon = max(2, int(np.ceil(params.horizon_s / period - 1e-9))) * period
        return replace(params, rate_hz=hz, node_dt_s=node, horizon_s=horizon)
    return replace(params, rate_hz=hz)


def scores(err: np.ndarray, stick: np.ndarray, tau_true: np.ndarray, tau_cmd: np.ndarray, lo: np.ndarray,
           hi: np.ndarray, solve_us: np.ndarray, failures: int, completed: bool) -> dict[str, Any]:
    """A case's scores (module docstring): err (N, 6) pose errors (m, rad), stick (6,) the yardstick (SI), tau_true
    (N', m) the cable tensions, tau_cmd (K, m) the commanded ones per control step."""
    rmse = np.sqrt(np.mean(err ** 2, axis=0))
    excess = np.maximum(np.maximum(lo - tau_true, tau_true - hi), 0.0)
    outside = excess > 1e-6
    steps = np.abs(np.diff(tau_cmd, axis=0))
    shown = rmse.copy()
    shown[3:] = np.rad2deg(shown[3:])
    return {"S": float(np.sum((rmse / stick) ** 2)), "rmse": dict(zip(DOFS, map(float, shown), strict=True)),
            "true_tension_violations": int(outside.sum()),
            "true_tension_within_pct": float(100.0 * (1.0 - outside.mean())),
            "true_tension_excess_max_n": float(excess.max()),
            "tension_tv_n": float(steps.sum()), "tension_step_max_n": float(steps.max()) if steps.size else 0.0,
            "solve_us": {"median": float(np.median(solve_us)), "p99": float(np.percentile(solve_us, 99))},
            "failures": int(failures), "completed": bool(completed)}


def ideal_case(sim: SimResult, ref: Reference, rig: Rig, stick: np.ndarray, params: config.Controller) -> dict:
    """Scores of an ideal-plant run (the applied tensions are the commanded ones)."""
    err = pose_error(sim.x[:, :6], ref.pose[:len(sim.t)])
    return {"controller": params.name, "plant": "ideal", "interface_hz": params.rate_hz, "state_source": "truth",
            "preview_s": 0.0, **scores(err, stick, sim.tau, sim.tau, rig.tension_min, rig.tension_max, sim.solve_us,
                                       int((~sim.ok).sum()), sim.completed)}


def twin_case(rig: Rig, model: PlatformModel, dyn: TwinDynamics, twin: TwinParams, loadcells: LoadCellArray,
              params: config.Controller, hz: float, source: str, preview_s: float, ref: Reference,
              landing: Landing | None, stick: np.ndarray, rng: np.random.Generator,
              lag: LagModel | None = None, mocap: Mocap | None = None,
              loadcell_gain: float = 0.0) -> tuple[dict, PlantRun]:
    """One controller on the twin at interface rate ``hz`` (pipeline/control/twin_loop.py), the drone landing
    unannounced as a point mass at landing.time_s; its scores and the run. ``lag``: an MPC predicts through this
    actuator model (pipeline/control/lag_model.py), its tension state corrected by the load cells with observer gain
    ``loadcell_gain`` (0: open loop); ``mocap``: the motion capture of ``source`` mocap."""
    at = at_rate(params, hz)
    controller = Mpc(model, at, actuator=lag) if lag is not None and isinstance(at, config.Mpc) else \
        make_controller(at, rig, model)
    controller.reset()
    controller.preview(ref)
    feedback = RigFeedback(controller, model, ref, source, preview_s, mocap, loadcell_gain)
    mass = None if landing is None else (lambda t: rig.mass + (landing.mass_kg if t >= landing.time_s - 1e-12
                                                                 else 0.0))
    res = run_plant(rig, model, dyn, [replace(twin, update_hz=hz)], [loadcells], feedback, ref.t, ref.stacked, [rng],
                    mass=mass, observe=feedback.observe if mocap is not None else None)
    err = pose_error(res.pose[0], res.pose_ref)
    cmd = np.array([res.desired[0, int(np.argmin(np.abs(res.t - t)))] for t in feedback.t])
    est = np.array(feedback.estimate)[:, :6] - np.array(feedback.truth)[:, :6]
    est_rmse = np.sqrt(np.mean(pose_error(est, np.zeros_like(est)) ** 2, axis=0))
    est_rmse[3:] = np.rad2deg(est_rmse[3:])
    out = {"controller": params.name, "plant": "twin", "interface_hz": hz, "state_source": source,
           "preview_s": preview_s, "actuator_model": lag is not None, "loadcell_gain": loadcell_gain,
           **scores(err, stick, res.tension[0], cmd, rig.tension_min, rig.tension_max, np.array(feedback.solve_us),
                    int(np.sum(~np.array(feedback.ok))), bool(res.completed[0])),
           "state_estimate_rmse": dict(zip(DOFS, map(float, est_rmse), strict=True)),
           "fk_failures": feedback.fk_failures}
    return out, res


def ideal_cases(compare: dict[str, config.Controller], own: config.Controller, own_sim: SimResult, rig: Rig,
                model: PlatformModel, ref: Reference, landing: Landing | None,
                stick: np.ndarray) -> tuple[list[dict], dict[str, tuple[np.ndarray, np.ndarray]]]:
    """Every compared controller on the ideal plant (the run's own controller's simulation reused when a compared
    config equals it); the scores and the error traces."""
    out, traces = [], {}
    for name, params in compare.items():
        sim = own_sim if params == own else simulate(Plant(model, float(params.plant_dt_s)),
                                                      make_controller(params, rig, model), ref, landing)
        out.append({**ideal_case(sim, ref, rig, stick, params), "case": f"{name} ideal"})
        traces[f"{name} ideal"] = (sim.t, pose_error(sim.x[:, :6], ref.pose[:len(sim.t)]))
    return out, traces


def twin_cases(compare: dict[str, config.Controller], rates: list[float], source: str, previews: list[float],
               rig: Rig, model: PlatformModel, dyn: TwinDynamics, twin: TwinParams, loadcells: LoadCellArray,
               ref: Reference, landing: Landing | None, stick: np.ndarray, rng: Callable[[], np.random.Generator],
               lag: LagModel | None, mocap: Callable[[], Mocap] | None, loadcell_gains: tuple[float, ...],
               ) -> tuple[list[dict], dict[str, tuple[np.ndarray, np.ndarray]]]:
    """Every compared controller on the twin at every interface rate, without and with each preview, and an MPC
    also predicting through the actuator model ``lag`` (label "… actuators"; no preview: it models the delay), once
    per load-cell observer gain of ``loadcell_gains`` (label "… load cells L=<gain>" for a gain > 0); a
    controller that cannot be built at a rate (e.g. the MPC's DARE at 1 Hz) gets a case with its ``error`` instead
    of scores. ``rng()`` gives each case the same noise draws, ``mocap()`` (state source mocap) its motion capture
    with the same draws."""
    out, traces = [], {}
    for name, params in compare.items():
        for hz in rates:
            runs: list[tuple[float, LagModel | None, float]] = [(p, None, 0.0) for p in previews]
            if lag is not None and isinstance(params, config.Mpc):
                runs += [(0.0, lag, float(g)) for g in loadcell_gains]
            for preview, model_lag, gain in runs:
                label = (f"{name} twin {hz:g} Hz" + (f" preview {preview:.3g} s" if preview > 0 else "")
                         + (" actuators" if model_lag is not None else "")
                         + (f" load cells L={gain:g}" if gain else ""))
                try:
                    case, res = twin_case(rig, model, dyn, twin, loadcells, params, hz, source, preview, ref,
                                          landing, stick, rng(), model_lag, mocap() if mocap else None, gain)
                except (ConfigError, np.linalg.LinAlgError) as exc:
                    out.append({"case": label, "controller": params.name, "plant": "twin", "interface_hz": hz,
                                "state_source": source, "preview_s": preview, "actuator_model": model_lag is not None,
                                "loadcell_gain": gain,
                                "error": f"cannot be built at {hz:g} Hz: {str(exc).splitlines()[0]}"})
                    continue
                out.append({**case, "case": label})
                traces[label] = (res.t, pose_error(res.pose[0], res.pose_ref))
    return out, traces


@dataclass(frozen=True)
class Comparison:
    """The comparison's top-level metrics (beside the run's own), its cases, their error traces (label -> (t, err))
    and figures (name, figure, caption)."""

    metrics: dict[str, Any]
    cases: list[dict]
    traces: dict[str, tuple[np.ndarray, np.ndarray]]
    figures: list[tuple[str, Figure, str]]


def twin_study(pcfg: PlantConfig, plant: TwinPlant, model: PlatformModel, ref: Reference, landing: Landing | None,
               stick: np.ndarray, sensors: str, seed: int, rng: Callable[[], np.random.Generator],
               mocap_rng: Callable[[], np.random.Generator]) -> Comparison:
    """plant=twin: the actuator model from the twin's step responses (metrics, figure), then every compared
    controller on the twin (:func:`twin_cases`); ``sensors`` the sensors option's name, ``seed`` its seed,
    ``mocap_rng()`` the motion capture's draws (state_source mocap)."""
    rig, twin = model.rig, plant.base
    test = actuator.step_test(rig, model, plant.dyn, twin, plant.loadcells, pcfg.step_amplitude_n,
                              pcfg.step_duration_s, seed)
    act = actuator.identify(test)
    lag = actuator.lag_of(act)
    fit, summary = np.column_stack([act.response(test.t, i) for i in range(rig.m)]), act.summary()
    fig = step_response_figure(
        test.t, test.tension, test.baseline, test.amplitudes, test.direction, fit,
        f"twin sensors={sensors}: delay {summary['delay_s']:.3f} s, lag {summary['time_constant_s']:.3f} s, "
        f"gain {summary['gain']:.3f}, largest rate {summary['slew_n_s']:.3g} N/s")
    caption = (f"The twin's tension actuators: true tension change over the desired step ({test.amplitudes[0]:g} N "
               f"solid, {test.amplitudes[1]:g} N dotted, along null(J)) and the fitted lag + delay (dashed)")
    cases, traces = twin_cases(pcfg.compare, list(pcfg.update_hz), pcfg.state_source,
                               [0.0, lag] if pcfg.preview else [0.0], rig, model, plant.dyn, twin, plant.loadcells,
                               ref, landing, stick, rng, act.lag_model(),
                               (lambda: Mocap(pcfg.mocap, mocap_rng())) if pcfg.mocap_used else None,
                               tuple(pcfg.loadcell_gains))
    per_cable = {k: getattr(act, k).tolist() for k in ("delay_s", "time_constant_s", "gain", "slew_n_s")}
    drive = actuator.drive_limit(rig, twin, ref.pose, ref.t, test.baseline[0])
    drive["speed_bound"] = actuator.speed_bound(rig, ref.pose, ref.t, stick, twin.motor.max_cable_speed,
                                                SPEED_BOUND_GRID_S)
    rate = act.realised_rate_max(rig.tension_max - rig.tension_min)
    seen = {"state_source": pcfg.state_source, **({"mocap": asdict(pcfg.mocap)} if pcfg.mocap_used else {})}
    return Comparison({"actuator_model": {**summary, "preview_s": lag, "per_cable": per_cable,
                                          "step_amplitudes_n": test.amplitudes.tolist(), "realised_rate_max_n_s": rate},
                       "drive": drive, "sensors": sensors, **seen}, cases, traces, [("actuator_steps", fig, caption)])


def comparison(pcfg: PlantConfig, own: config.Controller, own_sim: SimResult, model: PlatformModel, ref: Reference,
               landing: Landing | None, twin: TwinPlant | None, sensors: SensorsConfig | None,
               rng: Callable[..., np.random.Generator]) -> Comparison:
    """Every compared controller on the ideal plant (:func:`ideal_cases`), then on ``twin`` if given
    (:func:`twin_study`, the twin of ``sensors``, its draws from ``rng(sensors.seed)``, the motion capture's from
    ``rng(plant.mocap.seed, MOCAP_STREAM)``); the run's own case's plant
    keys, the ``yardstick`` every S and ``S_at_rest`` is on (plant.yardstick_file and _trajectory: Table 4.2's
    RMSEs of that row, whatever the run's trajectory), and ``S_at_rest``, S of a platform that never moves (what
    doing nothing scores)."""
    rig = model.rig
    path, rmse = yardstick.load(pcfg.yardstick_file, pcfg.yardstick_trajectory, "plant.yardstick_file")
    stick = yardstick.to_si(rmse)
    case = ideal_case(own_sim, ref, rig, stick, own)
    out: dict[str, Any] = {"plant": "ideal", "interface_hz": own.rate_hz, "state_source": "truth",
                           "yardstick": {"file": pcfg.yardstick_file, "trajectory": pcfg.yardstick_trajectory,
                                         "source": f"{path.name}: Table 4.2, {pcfg.yardstick_trajectory}",
                                         "rmse": rmse},
                           "true_tension_violations": case["true_tension_violations"],
                           "true_tension_excess_max_n": case["true_tension_excess_max_n"]}
    cases, traces = ideal_cases(pcfg.compare, own, own_sim, rig, model, ref, landing, stick)
    figures: list[tuple[str, Figure, str]] = []
    if twin is not None:
        assert sensors is not None, "a twin comes with its sensors config"
        seed = sensors.seed
        study = twin_study(pcfg, twin, model, ref, landing, stick, sensors.name, seed, lambda: rng(seed),
                           lambda: rng(pcfg.mocap.seed, MOCAP_STREAM))
        out["twin"] = study.metrics
        cases, traces, figures = cases + study.cases, {**traces, **study.traces}, study.figures
    out["cases"] = cases
    at_rest = pose_error(np.tile(ref.pose[0], (len(ref.t), 1)), ref.pose)        # a platform that never moves
    out["S_at_rest"] = float(np.sum(np.mean(at_rest ** 2, axis=0) / stick ** 2))
    return Comparison(out, cases, traces, figures)


def ideal_errors_table(cases: list[dict], traces: dict[str, tuple[np.ndarray, np.ndarray]]) -> pd.DataFrame:
    """The ideal plant's cases' pose errors (m, rad) on their plant grids, long: controller, t, e_x … e_yaw (the bound
    stage draws them beside its least-error trajectory)."""
    parts = [pd.DataFrame({"controller": c["controller"], "t": traces[c["case"]][0],
                           **dict(zip(ERROR_COLS, traces[c["case"]][1].T, strict=True))})
             for c in cases if c["plant"] == "ideal"]
    return pd.concat(parts, ignore_index=True)
