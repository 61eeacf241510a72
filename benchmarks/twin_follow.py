"""Can the seed's loop as the twin models it (sensors=paper_hardware: tension PID on the low-passed load cell, no
feed-forward, stiff cables) make the platform follow the reference anywhere inside ``sensors.uncertain``? (issue 26)
A diagnostic, not a speed benchmark: ``python -m benchmarks.twin_follow`` (≈ 3 min CPU on this machine).

The seed's 1 Hz pose NRMSEs are 16–18 % (§4.2.4): half those of a platform that does not move, 1/(2√2) = 35.4 % of a
pure sine's range whatever its amplitude (evaluate.still_nrmse_pct; ≈ 33 % on the twin's faded reference). So a
parameter vector reproduces the seed's data only if its platform follows. Three measurements, the seed's 1 Hz test on
the plant (hardware.seed_scores, the shipped calibration lines of Table 4.5):

1. the shipped identified values, noise seeds 0/1/2: the pose NRMSE per DOF, a still platform's, and the platform's
   RMS motion about home over the reference's (motion ratio);
2. a Latin hypercube of ``N_LHS`` points over the whole box of ``sensors.uncertain`` (grid steps kept), noise seed 0:
   the least mean pose NRMSE (over the five DOFs the seed gives a 1 Hz NRMSE for) and its parameters;
3. outside the box: the loop as tight as the box allows (every range at its fastest end) with the series compliance
   and the SIMC closed-loop time constant pushed beyond their ranges, at the shipped motion scales: where the platform
   starts to follow (pose NRMSE below ``FOLLOWS``); open loop as the seed describes, and with the CLF-QP closed on the
   platform's true state at 1 Hz (a perfect motion capture; the seed does not say its CLF-QP used one).

And the closed-form estimate: a winch on tension PID reels at v = K_v k_p e (K_v = r ω₀/V_s the cable speed per
volt, k_p = 1/(K_v k (τ_c + θ)) SIMC), so a cable moving at v carries a tension error e = k (τ_c + θ) v: following
the reference's cable speeds with the seed's tension RMSE e needs k (τ_c + θ) ≤ e / v.
"""
from __future__ import annotations

import time
from dataclasses import replace
from functools import partial

import numpy as np
from scipy.stats import qmc

from benchmarks.bench_twin import TABLE_4_5
from pipeline.control.factory import make_controller
from pipeline.control.plant import PlatformModel
from pipeline.engine.config import compose_group, compose_typed
from pipeline.motion.params import from_params
from pipeline.rig import rig_from_dict
from pipeline.rig.kinematics import cable_lengths, rotation_rpy
from pipeline.sensing import cable
from pipeline.sensing import identify as idf
from pipeline.sensing.desired import desired_source
from pipeline.sensing.dynamics import TwinDynamics
from pipeline.sensing.evaluate import STATE_KEYS
from pipeline.sensing.hardware import paper_nrmse, paper_numbers, scaled_reference, seed_scores, state_feedback
from pipeline.sensing.loadcell_model import LoadCellArray, noise_grams

N_LHS = 64
FOLLOWS = 25.0
"""A pose NRMSE (%) below this: the platform follows (the seed's 16–18 %; a still platform's ≈ 33–35 %)."""
POSE = [2 + j for j, q in enumerate(STATE_KEYS) if q != "roll_deg"]    # the five DOFs with a seed 1 Hz NRMSE
FASTEST = {"motor.deadband_v": 0.1, "motor.supply_resistance_ohm": 0.0, "cable.friction_n": 0.0,
           "cable.friction_coef": 0.0, "pid.derivative_time_factor": 0.0, "loadcell.latency_s": 0.01,
           "loadcell.lowpass_hz": 5.0}
"""Every range of sensors.uncertain at its end that makes the loop fastest (the box's own bounds)."""
OUTSIDE = [(c, f) for f in (0.5, 0.1) for c in (4e-4, 1.2e-3, 4e-3, 1.2e-2, 4e-2, 0.12)]
"""(series compliance m/N, SIMC τ_c factor) probed: the compliance's upper bound 4e-4 up to 300×, τ_c at the box's
0.5 θ and at 0.1 θ."""


def main() -> None:
    rig_cfg = compose_group("rig", "d0")
    rig = rig_from_dict(rig_cfg)
    model = PlatformModel(rig)
    traj = from_params(compose_group("trajectory", "periodic"))
    home = np.r_[rig.home, rig.home_rpy]
    ccfg = compose_typed("controller", "es_clf_qp")
    sensors = compose_typed("sensors", "paper_hardware")
    ranges = idf.ranges_of(sensors)
    shipped = idf.values_of(sensors, ranges)
    lc = LoadCellArray(*TABLE_4_5, noise_grams(sensors.loadcell.noise_sigma, sensors.loadcell.noise_unit))
    ref1 = np.hstack([traj.pose + home, traj.vel, traj.acc])
    tests: dict[tuple[float, float], tuple[np.ndarray, object]] = {}
    dyn: list[TwinDynamics] = []

    def run(sets: list[dict[str, float]], seeds: list[int],
            closed: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(n, 8) RMSE, (n, 8) NRMSE %, (n, 6) motion ratio (means over seeds), still NRMSE (n, 6) of each set; with
        ``closed`` the CLF-QP stepped on each run's true state at 1 Hz instead of the model profile."""
        trials = [idf.trial(sensors, v, 1.0, rig_cfg["cable"]) for v in sets]
        if not dyn:
            p = trials[0][0]
            dyn.append(TwinDynamics(rig, model, p.sim_dt, int(round(p.tick / p.sim_dt))))
        out = [np.empty((len(sets), n)) for n in (8, 8, 6, 6)]
        scales = [sc for _, sc in trials]
        for scale in sorted(set(scales)):
            rows = [i for i, sc in enumerate(scales) if sc == scale]
            if scale not in tests:
                ref = scaled_reference(ref1, home, *scale)
                tests[scale] = ref, desired_source("model", ccfg, rig, model, traj.t, ref)(1.0)
            ref, profile = tests[scale]
            fb = state_feedback(partial(make_controller, replace(ccfg, rate_hz=1.0), rig, model), traj.t,
                                ref) if closed else None
            got = seed_scores(rig, model, dyn[0], [trials[i][0] for i in rows], lc,
                              lambda t, profile=profile: profile(t, None, None), traj.t, ref, seeds, fb)
            for a, b in zip(out[:3], (got.rmse, got.nrmse_pct, got.motion_ratio), strict=True):
                a[rows] = b.mean(axis=1)
            out[3][rows] = got.still_nrmse_pct
        return out[0], out[1], out[2], out[3]

    paper_n = paper_nrmse(1)
    fmt = " ".join
    print("seed 1 Hz NRMSE %  (tension lower/upper, surge sway heave roll pitch yaw): "
          + fmt("  --" if not np.isfinite(v) else f"{v:5.2f}" for v in paper_n))

    # 1. the shipped identified twin
    t0 = time.process_time()
    rm, nr, ratio, still = run([shipped], [0, 1, 2])
    print(f"\n1. shipped identified values, seeds 0/1/2 ({time.process_time() - t0:.1f} s CPU)")
    print("   RMSE rel. err vs seed:  " + fmt(f"{v:+.2f}" for v in rm[0] / paper_numbers(1) - 1))
    print("   NRMSE % ours:           " + fmt(f"{v:5.2f}" for v in nr[0]))
    print("   still platform NRMSE %:             " + fmt(f"{v:5.2f}" for v in still[0]))
    print("   motion ratio (platform RMS / reference RMS about home): " + fmt(f"{v:.4f}" for v in ratio[0]))

    # the closed-form estimate on the shipped twin
    p, (s_t, s_r) = idf.trial(sensors, shipped, 1.0, rig_cfg["cable"])
    ref = scaled_reference(ref1, home, s_t, s_r)
    L = cable_lengths(rig, ref[:, :3], rotation_rpy(ref[:, 3:6]))
    v_rms = np.sqrt(np.mean(np.gradient(L, traj.t, axis=0) ** 2, axis=0))
    k = cable.stiffness(L[0], p.cable.youngs_modulus, p.cable.diameter, p.cable.series_compliance)
    k_rope = cable.stiffness(L[0], p.cable.youngs_modulus, p.cable.diameter, 0.0)
    theta = p.loop_delay()
    tc = p.pid.tau_c_factor * theta
    kv = p.motor.roller_radius * p.motor.speed_per_volt()
    e_seed = float(np.mean(paper_numbers(1)[:2]))
    print(f"\n   closed form: K_v = r ω₀/V_s = {kv:.4f} m/(s·V); θ = {theta:.3f} s, τ_c = {tc:.3f} s; "
          f"k = {k.min():.0f} … {k.max():.0f} N/m (rope alone {k_rope.min():.0f} … {k_rope.max():.0f}); "
          f"reference cable speeds RMS {1e3 * v_rms.min():.2f} … {1e3 * v_rms.max():.2f} mm/s")
    need = e_seed / v_rms.mean()
    have = k * (tc + theta)
    print(f"   a cable following its reference speed carries e = k (τ_c + θ) v = {(have * v_rms).min():.0f} … "
          f"{(have * v_rms).max():.0f} N RMS (seed: {e_seed:.2f} N); k (τ_c + θ) = {have.min():.0f} … "
          f"{have.max():.0f} N·s/m against e/v = {need:.0f} N·s/m allowed: {have.mean() / need:.0f}× too stiff/slow")
    th_min = replace(p, latency_s=FASTEST["loadcell.latency_s"], lowpass_hz=FASTEST["loadcell.lowpass_hz"]).loop_delay()
    c_need = (1.5 * th_min / need) - 1.0 / k_rope.min()
    print(f"   at the box's fastest loop (θ = {th_min:.3f} s, τ_c = 0.5 θ): k <= e/v / (1.5 θ) = "
          f"{need / (1.5 * th_min):.0f} N/m, a series compliance >= {c_need:.2e} m/N ({c_need / 4e-4:.1f}× the "
          "range's top 4e-4)")

    # 2. Latin hypercube over the box
    u = qmc.LatinHypercube(d=len(ranges), seed=0).random(N_LHS)
    sets = []
    for row in u:
        v = {}
        for r, x in zip(ranges, row, strict=True):
            val = r.value(float(x))
            v[r.key] = round(round((val - r.low) / r.step) * r.step + r.low, 9) if r.step else val
        sets.append(v)
    t0 = time.process_time()
    rm, nr, ratio, still = run(sets, [0])
    pose = nr[:, POSE].mean(axis=1)
    order = np.argsort(pose)
    print(f"\n2. Latin hypercube, {N_LHS} points × seed 0 ({time.process_time() - t0:.1f} s CPU): mean pose NRMSE "
          f"(5 DOFs) min {pose.min():.2f} %, median {np.median(pose):.2f} %, max {pose.max():.2f} %; "
          f"points below {FOLLOWS:.0f} % in every DOF: {int(np.sum(np.all(nr[:, POSE] < FOLLOWS, axis=1)))}")
    print("   least NRMSE % per number over the sample: " + fmt(f"{v:5.2f}" for v in nr.min(axis=0)))
    for i in order[:3]:
        print(f"   {pose[i]:.2f} %: NRMSE " + fmt(f"{v:5.2f}" for v in nr[i]) + "; motion ratio "
              + fmt(f"{v:.3f}" for v in ratio[i]) + "\n     at " + ", ".join(f"{key}={val:.4g}"
                                                                               for key, val in sets[i].items()))
    print("   largest motion ratio per DOF over the sample: " + fmt(f"{v:.3f}" for v in ratio.max(axis=0)))

    # 3. outside the box
    print("\n3. the fastest loop inside the box, series compliance and τ_c beyond their ranges (shipped scales, "
          "seed 0)")
    base = {**shipped, **FASTEST}
    sets = [{**base, "cable.series_compliance_m_per_n": c, "pid.tau_c_factor": f} for c, f in OUTSIDE]
    for label, closed in (("open loop (the model profile, as the seed describes)", False),
                          ("closed on the true state (CLF-QP at 1 Hz on a perfect motion capture)", True)):
        t0 = time.process_time()
        rm, nr, ratio, still = run(sets, [0], closed)
        print(f"   {label} ({time.process_time() - t0:.1f} s CPU)")
        for (c, f), n, rr, r in zip(OUTSIDE, nr, ratio, rm, strict=True):
            print(f"   compliance {c:.1e} m/N ({c / 4e-4:5.1f}× top), τ_c {f} θ: pose NRMSE "
                  + fmt(f"{v:5.2f}" for v in n[2:]) + f" (mean {n[POSE].mean():.2f}); motion ratio "
                  + fmt(f"{v:.3f}" for v in rr) + f"; tension RMSE {r[0]:.2f} / {r[1]:.2f} N")


if __name__ == "__main__":
    main()
