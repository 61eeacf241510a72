"""Why the MPC that predicts through its identified actuators scores worse on sensors=hardware (issue 27 follow-up).

``python -m benchmarks.mpc_actuators_twin <run dir> [seeds] [rates] [sources]`` with the run directory of a
``python -m pipeline experiment=control_twin sensors=hardware …`` run (its calibrated load cells,
``<run dir>/calibration/metrics.json``, so that every case is the control stage's own: seed 0 reproduces its
cases to the digit), e.g. ``… data/runs/<stamp> 0,1,2,3,4 10,100 encoder,truth``. Not a speed benchmark.

1. The step responses (actuator.step_test, as the stage) fitted per cable over actuator.FIT_S by the stage's first
   order plus dead time and by a second order, y = g (1 − e^{−ζ s/T} (cos ω_d s + ζ/(T ω_d) sin ω_d s)),
   s = t − d, ω_d = √(1 − ζ²)/T: RMSE of each fit.
2. Per draw (``sensors.seed``) × interface rate × state source, S of es_clf_qp, the plain MPC, the MPC through an
   identity actuator model (g = 1, T = 0.1 ms, no delay: on the ideal plant the plain MPC to 2e-4 in S; what the
   twin's scatter alone does to two practically equal controllers) and the MPC through the identified model (the
   stage's "… actuators" case), with their medians.
3. On the plain MPC's 100 Hz run with the true state (draw 0), how far the twin's true tension is from the desired
   one during tracking, RMSE(τ − u), and the best first-order lag + dead time fitted per cable to that record
   (desired → true), its RMSE against the true tension's own standard deviation, and the step-test model's RMSE
   on the same record.
4. On a plant that follows a lag exactly (tests/control/lagged_plant.py: the rigid-body platform fed the lag's true
   tension, 2 s sinusoid), at 100 and 10 Hz: the MPC through the sensors=hardware lag (g 1.09, 30 ms, 47 ms dead
   time) on a plant with it, the plain MPC on the same plant, and the plain MPC on plants with a 1 ms lag (g 1) and
   with none (1 ns): S and the true tensions' range.
"""
from __future__ import annotations

import json
import logging
import statistics
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import lfilter

from pipeline.control import actuator, yardstick
from pipeline.control import cases as C
from pipeline.control.lag_model import LagModel
from pipeline.control.plant import PlatformModel
from pipeline.control.simulate import Reference
from pipeline.engine.config import compose_group, compose_typed
from pipeline.motion.params import from_params
from pipeline.rig import rig_from_dict
from pipeline.sensing.setup import twin_plant


def second_order(t: np.ndarray, delay: float, tc: float, zeta: float, gain: float) -> np.ndarray:
    """The unit-step response of g / (T² s² + 2 ζ T s + 1) after a dead time d (any ζ ≥ 0: complex ω_d above 1)."""
    s = np.maximum(np.asarray(t, dtype=float) - delay, 0.0)
    wd = np.sqrt(complex(1.0 - zeta * zeta)) / tc
    y = 1.0 - np.exp(-zeta * s / tc) * (np.cos(wd * s) + (zeta / tc) * s * np.sinc(wd * s / np.pi))
    return gain * y.real


def setup(calibration: Path, seed: int) -> dict:
    rig_cfg = compose_group("rig", "d0")
    rig = rig_from_dict(rig_cfg)
    model = PlatformModel(rig)
    traj = from_params(compose_group("trajectory", "periodic"))
    ref = Reference(traj.t, traj.pose + np.r_[rig.home, rig.home_rpy], traj.vel, traj.acc).resample(0.001)
    sensors = compose_typed("sensors", "hardware", f"seed={seed}")
    plant = twin_plant(rig, model, sensors, rig_cfg["cable"], json.loads(calibration.read_text()), calibration,
                       "plant.kind: twin", "")
    plain = compose_typed("plant", "twin")
    test = actuator.step_test(rig, model, plant.dyn, plant.base, plant.loadcells, plain.step_amplitude_n,
                              plain.step_duration_s, seed)
    return {"rig": rig, "model": model, "ref": ref, "plant": plant, "seed": seed, "test": test,
            "act": actuator.identify(test), "landing": compose_typed("landing", "drone_1kg").active(rig),
            "stick": yardstick.yardstick_si(yardstick.PROJECT / "data/paper/control.csv", "periodic")}


def run(S: dict, name: str, hz: float, source: str, lag: LagModel | None) -> tuple[dict, object]:
    p = S["plant"]
    return C.twin_case(S["rig"], S["model"], p.dyn, p.base, p.loadcells, compose_typed("controller", name), hz, source,
                       0.0, S["ref"], S["landing"], S["stick"], np.random.default_rng([S["seed"]]), lag)


def fits(test: actuator.StepTest) -> None:
    t = test.t
    sel = t <= actuator.FIT_S
    y = (test.tension[0][sel] - test.baseline[0]) / (test.amplitudes[0] * test.direction)
    fo = actuator.identify(test)
    for i in range(y.shape[1]):
        f = least_squares(lambda th, i=i: second_order(t[sel], *th) - y[:, i], x0=[0.0, 0.1, 0.1, 1.0],
                          bounds=([0.0, 1e-3, 0.0, 0.0], [1.0, 5.0, 3.0, 3.0]))
        d, tc, z, g = f.x
        print(f"  cable {i}: first order d {fo.delay_s[i]:.3f} s T {fo.time_constant_s[i]:.3f} s g {fo.gain[i]:.3f} "
              f"RMSE {fo.fit_rmse[i]:.3f} | second order d {d:.3f} s ω_n {1 / tc:.2f} rad/s ζ {z:.3f} g {g:.3f} "
              f"RMSE {np.sqrt(np.mean(f.fun ** 2)):.3f}")


def tracking(S: dict) -> None:
    _, res = run(S, "mpc", 100.0, "truth", None)
    u, y = res.desired[0], res.tension[0]
    dt = float(res.t[1] - res.t[0])

    def lagged(th: np.ndarray, i: int) -> np.ndarray:
        d, tc, g, c = th
        nd = int(round(d / dt))
        a = np.exp(-dt / tc)
        ud = np.r_[np.full(nd, u[0, i]), u[:len(u) - nd, i]] if nd else u[:, i]
        return c + u[0, i] + lfilter([g * (1 - a)], [1, -a], ud - u[0, i])

    lag = S["act"].lag_model()
    for i in range(u.shape[1]):
        best = min((least_squares(lambda th, i=i: lagged(th, i) - y[:, i], x0=[d0, 0.05, 1.0, 0.0],
                                  bounds=([0, 1e-3, 0, -20], [0.5, 2, 3, 20])) for d0 in (0.0, 0.02, 0.05, 0.1)),
                   key=lambda f: f.cost)
        step = lagged(np.r_[lag.delay_s, lag.time_constant_s[i], lag.gain[i], 0.0], i) - y[:, i]
        print(f"  cable {i}: RMSE(τ − u) {np.sqrt(np.mean((y[:, i] - u[:, i]) ** 2)):.2f} N, std τ "
              f"{np.std(y[:, i]):.2f} N; best fit d {best.x[0]:.3f} s T {best.x[1]:.3f} s g {best.x[2]:.3f}: RMSE "
              f"{np.sqrt(np.mean(best.fun ** 2)):.2f} N; step-test model RMSE {np.sqrt(np.mean(step ** 2)):.2f} N")


def lagged() -> None:
    import warnings

    from pipeline.control.base import pose_error
    from pipeline.control.factory import make_controller
    from pipeline.control.mpc import Mpc
    from pipeline.control.plant import Plant
    from tests.control.conftest import D0, params, sinusoid
    from tests.control.lagged_plant import S, run_lagged

    warnings.filterwarnings("ignore", category=RuntimeWarning)        # the diverging runs overflow
    model = PlatformModel(D0)
    stick = yardstick.yardstick_si(yardstick.PROJECT / "data/paper/control.csv", "periodic")
    ref, plant, m = sinusoid(2.0), Plant(model, 1e-3), D0.m
    rest = S(pose_error(np.tile(ref.pose[0], (len(ref.t), 1)), ref.pose), stick)
    hw = LagModel(np.full(m, 1.09), np.full(m, 0.03), 0.047)
    print(f"  a motionless platform: S {rest:.1f}")
    for hz in (100.0, 10.0):
        p = C.at_rate(params("mpc"), hz)
        for label, ctrl, lag in (("MPC through it, plant with the hardware lag", Mpc(model, p, actuator=hw), hw),
                                 ("plain MPC, plant with the hardware lag", make_controller(p, D0, model), hw),
                                 ("plain MPC, plant with a 1 ms lag", make_controller(p, D0, model),
                                  LagModel(np.ones(m), np.full(m, 1e-3), 0.0)),
                                 ("plain MPC, plant without lag", make_controller(p, D0, model),
                                  LagModel(np.ones(m), np.full(m, 1e-9), 0.0))):
            out = run_lagged(plant, ctrl, ref, lag)
            print(f"  {hz:g} Hz {label:45s} S {S(out['err'], stick):10.4g}  true tension "
                  f"{np.nanmin(out['felt']):.2f}–{np.nanmax(out['felt']):.2f} N", flush=True)


def main() -> None:
    logging.disable(logging.WARNING)
    calibration = Path(sys.argv[1]) / "calibration" / "metrics.json"
    seeds = [int(s) for s in (sys.argv[2] if len(sys.argv) > 2 else "0,1,2,3,4").split(",")]
    rates = [float(r) for r in (sys.argv[3] if len(sys.argv) > 3 else "10,100").split(",")]
    sources = (sys.argv[4] if len(sys.argv) > 4 else "encoder,truth").split(",")
    print("4. on a plant that follows a lag exactly:")
    lagged()
    scores: dict[tuple[float, str, str], list[float]] = {}
    for seed in seeds:
        S = setup(calibration, seed)
        if seed == seeds[0]:
            print(f"1. step-response fits (sensors.seed {seed}):")
            fits(S["test"])
            print("3. desired vs true tension while the plain MPC tracks (100 Hz, true state):")
            tracking(S)
            print("2. S per draw:")
        m = S["rig"].m
        identity = LagModel(np.ones(m), np.full(m, 1e-4), 0.0)
        for hz in rates:
            for source in sources:
                for label, name, lag in (("es_clf_qp", "es_clf_qp", None), ("mpc", "mpc", None),
                                         ("mpc identity actuators", "mpc", identity),
                                         ("mpc actuators", "mpc", S["act"].lag_model())):
                    case, _ = run(S, name, hz, source, lag)
                    scores.setdefault((hz, source, label), []).append(case["S"])
                    print(f"  seed {seed} {hz:g} Hz {source:7s} {label:24s} S {case['S']:8.1f}  true tension in "
                          f"2–30 N {case['true_tension_within_pct']:.1f} %  step median "
                          f"{case['solve_us']['median']:.0f} µs", flush=True)
    print("medians over the draws:")
    for (hz, source, label), v in scores.items():
        print(f"  {hz:g} Hz {source:7s} {label:24s} median S {statistics.median(v):8.1f}  range "
              f"{min(v):.1f}–{max(v):.1f}")


if __name__ == "__main__":
    main()
