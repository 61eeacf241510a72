"""Figures of the landing stage: one landing's timeline, success rate against wait, touchdown attitudes."""
from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

COLORS = {"immediate": "tab:red", "threshold": "tab:orange", "predictive": "tab:blue", "oracle": "tab:green"}


def timeline(detail: dict[str, Any], limits: Any, home_rpy: np.ndarray, title: str) -> Figure:
    """True deck roll and pitch (tracked platform), the camera estimates, predictive's forecast for the touchdown
    instant, each policy's decision (dotted) and touchdown (solid), the cable tensions."""
    fig, ax = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    t, x = detail["t"], detail["x"]
    for i, (name, cap) in enumerate((("roll", limits.roll), ("pitch", limits.pitch))):
        a = ax[i]
        a.plot(t, np.degrees(x[:, 3 + i] - home_rpy[i]), "k-", lw=1, label="deck (tracked)")
        a.plot(detail["frames_t"], np.degrees(detail["est"][:, i]), ".", ms=3, color="tab:purple",
               label="camera estimate")
        for p, o in detail["outcomes"].items():
            c = COLORS.get(p, "gray")
            if o["forecast"] is not None:
                k = np.isfinite(o["forecast"][:, i])
                a.plot(detail["frame_times"][k] + detail["horizon_s"], np.degrees(o["forecast"][k, i]), "-", color=c,
                       lw=0.8, alpha=0.7, label=f"{p}: forecast for the contact")
            if np.isfinite(o["t_decide"]):
                a.axvline(o["t_decide"], color=c, ls=":", lw=1)
            if np.isfinite(o["t_contact"]):
                verdict = "ok" if o["success"] else "fail"
                a.axvline(o["t_contact"], color=c, ls="-", lw=1.2, label=f"{p} touchdown ({verdict})")
        a.axhspan(-np.degrees(cap), np.degrees(cap), color="green", alpha=0.08)
        a.set_ylabel(f"{name} (deg)")
    ax[0].legend(fontsize=7, ncol=2, loc="upper right")
    tau = detail["tau"]
    ax[2].plot(t, tau, lw=0.6)
    for o in detail["outcomes"].values():
        if o["post"] is not None:      # (t, x, tau at the steps idx): each step's tensions held to the next
            pt, _, ptau, pidx = o["post"]
            held = np.clip(np.searchsorted(pidx, np.arange(len(pt) - 1), side="right") - 1, 0, len(ptau) - 1)
            ax[2].plot(pt[:-1], ptau[held], "k", lw=0.4, alpha=0.5)
    ax[2].set_ylabel("cable tension (N)")
    ax[2].set_xlabel("t (s)")
    lo = detail["frames_t"][0] - 1.0 if len(detail["frames_t"]) else t[0]
    hi = max([o["t_contact"] for o in detail["outcomes"].values() if np.isfinite(o["t_contact"])] + [lo + 5]) + 1.5
    ax[2].set_xlim(lo, min(hi, t[-1]))
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def success_vs_wait(summary: dict[str, Any]) -> Figure:
    """Success rate (95 % Wilson interval) against mean wait per policy."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for p, s in summary.items():
        if s["wait_mean_s"] is None:
            continue
        lo, hi = s["success_ci95_pct"]
        err = [[max(0.0, s["success_pct"] - lo)], [max(0.0, hi - s["success_pct"])]]   # 100 %: hi rounds below
        ax.errorbar([s["wait_mean_s"]], [s["success_pct"]], yerr=err,
                    fmt="o", color=COLORS.get(p, "gray"), capsize=4, label=p)
    ax.set_xlabel("mean wait before touchdown (s)")
    ax.set_ylabel("successful landings (%)")
    ax.set_ylim(0, 105)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def attitude_histograms(rows: list[dict[str, Any]], policies: list[str], limits: Any) -> Figure:
    """Histograms of the touchdown roll and pitch per policy, with the limits."""
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for i, (name, cap) in enumerate((("roll", limits.roll), ("pitch", limits.pitch))):
        v = [np.degrees([r[name] for r in rows if r["policy"] == p and np.isfinite(r[name])]) for p in policies]
        allv = np.concatenate([x for x in v if len(x)] or [np.zeros(1)])
        bins = np.linspace(min(allv.min(), -np.degrees(cap)) - 0.5, max(allv.max(), np.degrees(cap)) + 0.5, 30)
        for p, x in zip(policies, v, strict=True):
            ax[i].hist(x, bins=bins, histtype="step", color=COLORS.get(p, "gray"), label=p, lw=1.5)
        for sgn in (-1, 1):
            ax[i].axvline(sgn * np.degrees(cap), color="k", ls="--", lw=1)
        ax[i].set_xlabel(f"deck {name} at touchdown (deg)")
        ax[i].set_ylabel("landings")
    ax[0].legend()
    fig.tight_layout()
    return fig
