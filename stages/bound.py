"""Bound stage: the least tracking error any controller of the control stage's rate can reach on the reference
(pipeline/control/bound.py: the window around the wrench-infeasible spans, the starts, the trajectory optimisation,
its summary). Writes bound.parquet (the optimal deviation and held tensions at every plant sample), the figure of
every controller the control stage compared on the ideal plant beside the bound and their S/S* (``controllers``;
pipeline/control/bound_view.py) and the metrics; the yardstick s_j is Table 4.2's RMSEs from
``bound.yardstick_file`` (data/paper/control.csv)."""
from __future__ import annotations

import logging
import time

import numpy as np
import pandas as pd

from pipeline.control import bound as opt
from pipeline.control import bound_view as view
from pipeline.control import yardstick
from pipeline.control.metrics import infeasible_reference, ranges
from pipeline.control.plant import PlatformModel
from pipeline.control.simulate import Reference, plant_mass
from pipeline.engine.runner import StageContext, stage
from pipeline.errors import ConfigError, DataError
from pipeline.motion.names import DESIRED_COLS, ERROR_COLS, POSE_COLS, VEL_COLS
from pipeline.motion.trajectory import Trajectory

log = logging.getLogger(__name__)
STATE, DESIRED, ERROR = [*POSE_COLS, *VEL_COLS], list(DESIRED_COLS), list(ERROR_COLS)


@stage("bound", reads=("rig", "landing", "bound"), needs=("trajectory", "control"))
def run(ctx: StageContext) -> dict:
    bcfg = ctx.cfg.bound
    rig = ctx.cfg.rig
    control = ctx.metrics("control")
    states, steps = ctx.read_table("control", "states"), ctx.read_table("control", "steps")
    missing = [c for c in (*STATE, *DESIRED, *ERROR, "t") if c not in states.columns]
    if missing or "t" not in steps.columns:
        raise DataError(f"{ctx.input('control')}: states/steps tables lack columns {missing or ['t']}; rerun control")
    landing = ctx.cfg.landing.active()
    if landing is not None and landing.payload == "rigid":
        raise ConfigError("landing.payload: the bound's trajectory optimisation carries the landed drone as a point "
                          "mass only (its NLP has one inertia); run it with landing.payload=point_mass")
    model = PlatformModel(rig)
    traj = Trajectory.from_frame(ctx.read_table("trajectory", "trajectory"))
    home = np.r_[rig.home, rig.home_rpy]
    ref = Reference(traj.t, traj.pose + home, traj.vel, traj.acc).resample(float(control["plant_dt_s"]))
    t = states["t"].to_numpy()
    mask = infeasible_reference(model, ref, plant_mass(rig.mass, ref.t, landing))[:len(t)]
    period = 1.0 / float(control["rate_hz"])
    path, stick = yardstick.load(bcfg.yardstick_file, bcfg.yardstick_trajectory, "bound.yardstick_file")
    scale = yardstick.to_si(stick)
    run_time = len(t) * float(control["plant_dt_s"])
    err = states[ERROR].to_numpy()
    out = {"controller": control["controller"], "trajectory": control["trajectory"], "rate_hz": control["rate_hz"],
           "yardstick_rmse": stick, "yardstick_source": f"{path.name}: Table 4.2, {bcfg.yardstick_trajectory}",
           "controller_normalised_rmse": opt.per_dof(np.sqrt(np.mean(err**2, axis=0)) / scale)}
    out["controller_sum_sq"] = float(sum(v**2 for v in out["controller_normalised_rmse"].values()))
    win, span, skipped = opt.control_window(t, steps["t"].to_numpy(), mask, bcfg.pad_s, bcfg.max_intervals)
    if win is None:
        return {**out, "window_s": None if span is None else list(span), "sum_sq": 0.0 if span is None else None,
                "factor": None, "skipped": skipped}
    nodes, n, sl = win.nodes, win.intervals, win.samples
    rw = Reference(ref.t[sl], ref.pose[sl], ref.vel[sl], ref.acc[sl])
    problem = opt.Problem(rw.t, rw.pose, plant_mass(rig.mass, rw.t[:-1], landing), period, bcfg.substeps,
                      scale, run_time)
    try:
        every = problem.per_step
    except ValueError as exc:
        raise ConfigError(f"bound.substeps: {exc}; choose a divisor of the plant steps per period") from None
    tau_run = steps[[f"tau_{i + 1}" for i in range(rig.m)]].to_numpy()[win.k0:win.k1]
    starts = opt.starts(model, problem, states[STATE].to_numpy()[sl], tau_run, rw.pose, rw.vel, rw.acc)
    log.info("[bound] trajectory optimisation over %.2f–%.2f s (%d periods of %.3g s, IPOPT from %d starts)",
             nodes[0], nodes[-1], n, period, len(starts))
    start = time.perf_counter()
    nlp = opt.TrackingBound(model, problem, bcfg.ipopt_options(), bcfg.jit_flags())
    built = time.perf_counter()
    solved = opt.solve_starts(nlp, starts, bcfg.processes)
    solve_s = time.perf_counter() - built
    b = opt.best(list(solved.values()))
    replayed = opt.replayed(model, rw, b, problem, float(control["plant_dt_s"]), float(control["rate_hz"]), landing)
    mm = opt.minimax_bound(nlp, b, bcfg.minimax_iterations) if bcfg.minimax_iterations > 0 and b.converged else None
    seconds = time.perf_counter() - start
    inside = (t >= nodes[0]) & (t <= nodes[-1])
    achieved = np.sqrt(np.sum(err[inside] ** 2, axis=0) / len(t)) / scale
    held = np.repeat(np.vstack([b.tension, b.tension[-1]]), every * problem.substeps, axis=0)[:len(b.t)]
    ctx.table("bound", pd.DataFrame(np.column_stack([b.t, b.deviation, held]),
                                    columns=["t", *ERROR, *[f"tau_{i + 1}" for i in range(rig.m)]]))
    spans = ranges(t, mask, 2.0 * period)
    rows = view.versus(control.get("cases", []), b.sum_sq)
    ctx.figure("bound", *view.figure(ctx.read_table("control", "ideal_errors"), rows, b, solved,
                                     (float(nodes[0]), float(nodes[-1])), spans, float(control["rate_hz"])))
    return {**out, "window_s": [float(nodes[0]), float(nodes[-1])], "infeasible_s": spans, "period_s": period,
            "intervals": n, "seconds": seconds, "build_s": built - start, "solve_s": solve_s, "controllers": rows,
            **opt.summary(b, solved, problem, replayed, achieved, out["controller_sum_sq"], mm,
                          bcfg.minimax_iterations)}
