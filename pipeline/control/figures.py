"""Figures of the control stage (cf. seed Figs. 4.4–4.6): matplotlib, no state."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from pipeline.control.metrics import ClfCheck
from pipeline.control.simulate import Landing, SimResult
from pipeline.rig.geometry import Rig

SHOW = np.array([1e3, 1e3, 1e3, *[np.rad2deg(1.0)] * 3])   # error display units: mm, deg
LABELS = ["surge (mm)", "sway (mm)", "heave (mm)", "roll (°)", "pitch (°)", "yaw (°)"]


def _mark(ax: Axes, landing: Landing | None, spans: list[list[float]]) -> None:
    if landing is not None and landing.mass_kg > 0:
        ax.axvline(landing.time_s, color="k", ls="--", lw=0.8)
    for a, b in spans:
        ax.axvspan(a, b, color="red", alpha=0.12, lw=0)


def errors_figure(sim: SimResult, err: np.ndarray, landing: Landing | None, spans: list[list[float]],
                  title: str) -> Figure:
    """Position (mm) and rotation (°) tracking errors over time (cf. Fig. 4.4)."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    shown = err * SHOW
    for j in range(3):
        axes[0].plot(sim.t, shown[:, j], lw=0.8, label=LABELS[j].split()[0])
        axes[1].plot(sim.t, shown[:, j + 3], lw=0.8, label=LABELS[j + 3].split()[0])
    axes[0].set_ylabel("position error (mm)")
    axes[1].set_ylabel("rotation error (°)")
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        _mark(ax, landing, spans)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, ncol=3)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def tensions_figure(sim: SimResult, rig: Rig, landing: Landing | None, spans: list[list[float]],
                    title: str) -> Figure:
    """Cable tensions of each cable group (the paper's upper and lower cables) at each control step with the
    tension limits (cf. Fig. 4.5)."""
    groups = rig.cable_groups()
    fig, axes = plt.subplots(len(groups), 1, figsize=(10, 3 * len(groups)), sharex=True, squeeze=False)
    axes = axes[:, 0]
    t = sim.t[sim.idx]
    for ax, (name, sel) in zip(axes, groups.items(), strict=True):
        for i in np.flatnonzero(sel):
            ax.step(t, sim.tau[:, i], where="post", lw=0.8, label=f"cable {i + 1}")
        for lim in np.unique(np.r_[rig.tension_min[sel], rig.tension_max[sel]]):
            ax.axhline(lim, color="r", lw=1.0, ls=":")
        _mark(ax, landing, spans)
        ax.set_ylabel(f"{name} tension (N)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=4)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def lyapunov_figure(sim: SimResult, chk: ClfCheck, landing: Landing | None, title: str) -> Figure:
    """The CLF V and V̇ from the controller and on the plant (cf. Fig. 4.6)."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    t = sim.t[sim.idx]
    axes[0].semilogy(t, np.maximum(sim.V, 1e-16), lw=0.8, label="V (controller, each step)")
    axes[0].semilogy(t[:len(chk.V0)], np.maximum(chk.V0, 1e-16), lw=0.8, alpha=0.7, label="V (plant)")
    axes[0].set_ylabel("V")
    axes[1].plot(t, sim.Vdot, lw=0.8, label="V̇ (controller model)")
    axes[1].plot(t[:len(chk.Vdot)], chk.Vdot, lw=0.6, alpha=0.7, label="V̇ (plant, interval mean)")
    axes[1].set_ylabel("V̇")
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        _mark(ax, landing, [])
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def comparison_errors_figure(runs: dict[str, tuple[np.ndarray, np.ndarray]], spans: list[list[float]],
                             title: str) -> Figure:
    """Per DOF, the tracking error of each run (name -> (t (N,), error (N,6))) in one plot, e.g. es_clf_qp, mpc
    and the bound's least-error deviation (dashed: every run named "... bound ...")."""
    fig, axes = plt.subplots(3, 2, figsize=(11, 7), sharex=True)
    for j, ax in enumerate(axes.T.ravel()):
        for name, (t, err) in runs.items():
            ax.plot(t, err[:, j] * SHOW[j], lw=0.9, ls="--" if "bound" in name else "-", label=name)
        _mark(ax, None, spans)
        ax.set_ylabel(LABELS[j])
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def comparison_tensions_figure(runs: dict[str, tuple[np.ndarray, np.ndarray]], rig: Rig, spans: list[list[float]],
                               title: str) -> Figure:
    """The cable tensions of each run (name -> (t (K,), τ (K, m)) at the control steps), one panel per run, with the
    tension limits (dotted)."""
    fig, axes = plt.subplots(len(runs), 1, figsize=(10, 3 * len(runs)), sharex=True, squeeze=False)
    for ax, (name, (t, tau)) in zip(axes[:, 0], runs.items(), strict=True):
        for i in range(tau.shape[1]):
            ax.step(t, tau[:, i], where="post", lw=0.7, label=f"cable {i + 1}")
        for lim in np.unique(np.r_[rig.tension_min, rig.tension_max]):
            ax.axhline(lim, color="r", lw=1.0, ls=":")
        _mark(ax, None, spans)
        tv = float(np.abs(np.diff(tau, axis=0)).sum())
        ax.set_ylabel(f"{name} tension (N)")
        ax.set_title(f"{name}: total variation {tv:.0f} N", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=4)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def cases_errors_figure(traces: dict[str, tuple[np.ndarray, np.ndarray]], landing: Landing | None,
                        title: str) -> Figure:
    """Tracking error per DOF, one panel each, of every case: ``traces`` label -> (t (N,), err (N, 6) in m, rad)."""
    fig, axes = plt.subplots(3, 2, figsize=(12, 8), sharex=True)
    for label, (t, err) in traces.items():
        for j, ax in enumerate(axes.T.ravel()):
            ax.plot(t, err[:, j] * SHOW[j], lw=0.7, label=label)
    for j, ax in enumerate(axes.T.ravel()):
        ax.set_ylabel(LABELS[j])
        _mark(ax, landing, [])
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    axes[0, 0].legend(fontsize=6, ncol=2)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def step_response_figure(t: np.ndarray, tension: np.ndarray, baseline: np.ndarray, amplitudes: np.ndarray,
                         direction: np.ndarray, fitted: np.ndarray, title: str) -> Figure:
    """The actuators' step responses: true tension change over each cable's desired step Δ = a n_i, per amplitude
    (rows of ``tension`` (2, K, m)), and the fitted lag + delay ``fitted`` (K, m) of the small one."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for a, style in zip(range(2), ("-", ":"), strict=True):
        y = (tension[a] - baseline[a]) / (amplitudes[a] * direction)
        for i in range(y.shape[1]):
            ax.plot(t, y[:, i], style, lw=0.8, color=f"C{i}", label=f"cable {i + 1}" if a == 0 else None)
    for i in range(fitted.shape[1]):
        ax.plot(t, fitted[:, i], "--", lw=0.8, color="k", label="fit" if i == 0 else None)
    ax.set_xlabel("time after the step (s)")
    ax.set_ylabel("true tension change / desired step")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig
