"""The tension actuators' low-order model, identified from the twin's step responses (issue 27).

The platform rests at home under the tension distribution τ₀ of its weight (eq. 1.11); at t_s the desired tensions
step to τ₀ + a n, n the internal-force direction of null(J) (J n = 0, max_i n_i = 1, every n_i > 0: the platform's
wrench does not change, so the response is the actuators' own), at the twin's loop rate (the step lands at t_s).
Two amplitudes: a (delay and lag) and ``step_plan.SLEW_FACTOR`` a (the slew), each desired tension within the rig's
[τ_min, τ_max] (pipeline/control/step_plan.py). Per cable, the true tension's response to the
desired step Δ, y(t) = (τ(t) − τ̄₀) / Δ (τ̄₀ the tension just before the step), is fitted by least squares with a
first-order lag plus dead time of static gain g over the first ``FIT_S`` (the PID's integral keeps creeping after it),

    y(t) = 0 for t < t_s + d,   y(t) = g (1 − exp(−(t − t_s − d) / T)) after,

and the slew is the largest |dτ/dt| of the true tension (differences over ``SLEW_WINDOW_S``) in the large step;
``linearity`` = (large step's largest rate / its Δ) / (the small one's): 1 for a linear actuator, < 1 where a slew
limit bites.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares

from pipeline.control import step_plan
from pipeline.control.lag_model import LagModel
from pipeline.control.plant import PlatformModel
from pipeline.control.step_plan import FIT_S  # one source: the plant group's config checks them
from pipeline.rig.geometry import Rig
from pipeline.rig.kinematics import cable_lengths, rotation_rpy
from pipeline.sensing import cable
from pipeline.sensing.dynamics import TwinDynamics
from pipeline.sensing.fk_estimate import ElasticFk
from pipeline.sensing.hardware import pid_gains_at, run_plant
from pipeline.sensing.loadcell_model import LoadCellArray
from pipeline.sensing.twin import TwinParams

BASELINE_S = 0.1
"""The tension before the step is averaged over this long (s)."""
SLEW_WINDOW_S = 0.05
"""The slew is measured as differences over this window (s): longer than the load cell's 0.1 s sampling is not
needed, the true tension is recorded every tick; shorter would count the PID's tick-to-tick ripple."""


@dataclass(frozen=True)
class StepTest:
    """The step responses: t (K,) from the step, per amplitude (2,) the desired (2, K, m) and true (2, K, m)
    tensions; amplitudes (2,) N; direction n (m,); baseline (2, m) the true tension before the step (its mean over
    the last ``BASELINE_S``)."""

    t: np.ndarray
    desired: np.ndarray
    tension: np.ndarray
    amplitudes: np.ndarray
    direction: np.ndarray
    baseline: np.ndarray


@dataclass(frozen=True)
class ActuatorModel:
    """Per cable (m,): dead time d (s), time constant T (s), gain g, fit RMSE of y; slew (N/s) from the large step,
    linearity (module docstring); the medians (the slew: the largest) summarise them."""

    delay_s: np.ndarray
    time_constant_s: np.ndarray
    gain: np.ndarray
    fit_rmse: np.ndarray
    slew_n_s: np.ndarray
    linearity: np.ndarray

    def summary(self) -> dict[str, float]:
        return {"delay_s": float(np.median(self.delay_s)), "time_constant_s": float(np.median(self.time_constant_s)),
                "gain": float(np.median(self.gain)), "fit_rmse": float(np.max(self.fit_rmse)),
                "slew_n_s": float(np.max(self.slew_n_s)), "linearity": float(np.median(self.linearity))}

    def response(self, t: np.ndarray, i: int) -> np.ndarray:
        """The fitted y(t) of cable i."""
        return first_order(t, self.delay_s[i], self.time_constant_s[i], self.gain[i])

    def lag_model(self) -> LagModel:
        """The model a prediction uses (pipeline/control/lag_model.py): per-cable gain and lag, the median delay."""
        return LagModel(self.gain.copy(), self.time_constant_s.copy(), float(np.median(self.delay_s)))

    def realised_rate_max(self, span: np.ndarray) -> float:
        """The fastest the fitted lag moves the true tension, max_i g_i Δ_i / T_i for desired steps Δ = ``span``
        (m,) (the whole tension range: no command can do more), N/s."""
        return float(np.max(self.gain * span / self.time_constant_s))


def first_order(t: np.ndarray, delay: float, tc: float, gain: float) -> np.ndarray:
    """y(t) = g (1 − exp(−(t − d) / T)) after d, 0 before (t from the step)."""
    s = np.maximum(np.asarray(t, dtype=float) - delay, 0.0)
    return gain * (1.0 - np.exp(-s / max(tc, 1e-9)))


def step_test(rig: Rig, model: PlatformModel, dyn: TwinDynamics, params: TwinParams, loadcells: LoadCellArray,
              amplitude: float, duration: float, seed: int, settle_s: float = 1.0) -> StepTest:
    """Both step responses (module docstring), one batched run_plant call, the step at ``settle_s``; ConfigError
    naming plant.step_amplitude_n if a step's desired tensions leave the rig's range or drown in the load cells'
    noise (step_plan.check_amplitude; the config checks the same with the configured noise before any stage)."""
    sigma = np.sqrt(loadcells.noise_n ** 2 + loadcells.resolution_n ** 2 / 12.0)   # one sample: noise, rounding
    step_plan.check_amplitude(rig, amplitude, sigma, "the calibrated load cell's noise and quantisation")
    p = replace(params, update_hz=params.loop_hz)
    q = np.r_[rig.home, rig.home_rpy]
    tau0, n, amps = step_plan.home_tensions(rig), step_plan.internal_direction(rig), step_plan.amplitudes(amplitude)
    t_ref = np.arange(0.0, settle_s + duration + 1e-9, p.tick)
    ref = np.tile(np.r_[q, np.zeros(12)], (len(t_ref), 1))

    def desired(t: float, x: np.ndarray, _reading: object) -> np.ndarray:
        return tau0 + (t >= settle_s - 1e-9) * amps[:, None] * n[None, :]

    res = run_plant(rig, model, dyn, [p, p], [loadcells, loadcells], desired, t_ref, ref,
                    [np.random.default_rng(seed), np.random.default_rng(seed)])
    if not np.all(res.completed):
        raise ValueError("the platform left the frame during the actuator step test")
    after = res.t >= settle_s - 1e-9
    before = (res.t < settle_s - 1e-9) & (res.t >= settle_s - BASELINE_S - 1e-9)
    return StepTest(res.t[after] - res.t[after][0], res.desired[:, after], res.tension[:, after], amps, n,
                    res.tension[:, before].mean(axis=1))


def identify(test: StepTest) -> ActuatorModel:
    """Fit d, T and g per cable to the small step over FIT_S (module docstring) and measure the slew of the large
    one."""
    t = test.t
    tick = float(t[1] - t[0])
    fit_t = t <= FIT_S
    rates = []
    for a in range(2):
        tau = test.tension[a]
        w = max(1, int(round(SLEW_WINDOW_S / tick)))
        rates.append(np.max(np.abs(tau[w:] - tau[:-w]), axis=0) / (w * tick))
    tau = test.tension[0][fit_t]
    y = (tau - test.baseline[0]) / (test.amplitudes[0] * test.direction)
    delay, tc, gain, rmse = (np.empty(tau.shape[1]) for _ in range(4))
    for i in range(tau.shape[1]):
        g0 = float(np.clip(np.max(y[:, i]), 0.01, 1.99))
        rising = np.flatnonzero(y[:, i] >= 0.5 * g0)
        t50 = float(t[rising[0]]) if len(rising) else FIT_S / 2
        fit = least_squares(lambda th, i=i: first_order(t[fit_t], *th) - y[:, i], x0=[0.3 * t50, max(t50, tick), g0],
                            bounds=([0.0, tick / 10, 0.0], [FIT_S, 10 * FIT_S, 2.0]))
        delay[i], tc[i], gain[i] = fit.x
        rmse[i] = float(np.sqrt(np.mean(fit.fun ** 2)))
    linearity = (rates[1] / test.amplitudes[1]) / (rates[0] / test.amplitudes[0])
    return ActuatorModel(delay, tc, gain, rmse, rates[1], linearity)


def lag_of(model: ActuatorModel) -> float:
    """The actuators' equivalent dead time d + T (s): the low-frequency phase lag of the fitted lag plus delay, the
    preview a controller is given."""
    s = model.summary()
    return s["delay_s"] + s["time_constant_s"]


def drive_limit(rig: Rig, params: TwinParams, pose: np.ndarray, t: np.ndarray, tension: np.ndarray) -> dict:
    """What the twin's winches allow along a reference pose (N, 6) at t (N,), per cable: the reference's peak cable
    speed |L̇| (IK, eq. 1.1), the motor's no-load cable speed ω₀ r (the most any command reaches), and the tension
    error a desired-tension controller must hold for the PID's proportional term alone to command that speed,
    e = (|L̇| / (r dθ̇/dV) + V_dead) / k_p (gains as run_plant sets them at the first pose with ``tension`` (m,)),
    beside the rig's whole tension range τ_max − τ_min (the most any desired-tension step can be), and the cable speed
    the proportional term commands with that whole range as its error, (k_p Δτ − V_dead)⁺ r dθ̇/dV."""
    L = cable_lengths(rig, pose[:, :3], rotation_rpy(pose[:, 3:6]))
    speed = np.abs(np.gradient(L, t, axis=0)).max(axis=0)
    m = params.motor
    lu0 = cable.unstretched_length(L[0], tension, params.cable.youngs_modulus, params.cable.diameter,
                                   params.cable.series_compliance)
    gains = pid_gains_at(ElasticFk(rig), params, np.r_[pose[0], np.zeros(6)], lu0)
    kp = np.broadcast_to(np.asarray(gains.kp, dtype=float), (rig.m,))
    volts = speed / (m.roller_radius * m.speed_per_volt()) + m.deadband_v
    span = float(np.min(rig.tension_max - rig.tension_min))
    p_speed = np.maximum(kp * span - m.deadband_v, 0.0) * m.roller_radius * m.speed_per_volt()
    return {"peak_cable_speed_m_s": speed.tolist(), "motor_cable_speed_max_m_s": float(m.max_cable_speed),
            "p_term_cable_speed_m_s": p_speed.tolist(), "deadband_v": float(m.deadband_v),
            "speed_reachable": bool(np.all(speed <= m.max_cable_speed)), "pid_kp_v_per_n": kp.tolist(),
            "tension_error_needed_n": (volts / kp).tolist(),
            "tension_range_n": span}


def speed_bound(rig: Rig, pose: np.ndarray, t: np.ndarray, stick: np.ndarray, speed: float, grid_s: float) -> dict:
    """The least S = Σ_j mean_k (e_kj / s_j)² any motion of the platform reaches when no cable moves faster than
    ``speed`` (m/s; the motors' no-load cable speed: what no command can exceed), on a grid of ``grid_s``
    along the reference pose (N, 6) at t: the errors e_k (6) with e_0 = 0, the cable lengths linearised about the
    reference, L(q_k + e_k) ≈ L_k + J_k e_k (J = ∂L/∂q by central differences, eq. 1.1), and
    |L_{k+1} − L_k + J_{k+1} e_{k+1} − J_k e_k| ≤ speed · grid_s per cable: one dense QP (DAQP). The cables' elastic
    give (a 28 N range on ~150 N/mm: 0.2 mm) is left out. Beside it S of a motionless platform on the same grid."""
    from pipeline.control.qp import DenseQP

    sel = np.arange(0, len(t), max(1, int(round(grid_s / float(t[1] - t[0])))))
    q = pose[sel]
    K, m = len(sel), rig.m
    h = float(t[sel[1]] - t[sel[0]])
    lengths = lambda p: cable_lengths(rig, p[:, :3], rotation_rpy(p[:, 3:6]))  # noqa: E731
    L = lengths(q)
    eps = 1e-6
    J = np.stack([(lengths(q + eps * np.eye(6)[j]) - lengths(q - eps * np.eye(6)[j])) / (2 * eps) for j in range(6)],
                 axis=2)                                                                         # (K, m, 6)
    n = 6 * (K - 1)
    A = np.zeros((m * (K - 1), n))
    for k in range(K - 1):
        A[m * k:m * (k + 1), 6 * k:6 * (k + 1)] = J[k + 1]                       # e_{k+1}
        if k > 0:
            A[m * k:m * (k + 1), 6 * (k - 1):6 * k] = -J[k]                      # −e_k (e_0 = 0)
    dL = np.diff(L, axis=0).ravel()
    w = np.tile(1.0 / stick ** 2, K - 1) / K
    qp = DenseQP(n, A.shape[0], "daqp")
    res = qp.solve(np.diag(2.0 * w), np.zeros(n), A, -speed * h - dL, speed * h - dL, np.full(n, -np.inf),
                   np.full(n, np.inf))
    at_rest = q[0] - q
    return {"S": float(w @ res.z ** 2) if res.ok else None, "solved": bool(res.ok), "grid_s": h,
            "cable_speed_max_m_s": float(speed), "S_at_rest_same_grid": float(np.sum(np.mean(at_rest ** 2, axis=0)
                                                                                        / stick ** 2))}
