"""Identification of the twin's uncertain parameters (``sensors.uncertain``) on the seed's 1 Hz test.

The seed's test gives eight numbers y (measured tension RMSE of the lower and upper cables, platform RMSE per DOF;
§4.2.4, data/paper/fusion.csv). For a parameter vector ϑ the twin's numbers ŷ(ϑ) are the mean over the noise seeds
of the plant's runs (hardware.py, the seed's loop). The fit minimises the mean squared log ratio

    J(ϑ) = (1/8) Σ_j ln²(ŷ_j(ϑ) / y_j)

(a relative error, the same weight for a newton and a degree) over the box of ``sensors.uncertain`` with Optuna's
TPE sampler, ``batch`` trials asked at once and evaluated in one batched plant call.

Identifiability at the fit: the sensitivities S_jk = ∂ ln ŷ_j / ∂u_k by central differences in the range-normalised
coordinate u_k = (ϑ_k − low_k)/(high_k − low_k) (step ``sensitivity_step``, one-sided at a bound), their singular
values, and the spread of every trial whose eight numbers all lie within ±20 % (if none does, the trials with
J ≤ 2 J_best).
"""
from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from pipeline.engine.keys import walk
from pipeline.sensing.config import Schema as Sensors
from pipeline.sensing.config import with_values
from pipeline.sensing.evaluate import HARDWARE_KEYS
from pipeline.sensing.params import twin_params
from pipeline.sensing.twin import TwinParams

log = logging.getLogger(__name__)
WITHIN = 0.20
"""The fit target of issue 26: each 1 Hz number within ±20 % of the seed's."""

DETERMINED = 0.05
"""A parameter direction counts as determined by the numbers if moving across its whole range changes their logs by at
least this much (singular value of the range-normalised sensitivity matrix; 0.05 ≈ 5 %)."""

Evaluate = Callable[[Sequence[Mapping[str, float]]], np.ndarray]
"""evaluate(parameter sets) -> (n_sets, 8) mean twin numbers of each set."""


@dataclass(frozen=True)
class Range:
    """One fitted parameter: its dotted sensors key, its range, and its grid step (0: continuous)."""

    key: str
    low: float
    high: float
    step: float = 0.0

    def value(self, u: float) -> float:
        return self.low + float(np.clip(u, 0.0, 1.0)) * (self.high - self.low)

    def unit(self, value: float) -> float:
        return (value - self.low) / (self.high - self.low)


def ranges_of(sensors: Sensors) -> list[Range]:
    """The fit box of ``sensors.uncertain``."""
    return [Range(u.key, float(u.low), float(u.high), float(u.step)) for u in sensors.uncertain]


def values_of(sensors: Sensors, ranges: Sequence[Range]) -> dict[str, float]:
    """The configured value of each range's key (the fit's first trial)."""
    plain = sensors.as_dict()
    return {r.key: float(walk(plain, r.key)) for r in ranges}


def trial(sensors: Sensors, values: Mapping[str, float], update_hz: float,
          rig_cable: Mapping[str, Any]) -> tuple[TwinParams, tuple[float, float]]:
    """The twin of ``sensors`` with the dotted keys of ``values`` set, at ``update_hz``, and its motion scales
    (translation, rotation)."""
    full = {**with_values(sensors.as_dict(), dict(values)), "update_hz": update_hz}
    scale = full["motion_scale"]
    return twin_params(full, rig_cable), (float(scale["translation"]), float(scale["rotation"]))


def objective(ours: np.ndarray, paper: np.ndarray) -> np.ndarray:
    """J = mean_j ln²(ŷ_j / y_j) over the last axis (inf where a number is not finite or not > 0)."""
    ratio = np.asarray(ours, dtype=float) / np.asarray(paper, dtype=float)
    ok = np.all(np.isfinite(ratio) & (ratio > 0), axis=-1)
    return np.where(ok, np.mean(np.log(np.where(ratio > 0, ratio, 1.0)) ** 2, axis=-1), np.inf)


def fit(ranges: Sequence[Range], evaluate: Evaluate, paper: np.ndarray, n_trials: int, batch: int,
        startup_trials: int, sampler_seed: int, start: Mapping[str, float]) -> dict[str, Any]:
    """Optuna TPE over the box (the configured values ``start``, clipped into it, enqueued first); returns every
    trial's values, numbers and J, and the best trial."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="minimize",
                                sampler=optuna.samplers.TPESampler(seed=sampler_seed, n_startup_trials=startup_trials))
    study.enqueue_trial({r.key: float(np.clip(start[r.key], r.low, r.high)) for r in ranges})
    values, numbers, scores = [], [], []
    done = 0
    while done < n_trials:
        trials = [study.ask() for _ in range(min(batch, n_trials - done))]
        sets = [{r.key: t.suggest_float(r.key, r.low, r.high, step=r.step or None) for r in ranges} for t in trials]
        got = evaluate(sets)
        J = objective(got, paper)
        for t, j in zip(trials, J, strict=True):
            study.tell(t, float(j) if np.isfinite(j) else 1e9)
        values += sets
        numbers.append(got)
        scores.append(J)
        done += len(trials)
        best = int(np.argmin(np.concatenate(scores)))
        rel = np.concatenate(numbers)[best] / paper - 1.0
        log.info("[identify] %d/%d trials: best J = %.4f, its worst 1 Hz number %+.0f %% (%s)", done, n_trials,
                 float(np.concatenate(scores)[best]), 100 * rel[np.argmax(np.abs(rel))],
                 ", ".join(f"{k.split('.')[-1]}={v:.3g}" for k, v in values[best].items()))
    numbers_all, J_all = np.concatenate(numbers), np.concatenate(scores)
    best = int(np.argmin(J_all))
    return {"values": values, "numbers": numbers_all, "objective": J_all, "best": best}


def sensitivities(ranges: Sequence[Range], evaluate: Evaluate, best: Mapping[str, float],
                  step: float) -> dict[str, Any]:
    """S (8, n) = ∂ ln ŷ / ∂u at the fit (module docstring), its singular values, and the numbers at each probe."""
    probes, where = [dict(best)], []
    for r in ranges:
        u = r.unit(best[r.key])
        h = max(step, r.step / (r.high - r.low))       # a gridded parameter moves by at least one grid step
        lo, hi = max(u - h, 0.0), min(u + h, 1.0)
        probes += [{**best, r.key: r.value(lo)}, {**best, r.key: r.value(hi)}]
        where.append(hi - lo)
    got = np.log(np.maximum(evaluate(probes), 1e-300))
    S = np.column_stack([(got[2 + 2 * i] - got[1 + 2 * i]) / where[i] for i in range(len(ranges))])
    return {"matrix": S, "singular_values": np.linalg.svd(S, compute_uv=False), "centre": np.exp(got[0])}


def spread(ranges: Sequence[Range], result: Mapping[str, Any], paper: np.ndarray) -> dict[str, Any]:
    """Per parameter the [min, max] over the trials that fit (every number within ±20 %; if none, J ≤ 2 J_best)."""
    rel = np.abs(result["numbers"] / paper - 1.0)
    within = np.flatnonzero(np.all(rel <= WITHIN, axis=1))
    basis = "all eight 1 Hz numbers within ±20 %"
    if within.size == 0:
        J = result["objective"]
        within = np.flatnonzero(J <= 2.0 * J[result["best"]])
        basis = "no trial has all eight within ±20 %: the trials with J <= 2 J_best"
    return {"basis": basis, "trials": int(within.size),
            "range": {r.key: [float(min(result["values"][i][r.key] for i in within)),
                              float(max(result["values"][i][r.key] for i in within))] for r in ranges}}


def report(ranges: Sequence[Range], result: Mapping[str, Any], sens: Mapping[str, Any], top: np.ndarray,
           top10: np.ndarray, paper: Mapping[int, np.ndarray], start: Mapping[str, float],
           seeds: Sequence[int]) -> dict[str, Any]:
    """The identify stage's metrics: the parameters (range, identified value, start, at a bound), the fit's 1 Hz row,
    the 10 Hz prediction of the best fit and the 10 Hz / 1 Hz ratios of the ``top`` fits (their 10 Hz numbers
    ``top10``), and the identifiability (sensitivities, singular values, spread)."""
    best = result["values"][result["best"]]
    fit1, fit10 = result["numbers"][result["best"]], top10[0]
    keys = [r.key for r in ranges]

    def row(ours: np.ndarray, hz: int) -> dict[str, Any]:
        return {q: {"paper": float(p), "ours": float(o), "rel_err": float(o / p - 1.0)}
                for q, p, o in zip(HARDWARE_KEYS, paper[hz], ours, strict=True)}
    at_bound = [r.key for r in ranges if min(r.unit(best[r.key]), 1 - r.unit(best[r.key])) < 0.02]
    return {
        "parameters": {r.key: {"low": r.low, "high": r.high, "identified": best[r.key], "start": start[r.key],
                               "at_bound": r.key in at_bound} for r in ranges},
        "fit": {"objective": float(result["objective"][result["best"]]), "trials": len(result["values"]),
                "seeds": list(seeds), "hz1": row(fit1, 1),
                "hz1_within_20pct": bool(np.all(np.abs(fit1 / paper[1] - 1) <= WITHIN))},
        "predicted": {"hz10": row(fit10, 10),
                      "hz10_within_factor_1_5": bool(np.all(np.abs(np.log(fit10 / paper[10])) <= np.log(1.5))),
                      "hz10_worse_than_hz1": {q: bool(fit10[j] > fit1[j]) for j, q in enumerate(HARDWARE_KEYS)},
                      "best_fits": {"trials": [int(i) for i in top],
                                    "objective": [float(result["objective"][i]) for i in top],
                                    "hz10_over_hz1": {q: [float(top10[n, j] / result["numbers"][i, j])
                                                          for n, i in enumerate(top)]
                                                      for j, q in enumerate(HARDWARE_KEYS)}}},
        "identifiability": {"sensitivity": {q: dict(zip(keys, map(float, sens["matrix"][j]), strict=True))
                                            for j, q in enumerate(HARDWARE_KEYS)},
                            "singular_values": sens["singular_values"].tolist(),
                            "undetermined_directions": len(ranges) - int(np.sum(sens["singular_values"] >= DETERMINED)),
                            "column_norm": {r.key: float(np.linalg.norm(sens["matrix"][:, i]))
                                            for i, r in enumerate(ranges)},
                            "spread": spread(ranges, result, paper[1])},
        "at_bound": at_bound,
    }


def trials_table(result: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One row per trial: its values, J and its eight 1 Hz numbers."""
    return [{**v, "objective": j, **{f"hz1.{q}": n for q, n in zip(HARDWARE_KEYS, num, strict=True)}}
            for v, j, num in zip(result["values"], result["objective"], result["numbers"], strict=True)]


def identified_yaml(name: str, best: Mapping[str, float], objective: float, trials: int, seeds: Sequence[int]) -> str:
    """``conf/sensors/<name>_identified.yaml``: defaults the fitted option, then the identified values (4 digits)."""
    values = OmegaConf.create({})
    for key, value in best.items():
        OmegaConf.update(values, key, float(f"{value:.4g}"), merge=True)
    text = OmegaConf.to_yaml(values)
    return (f"# Identified by `python -m pipeline experiment=twin_identification` on the seed's 1 Hz test (stage "
            f"identify)\n# objective J = {objective:.4f} after {trials} trials, seeds {list(seeds)}\n"
            f"defaults:\n  - {name}\n  - _self_\n\nname: {name}_identified\n{text}")
