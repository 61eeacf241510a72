"""Fusion stage (seed §4.2–4.3, §8.1): the hardware twin at 1 Hz and 10 Hz updates, and Kalman tension fusion.

Runs the twin (pipeline/sensing/twin.py) for the configured (update_hz, feedback) and, on the same noise draw, the
seed's two tests with load-cell and fused feedback and 10 Hz with the true tension (the oracle), plus with
``sensors.ablation`` the loop regimes of ``sensors.regimes`` (experiment.plan); the two tests are repeated with each
seed of ``sensors.nis_seeds`` for the filters' consistency tests (experiment.consistency) — every run in one lockstep
batch (twin.simulate_twins) — and run on the plant alone for the seed's eight numbers (hardware.hardware_tests).
Writes twin.parquet, runs.csv, fusion.mcap, the figures (figures.fusion_figures) and metrics.json (the configured run
at the top level, every run under ``runs``).
"""
from __future__ import annotations

import logging
from dataclasses import replace
from functools import partial

import pandas as pd

from pipeline.control.factory import make_controller
from pipeline.engine.keys import finite_or_none
from pipeline.engine.runner import StageContext, stage
from pipeline.errors import StageError
from pipeline.sensing import experiment as ex
from pipeline.sensing.desired import desired_source
from pipeline.sensing.evaluate import HARDWARE_KEYS
from pipeline.sensing.figures import fusion_figures
from pipeline.sensing.hardware import hardware_tests, state_feedback
from pipeline.sensing.loadcell_model import noise_grams
from pipeline.sensing.modes import ESTIMATORS
from pipeline.sensing.records import twin_table, write_mcap
from pipeline.sensing.setup import twin_setup
from pipeline.sensing.twin import simulate_twins

log = logging.getLogger(__name__)


@stage("fusion", reads=("rig", "sensors", "controller"), needs=("calibration", "trajectory"))
def run(ctx: StageContext) -> dict:
    s, ccfg = ctx.cfg.sensors, ctx.cfg.controller
    ts = twin_setup(ctx.cfg.rig, s, ctx.cfg.plain["rig"]["cable"], ctx.metrics("calibration"),
                    ctx.input("calibration") / "metrics.json", ctx.read_table("trajectory", "trajectory"),
                    ctx.input("trajectory") / "trajectory.parquet")
    rig, base = ts.rig, ts.base
    plan = ex.plan(base, s)
    other = ex.other_unit(s.loadcell.noise_unit)
    cells = {s.loadcell.noise_unit: ts.loadcells,
             other: replace(ts.loadcells, noise_g=noise_grams(s.loadcell.noise_sigma, other))}
    desired = {src: desired_source(src, ccfg, rig, ts.model, ts.traj.t, ts.ref)
               for src in sorted({r.source for r in plan.values()} | {"model"})}
    jobs = ex.batch(plan, s)
    log.info("[fusion] %d twin runs in one lockstep batch", len(jobs))
    results = dict(zip([name for name, _, _ in jobs], simulate_twins(
        rig, ts.model, [desired[r.source](r.params.update_hz) for _, r, _ in jobs],
        [cells[r.noise_unit] for _, r, _ in jobs], [r.params for _, r, _ in jobs], ts.traj.t, ts.ref,
        [ctx.rng(seed) for *_, seed in jobs], ts.dyn, [r.estimate for _, r, _ in jobs], ts.fk), strict=True))
    runs = {name: results[name] for name in plan}
    for name, res in runs.items():
        if not res.completed:
            log.warning("[fusion] run %s stopped at t = %.3f s (state non-finite or outside the frame)", name,
                        res.stop_time)
    scores = {name: {**ex.score(res, plan[name].params, rig), "desired_source": plan[name].source,
                     "pid_tau_c_factor": plan[name].params.pid.tau_c_factor} for name, res in runs.items()}
    pname = ex.run_name(s)
    if not runs[pname].completed:
        raise StageError(f"fusion: twin state (run {pname}) non-finite or outside the frame at "
                         f"t = {runs[pname].stop_time:.3f} s")
    paper_rmse, paper_nrmse = ex.paper_tracking()
    metrics = ex.summary(scores, s, base, ctx.metrics("trajectory").get("name", ""), paper_rmse, paper_nrmse)
    metrics["consistency"] = ex.consistency(ex.by_rate(results, s))
    log.info("[fusion] Kalman consistency on the twin (averaged NIS, NEES, whiteness): %s",
             {f: {hz: c["passed"] for hz, c in v.items()} for f, v in metrics["consistency"].items()})
    profile = desired["model"](1.0)
    closed = (lambda hz: state_feedback(partial(make_controller, replace(ccfg, rate_hz=hz), rig, ts.model),
                                        ts.traj.t, ts.ref)) if s.desired_source == "twin" else None
    metrics["hardware"] = hardware_tests(rig, ts.model, ts.dyn, base, ts.loadcells,
                                         lambda t: profile(t, None, None), ts.traj.t, ts.ref, s.hardware_seeds,
                                         bool(s.uncertain), closed)
    metrics["fitted_on"] = metrics["hardware"]["fitted_on"]
    for name, fig, caption in fusion_figures(runs, scores, metrics, rig, paper_rmse, pname, ESTIMATORS, HARDWARE_KEYS,
                                             s.name, bool(s.uncertain)):
        ctx.figure(name, fig, caption)
    ctx.table("twin", twin_table(runs[pname]))
    ctx.csv("runs", pd.json_normalize([{"run": n, **finite_or_none(sc)} for n, sc in scores.items()]))
    with ctx.mcap() as mcap:
        write_mcap(mcap, runs[pname], ex.fused_name(base))
    return finite_or_none(metrics)
