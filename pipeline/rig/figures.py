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

COLOURS = ListedColormap(["#2ca02c", "#d9d9d9", "#d62728", "#ff7f0e", "#9467bd", "#8c564b"])
LABELS = ["feasible", "no tension solution", "cable-cable", "cable-platform", "frame", "mesh"]


def case_figure(rig: Rig, positions: np.ndarray, m: CaseMap, k: int, design: str, step: float, points_max: int,
                rng: np.random.Generator) -> Figure:
    """Case k: feasible points in 3-D (drawn by ``rng``) and slices by first failed check (cf. Figs. 3.8–3.10)."""
    v = m.verdicts
    reason = np.select([v["feasible"], ~v["static"], v["cable_cable"], v["cable_platform"], v["frame"]],
                       [0, 1, 2, 3, 4], 5)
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
        sub.imshow(img, origin="lower", cmap=COLOURS, vmin=0, vmax=5, interpolation="nearest",
                   extent=[xs[0] - half, xs[-1] + half, ys[0] - half, ys[-1] + half])
        sub.set(xlabel=f"{'xyz'[a]} (m)", ylabel=f"{'xyz'[b]} (m)", title=f"slice {label} = {level:.3f} m")
    handles = [plt.Rectangle((0, 0), 1, 1, color=COLOURS(i)) for i in range(6)]
    fig.legend(handles, LABELS, loc="lower center", ncol=6, fontsize=8)
    return fig


def table_3_2_figure(cases: dict[str, Any], paper: list[float] | None, design: str, grid_step_m: float) -> Figure:
    """Feasible workspace volume per rotation case beside the seed's column (cf. Table 3.2)."""
    idx = np.arange(1, len(cases) + 1)
    fig, ax = plt.subplots(figsize=(8, 4))
    ours = [c["feasible_pct"] for c in cases.values()]
    ax.bar(idx - 0.2, ours, 0.4, label=f"this pipeline ({grid_step_m * 100:g} cm grid)")
    if paper is not None:
        ax.bar(idx + 0.2, paper, 0.4, label="seed Table 3.2")
        for i, (o, p) in enumerate(zip(ours, paper), 1):
            ax.annotate(f"{o - p:+.1f}", (i, max(o, p) + 0.8), ha="center", fontsize=8)
    ax.plot(idx, [c["static_pct"] for c in cases.values()], "k.--", label="static only (τ ≥ 0)")
    ax.set(xlabel="case (Table 3.1)", ylabel="feasible workspace volume (%)", xticks=idx,
           title=f"Table 3.2, design {design.upper()}")
    ax.legend(fontsize=8)
    return fig
