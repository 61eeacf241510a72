"""The design stage's steps around the search (pipeline/design/search.py): the config's checks against the base
rig, the study's storage, the progress line, the final re-evaluation, the held-out orientations and the tables
(stages/design.py writes them)."""
from __future__ import annotations

import functools
import logging
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import optuna

from pipeline.design import compare, search, space
from pipeline.design.config import DesignConfig
from pipeline.engine.artifacts import ROOT
from pipeline.errors import ConfigError
from pipeline.rig.config import MIN_CLEARANCE
from pipeline.rig.cube import variant as cube_variant
from pipeline.rig.geometry import Rig
from pipeline.rig.parts import Drone, PartsError, drone_from_dict
from pipeline.rig.trends import VARIANTS

log = logging.getLogger(__name__)

LEAD_PP = 5.0
"""Target 1 of issue 17: beat the best of the seven designs in every case by this many points."""

SEARCH_ONLY = ("n_trials", "finalists_max", "final_grid_step_m", "storage")
"""design keys that do not change any trial (left out of the study's name)."""

RESULT_KEYS = ("worst_case_pct", "reference_infeasible_pct", "wrench_worst_case_pct", "feasible_pct",
               "feasible_wrench_pct", "worst_case_ignoring_drone_pct", "feasible_ignoring_drone_pct", "error",
               "buildable", "builder", "mass_model", "mass_kg")


def check(cfg: DesignConfig, base: space.Base, bounds: np.ndarray) -> None:
    """The ranges inside the base rig's frame, above its cable diameter; grids and pulley travel within it."""
    L = base.frame_size
    w_hi, h_hi = cfg.ranges.width_m[1], cfg.ranges.height_m[1]
    diagonal = (2.0 * w_hi**2 + h_hi**2) ** 0.5
    if diagonal > (1.0 - MIN_CLEARANCE) * L:
        raise ConfigError(f"design.ranges.width_m: the largest platform's diagonal {diagonal:.4g} m leaves less than "
                          f"{MIN_CLEARANCE:.0%} of the {L} m frame free; lower the high ends of width_m / height_m")
    if cfg.ranges.width_m[0] <= base.cable_diameter:
        raise ConfigError(f"design.ranges.width_m: low end must exceed the cable diameter ({base.cable_diameter} m)")
    extent = float(np.ptp(bounds, axis=1).min())
    for key, step in (("grid_step_m", cfg.grid_step_m), ("final_grid_step_m", cfg.final_grid_step_m)):
        if step > extent:
            raise ConfigError(f"design.{key}: {step} m is larger than the frame ({extent:.4g} m); use e.g. 0.03")
    if cfg.pulley_travel_m > L / 2:
        raise ConfigError(f"design.pulley_travel_m: {cfg.pulley_travel_m} m is more than half the {L} m frame "
                          "member; use at most L/2")


def storage(cfg: DesignConfig, name: str, objectives: list[str]) -> tuple[Path, optuna.Study]:
    """The study ``name`` in the journal file ``design.storage`` (ConfigError when it cannot be written)."""
    path = Path(cfg.storage)
    path = path if path.is_absolute() else ROOT / path
    try:
        return path, search.open_study(path, name, objectives)
    except OSError as exc:
        raise ConfigError(f"design.storage: {exc.filename or path}: cannot write ({exc.strerror or exc}); choose a "
                          "writable path") from None


def progress(names: list[str], n_trials: int, study: optuna.Study, seconds: float) -> None:
    """Log the study's progress: trials done, Pareto size, best of each of the first two objectives."""
    trials = study.get_trials(deepcopy=False)
    done = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
    front = search.pareto(done, names, feasible_only=False)
    lead = (f", best lead over the seven {max(t.values[names.index(search.LEAD)] for t in done):.2f} pp"
            if search.LEAD in names else "")
    log.info("[design] trials %d/%d, Pareto %d, best worst-case %.2f %%, best reference-infeasible %.2f %%%s, %.0f s",
             len(done), n_trials, len(front), max(t.values[0] for t in done), min(t.values[1] for t in done), lead,
             seconds)


def with_lead(setup: search.Setup, paper: dict[str, space.Design], names: list[str]) -> search.Setup:
    """The search's setup with the seven's per-case best on its grid (search.seven_best, once per run) when the
    lead over them is an objective (``design.objectives`` has search.LEAD), else ``setup`` unchanged."""
    if search.LEAD not in names:
        return setup
    best = search.seven_best(setup, paper)
    log.info("[design] best of the seven per case on the search grid (same conditions): %s %%",
             " ".join(f"{v:.1f}" for v in best))
    return replace(setup, seven_best=best)


def reevaluate(setups: dict[str, search.Setup], jobs: list[tuple[str, str, space.Design]], workers: int
               ) -> dict[tuple[str, str], dict[str, Any]]:
    """Every job (setup name, design name, design) evaluated on its setup, in one pool of ``workers`` processes
    (one map over all jobs keeps both workers busy to the end); keyed by (setup name, design name)."""
    log.info("[design] re-evaluating %d design x setup jobs (%s)", len(jobs),
             ", ".join(f"{k}: {sum(j[0] == k for j in jobs)}" for k in setups))
    pairs = [(k, d) for k, _, d in jobs]
    if workers > 1:
        with search.pool(setups, workers) as ex:
            results = list(ex.map(search.evaluate_job, pairs))
    else:
        results = [search.evaluate(d, setups[k]) for k, d in pairs]
    return {(k, n): r for (k, n, _), r in zip(jobs, results, strict=True)}


def held_out_cases(traj: dict[str, Any], n: int, seed: int) -> list[list[float]]:
    """n orientations [roll, pitch, yaw] (deg) drawn uniformly within the trajectory's Table 4.1 ranges, seeded."""
    rng = np.random.default_rng([seed, 4_1])
    lo_hi = np.array([traj["periodic"][k]["range_deg"] for k in ("roll", "pitch", "yaw")], dtype=float)
    return np.round(rng.uniform(lo_hi[:, 0], lo_hi[:, 1], size=(n, 3)), 3).tolist()


def inside(d: space.Design, sp: search.Space) -> bool:
    """Whether design ``d`` lies in the search space (then it is enqueued)."""
    return all(lo <= v <= hi for v, (lo, hi) in ((d.width, sp.width), (d.height, sp.height),
                                                  (d.offset_frac, sp.offset_frac)))


def plain(result: dict[str, Any]) -> dict[str, Any]:
    """The metrics of one evaluated design."""
    return {k: result[k] for k in RESULT_KEYS if k in result}


def trials_rows(trials: list, names: list[str]) -> list[dict[str, Any]]:
    """trials.csv: every trial's parameters, objective values and error."""
    return [{"trial": t.number, "state": t.state.name, **t.params, **dict(zip(names, t.values or [], strict=False)),
             "error": t.user_attrs.get("error", "")} for t in trials]


def finalists_rows(final: dict[str, Any], reading: dict[str, Any], paper: dict[str, space.Design],
                   verdict: dict[str, Any]) -> list[dict[str, Any]]:
    """finalists_vs_table_3_2.csv: per design and conditions (targets.conditions) its per-case feasible shares,
    both objectives and, for a finalist, its leads over the seven under each comparison."""
    lenient, old = verdict["seven_not_charged_drone_volume"], verdict["paper_reading"]
    table = []
    for kind, results in (("Table 3.2, same conditions", {n: final[n] for n in paper}),
                          ("Table 3.2, paper reading", reading),
                          ("finalist", {n: r for n, r in final.items() if n not in paper})):
        for n, r in results.items():
            row = {"design": n, "kind": kind, "mass_model": r.get("mass_model"), "mass_kg": r.get("mass_kg")}
            row |= {f"case{k}_pct": v for k, v in enumerate(r.get("feasible_pct", []), 1)}
            row |= {"worst_case_pct": r["worst_case_pct"],
                    "worst_case_ignoring_drone_pct": r.get("worst_case_ignoring_drone_pct"),
                    "reference_infeasible_pct": r["reference_infeasible_pct"], "buildable": r.get("buildable"),
                    "lead_over_best_of_seven_pp": verdict["lead_pp"].get(n) if kind == "finalist" else None,
                    "held_out_lead_pp": verdict["held_out"]["lead_pp"].get(n) if kind == "finalist" else None,
                    "lead_seven_not_charged_drone_pp": lenient["lead_pp"].get(n) if kind == "finalist" else None,
                    "held_out_lead_seven_not_charged_drone_pp":
                        lenient["held_out"]["lead_pp"].get(n) if kind == "finalist" else None,
                    "lead_over_paper_reading_pp": old["lead_pp"].get(n) if kind == "finalist" else None}
            table.append(row)
    return table


def search_front(optuna_study: optuna.Study, sp: search.Space, names: list[str], budget: search.Budget,
                 setup: search.Setup, enqueue: list) -> tuple[int, list, list, bool]:
    """Run the study to its budget (in ``budget.workers`` processes): trials evaluated now, the budget's trials,
    their Pareto front (the constrained one; the unconstrained one, logged, when no trial meets the constraints)
    and whether the constraints were met."""
    report = functools.partial(progress, names, budget.n_trials)
    if budget.workers > 1:
        with search.pool(setup, budget.workers) as ex:
            evaluated = search.run(optuna_study, sp, names, budget, ex, search.evaluate_in_worker, enqueue, report)
    else:
        evaluated = search.run(optuna_study, sp, names, budget, None, functools.partial(search.evaluate, setup=setup),
                               enqueue, report)
    trials = [t for t in optuna_study.get_trials(deepcopy=False) if t.number < budget.n_trials]
    front = search.pareto(trials, names, feasible_only=True)
    if front:
        return evaluated, trials, front, True
    log.warning("[design] design.constraints: no design among the %d trials has worst_case_pct >= %g and "
                "reference_infeasible_pct <= %g; writing the unconstrained Pareto front so far — relax "
                "design.constraints or widen design.ranges", len(trials), budget.worst_case_min, budget.reference_max)
    return evaluated, trials, search.pareto(trials, names, feasible_only=False), False


CONDITIONS = {
    "same": "the seven and the finalists alike: mass, CoM, inertia as design.mass_model gives them (parts: the base "
            "rig's parts under the search's design.deck_thickness_m deck; on a deck too small for them the "
            "electronics reach past it, for the mass only), "
            "the landing's drone (landing.payload) from landing.time_s in the reference, and in the cases (the 8 "
            "and the held-out) no cable through the landed rigid drone's volume and, with workspace.drone_on_deck, "
            "its weight in the statics (the workspace stage's gravity wrench of the platform carrying it)",
    "seven_not_charged_drone_volume": "as 'same', but the seven's cases ignore the drone's volume (their decks are "
                                      "smaller than its feet, so charging it is the drone not fitting)",
    "paper_reading": "the seven with the seed's fixed mass as a solid cuboid (Table 3.2's reading), cases without "
                     "the drone's volume or weight (the platform alone), the same drone in the reference; the "
                     "finalists as in 'same'",
}
"""What each verdict of :func:`finals` compares (metrics targets.*.conditions)."""


def _ignoring_drone(r: dict[str, Any]) -> dict[str, Any]:
    return {**r, "feasible_pct": r["feasible_ignoring_drone_pct"], "worst_case_pct": r["worst_case_ignoring_drone_pct"]}


def finals(final_setup: search.Setup, held_setup: search.Setup, paper: dict[str, space.Design],
           designs: dict[str, space.Design], workers: int) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """The finalists and the seven paper designs on the final grid and on the held-out orientations under the same
    conditions (CONDITIONS["same"]), and the seven in the paper's reading (fixed mass; the final grid only); the
    verdicts on the issue's targets (pipeline.design.compare) for each comparison of CONDITIONS."""
    fixed = replace(final_setup.base, parts=None)
    setups = {"held": held_setup, "held_seven": replace(held_setup, outline=False), "final": final_setup,
              "final_seven": replace(final_setup, outline=False),
              "paper_reading": replace(final_setup, base=fixed, drone_volume=False, on_deck=None)}
    jobs = [(k, n, d) for stage in ("held", "final") for k, group in ((stage, designs), (f"{stage}_seven", paper))
            for n, d in group.items()] + [("paper_reading", n, d) for n, d in paper.items()]
    out = reevaluate(setups, jobs, workers)
    final = {n: out["final", n] for n in designs} | {n: out["final_seven", n] for n in paper}
    held = {n: out["held", n] for n in designs}
    seven_held = {n: out["held_seven", n] for n in paper}
    reading = {n: out["paper_reading", n] for n in paper}
    fin = {n: final[n] for n in designs}
    verdict = compare.targets({d: final[d] for d in paper}, fin, LEAD_PP)
    verdict["held_out"] = compare.held_out(seven_held, held, verdict["lead_pp"], LEAD_PP)
    verdict["held_out"]["cases_rpy_deg"] = held_setup.cases
    verdict["conditions"] = CONDITIONS["same"]
    lenient = compare.targets({d: _ignoring_drone(final[d]) for d in paper}, fin, LEAD_PP)
    lenient["held_out"] = compare.held_out({d: _ignoring_drone(r) for d, r in seven_held.items()}, held,
                                           lenient["lead_pp"], LEAD_PP)
    lenient["conditions"] = CONDITIONS["seven_not_charged_drone_volume"]
    verdict["seven_not_charged_drone_volume"] = lenient
    verdict["paper_reading"] = {**compare.targets(reading, fin, LEAD_PP), "conditions": CONDITIONS["paper_reading"]}
    return final, reading, verdict


def pareto_points(trials: list, names: list[str], paper: dict[str, space.Design], designs: dict[str, space.Design],
                  chosen: list) -> tuple[np.ndarray, np.ndarray, dict, dict]:
    """The first two objectives of every completed trial, of the front, of the paper's designs and the finalists."""
    done = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE and "error" not in t.user_attrs]
    pts = np.array([t.values[:2] for t in done]).reshape(-1, 2)
    front = np.array([t.values[:2] for t in search.pareto(done, names, feasible_only=False)]).reshape(-1, 2)
    labelled = {n: tuple(t.values[:2]) for t in done for n, d in paper.items() if search.design_of(t.params) == d}
    return pts, front, labelled, {n: tuple(t.values[:2]) for n, t in zip(designs, chosen, strict=True)}


def base(cfg: DesignConfig, rig_cfg: dict[str, Any], rig: Rig) -> space.Base:
    """The fixed part of every candidate: the base rig (a cube rig) with, for ``design.mass_model: parts``, its
    parts model under a ``design.deck_thickness_m`` deck; checked against the design ranges (:func:`check`)."""
    if rig_cfg.get("family") != "cube":
        raise ConfigError(f"rig.family: the design search varies the paper's cube family; got {rig_cfg.get('family')!r}"
                          " — choose a cube rig, e.g. rig=d0")
    parts = {**rig_cfg["platform"], "deck": {**(rig_cfg["platform"].get("deck") or {}),
                                             "thickness_m": cfg.deck_thickness_m}}
    out = space.Base.of(rig, parts if cfg.mass_model == "parts" else None)
    check(cfg, out, rig.bounds)
    return out


def drone(cfg: DesignConfig, landing: dict[str, Any]) -> tuple[Drone | None, float]:
    """The landing's rigid drone (None for a point mass) and its deck margin; the widest deck must hold it."""
    body = drone_from_dict(landing) if landing["payload"] == "rigid" else None
    if body is None:
        return None, 0.0
    margin = float(landing["drone"]["deck_margin_m"] or 0.0)
    if cfg.ranges.width_m[1] < body.footprint_m.max() + 2 * margin:
        raise ConfigError(f"landing.drone.feet_m: the drone's feet ({body.footprint_m.max():.4g} m) plus "
                          f"2 x {margin:g} m margin need a larger deck than any in design.ranges.width_m "
                          f"{cfg.ranges.width_m}; widen the range or use a smaller drone")
    return body, margin


def on_deck(workspace: dict[str, Any], landing: dict[str, Any]) -> Drone | None:
    """The drone the cases' statics carry (``workspace.drone_on_deck``, the workspace stage's switch; modelled as
    ``landing.payload``, pipeline.rig.parts.loaded), None for the platform alone."""
    if not workspace["drone_on_deck"]:
        return None
    try:
        return drone_from_dict(landing)
    except PartsError as exc:
        raise ConfigError(str(exc)) from None


def paper_designs(rig: Rig) -> dict[str, space.Design]:
    """Table 3.2's seven designs: the base rig and its six +-50 % variants."""
    return {"d0": space.of_cube(rig),
            **{v: space.of_cube(cube_variant(rig, **{VARIANTS[v][0]: VARIANTS[v][1]})) for v in VARIANTS}}


def metrics(name: str, path: Path, names: list[str], constraints_met: bool, trials: list, evaluated: int,
            before: int, search_s: float, final_s: float, cfg: DesignConfig, front: list,
            designs: dict[str, space.Design], chosen: list, final: dict[str, Any], reading: dict[str, Any],
            paper: dict[str, space.Design], verdict: dict[str, Any], final_on_deck: bool) -> dict[str, Any]:
    """The design stage's metrics.json; ``final_on_deck``: the cases' statics carried the drone."""
    return {
        "study": name, "storage": str(path), "objectives": names, "constraints_met": constraints_met,
        "cases_drone_on_deck": final_on_deck,
        "trials": len(trials), "trials_evaluated_this_run": evaluated, "trials_stored_before": before,
        "search_s": round(search_s, 1), "final_s": round(final_s, 1),
        "search_grid_step_m": cfg.grid_step_m, "final_grid_step_m": cfg.final_grid_step_m,
        "pareto_size": len(front), "finalists": {n: {"trial": t.number, **space.describe(designs[n]),
                                                     "pattern": t.params["pattern"],
                                                     "search": dict(zip(names, t.values, strict=False)),
                                                     **plain(final[n])}
                                                 for n, t in zip(designs, chosen, strict=True)},
        "paper_designs": {d: plain(final[d]) for d in paper},
        "paper_designs_paper_reading": {d: plain(reading[d]) for d in paper},
        "targets": verdict,
    }
