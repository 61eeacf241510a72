"""The fusion experiment: which twin runs to make (the seed's 1 Hz / 10 Hz tests, fused and oracle feedback, the
ablation), how each is scored, and the summary that answers the seed's questions (§4.2.4, §4.3, §8.1).

Run names: ``hz<rate>_<feedback>`` for the comparison runs, ``<regime>_hz<rate>_<feedback>`` for the loop regimes
of ``sensors.regimes``, and with the ablation ``hz<rate>_loadcell_no_feedforward``, ``hz<rate>_loadcell_reset``
and ``hz10_loadcell_noise_<unit>`` (the other reading of Fig. 4.11's noise unit).

Overall RMSE of the eight cables from the two group RMSEs (four cables each): √((RMSE_l² + RMSE_u²)/2);
the reduction of feedback B over A: 100 (1 − RMSE_B / RMSE_A).
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from pipeline.report.paper import paper_rows, paper_value
from pipeline.rig.geometry import Rig
from pipeline.sensing import evaluate as ev
from pipeline.sensing.config import Schema as Sensors
from pipeline.sensing.modes import ESTIMATORS
from pipeline.sensing.twin import TwinParams, TwinResult

COMPARE = ((1.0, "loadcell"), (10.0, "loadcell"), (10.0, "fused"), (1.0, "fused"), (10.0, "oracle"))
REGIME_RUNS = ((1.0, "loadcell"), (10.0, "loadcell"), (10.0, "fused"), (10.0, "oracle"))  # per regime (ablation)
GROUPS = ("lower", "upper")
NIS_SCALE_RIGHT = 0.8      # a mean NIS/dof at least this: the noise scale is about right (a low share: its shape)
FUSED_TARGET_PCT = 30.0     # the fused feedback should cut the 10 Hz tracking RMSE by at least this much (§4.3)
KALMAN_TARGET = 0.6         # Kalman RMSE at most this share of the better single sensor's


@dataclass(frozen=True)
class Run:
    """One planned twin run: its parameters, where its desired tensions come from, its noise unit."""

    params: TwinParams
    source: str
    noise_unit: str
    estimate: bool = True      # False: nothing reads this run's estimators (twin.simulate_twin skips them)


def other_unit(unit: str) -> str:
    return "N" if unit == "kgf" else "kgf"


def plan(base: TwinParams, s: Sensors) -> dict[str, Run]:
    """Every run of the experiment for the ``sensors`` config ``s`` and its twin ``base``."""
    unit, source = s.loadcell.noise_unit, s.desired_source
    primary = (float(s.update_hz), s.feedback)
    runs = {f"hz{hz:g}_{fb}": Run(replace(base, update_hz=hz, feedback=fb), source, unit)
            for hz, fb in (*COMPARE, primary)}
    if not s.ablation:
        return runs
    for r in s.regimes:
        for hz, fb in REGIME_RUNS:
            runs[f"{r.name}_hz{hz:g}_{fb}"] = Run(
                replace(base, update_hz=hz, feedback=fb, pid=replace(base.pid, tau_c_factor=r.tau_c_factor)),
                r.desired_source, unit, estimate=fb == "fused")
    for hz in (1.0, 10.0):
        runs[f"hz{hz:g}_loadcell_no_feedforward"] = Run(replace(base, update_hz=hz, feedback="loadcell",
                                                                feedforward="none"), source, unit, False)
        runs[f"hz{hz:g}_loadcell_reset"] = Run(replace(base, update_hz=hz, feedback="loadcell",
                                                       pid=replace(base.pid, reset_on_update=True)), source, unit,
                                               False)
    other = other_unit(unit)
    runs[f"hz10_loadcell_noise_{other}"] = Run(replace(base, update_hz=10.0, feedback="loadcell"), source, other)
    return runs


def batch(runs: Mapping[str, Run], s: Sensors) -> list[tuple[str, Run, int]]:
    """The stage's twin runs as (name, run, noise seed): every planned run on ``sensors.seed``, then the seed's two
    load-cell tests on each other seed of ``sensors.nis_seeds`` for the consistency tests (``hz1_loadcell_seed<n>``,
    ``hz10_loadcell_seed<n>``; their estimators run)."""
    extra = [(f"{hz}_loadcell_seed{seed}", replace(runs[f"{hz}_loadcell"], estimate=True), seed)
             for hz in ("hz1", "hz10") for seed in s.nis_seeds if seed != s.seed]
    return [(name, run, s.seed) for name, run in runs.items()] + extra


def by_rate(results: Mapping[str, TwinResult], s: Sensors) -> dict[str, dict[int, TwinResult]]:
    """The seed's two load-cell tests per rate and noise seed of ``sensors.nis_seeds`` (from :func:`batch`'s runs)."""
    return {hz: {seed: results[f"{hz}_loadcell" if seed == s.seed else f"{hz}_loadcell_seed{seed}"]
                 for seed in s.nis_seeds} for hz in ("hz1", "hz10")}


def run_name(s: Sensors) -> str:
    """The configured run's name, ``hz<update_hz>_<feedback>``."""
    return f"hz{float(s.update_hz):g}_{s.feedback}"


def fused_name(params: TwinParams) -> str:
    """The estimator the ``fused`` feedback uses."""
    return "kalman_per_cable" if params.fusion.filter == "per_cable" else "kalman_joint"


def score(res: TwinResult, params: TwinParams, rig: Rig) -> dict[str, Any]:
    """Estimator, tracking, state, FK, gap, NIS and PID scores of one run."""
    est = {name: ev.rmse(res.estimates[name], res.tension) for name in ESTIMATORS}
    kalman = est[fused_name(params)]
    best_single = min(est["loadcell"], est["encoder"])
    upper = rig.groups["upper"]
    track, meas = ev.group_scores(res.tension, res.desired, upper), ev.measured_tracking(res, upper)
    state = ev.state_scores(res)
    return {
        "update_hz": params.update_hz, "feedback": params.feedback, "feedforward": params.feedforward,
        "pid_reset_on_update": params.pid.reset_on_update, "completed": res.completed, "stop_time_s": res.stop_time,
        "tension_rmse_n": {**{k: est[k] for k in ("loadcell", "lowpass", "encoder", "complementary")},
                           "kalman": kalman, "kalman_per_cable": est["kalman_per_cable"],
                           "kalman_joint": est["kalman_joint"]},
        "kalman_over_best_single": kalman / best_single if best_single > 0 else None,
        "tracking_rmse_n": track["rmse_n"], "tracking_nrmse_pct": track["nrmse_pct"],
        "measured_tracking_rmse_n": meas["rmse_n"], "measured_tracking_nrmse_pct": meas["nrmse_pct"],
        "state_rmse": state["rmse"], "state_nrmse_pct": state["nrmse_pct"],
        "fk_pose_rmse": ev.fk_pose_scores(res), "gaps": ev.gaps(res),
        "anis": {"per_cable": ev.averaged_nis(res.nis, res.dof)["value"],
                 "joint": ev.averaged_nis(res.nis_joint, res.dof_joint)["value"]},
        "pid": {"kp_v_per_n": np.asarray(res.gains.kp, dtype=float).tolist(),
                "ki_v_per_n_s": np.asarray(res.gains.ki, dtype=float).tolist(), "loop_delay_s": res.loop_delay},
        "fk_failures": res.fk_failures, "qp_failures": res.qp_failures,
        "tension_range_n": [float(np.min(res.tension)), float(np.max(res.tension))],
        "desired_range_n": {g: float(np.ptp(res.desired[:, cols])) for g, cols in (("lower", ~rig.groups["upper"]),
                                                                                    ("upper", rig.groups["upper"]))},
    }


def ratio(a: Mapping[str, float], b: Mapping[str, float]) -> dict[str, float | None]:
    """a / b per cable group (None where b is 0)."""
    return {k: (a[k] / b[k] if b[k] else None) for k in GROUPS}


def overall(s: Mapping[str, float]) -> float:
    """RMSE over all eight cables from the two group RMSEs (4 cables each)."""
    return math.sqrt(0.5 * (s["lower"] ** 2 + s["upper"] ** 2))


def reduction(raw: Mapping[str, float], other: Mapping[str, float]) -> dict[str, float]:
    """Per cent by which ``other`` tracks better than ``raw``, per group and over all cables."""
    out = {k: 100.0 * (1.0 - other[k] / raw[k]) for k in GROUPS}
    out["all"] = 100.0 * (1.0 - overall(other) / overall(raw))
    return out


def mechanism(scores: Mapping[str, Mapping[str, Any]], prefix: str) -> dict[str, Any]:
    """One regime's 10 Hz / 1 Hz tracking ratio (load cell) and what fused and oracle feedback cut at 10 Hz."""
    track = {n: scores[f"{prefix}{n}"]["tracking_rmse_n"] for n in ("hz1_loadcell", "hz10_loadcell", "hz10_fused",
                                                                    "hz10_oracle")}
    r = ratio(track["hz10_loadcell"], track["hz1_loadcell"])
    return {"ratio_10hz_over_1hz": r, "10hz_worse": bool(all(v is not None and v > 1 for v in r.values())),
            "tracking_rmse_n": track,
            "desired_range_n": {n: scores[f"{prefix}{n}"]["desired_range_n"]
                                for n in ("hz1_loadcell", "hz10_loadcell")},
            "fused_reduction_pct": reduction(track["hz10_loadcell"], track["hz10_fused"]),
            "oracle_reduction_pct": reduction(track["hz10_loadcell"], track["hz10_oracle"])}


def summary(scores: Mapping[str, dict[str, Any]], s: Sensors, base: TwinParams, trajectory: str,
            paper_rmse: Mapping[float, Mapping[str, float]], paper_nrmse: Mapping[float, Mapping[str, float]],
            ) -> dict[str, Any]:
    """metrics.json of the stage: the configured run at the top level, the seed's findings checked, every run.

    ``paper_rmse`` / ``paper_nrmse``: the seed's measured tracking RMSE (N) / NRMSE (%) per update rate and cable
    group (§4.2.4, from data/paper/fusion.csv).
    """
    pname = run_name(s)
    mech = mechanism(scores, "")
    order, track = mech["ratio_10hz_over_1hz"], mech["tracking_rmse_n"]
    kal = {f"hz{hz:g}": scores[f"hz{hz:g}_loadcell"]["kalman_over_best_single"] for hz in (1.0, 10.0)}
    metrics: dict[str, Any] = {
        **scores[pname], "trajectory": trajectory, "desired_source": s.desired_source,
        "fusion_filter": base.fusion.filter, "noise_unit": s.loadcell.noise_unit,
        "paper_finding_10hz_worse": {"ratio_10hz_over_1hz": order, "reproduced": mech["10hz_worse"],
                                     "paper_ratio": ratio(paper_rmse[10.0], paper_rmse[1.0])},
        "raw_vs_fused_10hz": {"raw_tracking_rmse_n": track["hz10_loadcell"],
                              "fused_tracking_rmse_n": track["hz10_fused"],
                              "oracle_tracking_rmse_n": track["hz10_oracle"],
                              "reduction_pct": mech["fused_reduction_pct"],
                              "oracle_reduction_pct": mech["oracle_reduction_pct"],
                              "target_met": bool(mech["fused_reduction_pct"]["all"] >= FUSED_TARGET_PCT),
                              "target_reachable": bool(mech["oracle_reduction_pct"]["all"] >= FUSED_TARGET_PCT)},
        "nrmse_range_n": {"paper_implied": {f"hz{hz:g}": {g: paper_rmse[hz][g] / (paper_nrmse[hz][g] / 100.0)
                                                         for g in GROUPS} for hz in (1.0, 10.0)},
                          "ours_desired": {f"hz{hz:g}": scores[f"hz{hz:g}_loadcell"]["desired_range_n"]
                                           for hz in (1.0, 10.0)}},
        "kalman_target": {"ratio_to_best_single": kal, "target": KALMAN_TARGET,
                          "met": bool(all(v is not None and v <= KALMAN_TARGET for v in kal.values()))},
        "runs": scores,
    }
    if s.ablation:
        metrics["mechanism"] = {"configured": {"desired_source": s.desired_source,
                                               "tau_c_factor": base.pid.tau_c_factor, **mech},
                                **{r.name: {"desired_source": r.desired_source, "tau_c_factor": r.tau_c_factor,
                                            **mechanism(scores, f"{r.name}_")} for r in s.regimes}}
        unit, other = s.loadcell.noise_unit, other_unit(s.loadcell.noise_unit)
        metrics["noise_unit_consequence"] = {
            u: {k: scores[n]["tension_rmse_n"][k] for k in ("loadcell", "kalman")}
            for u, n in ((unit, "hz10_loadcell"), (other, f"hz10_loadcell_noise_{other}"))}
    return metrics


FILTER_RESULTS = {"per_cable": "kalman_per_cable", "joint": "kalman_joint"}


def consistency(runs: Mapping[str, Mapping[int, TwinResult]]) -> dict[str, Any]:
    """The consistency tests of both Kalman filters on the twin (whose true tension is known), per desired-tension
    rate (``runs[rate][seed]``, runs that differ only in their noise seed), pooled over seeds and ticks:
    averaged NIS with its 95 % χ² bounds, averaged NEES of the tension against the twin's true tension with its
    bounds, and the whiteness of the whitened load-cell innovations (normalised autocorrelation at lags 1–10 against
    ±1.96/√N per lag; passed against the 10-lag family band, evaluate.whiteness). ``passed``: all three. The bounds
    assume independent steps; the whiteness test says whether they are.
    """
    out: dict[str, Any] = {}
    for name, est in FILTER_RESULTS.items():
        out[name] = {}
        for rate, by_seed in runs.items():
            res = list(by_seed.values())
            if name == "per_cable":
                nis = ev.averaged_nis(np.concatenate([r.nis.ravel() for r in res]),
                                      np.concatenate([r.dof.ravel() for r in res]))
            else:
                nis = ev.averaged_nis(np.concatenate([r.nis_joint for r in res]),
                                      np.concatenate([r.dof_joint for r in res]))
            nees = ev.averaged_nees(np.concatenate([r.estimates[est] - r.tension for r in res]),
                                    np.concatenate([r.tension_cov[est] for r in res]))
            white = ev.whiteness([r.innovation[est][:, i] for r in res for i in range(r.innovation[est].shape[1])])
            out[name][rate] = {"anis": nis["value"], "anis_bounds": nis["bounds"], "nees": nees["value"],
                               "nees_bounds": nees["bounds"], "whiteness_max": white["max"],
                               "whiteness_bound": white["bound"], "whiteness_family_bound": white["family_bound"],
                               "whiteness_rho": white["rho"],
                               "passed": bool(nis["passed"] and nees["passed"] and white["passed"]),
                               "seeds": sorted(by_seed)}
    return out


def paper_tracking() -> tuple[dict[float, dict[str, float]], dict[float, dict[str, float]]]:
    """The seed's measured tracking RMSE (N) and NRMSE (%) per update rate and cable group (data/paper/fusion.csv)."""
    rows = paper_rows("fusion")
    get = {kind: {hz: {g: paper_value(rows, f"measured_tracking_{kind}.{g}", update_hz=hz, feedback="loadcell",
                                      fitted_on="none")
                       for g in GROUPS} for hz in (1.0, 10.0)} for kind in ("rmse_n", "nrmse_pct")}
    return get["rmse_n"], get["nrmse_pct"]
