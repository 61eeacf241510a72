"""Stage `identify` (issue 26): the twin's uncertain parameters (``sensors.uncertain``) fitted to the seed's 1 Hz
hardware test (pipeline/sensing/identify.py), the 10 Hz test predicted with them. Run on request only:
``python -m pipeline experiment=twin_identification``. Writes ``conf/sensors/<name>_identified.yaml`` (defaults:
the fitted sensors option, then the identified values), runnable with ``--config-dir <run>/identify/conf``."""
from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from functools import partial
from typing import Any

import numpy as np
import pandas as pd

from pipeline.control.factory import make_controller
from pipeline.engine.runner import StageContext, stage
from pipeline.errors import ConfigError
from pipeline.sensing import identify as idf
from pipeline.sensing.desired import DesiredTensions, desired_source
from pipeline.sensing.evaluate import HARDWARE_KEYS
from pipeline.sensing.hardware import paper_numbers, scaled_reference, seed_test, state_feedback
from pipeline.sensing.setup import twin_setup

log = logging.getLogger(__name__)


@stage("identify", reads=("rig", "sensors", "controller"), needs=("calibration", "trajectory"), on_request=True)
def run(ctx: StageContext) -> dict[str, Any]:
    s, ccfg, ident = ctx.cfg.sensors, ctx.cfg.controller, ctx.cfg.sensors.identify
    if not s.uncertain:
        raise ConfigError(f"sensors.uncertain: sensors={s.name} names no parameter to identify; use "
                          "sensors=paper_hardware (experiment=twin_identification)")
    rig_cable = ctx.cfg.plain["rig"]["cable"]
    ts = twin_setup(ctx.cfg.rig, s, rig_cable, ctx.metrics("calibration"),
                    ctx.input("calibration") / "metrics.json", ctx.read_table("trajectory", "trajectory"),
                    ctx.input("trajectory") / "trajectory.parquet")
    tests: dict[tuple[float, float], tuple[np.ndarray, DesiredTensions]] = {}

    def test_at(scale: tuple[float, float]) -> tuple[np.ndarray, DesiredTensions]:
        """The reference at these motion scales and the CLF-QP's model profile along it (one model run per pair)."""
        key = (round(scale[0], 9), round(scale[1], 9))
        if key not in tests:
            ref = scaled_reference(ts.ref1, ts.home, *key)
            tests[key] = ref, desired_source("model", ccfg, ts.rig, ts.model, ts.traj.t, ref)(1.0)
        return tests[key]

    def evaluate_at(hz: float) -> Callable[[Sequence[Mapping[str, float]]], np.ndarray]:
        def evaluate(sets: Sequence[Mapping[str, float]]) -> np.ndarray:
            trials = [idf.trial(s, v, hz, rig_cable) for v in sets]
            out = np.empty((len(sets), len(HARDWARE_KEYS)))
            scales = [scale for _, scale in trials]
            for scale in sorted(set(scales)):                     # one batched plant call per reference
                rows = [i for i, sc in enumerate(scales) if sc == scale]
                ref, profile = test_at(scale)
                closed = state_feedback(partial(make_controller, replace(ccfg, rate_hz=hz), ts.rig, ts.model),
                                        ts.traj.t, ref) if s.desired_source == "twin" else None
                out[rows] = seed_test(ts.rig, ts.model, ts.dyn, [trials[i][0] for i in rows], ts.loadcells,
                                      partial(profile, x=None, ref=None), ts.traj.t, ref, ident.seeds,
                                      closed).mean(axis=1)
            return out
        return evaluate

    ranges = idf.ranges_of(s)
    paper = {hz: paper_numbers(hz) for hz in (1, 10)}
    start = idf.values_of(s, ranges)
    result = idf.fit(ranges, evaluate_at(1.0), paper[1], ident.n_trials, ident.batch, ident.startup_trials,
                     ident.sampler_seed, start)
    best = result["values"][result["best"]]
    sens = idf.sensitivities(ranges, evaluate_at(1.0), best, ident.sensitivity_step)
    top = np.argsort(result["objective"])[:ident.batch]          # the best fits, one batch of them
    metrics = idf.report(ranges, result, sens, top, evaluate_at(10.0)([result["values"][i] for i in top]), paper,
                         start, ident.seeds)
    ctx.csv("trials", pd.DataFrame(idf.trials_table(result)))
    conf = ctx.out / "conf" / "sensors"
    conf.mkdir(parents=True)
    (conf / f"{s.name}_identified.yaml").write_text(idf.identified_yaml(
        s.name, best, metrics["fit"]["objective"], len(result["values"]), ident.seeds))
    return metrics
