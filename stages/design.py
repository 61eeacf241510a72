"""Stage `design`: the design search of issue 17 (pipeline/design/) -- an Optuna study over platform sizes and
attachment patterns on the paper's frame, its Pareto finalists re-evaluated at 1 cm beside Table 3.2's designs."""
from __future__ import annotations

import logging
import time
from dataclasses import asdict, replace
from typing import Any

import optuna
import pandas as pd
from omegaconf import OmegaConf

from pipeline.design import figures, objectives, search, space, study
from pipeline.design.config import DesignConfig
from pipeline.engine.runner import StageContext, code_digest, stage
from pipeline.motion.params import from_params
from pipeline.rig.workspace import grid_positions

log = logging.getLogger(__name__)


@stage("design", reads=("rig", "workspace.cases", "workspace.frame_member_m", "workspace.grid",
                       "workspace.drone_on_deck", "trajectory",
                       "landing.mass_kg", "landing.time_s", "landing.payload", "landing.drone", "design"),
       on_request=True)
def run(ctx: StageContext) -> dict[str, Any]:
    cfg: DesignConfig = ctx.cfg.design
    ws, lcfg = ctx.cfg.plain["workspace"], ctx.cfg.plain["landing"]
    rig_cfg, base_rig, ref, rng = ctx.cfg.plain["rig"], ctx.cfg.rig, cfg.reference, cfg.ranges
    base = study.base(cfg, rig_cfg, base_rig)
    drone, margin = study.drone(cfg, lcfg)
    on_deck = study.on_deck(ws, lcfg)
    names = list(cfg.objectives)
    reference = objectives.scaled_rotations(from_params(ctx.cfg.trajectory), ref.rotation_scale)

    def setup(step: float, stride: int, builder: bool = True) -> search.Setup:
        return search.Setup(base, grid_positions(base_rig.bounds, step, ws["grid"]), ws["cases"],
                            ws["frame_member_m"] or None, reference, ref.tension_min, ref.tension_max, stride,
                            (float(lcfg["mass_kg"]), float(lcfg["time_s"])), drone, lcfg["payload"], builder, margin,
                            on_deck=on_deck)

    fingerprint = {"design": {k: v for k, v in asdict(cfg).items() if k not in study.SEARCH_ONLY}, "rig": rig_cfg,
                   "workspace": ws, "trajectory": ctx.cfg.trajectory.as_dict(), "landing": lcfg,
                   "code": code_digest("pipeline.design.search")}
    name = search.study_name(fingerprint)
    path, optuna_study = study.storage(cfg, name, names)
    sp = search.Space(rng.pair("width_m"), rng.pair("height_m"), rng.pair("attach_offset_frac"), tuple(cfg.patterns),
                      cfg.pulley_travel_m)
    budget = search.Budget(cfg.n_trials, cfg.workers, cfg.seed, cfg.startup_trials,
                           cfg.constraints.worst_case_pct_min, cfg.constraints.reference_infeasible_pct_max)
    paper = study.paper_designs(base_rig)
    enqueue = [search.params_of(d, sp) for d in paper.values() if study.inside(d, sp)] if "cross" in sp.patterns else []
    before = sum(t.state == optuna.trial.TrialState.COMPLETE for t in optuna_study.get_trials(deepcopy=False))
    log.info("[design] study %s in %s: %d trials stored, budget %d, %d workers", name, path, before, cfg.n_trials,
             cfg.workers)
    start = time.perf_counter()
    evaluated, trials, front, constraints_met = study.search_front(
        optuna_study, sp, names, budget, study.with_lead(setup(cfg.grid_step_m, ref.stride), paper, names), enqueue)
    search_s = time.perf_counter() - start
    chosen = search.finalists(front, cfg.finalists_max, names)
    final_designs = {f"opt_t{t.number:04d}": search.design_of(t.params) for t in chosen}
    start = time.perf_counter()
    held_cases = study.held_out_cases(ctx.cfg.trajectory.as_dict(), cfg.held_out_orientations, cfg.seed)
    held_setup = replace(setup(cfg.final_grid_step_m, len(reference.t), builder=False), cases=held_cases)
    final_setup = setup(cfg.final_grid_step_m, ref.final_stride, builder=False)
    final, reading, verdict = study.finals(final_setup, held_setup, paper, final_designs, cfg.workers)
    final_s = time.perf_counter() - start
    _write(ctx, trials, names, chosen, final_designs, final, reading, base, verdict, cfg, paper, final_setup)
    return study.metrics(name, path, names, constraints_met, trials, evaluated, before, search_s, final_s, cfg,
                         front, final_designs, chosen, final, reading, paper, verdict, on_deck is not None)


def _write(ctx: StageContext, trials: list, names: list[str], chosen: list, final_designs: dict[str, space.Design],
           final: dict[str, Any], reading: dict[str, Any], base: space.Base, verdict: dict[str, Any],
           cfg: DesignConfig, paper: dict[str, space.Design], final_setup: search.Setup) -> None:
    ctx.csv("trials", pd.DataFrame(study.trials_rows(trials, names)))
    ctx.csv("finalists_vs_table_3_2", pd.DataFrame(study.finalists_rows(final, reading, paper, verdict)))
    conf = ctx.out / "conf" / "rig"
    conf.mkdir(parents=True, exist_ok=True)
    for n, d in final_designs.items():
        rig = space.design_rig(n, d, base)
        about = ", ".join(f"{k} {v}" for k, v in space.describe(d).items())
        (conf / f"{n}.yaml").write_text(f"# Design-search finalist {n} (study {cfg.storage}): {about}\n"
                                        + OmegaConf.to_yaml(OmegaConf.create(space.rig_config(n, d, rig, base.parts))))
        box = search.carried_box(rig, final_setup)
        ctx.figure(f"rig_{n}", figures.rig_figure(rig, n, d.kinds, box),
                   f"Finalist {n}: the rig at home (frame, cables, platform) and its platform with the attachment "
                   f"point of each cable (w = {d.width * 1e3:.1f} mm, h = {d.height * 1e3:.1f} mm, "
                   f"c = {d.attach_offset * 1e3:.1f} mm); blue: the landed rigid drone's box, if any.")
    pts, front, labelled, finals = study.pareto_points(trials, names, paper, final_designs, chosen)
    ref = cfg.reference
    ctx.figure("pareto_front", figures.pareto_figure(pts, front, labelled, finals, cfg.grid_step_m),
               f"Design search: every trial's worst-case feasible workspace ({cfg.grid_step_m * 100:g} cm grid, "
               "floor included) against the share of the demanding reference (Table 4.1 with rotations "
               f"×{ref.rotation_scale}, {ref.tension_min}–{ref.tension_max} N) that is not wrench-feasible; the "
               "Pareto front, the seven Table 3.2 designs and the finalists.")
