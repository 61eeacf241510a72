"""Fusion stage speed (issue 26): the stage's twin runs (sensors=hardware: the 18 runs of its plan and the 4 extra
noise seeds of the consistency tests, 11 s each on the default periodic trajectory) one at a time, as the stage ran
them before, and in one lockstep batch (``twin.simulate_twins``: per tick one compiled plant call and one elastic-FK
call for every run, the filters stacked), CPU seconds of this process (``time.process_time``; the machine is shared).

``python -m benchmarks.bench_fusion``. Prints both, their ratio, and the largest difference between the two paths'
results (true tensions, poses, every estimator, NIS, covariances): the batch does each run's arithmetic as a lone run
does, so it is 0. The stage's own cold time is in the README (``python -m pipeline stages=[fusion] rerun=[fusion]``).
"""
from __future__ import annotations

import time

import numpy as np

from pipeline.control.plant import PlatformModel
from pipeline.engine.config import compose_group, compose_typed
from pipeline.motion.params import from_params
from pipeline.rig import rig_from_dict
from pipeline.sensing import experiment as ex
from pipeline.sensing.desired import desired_source
from pipeline.sensing.dynamics import TwinDynamics
from pipeline.sensing.fk_estimate import ElasticFk
from pipeline.sensing.loadcell_model import LoadCellArray, noise_grams
from pipeline.sensing.params import twin_params
from pipeline.sensing.twin import TwinResult, simulate_twin, simulate_twins

TABLE_4_5 = (np.array([-146.41, -79.16, -85.69, -134.15, -139.85, -81.53, -86.67, -79.05]),
             np.array([1443782, 587084, 476585, 1495753, 890682, 220441, 857388, 787862], dtype=float))
"""The seed's calibration lines (Table 4.5: counts/g, counts) — the calibration stage reproduces them closely."""


def _largest_difference(a: TwinResult, b: TwinResult) -> float:
    pairs = [(a.tension, b.tension), (a.pose, b.pose), (a.volts, b.volts), (a.nis, b.nis), (a.nis_joint, b.nis_joint)]
    pairs += [(a.estimates[k], b.estimates[k]) for k in a.estimates]
    pairs += [(a.tension_cov[k], b.tension_cov[k]) for k in a.tension_cov]
    worst = 0.0
    for x, y in pairs:
        if not np.array_equal(np.isnan(x), np.isnan(y)):
            return float("inf")
        worst = max(worst, float(np.nanmax(np.abs(x - y), initial=0.0)))
    return worst


def main() -> bool:
    rig_cfg = compose_group("rig", "d0")
    rig = rig_from_dict(rig_cfg)
    model = PlatformModel(rig)
    traj = from_params(compose_group("trajectory", "periodic"))
    ref = np.hstack([traj.pose + np.r_[rig.home, rig.home_rpy], traj.vel, traj.acc])
    s = compose_typed("sensors", "hardware")
    ccfg = compose_typed("controller", "es_clf_qp")
    base = twin_params(s.as_dict(), rig_cfg["cable"])
    unit = s.loadcell.noise_unit
    cells = {u: LoadCellArray(*TABLE_4_5, noise_grams(s.loadcell.noise_sigma, u)) for u in ("kgf", "N")}
    jobs = [(r, seed) for _, r, seed in ex.batch(ex.plan(base, s), s)]
    sources = {src: desired_source(src, ccfg, rig, model, traj.t, ref) for src in ("model", "twin")}
    dyn = TwinDynamics(rig, model, base.sim_dt, int(round(base.tick / base.sim_dt)))
    fk = ElasticFk(rig, slack=True)

    def args():                   # fresh desired sources (the twin source's controllers keep state) and generators
        return ([sources[r.source](r.params.update_hz) for r, _ in jobs], [cells[r.noise_unit] for r, _ in jobs],
                [r.params for r, _ in jobs], [np.random.default_rng(seed) for _, seed in jobs],
                [r.estimate for r, _ in jobs])

    des, lcs, params, rngs, est = args()
    start = time.process_time()
    alone = [simulate_twin(rig, model, d, lc, p, traj.t, ref, g, dyn, e, fk)
             for d, lc, p, g, e in zip(des, lcs, params, rngs, est, strict=True)]
    alone_s = time.process_time() - start
    des, lcs, params, rngs, est = args()
    start = time.process_time()
    batch = simulate_twins(rig, model, des, lcs, params, traj.t, ref, rngs, dyn, est, fk)
    batch_s = time.process_time() - start
    diff = max(_largest_difference(a, b) for a, b in zip(alone, batch, strict=True))
    print(f"{len(jobs)} twin runs of {traj.t[-1] - traj.t[0]:.1f} s ({sum(est)} with estimators), noise unit {unit}")
    print(f"{'':44s} {'CPU s':>7s} {'per run':>8s} {'vs one at a time':>17s}")
    for label, sec in (("one at a time (simulate_twin, the old path)", alone_s),
                       ("one lockstep batch (simulate_twins)", batch_s)):
        print(f"{label:44s} {sec:7.2f} {sec / len(jobs):8.3f} {alone_s / sec:17.1f}")
    print(f"largest |difference| between the two paths' results: {diff:.1e} (tensions N, poses, NIS, covariances)")
    return bool(diff == 0.0)


if __name__ == "__main__":
    raise SystemExit(0 if main() else 1)
