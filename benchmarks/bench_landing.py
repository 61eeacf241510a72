"""Landing experiment cost per sea, one core: the rig's tracking run, the camera frames (render + detect +
estimate), the four policies with their after-touchdown runs and the failures' re-runs.

``python -m benchmarks.bench_landing [--seas N]``. Baseline measured in the same run: the tracking simulation of
one sea alone (what any deck-motion experiment pays). Prints CPU seconds per sea and the projection for the target,
4 policies x 50 seas on 2 cores <= 5 min (CPU time, so the projection holds on an idle machine; wall time on a
loaded machine is longer).
"""
from __future__ import annotations

import argparse
import time

from pipeline.control.simulate import simulate
from pipeline.engine.config import compose_group, compose_typed
from pipeline.landing.experiment import Worker, run_sea
from pipeline.landing.setup import build
from pipeline.motion.params import generate
from pipeline.rig.config import build as build_rig

TARGET_S = 300.0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seas", type=int, default=3)
    n = ap.parse_args().seas
    rig = build_rig(compose_group("rig", "d0"))
    L = compose_typed("landing", "drone_1kg", "payload=rigid")
    traj = compose_typed("trajectory", "perry_ss6_paper").as_dict()   # no hydro stage needed: same sizes as the BEM
    comp = generate({**traj, "seed": L.forecast.spectral_seed}).components
    camera = compose_typed("camera", "pi_v2").as_dict()
    s = build(L, rig, compose_typed("controller", "es_clf_qp"), traj, camera, None, (comp.amp[:, 3:5], comp.omega_e))
    w = Worker(s)
    t0 = time.process_time()
    for seed in range(n):
        simulate(w.plant, w.controller, w.reference(seed))
    base = (time.process_time() - t0) / n
    t0 = time.process_time()
    frames = 0
    for seed in range(n):
        _, st, _, _ = run_sea(w, seed)
        frames += st.done
    per = (time.process_time() - t0) / n
    print(f"tracking run alone (baseline): {base:.2f} CPU s per sea")
    print(f"whole sea (tracking, {frames / n:.0f} frames, 4 policies, re-runs): {per:.2f} CPU s per sea "
          f"= {per / base:.2f} x baseline")
    proj = 50 * per / 2
    print(f"projected 4 policies x 50 seas on 2 cores: {proj:.0f} s "
          f"(target {TARGET_S:.0f} s: ratio {proj / TARGET_S:.2f})")


if __name__ == "__main__":
    main()
