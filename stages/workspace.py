"""Stage `workspace`: feasible-workspace map of one rig design (seed Ch. 3, Table 3.2, Figs 3.8-3.10). The
analysis is pipeline/rig/workspace.py (the map) and pipeline/rig/workspace_report.py (its metrics)."""
from __future__ import annotations

import logging
import time
from typing import Any

import numpy as np
import pandas as pd

from pipeline.engine.runner import StageContext, stage
from pipeline.rig import workspace_report as report
from pipeline.rig.collision import CollisionScene, frame_members
from pipeline.rig.conditions import run_conditions
from pipeline.rig.figures import case_figure, slices_figure, table_3_2_figure
from pipeline.rig.workspace import map_cases, mesh_positions
from pipeline.rig.workspace_config import WorkspaceConfig

log = logging.getLogger(__name__)
FIGURES = {1: "3.8", 2: "3.9", 6: "3.10"}   # case -> seed figure it mirrors


@stage("workspace", reads=("rig", "workspace"),
       reads_if={"landing.mass_kg": "workspace.drone_on_deck=True", "landing.payload": "workspace.drone_on_deck=True",
                 "landing.drone": "workspace.drone_on_deck=True"})
def run(ctx: StageContext) -> dict[str, Any]:
    cfg: WorkspaceConfig = ctx.cfg.workspace
    rig = ctx.cfg.rig
    carried = report.carried(rig, ctx.cfg.plain["landing"]) if cfg.drone_on_deck else rig
    bounds, axes = report.grid(rig, cfg)
    frame_section, meshes = cfg.frame_member_m or None, report.meshes(cfg)
    obstacles = ((frame_members(rig.bounds, frame_section),) if frame_section else ()) + tuple(meshes)
    positions, conditions = mesh_positions(axes), run_conditions(cfg.conditions, cfg.floor)
    log.info("[workspace] %s: %d positions x %d cases, conditions %s, FCL sample %d per case", rig.name,
             len(positions), len(cfg.cases), conditions, cfg.fcl_sample)
    start = time.perf_counter()
    maps = map_cases(carried, positions, cfg.cases, frame_section=frame_section,
                     scene=CollisionScene(rig, obstacles) if meshes else None, fcl_sample=cfg.fcl_sample,
                     rng=ctx.rng(cfg.seed), threads=cfg.threads, chunk=cfg.chunk, euler=cfg.euler, floor=cfg.floor,
                     conditions=conditions,
                     evaluate=[c for c in cfg.columns if c != "floor" or rig.floor_z is not None],
                     required_wrench=np.asarray(cfg.required_wrench, dtype=float),
                     refine_levels=cfg.refine_levels if cfg.refine else 0, axes=axes)
    seconds = time.perf_counter() - start
    applies = {"cable_platform": rig.platform_box is not None, "frame": frame_section is not None,
               "mesh": bool(meshes), "floor": rig.floor_z is not None}
    table_3_1_setup = cfg.euler == "rpy" and report.paper_column("d0", cfg.cases) is not None
    s = report.summary(rig, cfg, positions, maps, applies, table_3_1_setup)
    cases = s.pop("cases")
    metrics: dict[str, Any] = {
        "design": rig.name, "cable_set": ctx.cfg.plain["rig"].get("cable_set"),
        **({"body": f"{rig.params['body']} ({rig.mass:g} kg)"} if "body" in rig.params else {}),
        "setup": "table_3_1" if table_3_1_setup else "custom",
        "grid_step_m": cfg.grid_step_m, "axis_steps_m": cfg.axis_steps_m, "grid": cfg.grid,
        "bounds_m": bounds.tolist(), "poses": len(positions), "euler": cfg.euler,
        "conditions": conditions, "floor": cfg.floor, "required_wrench": cfg.required_wrench,
        "not_applicable": sorted(k for k, ok in applies.items() if not ok),
        "capacity_margin_normalisation": "tension space (N): the largest delta with every cable within "
                                         "[min + delta, max - delta] at every required wrench; NaN where not static",
        "cases": cases, "seconds": round(seconds, 3), "fcl": s.pop("fcl"),
        "rig": report.mass_metrics(rig, ctx.cfg.plain["rig"]),
        "drone_on_deck": cfg.drone_on_deck and report.drone_metrics(rig, carried, ctx.cfg.plain["landing"]),
        **s,
    }
    for k, m in enumerate(maps, 1):
        cols = {"x": positions[:, 0], "y": positions[:, 1], "z": positions[:, 2]}
        cols.update({c: v for c, v in m.verdicts.items() if c not in ("feasible", "feasible_without_floor")})
        ctx.table(f"points_case{k}", pd.DataFrame({**cols, "feasible": m.verdicts["feasible"]}))
    if table_3_1_setup or maps[0].euler == "rpy":
        ctx.csv("table_3_2", pd.DataFrame(report.table_3_2_rows(rig.name, cases)))
    with ctx.mcap() as mcap:
        mcap.write("/workspace/scene", "foxglove.SceneUpdate", {"deletions": [], "entities": report.scene(
            rig, positions, maps[0], cfg.mcap_points_max, frame_section, cfg.grid_step_m)}, 0.0)
    _figures(ctx, rig, positions, maps, cfg, cases)
    return metrics


def _figures(ctx: StageContext, rig: Any, positions: np.ndarray, maps: list, cfg: WorkspaceConfig,
             cases: dict[str, Any]) -> None:
    design = rig.name
    if not rig.params or cfg.euler != "rpy":   # not the seed's cube family: slices of each case's map
        conditions = run_conditions(cfg.conditions, cfg.floor)
        for k, m in enumerate(maps, 1):
            ctx.figure(f"slices_case{k}", slices_figure(positions, m, design, conditions),
                       f"{design}: poses meeting {' and '.join(conditions)} at {cfg.euler} angles "
                       f"{list(m.rpy_deg)}° in z slices (cf. CASPR IROS 2016 Fig. 8).")
        return
    rng = np.random.default_rng(0)
    for k, number in FIGURES.items():
        if k <= len(maps):
            m = maps[k - 1]
            ctx.figure(f"fig_3_{number.split('.')[1]}_case{k}",
                       case_figure(rig, positions, m, k, design, cfg.grid_step_m, cfg.figure_points_max, rng),
                       f"Feasible workspace of {design.upper()}, case {k} (rpy {list(m.rpy_deg)}°): 3-D view and "
                       f"slices through the frame centre, coloured by the first failed check (cf. Fig. {number}).")
    paper = report.paper_column(design, [c["rpy_deg"] for c in cases.values()])
    ctx.figure("table_3_2", table_3_2_figure(cases, paper, design, cfg.grid_step_m),
               f"Table 3.2 column of {design.upper()}: feasible workspace volume per rotation "
               "case, this pipeline beside the seed (differences in percentage points).")
