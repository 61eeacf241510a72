"""The bound beside the control stage's controllers (issue 31 §5): every controller the control stage compared on the
ideal plant (its ``ideal_errors`` table and ``cases`` metrics: es_clf_qp and the MPC by default), its S and S/S*,
and one figure of their tracking errors with the least-error trajectory over the bound's window."""
from __future__ import annotations

from typing import Any

import pandas as pd
from matplotlib.figure import Figure

from pipeline.control.bound import Bound
from pipeline.control.figures import comparison_errors_figure
from pipeline.motion.names import ERROR_COLS


def versus(cases: list[dict[str, Any]], s_star: float) -> list[dict[str, Any]]:
    """Per ideal-plant case of the control stage: controller, its rate, S and S/S* (the bound at the run's rate)."""
    return [{"controller": c["controller"], "rate_hz": c["interface_hz"], "S": c["S"],
             "S_over_S_star": c["S"] / s_star if s_star > 0 else None}
            for c in cases if c.get("plant") == "ideal" and "S" in c]


def figure(errors: pd.DataFrame, rows: list[dict[str, Any]], b: Bound, solved: dict[str, Bound],
           window: tuple[float, float], spans: list[list[float]], rate_hz: float) -> tuple[Figure, str]:
    """Every compared controller's error (solid) and the least-error trajectory (dashed) over ``window``; the
    caption."""
    runs = {}
    for r in rows:
        e = errors[errors["controller"] == r["controller"]]
        inside = (e["t"] >= window[0]) & (e["t"] <= window[1])
        runs[f"{r['controller']} (S = {r['S']:.4g}, S/S* = {r['S_over_S_star']:.3g})"] = (
            e["t"].to_numpy()[inside], e[list(ERROR_COLS)].to_numpy()[inside])
    runs["least-error trajectory (bound)"] = (b.t, b.deviation)
    listed = ", ".join(f"{name.replace('_', ' ')} S = {v.sum_sq:.4g}{'' if v.converged else ' (not converged)'}"
                       for name, v in solved.items())
    title = (f"The controllers at {rate_hz:g} Hz vs the least-error trajectory within the tension limits "
             f"(S* = {b.sum_sq:.4g}, F* = {b.factor:.3g}; local optimum, best of {len(solved)} starts:\n{listed})")
    caption = ("Tracking error of each controller the control stage compares on the ideal plant (solid; S over the "
               "whole run) and the least-error trajectory within the tension limits found by IPOPT (dashed; a local "
               "optimum of a non-convex problem), over the window around the wrench-infeasible spans (red)")
    return comparison_errors_figure(runs, spans, title), caption

