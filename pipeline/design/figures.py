"""Figures of the design search: the Pareto front and each finalist's platform and cables at home."""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from pipeline.rig.geometry import Rig  # noqa: E402
from pipeline.rig.scene import cable_segments, frame_segments  # noqa: E402


def box_corners(half: np.ndarray) -> np.ndarray:
    """(8,3) corners of the box with half extents ``half`` (index bits: x, y, z)."""
    s = np.array(np.meshgrid([-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0], indexing="ij")).reshape(3, -1).T
    return s * np.asarray(half, dtype=float)


FACES = ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5))
"""Faces of box_corners' 8 corners (index bits x, y, z)."""


def pareto_figure(points: np.ndarray, front: np.ndarray, labelled: Mapping[str, tuple[float, float]],
                  finals: Mapping[str, tuple[float, float]], grid_m: float) -> Figure:
    """All trials (worst-case feasible %, reference infeasible %), the front, the paper's designs and the
    finalists (their search-grid values)."""
    fig, ax = plt.subplots(figsize=(7.5, 5))
    ax.scatter(points[:, 0], points[:, 1], s=10, c="0.7", label="trials")
    order = np.argsort(front[:, 0])
    ax.plot(front[order, 0], front[order, 1], "o-", c="tab:red", ms=5, label="Pareto front")
    for name, (x, y) in labelled.items():
        ax.scatter([x], [y], marker="s", c="tab:blue", s=30)
        ax.annotate(name.upper(), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8, color="tab:blue")
    for name, (x, y) in finals.items():
        ax.annotate(name, (x, y), textcoords="offset points", xytext=(4, -10), fontsize=7, color="tab:red")
    ax.set_xlabel(f"worst of the rotation cases: feasible workspace % ({grid_m * 100:g} cm grid, floor included)")
    ax.set_ylabel("demanding reference: wrench-infeasible % of samples")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def _platform(ax, rig: Rig, p: np.ndarray, carried: tuple[np.ndarray, np.ndarray] | None) -> None:
    assert rig.platform_box is not None   # a design's rig has its platform box
    boxes = [(p + box_corners(rig.platform_box), "tab:orange", 0.35)]
    if carried is not None:                # the landed drone's box (body frame = world frame at home)
        lo, hi = carried
        boxes.append((p + (lo + hi) / 2 + box_corners((hi - lo) / 2), "tab:blue", 0.12))
    for corners, color, alpha in boxes:
        ax.add_collection3d(Poly3DCollection([corners[list(f)] for f in FACES], facecolor=color, alpha=alpha,
                                             edgecolor="k", linewidth=0.5))


def rig_figure(rig: Rig, title: str, kinds: Sequence[str],
               carried: tuple[np.ndarray, np.ndarray] | None = None) -> Figure:
    """Left: the rig at home (frame, cables, platform and, ``carried``, the landed drone's box); right: the
    platform close up with its attachment points (numbered, kind in the legend) and the first part of each cable."""
    fig = plt.figure(figsize=(11, 5))
    p = np.asarray(rig.home)
    seg = cable_segments(rig, p, np.eye(3)).reshape(-1, 2, 3)
    frame = frame_segments(rig.bounds).reshape(-1, 2, 3)
    colors = plt.get_cmap("tab10")(np.arange(rig.m) % 10)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    for a, b in frame:
        ax.plot(*np.c_[a, b], c="0.4", lw=1)
    for i, (a, b) in enumerate(seg):
        ax.plot(*np.c_[a, b], c=colors[i], lw=1)
    _platform(ax, rig, p, carried)
    ax.set_box_aspect(np.ptp(rig.bounds, axis=1))
    ax.set_title(f"{title}: rig at home", fontsize=9)
    ax2 = fig.add_subplot(1, 2, 2, projection="3d")
    _platform(ax2, rig, p, carried)
    assert rig.platform_box is not None
    reach = 1.5 * float(np.max(rig.platform_box))
    for i, (a, b) in enumerate(seg):
        u = (b - a) / np.linalg.norm(b - a)
        ax2.plot(*np.c_[a, a + reach * u], c=colors[i], lw=1.5, label=f"{i}: {kinds[i]}")
        ax2.text(*a, str(i), fontsize=7)
    lim = p[:, None] + np.array([-1, 1]) * (reach + float(np.max(rig.platform_box)))
    ax2.set_xlim(*lim[0]), ax2.set_ylim(*lim[1]), ax2.set_zlim(*lim[2])
    ax2.set_box_aspect((1, 1, 1))
    ax2.set_title("platform and attachment points", fontsize=9)
    ax2.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    return fig
