"""The workspace map's analysis (seed Ch. 3, Table 3.2): the grid, the collision meshes, per-case metrics, the
FCL summary, the mass model, the Table 3.2 column beside the paper and the seed's design trends
(stages/workspace.py writes them)."""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.engine.artifacts import ROOT
from pipeline.errors import ConfigError
from pipeline.mcap_log import stamp
from pipeline.report.paper import paper_rows, paper_value, seed_table
from pipeline.rig import parts
from pipeline.rig.collision import Obstacle, load_mesh
from pipeline.rig.conditions import run_conditions
from pipeline.rig.families import described_parts
from pipeline.rig.geometry import Rig, RigError
from pipeline.rig.rotation import rotation_rpy
from pipeline.rig.scene import cube, entity, rig_primitives
from pipeline.rig.trends import VARIANTS, check_trends, variant
from pipeline.rig.workspace import CONTACTS, CaseMap, grid_axes, grid_positions, map_cases
from pipeline.rig.workspace_config import WorkspaceConfig

log = logging.getLogger(__name__)


def table_3_1() -> list[list[float]]:
    """The seed's rotation cases, Table 3.1 (data/paper/workspace_table_3_1.csv), [roll, pitch, yaw] deg; the
    shipped ``workspace.cases`` are these (tests/engine/test_one_source.py checks it)."""
    return [[r["roll_deg"], r["pitch_deg"], r["yaw_deg"]] for r in seed_table("workspace", "table_3_1")]


def pct(mask: np.ndarray) -> float:
    return round(100.0 * float(np.mean(mask)), 3) if mask.size else 0.0


def meshes(cfg: WorkspaceConfig) -> list[Obstacle]:
    out = []
    for i, spec in enumerate(cfg.meshes):
        path = Path(spec.path)
        try:
            out.append(load_mesh(path if path.is_absolute() else ROOT / path, spec.on_platform,
                                 np.asarray(spec.offset_m, dtype=float), spec.scale))
        except ValueError as exc:
            raise ConfigError(f"workspace.meshes.{i}.path: {exc}; give a triangle mesh (STL, OBJ, PLY)") from None
    return out


def case_metrics(m: CaseMap, applies: dict[str, bool], refined: bool) -> dict[str, Any]:
    """Share (%) of each condition (contacts: share of poses in contact) and of feasible, as in the seed's
    map; a condition the rig cannot have (no platform box, no frame members, no floor) is "not applicable"."""
    v = m.verdicts
    z = np.zeros(len(v["feasible"]), dtype=bool)
    g = lambda k: v.get(k, z)  # noqa: E731
    contact = g("cable_cable") | g("cable_platform") | g("frame") | g("mesh")
    out: dict[str, Any] = {"rpy_deg" if m.euler == "rpy" else "xyz_deg": list(m.rpy_deg),
                           "feasible_pct": pct(v["feasible"])}
    for k in ("static", "wrench_feasible", "wrench_closure", *CONTACTS, "line_cable_cable"):
        if k in v:
            out[f"{k}_pct"] = pct(v[k]) if applies.get(k, True) else "not applicable"
    if "floor" in v and applies["floor"]:
        off = v.get("feasible_without_floor", v["feasible"])
        out["feasible_floor_off_pct"], out["feasible_floor_on_pct"] = pct(off), pct(off & ~v["floor"])
    if "static" in v:
        out["feasible_wrench_pct"] = pct(g("wrench_feasible") & ~contact)
        out["feasible_line_pct"] = pct(v["static"] & ~g("line_cable_cable") & ~g("cable_platform") & ~g("frame")
                                        & ~g("mesh"))
    if "capacity_margin" in v:
        s = v["capacity_margin"][np.isfinite(v["capacity_margin"])]
        out["capacity_margin_n"] = ({"min": round(float(s.min()), 4), "median": round(float(np.median(s)), 4),
                                     "max": round(float(s.max()), 4), "poses": int(s.size)} if s.size else None)
    if "line_cable_cable" in v and "cable_cable" in v:
        out["line_vs_segment"] = {"line_only": int(np.sum(v["line_cable_cable"] & ~v["cable_cable"])),
                                  "segment_only": int(np.sum(v["cable_cable"] & ~v["line_cable_cable"]))}
    if refined:
        out["evaluated_poses"] = m.evaluated
    out["fcl"] = {"poses": m.fcl_poses, **m.fcl, "differ": m.differ}
    return out


def carried(rig: Rig, landing: dict[str, Any]) -> Rig:
    """The rig carrying the landing's drone as ``landing.payload`` models it (pipeline.rig.parts.carried): the
    workspace's gravity wrench is then that rig's, m g [e_z; (R c) x e_z] with the combined mass and CoM."""
    try:
        return parts.carried(rig, landing)
    except parts.PartsError as exc:
        raise ConfigError(str(exc)) from None


def drone_metrics(rig: Rig, carried_rig: Rig, landing: dict[str, Any]) -> bool | dict[str, Any]:
    """False for the platform alone, else the payload model and the loaded platform whose gravity the map used."""
    if carried_rig is rig:
        return False
    return {"payload": landing["payload"], "mass_kg": carried_rig.mass, "com_m": np.asarray(carried_rig.com).tolist()}


def mass_metrics(rig: Rig, rig_cfg: dict[str, Any]) -> dict[str, Any]:
    """The mass model used and the platform's mass, CoM and inertia; the parts-based ones beside a fixed mass."""
    model = (rig_cfg.get("platform") or {}).get("mass_model") or "fixed"
    out: dict[str, Any] = {"mass_model": model, "mass_kg": rig.mass, "com_m": rig.com.tolist(),
                           "inertia_kgm2": rig.inertia.tolist()}
    try:
        body = described_parts(rig_cfg) if model == "fixed" else None
    except RigError as exc:   # e.g. W1: the seed's electronics do not fit its 5 cm deck
        out["parts"] = {"error": str(exc)}
        body = None
    if body is not None:
        out["parts"] = {"mass_kg": round(body.mass, 6), "com_m": body.com.round(6).tolist(),
                        "inertia_kgm2": body.inertia.round(9).tolist(),
                        "vs_fixed_pct": round(100.0 * (body.mass / rig.mass - 1.0), 3)}
    return out


def grid(rig: Rig, cfg: WorkspaceConfig) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """Bounds (3,2) and axes of the grid, checked against the frame size, workspace.max_poses, the rig's floor
    (workspace.floor) and the refinement (workspace.refine)."""
    if cfg.floor and rig.floor_z is None:
        raise ConfigError(f"workspace.floor: rig {rig.name!r} has no floor plane (rig.frame.floor_z is null); set "
                          "workspace.floor=false or give the rig a floor (rig.frame.floor_z)")
    bounds = np.asarray(cfg.bounds_m if cfg.bounds_m is not None else rig.bounds, dtype=float)
    steps = np.asarray(cfg.axis_steps_m if cfg.axis_steps_m is not None else [cfg.grid_step_m] * 3)
    key = "workspace.axis_steps_m" if cfg.axis_steps_m is not None else "workspace.grid_step_m"
    extent = np.ptp(bounds, axis=1)
    if np.any(steps > extent + 1e-12):
        i = int(np.argmax(steps > extent + 1e-12))
        raise ConfigError(f"{key}: {steps[i]:g} m is larger than the grid's {'xyz'[i]} extent ({extent[i]:.4g} m); "
                          f"use a step of a few percent of it, e.g. {extent[i] / 45:.2g}")
    axes = grid_axes(bounds, steps, cfg.grid)
    n = int(np.prod([len(a) for a in axes]))
    if n > cfg.max_poses:
        raise ConfigError(f"workspace.max_poses: the grid has {n} poses per case, more than max_poses = "
                          f"{cfg.max_poses}; use a coarser {key}, smaller workspace.bounds_m or raise max_poses")
    if cfg.refine and min(len(a) for a in axes) < 2:
        raise ConfigError("workspace.refine: needs at least 2 grid nodes per axis; set workspace.refine=false")
    return bounds, axes


def trends(rig: Rig, own: list[float], cfg: WorkspaceConfig, frame_section: float | None) -> dict[str, Any]:
    """Map the six +-50 % variants of this rig on the coarse trend grid and check the seed's statements."""
    step = cfg.trends_grid_step_m
    positions = grid_positions(rig.bounds, step, cfg.grid)
    log.info("[workspace] trend check: D0 and six +-50 %% variants of this rig on a %g m grid", step)
    table: dict[str, list[float]] = {}
    for name in ["d0", *VARIANTS]:
        design = rig if name == "d0" else variant(rig, name)
        maps = map_cases(design, positions, cfg.cases, frame_section=frame_section, threads=cfg.threads,
                         chunk=cfg.chunk, floor=cfg.floor,
                         conditions=run_conditions(cfg.conditions, cfg.floor))
        table[name] = [pct(m.verdicts["feasible"]) for m in maps]
    columns = {d: paper_column(d, cfg.cases) for d in table}
    paper = {d: c for d, c in columns.items() if c is not None}
    checks = check_trends(table, cfg.cases, paper if len(paper) == len(columns) else None)
    return {"basis": "this rig and its six +-50 % variants (h, w, c) on the trend grid; for rig d0 these are the "
                     "seed's designs. The full-resolution check over a rig sweep: pipeline.rig.trends.check_trends",
            "grid_step_m": step, "table": table, "this_design_full_grid": own, "checks": checks,
            "holds": sum(c["holds"] for c in checks), "total": len(checks),
            "paper_holds": sum(c.get("paper_holds", False) for c in checks)}


def floor_comparison(cases: dict[str, Any], paper: list[float]) -> dict[str, Any]:
    """Table 3.2 column with and without the floor check beside the paper: mean |difference| (pp) each way."""
    on = [c["feasible_floor_on_pct"] for c in cases.values()]
    off = [c["feasible_floor_off_pct"] for c in cases.values()]
    d_on = float(np.mean(np.abs(np.subtract(on, paper))))
    d_off = float(np.mean(np.abs(np.subtract(off, paper))))
    return {"paper_pct": paper, "floor_on_pct": on, "floor_off_pct": off,
            "floor_on_mean_abs_diff_pp": round(d_on, 3), "floor_off_mean_abs_diff_pp": round(d_off, 3),
            "closer_to_paper": "floor on" if d_on < d_off else "floor off"}


def fcl_summary(maps: list[CaseMap]) -> dict[str, Any]:
    checks = sorted({k for m in maps for k in m.fcl})
    total = sum(m.fcl_poses for m in maps)
    per = {k: {f: sum(m.fcl[k][f] for m in maps) for f in ("agree", "ties", "fast_only", "fcl_only")} for k in checks}
    disagree = sum(v["fast_only"] + v["fcl_only"] for v in per.values())
    return {"sample_per_case": maps[0].fcl_poses if maps else 0, "poses": total, "checks": per,
            "disagreements": disagree, "ties": sum(v["ties"] for v in per.values()),
            "agreement_pct": round(100.0 * (1 - disagree / (total * len(checks))), 4) if total and checks else None}


def paper_column(design: str, cases: list[list[float]]) -> list[float] | None:
    """The seed's Table 3.2 column of ``design`` (data/paper/workspace.csv) when ``cases`` are the rotations of
    Table 3.1 and the paper has that design, else None."""
    if [[float(v) for v in c] for c in cases] != table_3_1():
        return None
    rows = paper_rows("workspace")
    if not any(r.match.get("design") == design for r in rows):
        return None
    return [paper_value(rows, f"cases.{k}.feasible_pct", design=design, setup="table_3_1")
            for k in range(1, len(cases) + 1)]


def table_3_2_rows(design: str, cases: dict[str, Any]) -> list[dict[str, Any]]:
    """Table 3.2's rows of this design (per case: its feasible shares, beside the paper's when it has them)."""
    paper = paper_column(design, [c["rpy_deg"] for c in cases.values()])
    rows = []
    for k, c in cases.items():
        row = {"case": int(k), "roll_deg": c["rpy_deg"][0], "pitch_deg": c["rpy_deg"][1], "yaw_deg": c["rpy_deg"][2],
               "design": design, **{key: c[key] for key in ("feasible_pct", "feasible_floor_on_pct",
                                                           "feasible_floor_off_pct", "static_pct",
                                                           "wrench_feasible_pct", "cable_cable_pct",
                                                           "cable_platform_pct", "feasible_line_pct") if key in c}}
        if paper is not None:
            row["paper_pct"] = paper[int(k) - 1]
            row["diff_pp"] = round(c["feasible_pct"] - paper[int(k) - 1], 3)
            for way in ("on", "off"):
                if f"feasible_floor_{way}_pct" in c:
                    row[f"diff_floor_{way}_pp"] = round(c[f"feasible_floor_{way}_pct"] - paper[int(k) - 1], 3)
        rows.append(row)
    return rows


def scene(rig: Rig, positions: np.ndarray, case1: CaseMap, points_max: int, frame_section: float | None,
          step: float) -> list[dict[str, Any]]:
    """foxglove.SceneUpdate entities: frame edges, cables and platform at the home pose, at most ``points_max``
    feasible points of case 1 as cubes."""
    I3 = np.eye(3)
    ts = stamp(0.0)
    rig_at_home = rig_primitives(rig, rig.home, rotation_rpy(rig.home_rpy)[0], frame_thickness=frame_section or 0.005,
                                 cable_thickness=rig.cable_diameter)
    feasible = positions[case1.verdicts["feasible"]]
    keep = np.random.default_rng(0).permutation(len(feasible))[:points_max]
    size = np.full(3, step / 2)
    green = {"r": 0.1, "g": 0.7, "b": 0.2, "a": 0.35}
    return [
        entity("frame", ts, lines=[rig_at_home["frame"]]),
        entity("cables_home", ts, lines=[rig_at_home["cables"]]),
        entity("platform_home", ts, cubes=[rig_at_home["platform"]]),
        entity("feasible_case1", ts, cubes=[cube(q, I3, size, green) for q in feasible[keep]],
               metadata=[{"key": "rpy_deg", "value": str(list(case1.rpy_deg))},
                         {"key": "shown", "value": f"{len(keep)} of {len(feasible)}"}]),
    ]


def summary(rig: Rig, cfg: WorkspaceConfig, positions: np.ndarray, maps: list[CaseMap], applies: dict[str, bool],
            table_3_1_setup: bool) -> dict[str, Any]:
    """The per-case metrics and what sums them: line vs segment distance, the refinement, Table 3.2 against the
    paper (floor on/off), the seed's trends (cube family, rpy cases)."""
    cases = {str(k): case_metrics(m, applies, cfg.refine) for k, m in enumerate(maps, 1)}
    out: dict[str, Any] = {"cases": cases, "fcl": fcl_summary(maps)}
    if all("line_vs_segment" in c for c in cases.values()):
        out["line_vs_segment"] = {k: sum(c["line_vs_segment"][k] for c in cases.values())
                                  for k in ("line_only", "segment_only")}
    if cfg.refine:
        out["refine"] = {"levels": cfg.refine_levels, "evaluated_poses": sum(m.evaluated for m in maps),
                         "grid_poses": len(positions) * len(maps)}
    paper = paper_column(rig.name, cfg.cases) if table_3_1_setup else None
    if paper is not None and applies["floor"]:
        out["table_3_2"] = floor_comparison(cases, paper)
    if cfg.trends_grid_step_m > 0 and rig.params and cfg.euler == "rpy":   # the seed's trends: cube family
        out["trends"] = trends(rig, [c["feasible_pct"] for c in cases.values()], cfg, cfg.frame_member_m or None)
    return out
