"""Figures of the workspace stage (cf. seed Figs. 3.8–3.10, Table 3.2): matplotlib, no state."""
from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

from pipeline.rig.geometry import Rig
from pipeline.rig.workspace import CaseMap

COLOURS = ListedColormap(["#2ca02c", "#d9d9d9", "#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#1f77b4"])
LABELS = ["feasible", "no tension solution", "cable-cable", "cable-platform", "frame", "mesh", "below floor"]


def case_figure(rig: Rig, positions: np.ndarray, m: CaseMap, k: int, design: str, step: float, points_max: int,
                rng: np.random.Generator) -> Figure:
    """Case k: feasible points in 3-D (drawn by ``rng``) and slices by first failed check (cf. Figs. 3.8–3.10)."""
    v = m.verdicts
    z = np.zeros(len(v["feasible"]), dtype=bool)
    reason = np.select([v["feasible"], ~v.get("static", ~z), v.get("cable_cable", z), v.get("cable_platform", z),
                        v.get("frame", z), v.get("mesh", z)], [0, 1, 2, 3, 4, 5], 6)
    fig = plt.figure(figsize=(13, 4.4))
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    pts = positions[v["feasible"]]
    pts = pts[rng.permutation(len(pts))[:points_max]]
    ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=1, c=pts[:, 2], cmap="viridis", alpha=0.5)
    ax.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)", title=f"{design.upper()} case {k} {list(m.rpy_deg)}°")
    for j, (axis, label) in enumerate(((2, "z"), (1, "y")), start=2):
        values = np.unique(positions[:, axis])
        level = values[np.argmin(np.abs(values - (rig.home[axis])))]
        sel = positions[:, axis] == level
        a, b = [i for i in range(3) if i != axis]
        xs, ys = np.unique(positions[sel, a]), np.unique(positions[sel, b])
        img = reason[sel].reshape(len(xs), len(ys)).T
        sub = fig.add_subplot(1, 3, j)
        half = step / 2.0
        sub.imshow(img, origin="lower", cmap=COLOURS, vmin=0, vmax=6, interpolation="nearest",
                   extent=(xs[0] - half, xs[-1] + half, ys[0] - half, ys[-1] + half))
        sub.set(xlabel=f"{'xyz'[a]} (m)", ylabel=f"{'xyz'[b]} (m)", title=f"slice {label} = {level:.3f} m")
    handles = [plt.Rectangle((0, 0), 1, 1, color=COLOURS(i)) for i in range(7)]
    fig.legend(handles, LABELS, loc="lower center", ncol=7, fontsize=8)
    return fig


def table_3_2_figure(cases: dict[str, Any], paper: list[float] | None, design: str, grid_step_m: float) -> Figure:
    """Feasible workspace volume per rotation case beside the seed's column (cf. Table 3.2)."""
    idx = np.arange(1, len(cases) + 1)
    fig, ax = plt.subplots(figsize=(8, 4))
    ours = [c["feasible_pct"] for c in cases.values()]
    ax.bar(idx - 0.2, ours, 0.4, label=f"this pipeline ({grid_step_m * 100:g} cm grid)")
    if paper is not None:
        ax.bar(idx + 0.2, paper, 0.4, label="seed Table 3.2")
        for i, (o, p) in enumerate(zip(ours, paper, strict=True), 1):
            ax.annotate(f"{o - p:+.1f}", (i, max(o, p) + 0.8), ha="center", fontsize=8)
    ax.plot(idx, [c["static_pct"] for c in cases.values()], "k.--", label="static only (τ ≥ 0)")
    ax.set(xlabel="case (Table 3.1)", ylabel="feasible workspace volume (%)", xticks=idx,
           title=f"Table 3.2, design {design.upper()}")
    ax.legend(fontsize=8)
    return fig


def slices_figure(positions: np.ndarray, m: CaseMap, design: str, conditions: list[str],
                  max_slices: int = 4) -> Figure:
    """The feasible map of one case in x-y slices at (up to ``max_slices``) z levels of the grid, like CASPR's
    IROS 2016 Fig. 8 (wrench-closure workspace of IPAnema 2 at z = 2, 3, 4 m)."""
    levels = np.unique(positions[:, 2])
    if len(levels) > max_slices:
        levels = levels[np.linspace(0, len(levels) - 1, max_slices).round().astype(int)]
    fig, axes = plt.subplots(1, len(levels), figsize=(4.2 * len(levels), 3.8), squeeze=False)
    for ax, level in zip(axes[0], levels, strict=True):
        sel = positions[:, 2] == level
        xs, ys = np.unique(positions[sel, 0]), np.unique(positions[sel, 1])
        img = m.verdicts["feasible"][sel].reshape(len(xs), len(ys)).T
        dx = (xs[1] - xs[0]) / 2 if len(xs) > 1 else 0.5
        dy = (ys[1] - ys[0]) / 2 if len(ys) > 1 else 0.5
        ax.imshow(img, origin="lower", cmap=ListedColormap(["#d9d9d9", "#1f77b4"]), vmin=0, vmax=1,
                  interpolation="nearest", extent=[xs[0] - dx, xs[-1] + dx, ys[0] - dy, ys[-1] + dy])
        ax.set(xlabel="x (m)", ylabel="y (m)", title=f"z = {level:g} m: {100 * img.mean():.1f} %")
    fig.suptitle(f"{design}: {' & '.join(conditions)} (blue), angles {list(m.rpy_deg)}° ({m.euler})")
    return fig
