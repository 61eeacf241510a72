"""predictive's success and wait against its chance level, and what limits it: the chance rule fed (a) the Kalman
forecast (predictive), (b) the true deck future with the hover error still sampled (conditioned on the drone's estimate of it now, as
predictive: a perfect deck forecast),
(c) the true future of both (the oracle). One pass per sea records each frame's predicted probability; a level's
decision is the first frame at or above it, then landed in truth (pipeline.landing.experiment.touchdown).

``python -m benchmarks.landing_levels [--seas N] [--processes P] [override ...]`` on perry_ss6_bem (needs the
hydro stage in data/cache: ``python -m pipeline stages=[hydro]``), D0, es_clf_qp, the rigid drone; the camera
estimates replaced by the true attitude (the measured estimation error is 0.01° RMS: the estimate is not the limit).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.engine.config import compose_group, compose_typed
from pipeline.landing import montecarlo
from pipeline.landing.chance import predict
from pipeline.landing.experiment import Stream, Touchdowns, forecaster, sea_deck, touchdown, truth
from pipeline.landing.setup import build, ship_model
from pipeline.rig.config import build as build_rig

LEVELS = (0.5, 0.6, 0.7, 0.8, 0.9, 0.95)
SOURCES = ("forecast", "deck truth, hover sampled", "truth (oracle)")


def setup(overrides: list[str]) -> Any:
    folders = sorted(Path("data/cache/hydro").glob("*/metrics.json"))
    if not folders:
        raise SystemExit("data/cache/hydro: no hydro stage in the cache; run python -m pipeline stages=[hydro]")
    folder = folders[0].parent
    L = compose_typed("landing", "drone_1kg", "payload=rigid", *overrides)
    traj = compose_typed("trajectory", "perry_ss6_bem").as_dict()
    ship = compose_typed("ship", "ffg7").as_dict()
    cog = np.asarray(json.loads(folders[0].read_text())["hydrostatics"]["cog_m"])
    hydro, spectral = ship_model(traj, L.forecast.spectral_seed, (folder, ship, cog))
    return build(L, build_rig(compose_group("rig", "d0")), compose_typed("controller", "es_clf_qp"), traj,
                 compose_typed("camera", "pi_v2").as_dict(), hydro, spectral)


def sea(seed: int) -> dict[str, Any]:
    w = montecarlo._WORKER
    assert w is not None
    s = w.s
    d = sea_deck(w, seed)
    st = Stream(s, d, seed, truth=True)
    fc, td = forecaster(s), Touchdowns(w, seed)
    home = np.asarray(s.rig.home_rpy, float)
    P = np.zeros((len(st.t), 3))
    for k in range(len(st.t)):
        e = st.rpy(k)
        fc.update(e)
        tk = float(st.t[k])
        noise = td.hover(k, d.hover[st.j[k]])
        got = td(fc, float(e[2]), noise)
        deck = np.column_stack([np.interp(tk + td.tau, d.t, d.x[:, 3 + i]) for i in range(3)])
        perfect = predict(td.tau, td.h, np.broadcast_to(deck, noise.shape), noise[..., :2], noise[..., 2],
                          w.feet, home, s.limits)
        P[k] = (np.nan if got is None else got.prob), perfect.prob, truth(w, d, tk).prob
    out: dict[str, Any] = {}
    for i, src in enumerate(SOURCES):
        for lv in LEVELS:
            ks = np.flatnonzero(P[:, i] >= lv)
            first = int(ks[0]) if ks.size else None
            o = touchdown(w, d, "predictive", first, float(st.t[first]) if first is not None else np.nan)
            out[f"{src}|{lv}"] = (o.success, o.wait_s, o.failed)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seas", type=int, default=20)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("overrides", nargs="*")
    a = ap.parse_args()
    s = setup(a.overrides)
    seeds = [s.landing.seed + i for i in range(a.seas)]
    f = s.landing.forecast
    if f.calibration_seas:
        s, cal = montecarlo.calibrate(s, list(range(f.calibration_seed, f.calibration_seed + f.calibration_seas)),
                                      seeds[:f.compare_seas], a.processes)
        print("calibration", cal)
    res = montecarlo._map(s, sea, seeds, a.processes, "levels")
    print(f"{a.seas} seas from {s.landing.seed}, overrides {a.overrides or 'none'}")
    for src in SOURCES:
        for lv in LEVELS:
            got = [r[f"{src}|{lv}"] for r in res]
            waits = [g[1] for g in got if np.isfinite(g[1])]
            fails: dict[str, int] = {}
            for g in got:
                for c in g[2]:
                    fails[c] = fails.get(c, 0) + 1
            print(f"{src:26s} level {lv:.2f}: success {sum(g[0] for g in got)}/{len(got)}, mean wait "
                  f"{np.mean(waits) if waits else np.nan:.1f} s, failed checks {fails}")


if __name__ == "__main__":
    main()
