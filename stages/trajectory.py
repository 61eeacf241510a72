"""Trajectory stage (seed §4.1.1): the desired platform motion — periodic (Table 4.1) or the FFG-7 ship model.

Writes trajectory.parquet (the contract table), components.parquet (ship model: the wave components that
reproduce the run exactly), trajectory.mcap (desired pose in "world" and a plot channel, ~100 Hz), the
Fig. 4.3-style plot, the envelope against the paper, and metrics (pipeline/motion/report.py): peak-to-peak ranges
(the NRMSE normaliser of Table 4.2) and the share of poses the workspace checks find feasible under the run's
workspace conditions.
"""
from __future__ import annotations

import logging

import numpy as np

from pipeline.engine.artifacts import ROOT
from pipeline.engine.runner import StageContext, stage
from pipeline.motion import report
from pipeline.motion.config import TrajectoryConfig
from pipeline.motion.figures import envelope_figure, motion_figure
from pipeline.motion.params import Generated, generate
from pipeline.motion.sampling import decimation
from pipeline.ship import store
from pipeline.ship import trajectory as bem_trajectory
from pipeline.ship.figures import operability_figure

log = logging.getLogger(__name__)
PAPER = ROOT / "data" / "paper" / "trajectory.csv"
LOG_RATE_HZ = 100.0  # MCAP and workspace checks: every decimation(rate, dt)-th sample


def _bem(ctx: StageContext, config: TrajectoryConfig) -> tuple[Generated, dict]:
    """kind ship_bem: the deck-point trajectory from the hydro stage's model, its deck.* statistics, the
    spectral-vs-time RMS check and the operability polar figure."""
    ship, params = ctx.cfg.ship, config.as_dict()
    model = store.load(ctx.input("hydro"), ship.g_m_s2)
    r = bem_trajectory.deck_point(ship.as_dict(), np.asarray(ctx.metrics("hydro")["hydrostatics"]["cog_m"]))
    gen = bem_trajectory.generate(params, model, r)
    stats, grid = bem_trajectory.deck_statistics(params, ship.as_dict(), model, r)
    check = bem_trajectory.rms_check(params, model, r, ship.deck.rms_record_s, ship.deck.rms_dt_s)
    sea = params["ship"]["sea"]
    ctx.figure("operability", operability_figure(grid["heading_deg"], grid["speed_kn"], grid["roll"], grid["pitch"],
                                                 grid["ok"], stats["limits"]),
               f"Operability at the {ship.deck.name} of {ship.name} in this sea (H_s {sea['hs_m']} m, T_p "
               f"{sea['modal_period_s']} s): significant single amplitudes of roll and pitch over wave heading × "
               "speed, from the RAOs and the spectrum")
    return gen, {"deck": {"point_m": ship.deck.point_m, **stats}, **check}


@stage("trajectory", reads=("trajectory", "rig", "workspace.conditions", "workspace.floor", "workspace.chunk"),
       needs_if={"hydro": "trajectory.kind=ship_bem"}, reads_if={"ship": "trajectory.kind=ship_bem"})
def run(ctx: StageContext) -> dict:
    config: TrajectoryConfig = ctx.cfg.trajectory
    gen, extra = _bem(ctx, config) if config.kind == "ship_bem" else (generate(config), {})
    traj = gen.trajectory
    report.check_finite(traj)
    ctx.table("trajectory", traj.to_frame())
    if gen.components is not None:
        ctx.table("components", gen.components.to_frame())

    rig, ws = ctx.cfg.rig, ctx.cfg.workspace
    idx = np.arange(0, traj.t.size, decimation(LOG_RATE_HZ, config.dt_s))
    checks, bad = report.workspace_check(rig, traj, idx, list(ws.conditions), ws.floor, ws.chunk)
    if bad:
        spans = ", ".join(f"{a:.2f}–{b:.2f} s" for a, b in bad[:10]) + (" …" if len(bad) > 10 else "")
        log.warning("[trajectory] %s leaves the workspace of rig %s at %d of %d poses: %s", traj.name,
                    rig.name, int((~checks["feasible"]).sum()), checks["feasible"].size, spans)
    metrics = report.metrics(traj, gen, config, checks, bad, extra)
    ctx.figure("fig_4_3", motion_figure(traj, bad),
               f"Desired platform motion '{traj.name}' (cf. Fig. 4.3): offsets from the home pose; "
               f"red spans: poses outside the workspace of rig {rig.name}")
    ctx.figure("envelope", envelope_figure(traj.name, metrics["range"], report.linear_envelope(gen, metrics),
                                           report.paper_ranges(PAPER, metrics)),
               f"Peak-to-peak envelope of '{traj.name}' against the paper's ranges (Table 4.1, or implied by "
               "Table 4.2 as RMSE / NRMSE for the ship model)")
    with ctx.mcap() as log_file:
        report.write_mcap(log_file, traj, rig.home, idx)
    return metrics
