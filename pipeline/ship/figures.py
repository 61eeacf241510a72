"""Figures of the hydro stage and of the BEM deck motion: matplotlib, no state."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from pipeline.motion.names import DOFS, TRANSLATIONS

COLORS = plt.rcParams["axes.prop_cycle"].by_key()["color"]


def rao_figure(omega: np.ndarray, headings_deg: list[float], bem: np.ndarray, closed: np.ndarray,
               title: str) -> Figure:
    """|RAO| per DOF against ω: BEM (solid) and closed form (dashed), one colour per heading.
    ``bem``, ``closed``: (n_heading, n_omega, 6) complex."""
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    for j, ax in enumerate(axes.T.flat):
        unit = 1.0 if DOFS[j] in TRANSLATIONS else np.rad2deg(1.0)
        for i, mu in enumerate(headings_deg):
            c = COLORS[i % len(COLORS)]
            ax.plot(omega, np.abs(bem[i, :, j]) * unit, color=c, lw=1.4, label=f"BEM μ = {mu:g}°")
            ax.plot(omega, np.abs(closed[i, :, j]) * unit, color=c, lw=1.0, ls="--",
                    label=f"closed form μ = {mu:g}°")
        ax.set_ylabel(f"|{DOFS[j]}| ({'m/m' if DOFS[j] in TRANSLATIONS else '°/m'})")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("wave frequency ω (rad/s)")
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def periods_figure(bem: dict[str, float], closed: dict[str, float | None]) -> Figure:
    """Natural periods of heave, roll, pitch: BEM (computed) beside the closed form's (assumed) ones."""
    fig, ax = plt.subplots(figsize=(6, 4))
    names = list(bem)
    x = np.arange(len(names))
    ax.bar(x - 0.2, [bem[n] for n in names], 0.4, label="BEM: 2π √((M + A(ω))/C)")
    ax.bar(x + 0.2, [closed[n] or 0.0 for n in names], 0.4, label="closed form (assumed in perry_ss6.yaml)")
    for xi, n in zip(x, names, strict=True):
        ax.text(xi - 0.2, bem[n], f"{bem[n]:.1f}", ha="center", va="bottom")
    ax.set_xticks(x, names)
    ax.set_ylabel("natural period (s)")
    ax.legend()
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    return fig


def hemisphere_figure(ka: np.ndarray, a_ref: np.ndarray, b_ref: np.ndarray, a: np.ndarray, b: np.ndarray) -> Figure:
    """Heave added mass and damping of a floating hemisphere: capytaine as set up here against Hulme (1982)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ka, a_ref, "o", color=COLORS[0], label="A/(ρ∇), Hulme 1982")
    ax.plot(ka, a, "-", color=COLORS[0], label="A/(ρ∇), capytaine")
    ax.plot(ka, b_ref, "s", color=COLORS[1], label="B/(ρ∇ω), Hulme 1982")
    ax.plot(ka, b, "-", color=COLORS[1], label="B/(ρ∇ω), capytaine")
    ax.set_xlabel("ka = ω²a/g")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def operability_figure(heading_deg: np.ndarray, speed_kn: np.ndarray, ssa_roll: np.ndarray, ssa_pitch: np.ndarray,
                       ok: np.ndarray, limits: dict[str, float | None]) -> Figure:
    """Polar plot over wave heading (angle, 0 = following) × ship speed (radius): operable cells green, the
    significant single amplitudes of roll and pitch as contours. Arrays are (n_heading, n_speed)."""
    fig, axes = plt.subplots(1, 2, subplot_kw={"projection": "polar"}, figsize=(11, 5))
    th = np.deg2rad(np.append(heading_deg, heading_deg[0] + 360.0))

    def wrap(a: np.ndarray) -> np.ndarray:
        return np.vstack([a, a[:1]])

    for ax, ssa, name in ((axes[0], ssa_roll, "roll"), (axes[1], ssa_pitch, "pitch")):
        cs = ax.contourf(th, speed_kn, wrap(ssa).T, levels=12, cmap="viridis")
        fig.colorbar(cs, ax=ax, shrink=0.7, label=f"{name} SSA (°)")
        lim = limits.get(f"{name}_deg")
        if lim is not None and np.nanmin(ssa) < lim < np.nanmax(ssa):
            ax.contour(th, speed_kn, wrap(ssa).T, levels=[lim], colors="red", linewidths=2)
        bad = ~ok
        hh, ss = np.meshgrid(np.deg2rad(heading_deg), speed_kn, indexing="ij")
        ax.plot(hh[bad], ss[bad], "x", color="red", ms=4)
        ax.set_theta_zero_location("N")
        ax.set_title(f"{name} SSA; red ×: not operable; red line: the limit")
    fig.suptitle("Operability over wave heading (0° following, 180° head) × ship speed (kn, radius)")
    fig.tight_layout()
    return fig
