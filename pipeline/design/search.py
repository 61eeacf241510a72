"""The design study: Optuna (TPE, multi-objective) over pipeline.design.space, stored in a JournalStorage file.

Reproducible and resumable: every trial is asked with a fresh TPESampler seeded by (seed, trial number), so a
trial's parameters depend only on the seed and the trials stored before it; trials are asked in batches of
``workers`` (numbers aligned to multiples of ``workers``), evaluated in parallel, and told in number order. A
killed search leaves its batch RUNNING in the journal; the next run evaluates those trials again (their
parameters are stored), completes their batch and carries on -- ending with the trials, hence the Pareto set, of
an uninterrupted run. Finished trials are never recomputed.
"""
from __future__ import annotations

import hashlib
import json
import multiprocessing
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import optuna
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend
from optuna.trial import FrozenTrial, Trial, TrialState

from pipeline.control.simulate import Landing, plant_mass
from pipeline.design import objectives
from pipeline.design.space import (
    KINDS,
    MEMBERS,
    PATTERNS,
    Base,
    Design,
    builder_violation,
    cables,
    design_rig,
    from_choices,
    group_of,
    pattern_kinds,
)
from pipeline.motion.trajectory import Trajectory
from pipeline.rig.geometry import Rig, RigError
from pipeline.rig.parts import Drone, loaded
from pipeline.rig.rotation import rotation_rpy

LEAD = "lead_over_seven_pp"
"""The objective of issue 30's target 1: min over the cases of (feasible % - the seven's best feasible % there)."""

OBJECTIVES = {"worst_case_pct": "maximize", "reference_infeasible_pct": "minimize",
              "wrench_worst_case_pct": "maximize", LEAD: "maximize"}
"""Objective -> direction: the worst case's feasible % (floor included), the demanding reference's infeasible %,
the worst case's feasible % within the rig's own tension limits (2-30 N for D0), and the least lead over the
per-case best of the seven Table 3.2 designs (pp; :func:`min_lead`, ``Setup.seven_best``)."""

INVALID = {"worst_case_pct": 0.0, "reference_infeasible_pct": 100.0, "wrench_worst_case_pct": 0.0, LEAD: -100.0}
"""Objective values of a candidate that is not a cable robot (e.g. rank-deficient at home)."""

GROUPS = ("upper", "lower")


@dataclass(frozen=True)
class Space:
    """Ranges and choices of the search (conf/design/*.yaml)."""

    width: tuple[float, float]
    height: tuple[float, float]
    offset_frac: tuple[float, float]
    patterns: tuple[str, ...]
    pulley_travel: float


@dataclass(frozen=True)
class Setup:
    """Everything an evaluation needs besides the design (sent once to each worker process)."""

    base: Base
    positions: np.ndarray
    cases: list[list[float]]
    frame_section: float | None
    reference: Trajectory
    tension_min: float
    tension_max: float
    stride: int
    payload: tuple[float, float] = (0.0, 0.0)   # (kg, landing time s): a drone landed during the reference
    drone: Drone | None = None                  # the drone as a rigid body (landing.drone), for payload "rigid"
    payload_model: str = "point_mass"           # landing.payload: point_mass | rigid (pipeline.rig.parts.loaded)
    builder: bool = True                        # refuse (INVALID) what a builder would; False: report it only
    deck_margin: float = 0.0                    # landing.drone.deck_margin_m
    outline: bool = True                        # False: the base's parts may reach past a small deck (mass only)
    drone_volume: bool = True                   # False: cables may cross a landed drone (the paper's reading)
    on_deck: Drone | None = None                # workspace.drone_on_deck: the drone in the cases' statics (as
                                                #   payload_model models it, parts.loaded); None: the platform alone
    seven_best: tuple[float, ...] | None = None  # per case, the seven's best feasible % on these positions under
                                                 #   these conditions (:func:`seven_best`): objective LEAD; None: none


def suggest(trial: Trial, space: Space) -> Design:
    """Draw one design: sizes, a pattern, the pattern's kinds (per group for ``tiers``, per cable for
    ``per_cable``) and, with pulley travel, each group's member and travel."""
    trial.suggest_float("width_m", *space.width)
    trial.suggest_float("height_m", *space.height)
    trial.suggest_float("attach_offset_frac", *space.offset_frac)
    pattern = trial.suggest_categorical("pattern", space.patterns)
    if pattern == "tiers":
        for g in GROUPS:
            trial.suggest_categorical(f"kind_{g}", KINDS)
    elif pattern == "per_cable":
        for i in range(cables()):
            trial.suggest_categorical(f"kind_{i}", KINDS)
    if space.pulley_travel > 0:
        for g in GROUPS:
            trial.suggest_categorical(f"member_{g}", MEMBERS)
            trial.suggest_float(f"travel_{g}_m", 0.0, space.pulley_travel)
    return design_of(trial.params)


def design_of(params: dict[str, Any]) -> Design:
    """The design a trial's parameters describe (the inverse of :func:`suggest`)."""
    pattern = params["pattern"]
    if pattern in PATTERNS:
        kinds = pattern_kinds(pattern)
    elif pattern == "tiers":
        kinds = tuple(params[f"kind_{group_of(i)}"] for i in range(cables()))
    else:
        kinds = tuple(params[f"kind_{i}"] for i in range(cables()))
    travel = {g: (params[f"member_{g}"], params[f"travel_{g}_m"]) for g in GROUPS if f"member_{g}" in params}
    return from_choices(params["width_m"], params["height_m"], params["attach_offset_frac"], kinds, travel)


def params_of(design: Design, space: Space, pattern: str = "cross") -> dict[str, Any]:
    """Trial parameters of a named-pattern design with its pulleys at the corners (to enqueue the paper's designs)."""
    params: dict[str, Any] = {"width_m": design.width, "height_m": design.height,
                              "attach_offset_frac": design.offset_frac, "pattern": pattern}
    if space.pulley_travel > 0:
        params |= {k: v for g in GROUPS for k, v in ((f"member_{g}", "z"), (f"travel_{g}_m", 0.0))}
    return params


def invalid(setup: Setup, why: str) -> dict[str, Any]:
    """:data:`INVALID` with ``why`` as its ``error`` and every per-case share 0 %, so that a refused design (a paper
    design too) counts 0 % everywhere in every comparison, as in :func:`seven_best`."""
    zero = [0.0] * len(setup.cases)
    return {**INVALID, "feasible_pct": zero, "feasible_wrench_pct": zero, "worst_case_ignoring_drone_pct": 0.0,
            "feasible_ignoring_drone_pct": zero, "error": why}


def evaluate(design: Design, setup: Setup, name: str = "candidate") -> dict[str, Any]:
    """The objectives of one design: per-case feasible % (and within the rig's limits, and without the drone's
    volume) on setup.positions, ``setup.on_deck`` in the statics, the reference's infeasible % within
    [setup.tension_min, setup.tension_max]; ``error`` when it is no rig (or, with ``setup.builder``, one a
    builder would refuse)."""
    why = deck_violation(design, setup) or (builder_violation(design, setup.base) if setup.base.parts else None)
    mass_model = "parts" if setup.base.parts is not None else "fixed"
    try:
        rig = design_rig(name, design, setup.base if setup.outline else unbounded(setup.base), check_builder=False)
    except RigError as exc:
        return invalid(setup, str(exc))
    box = carried_box(rig, setup)
    why = why or (drone_route_violation(rig, design, box) if box is not None else None)
    if why is not None and setup.builder:
        return invalid(setup, why)
    statics = loaded(rig, setup.on_deck, setup.payload_model)   # the workspace stage's drone_on_deck wrench
    shares = objectives.workspace_shares(statics, setup.positions, setup.cases, setup.frame_section, box)
    kg, t_land = setup.payload
    if setup.drone is not None and kg > 0:
        bad = objectives.reference_infeasible(rig, setup.reference, setup.tension_min, setup.tension_max,
                                              setup.stride, landed=(loaded(rig, setup.drone, setup.payload_model),
                                                                    t_land))
    else:
        mass = plant_mass(rig.mass, setup.reference.t, Landing(kg, t_land, False) if kg > 0 else None)
        bad = objectives.reference_infeasible(rig, setup.reference, setup.tension_min, setup.tension_max,
                                              setup.stride, mass)
    buildable = (why is None) if setup.base.parts is not None else (False if why else None)   # None: not checked
    return {"buildable": buildable, **({"builder": why} if why else {}), "mass_model": mass_model,
            "mass_kg": round(rig.mass, 6), "worst_case_pct": shares.worst,
            "reference_infeasible_pct": round(100.0 * float(bad.mean()), 3),
            "wrench_worst_case_pct": shares.worst_wrench, "feasible_pct": shares.feasible_pct,
            "feasible_wrench_pct": shares.feasible_wrench_pct,
            "worst_case_ignoring_drone_pct": min(shares.ignoring_drone_pct),
            "feasible_ignoring_drone_pct": shares.ignoring_drone_pct,
            **({LEAD: min_lead(shares.feasible_pct, setup.seven_best)} if setup.seven_best is not None else {})}


def min_lead(feasible_pct: Sequence[float], best: Sequence[float]) -> float:
    """The least lead (pp, rounded to 1e-3) of per-case shares over the per-case best ``best``: min_k (f_k - b_k)."""
    f, b = np.asarray(feasible_pct, dtype=float), np.asarray(best, dtype=float)
    if f.shape != b.shape or f.size == 0:
        raise ValueError(f"min_lead: {f.size} case shares against {b.size} best-of-seven shares")
    return round(float(np.min(f - b)), 3)


def seven_best(setup: Setup, designs: Mapping[str, Design]) -> tuple[float, ...]:
    """Per case, the best feasible % of ``designs`` (the seven Table 3.2 designs) on ``setup``'s positions and cases
    under its conditions, as the final comparison scores them (pipeline.design.study.finals, "final_seven"): not
    refused for what a builder would refuse (``builder=False``), their parts' mass even where the electronics
    overhang a small deck (``outline=False``), the drone's volume and weight as the setup carries them. A design
    that is no rig counts 0 % everywhere. Computed once per run; it makes :data:`LEAD` an objective."""
    plain = replace(setup, builder=False, outline=False, seven_best=None)
    best = np.zeros(len(setup.cases))
    for name, d in designs.items():
        best = np.maximum(best, evaluate(d, plain, name)["feasible_pct"])
    return tuple(float(v) for v in best)


def deck_violation(design: Design, setup: Setup) -> str | None:
    """A rigid drone needs a deck at least its feet's extent plus the margin on each side; None when it fits."""
    if setup.drone is None or setup.payload_model != "rigid":
        return None
    need = float(setup.drone.footprint_m.max()) + 2.0 * setup.deck_margin
    return None if design.width >= need - 1e-12 else (
        f"design.ranges.width_m: a {design.width:.4g} m deck is smaller than the drone's feet plus margin "
        f"({need:.4g} m, landing.drone.feet_m and deck_margin_m)")


def unbounded(base: Base) -> Base:
    """The base with its lumped parts allowed past the deck's outline (``deck.overhang_m`` infinite): the parts
    model's mass, CoM and inertia of a deck too small for the base's electronics (the paper's 5 cm W1)."""
    if base.parts is None:
        return base
    return replace(base, parts={**base.parts, "deck": {**(base.parts.get("deck") or {}), "overhang_m": float("inf")}})


def carried_box(rig: Rig, setup: Setup) -> tuple[np.ndarray, np.ndarray] | None:
    """The landed rigid drone's body-frame box (objectives.drone_box) when the setup carries one, else None."""
    if (not setup.drone_volume or setup.drone is None or setup.payload_model != "rigid" or setup.payload[0] <= 0
            or rig.platform_box is None):
        return None
    return objectives.drone_box(setup.drone, rig.platform_box)


def drone_route_violation(rig: Rig, design: Design, box: tuple[np.ndarray, np.ndarray]) -> str | None:
    """A cable running through the landed drone's volume at home (a builder routes none across the landing spot),
    as one line; None when every cable clears it."""
    hit = objectives.cable_box_contact(rig, rig.home[None], rotation_rpy(rig.home_rpy)[0], *box)[0]
    if not hit.any():
        return None
    i = int(np.flatnonzero(hit)[0])
    return (f"design.patterns: at home cable {i} ({design.kinds[i]} attachment at "
            f"{np.round(rig.attachments[i], 4).tolist()} m) runs through the landed drone's volume "
            f"({np.round(box[0], 4).tolist()} .. {np.round(box[1], 4).tolist()} m, body frame; landing.drone.feet_m, "
            "com_height_m); attach it outside the drone's footprint")


_SETUPS: dict[str, Setup] = {}


def _init(setups: dict[str, Setup]) -> None:
    _SETUPS.clear()
    _SETUPS.update(setups)


def evaluate_in_worker(design: Design) -> dict[str, Any]:
    """:func:`evaluate` with the (only) Setup of this worker process (:func:`pool`)."""
    (setup,) = _SETUPS.values()
    return evaluate(design, setup)


def evaluate_job(job: tuple[str, Design]) -> dict[str, Any]:
    """:func:`evaluate` of design ``job[1]`` with this worker's Setup named ``job[0]`` (:func:`pool`)."""
    return evaluate(job[1], _SETUPS[job[0]])


def pool(setup: Setup | dict[str, Setup], workers: int) -> ProcessPoolExecutor:
    """``workers`` processes (forked; numpy's small-array work holds the GIL, so threads do not scale here),
    each holding ``setup`` (or the named setups of :func:`evaluate_job`)."""
    setups = setup if isinstance(setup, dict) else {"search": setup}
    return ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"), initializer=_init,
                               initargs=(setups,))


def study_name(fingerprint: dict[str, Any]) -> str:
    """``design-<12 hex>``: SHA-256 of everything that decides the trials (a changed config gets a new study)."""
    return "design-" + hashlib.sha256(json.dumps(fingerprint, sort_keys=True, default=str).encode()).hexdigest()[:12]


def open_study(path: Path, name: str, objective_names: Sequence[str]) -> optuna.Study:
    """Create or load study ``name`` in the journal file ``path`` (OSError if it cannot be written)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("ab"):
        pass
    storage = JournalStorage(JournalFileBackend(str(path)))
    return optuna.create_study(storage=storage, study_name=name, load_if_exists=True,
                               directions=[OBJECTIVES[k] for k in objective_names])


def _constraints(trial: FrozenTrial) -> Sequence[float]:
    return trial.user_attrs.get("constraints", [0.0])


def sampler(seed: int, number: int, startup: int) -> optuna.samplers.TPESampler:
    """Multi-objective TPE (conditional space: multivariate, grouped; running trials as worst values), seeded
    by (seed, trial number). Optuna marks these options experimental; its warning is silenced here."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return optuna.samplers.TPESampler(seed=int(np.random.SeedSequence([seed, number]).generate_state(1)[0]),
                                          n_startup_trials=startup, multivariate=True, group=True,
                                          constant_liar=True, constraints_func=_constraints)


@dataclass(frozen=True)
class Budget:
    n_trials: int
    workers: int
    seed: int
    startup: int
    worst_case_min: float
    reference_max: float


def _finished(study: optuna.Study) -> int:
    return sum(t.state in (TrialState.COMPLETE, TrialState.FAIL) for t in study.get_trials(deepcopy=False))


def _tell(study: optuna.Study, trial_id: int, number: int, result: dict[str, Any], names: Sequence[str],
          budget: Budget) -> None:
    trial = Trial(study, trial_id)
    for key in ("feasible_pct", "feasible_wrench_pct", "error"):
        if key in result:
            trial.set_user_attr(key, result[key])
    trial.set_user_attr("constraints", [budget.worst_case_min - result["worst_case_pct"],
                                        result["reference_infeasible_pct"] - budget.reference_max])
    study.tell(number, [result[k] for k in names])


def run(study: optuna.Study, space: Space, names: Sequence[str], budget: Budget, execute: Executor | None,
        evaluate_one: Callable[[Design], dict[str, Any]], enqueue: Iterable[dict[str, Any]] = (),
        progress: Callable[[optuna.Study, float], None] | None = None) -> int:
    """Run the study until ``budget.n_trials`` trials have finished; returns the trials evaluated by this call.
    ``enqueue``: parameters of the first trials of a new study (e.g. the paper's designs)."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    if not study.get_trials(deepcopy=False):
        for params in enqueue:
            study.enqueue_trial(params)
    start, evaluated = time.perf_counter(), 0
    while _finished(study) < budget.n_trials:
        trials = study.get_trials(deepcopy=False)
        batch = [(t._trial_id, t.number, design_of(t.params)) for t in trials if t.state == TrialState.RUNNING]
        first = batch[0][1] if batch else _finished(study)
        end = min(budget.n_trials, (first // budget.workers + 1) * budget.workers)
        while first + len(batch) < end:
            study.sampler = sampler(budget.seed, len(study.get_trials(deepcopy=False)), budget.startup)
            trial = study.ask()
            batch.append((trial._trial_id, trial.number, suggest(trial, space)))
        designs = [d for *_, d in batch]
        results = list(execute.map(evaluate_one, designs)) if execute else [evaluate_one(d) for d in designs]
        for (trial_id, number, _), result in zip(batch, results, strict=True):
            _tell(study, trial_id, number, result, names, budget)
        evaluated += len(batch)
        if progress:
            progress(study, time.perf_counter() - start)
    return evaluated


def dominates(a: np.ndarray, b: np.ndarray) -> bool:
    """a (as minimised values) is no worse than b everywhere and better somewhere."""
    return bool(np.all(a <= b) and np.any(a < b))


def pareto(trials: Sequence[FrozenTrial], names: Sequence[str], feasible_only: bool) -> list[FrozenTrial]:
    """Non-dominated completed trials (lowest number first among equal values); ``feasible_only``: among those
    meeting the constraints."""
    sign = np.array([-1.0 if OBJECTIVES[k] == "maximize" else 1.0 for k in names])
    done = [t for t in trials if t.state == TrialState.COMPLETE and "error" not in t.user_attrs
            and (not feasible_only or max(_constraints(t)) <= 0)]
    values = [sign * np.asarray(t.values) for t in done]
    front, seen = [], set()
    for t, v in zip(done, values, strict=True):
        if tuple(v) in seen or any(dominates(u, v) for u in values):
            continue
        seen.add(tuple(v))
        front.append(t)
    return front


def finalists(front: Sequence[FrozenTrial], most: int, names: Sequence[str] = ()) -> list[FrozenTrial]:
    """At most ``most`` trials of the front: with the :data:`LEAD` objective among ``names`` the ``most`` of
    largest lead (ties: lower trial number; issue 30's target is that lead), else spread evenly along the first
    objective (ends included)."""
    if LEAD in names:
        k = list(names).index(LEAD)
        return sorted(front, key=lambda t: (-t.values[k], t.number))[:most]
    ordered = sorted(front, key=lambda t: (t.values[0], t.number))
    if len(ordered) <= most:
        return ordered
    idx = np.unique(np.round(np.linspace(0, len(ordered) - 1, most)).astype(int))
    return [ordered[i] for i in idx]
