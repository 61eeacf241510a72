"""The ``workspace`` group's typed config: the feasible-workspace map of seed Ch. 3 (grid, Table 3.1 rotation
cases, FCL check; pipeline/rig/workspace.py, pipeline/rig/workspace_report.py, stages/workspace.py). Values and
their meaning in conf/workspace/default.yaml. (grid_step_m against the frame size is checked with the rig:
pipeline.rig.workspace_report.grid.)"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omegaconf import MISSING

from pipeline.engine.artifacts import ROOT
from pipeline.engine.fields import setting
from pipeline.errors import non_negative, positive, require
from pipeline.rig.conditions import COLUMNS, CONDITIONS

GROUP = "workspace"


@dataclass
class Mesh:
    """One entry of ``workspace.meshes``. No YAML holds an entry's defaults, so the optional keys default here."""

    path: str = MISSING          # mesh file trimesh can read (STL, OBJ, PLY, ...); relative to the project root
    on_platform: bool = True         # True: carried by the platform (body frame, e.g. a payload); False: world
    offset_m: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # added after scaling
    scale: float = 1.0               # mesh units -> m


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


@dataclass
class WorkspaceConfig:
    bounds_m: Any = MISSING         # [[x0, x1], [y0, y1], [z0, z1]] of the grid; null: the rig's frame box
    grid_step_m: float = MISSING    # spacing of the platform-centre grid
    axis_steps_m: Any = MISSING     # [sx, sy, sz] per-axis spacing overriding grid_step_m; null: grid_step_m
    max_poses: int = MISSING        # largest grid per case
    euler: str = MISSING            # rpy: cases are [roll, pitch, yaw] (R = Rz Ry Rx); xyz: CASPR's R = Rx Ry Rz
    conditions: list[str] = MISSING  # conditions ANDed into "feasible" (pipeline.rig.conditions.CONDITIONS)
    columns: list[str] = MISSING    # further conditions/columns computed and written (pipeline.rig.conditions.COLUMNS)
    floor: bool = MISSING           # the platform may not go below the rig's floor plane (needs rig floor_z)
    required_wrench: list[float] = MISSING  # half-widths [Fx, Fy, Fz, Mx, My, Mz] (N, N m) around gravity
    drone_on_deck: bool = MISSING   # gravity of the platform carrying the landing's drone (landing.payload's model)
    refine: bool = MISSING          # coarse grid refined where feasibility changes
    refine_levels: int = MISSING    # coarse grid = every 2^levels-th node
    grid: str = MISSING             # cells: cell centres (volume fractions); nodes: grid nodes incl. faces
    # [roll, pitch, yaw] deg per case (typed loosely: OmegaConf rejects ints in a nested float list; checked below)
    cases: list[Any] = MISSING
    fcl_sample: int = MISSING       # random grid poses per case checked against FCL
    seed: int = MISSING             # draws the FCL sample
    frame_member_m: float = MISSING  # side of the square frame members (0: no members)
    meshes: list[Mesh] = MISSING    # extra collision meshes (payload, ...)
    trends_grid_step_m: float = MISSING  # grid for the +-50 % design variants of the trend check (0: off)
    threads: int = setting()        # worker threads of the map (keys nothing)
    chunk: int = setting()          # poses per vectorised block (memory ~ 4 kB per pose; keys nothing)
    mcap_points_max: int = MISSING  # feasible points of case 1 drawn as cubes in the MCAP (subsampled)
    figure_points_max: int = MISSING  # points per 3-D scatter figure (subsampled)

    def __post_init__(self) -> None:
        c = vars(self)
        positive(c, GROUP, "grid_step_m")
        if self.bounds_m is not None:
            b = self.bounds_m
            ok = isinstance(b, list) and len(b) == 3 and all(
                isinstance(r, list) and len(r) == 2 and all(_num(v) for v in r) for r in b)
            require(ok, "workspace.bounds_m", f"must be [[x0, x1], [y0, y1], [z0, z1]] in m (or null), got {b}")
            for axis, (lo, hi) in zip("xyz", b, strict=True):
                require(lo < hi, "workspace.bounds_m",
                        f"{axis}0 = {lo} >= {axis}1 = {hi}; give each axis as [low, high]")
        if self.axis_steps_m is not None:
            s = self.axis_steps_m
            require(isinstance(s, list) and len(s) == 3 and all(_num(v) and v > 0 for v in s),
                    "workspace.axis_steps_m", f"must be three spacings [sx, sy, sz] > 0 in m (or null), got {s}")
        require(self.euler in ("rpy", "xyz"), "workspace.euler", f"must be 'rpy' or 'xyz', got {self.euler!r}")
        for key, allowed in (("conditions", CONDITIONS), ("columns", COLUMNS)):
            bad = [k for k in c[key] if k not in allowed]
            require(not bad, f"workspace.{key}", f"unknown condition(s) {bad}; choose from {list(allowed)}")
        require(len(self.conditions) > 0, "workspace.conditions", "must name at least one condition, e.g. [static]")
        w = self.required_wrench
        require(len(w) == 6 and all(_num(v) for v in w), "workspace.required_wrench",
                f"must be six half-widths [Fx, Fy, Fz, Mx, My, Mz] (N, N m), got {list(w)}")
        require(all(v >= 0 for v in w), "workspace.required_wrench",
                f"half-widths must be >= 0 (a box around the gravity wrench), got {list(w)}")
        for key in ("max_poses", "refine_levels"):
            require(isinstance(c[key], int) and c[key] >= 1, f"workspace.{key}",
                    f"must be an integer >= 1, got {c[key]!r}")
        require(self.grid in ("cells", "nodes"), "workspace.grid", f"must be 'cells' or 'nodes', got {self.grid!r}")
        non_negative(c, GROUP, "frame_member_m", "trends_grid_step_m")
        require(isinstance(self.cases, list) and len(self.cases) > 0, "workspace.cases",
                "must be a non-empty list of [roll, pitch, yaw] in degrees")
        for i, case in enumerate(self.cases):
            ok = isinstance(case, list) and len(case) == 3 and all(_num(a) for a in case)
            require(ok, f"workspace.cases.{i}", f"must be three numbers [roll, pitch, yaw] in degrees, got {case}")
        for key in ("fcl_sample", "threads", "chunk", "mcap_points_max", "figure_points_max", "seed"):
            lo = 1 if key in ("threads", "chunk") else 0
            require(isinstance(c[key], int) and c[key] >= lo, f"workspace.{key}",
                    f"must be an integer >= {lo}, got {c[key]!r}")
        for i, mesh in enumerate(self.meshes):
            path = Path(mesh.path) if Path(mesh.path).is_absolute() else ROOT / mesh.path
            require(bool(mesh.path) and path.is_file(), f"workspace.meshes.{i}.path",
                    f"mesh file {mesh.path!r} does not exist; give an STL/OBJ/PLY path relative to the project root")
            positive(vars(mesh), f"workspace.meshes.{i}", "scale")
            require(len(mesh.offset_m) == 3, f"workspace.meshes.{i}.offset_m", "must be three numbers [x, y, z] in m")


Schema = WorkspaceConfig
