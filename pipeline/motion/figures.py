"""Figures of the trajectory stage (cf. seed Fig. 4.3, Tables 4.1–4.2): matplotlib, no state."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from pipeline.motion.names import RANGE_KEYS
from pipeline.motion.trajectory import Trajectory


def motion_figure(traj: Trajectory, bad: list[tuple[float, float]]) -> Figure:
    """Desired platform motion per DOF, spans outside the workspace in red (cf. Fig. 4.3)."""
    fig, axes = plt.subplots(3, 2, figsize=(11, 7), sharex=True)
    labels = ["surge (cm)", "sway (cm)", "heave (cm)", "roll (°)", "pitch (°)", "yaw (°)"]
    shown = traj.pose * np.array([100, 100, 100, *[np.rad2deg(1.0)] * 3])
    for j, ax in enumerate(axes.T.flat):
        ax.plot(traj.t, shown[:, j], lw=1)
        for a, b in bad:
            ax.axvspan(a, b, color="red", alpha=0.15, lw=0)
        ax.set_ylabel(labels[j])
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(f"Desired platform motion: {traj.name}" + (" (red: outside the workspace)" if bad else ""))
    fig.tight_layout()
    return fig


def envelope_figure(name: str, ranges: dict[str, float], linear: dict[str, float] | None,
                    paper: dict[str, float]) -> Figure:
    """Peak-to-peak envelope beside the paper's ranges (cf. Table 4.1, or Table 4.2 RMSE / NRMSE)."""
    fig, (ax_t, ax_r) = plt.subplots(1, 2, figsize=(10, 3.8))
    series = [(name, ranges)] + ([("linear theory (gain 1)", linear)] if linear else []) + \
             ([("paper (Table 4.1 / 4.2)", paper)] if paper else [])
    width = 0.8 / len(series)
    for ax, keys, scale, unit in ((ax_t, RANGE_KEYS[:3], 100.0, "cm"), (ax_r, RANGE_KEYS[3:], 1.0, "°")):
        x = np.arange(3)
        for i, (label, values) in enumerate(series):
            ax.bar(x + (i - (len(series) - 1) / 2) * width, [values.get(k, np.nan) * scale for k in keys],
                   width, label=label)
        ax.set_xticks(x, [k.rsplit("_", 1)[0] for k in keys])
        ax.set_ylabel(f"peak-to-peak ({unit})")
        ax.grid(axis="y", alpha=0.3)
    ax_t.legend(fontsize=8)
    fig.tight_layout()
    return fig
