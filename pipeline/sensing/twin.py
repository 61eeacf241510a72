"""Hardware twin of the seed's tension-controlled simulator (§4.2, Fig. 4.8, Fig. 4.12) with tension fusion.

Continuous part (CasADi, RK4 every ``sim_dt``), state z = [q (6), q̇ (6), θ (m), θ̇ (m)]:

    platform   q̈ = a₀(q, q̇) + B(q) τ                       (control/plant.py, rigid body)
    cables     τ_i = max(0, k_i (L_i(q) − L_u,i) + c (L̇_i − L̇_u,i)),  L_u,i = L_u0,i − r θ_i   (cable.py)
    motors     J θ̈_i = T_s V_i/V_s − (T_s/ω₀) θ̇_i − r τ_i                (motor.py)

Discrete part, every control tick (1/``loop_hz``), in the order of Fig. 4.12:

1. encoders are read (counts → unstretched lengths with the estimator's homing error), the elastic FK
   gives the pose and the encoder-derived tensions (fk_estimate.py: the rig's FK once at the start, then Newton on
   the elastic equilibrium from the previous tick's estimate);
2. every 1/``sensor_hz`` the load cells are sampled as raw counts (loadcell_model.py); the packet arrives
   ``latency_s`` later over the radio, unless dropped (loss, outage) or carrying NaN values;
3. estimators: load cell held (ZOH), the paper's low-pass on the samples, encoder alone, the
   complementary filter and the Kalman filters (per cable and joint) — all on the same samples;
4. every 1/``update_hz`` the desired tensions are updated (desired.py: the CLF-QP stepped on the twin's
   state, or a model run's profile);
5. per motor PID on (desired − feedback), feedback the low-passed load cell (``loadcell``), the
   Kalman estimate (``fused``) or the true tension (``oracle``: the ceiling of any estimator); the
   voltage is held over the tick.
"""
from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pipeline.control.plant import PlatformModel
from pipeline.rig.geometry import Rig
from pipeline.rig.kinematics import cable_lengths, rotation_rpy
from pipeline.sensing import cable, config
from pipeline.sensing.complementary import Complementary, LowPass, lowpass_alpha
from pipeline.sensing.desired import DesiredTensions
from pipeline.sensing.dynamics import TwinDynamics
from pipeline.sensing.fk_estimate import ElasticFk
from pipeline.sensing.kalman import (
    CommandAccel,
    JointKalman,
    KalmanParams,
    PerCableKalman,
    encoder_tension_covariance,
    motor_accel_std,
)
from pipeline.sensing.loadcell_model import LoadCellArray
from pipeline.sensing.modes import ESTIMATORS, FEEDBACKS, FEEDFORWARDS, FILTERS, PID_MODES
from pipeline.sensing.motor import GearMotor
from pipeline.sensing.pid import Pid, PidGains, simc_pi

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class CableModel:
    """Elastic cable of cable.py: k = 1 / (L_u / (E A) + series_compliance), A = π d²/4, viscous damping c;
    pulley friction F_c + μ τ on the moving cable (dynamics.py)."""

    youngs_modulus: float       # Pa
    diameter: float             # m
    series_compliance: float    # m/N (pulley mount + inline load cell)
    damping: float              # N·s/m
    friction_n: float           # N, Coulomb part F_c
    friction_coef: float        # μ, share of the tension
    friction_speed: float       # m/s, cable speed over which the friction's sign is smoothed (tanh)

    def __post_init__(self) -> None:
        for name in ("youngs_modulus", "diameter", "friction_speed"):
            if not getattr(self, name) > 0:
                raise ValueError(f"CableModel.{name}: must be > 0, got {getattr(self, name)!r}")
        for name in ("series_compliance", "damping", "friction_n", "friction_coef"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"CableModel.{name}: must be >= 0, got {getattr(self, name)!r}")


@dataclass(frozen=True)
class TwinParams:
    """Everything of one twin run except the rig and the reference: motor, cable, PID, fusion, rates (Hz), dt (s).

    No defaults: every value comes from the ``sensors`` config (pipeline/sensing/params.py builds it)."""

    motor: GearMotor
    cable: CableModel
    pid: config.Pid
    fusion: config.Fusion
    dropouts: config.Dropouts
    sim_dt: float
    loop_hz: float
    sensor_hz: float
    update_hz: float
    latency_s: float
    lowpass_hz: float
    homing_error_m: float
    stiffness_error: float
    feedback: str
    feedforward: str

    def __post_init__(self) -> None:
        if self.feedback not in FEEDBACKS:
            raise ValueError(f"TwinParams.feedback: one of {FEEDBACKS}, got {self.feedback!r}")
        if self.feedforward not in FEEDFORWARDS:
            raise ValueError(f"TwinParams.feedforward: one of {FEEDFORWARDS}, got {self.feedforward!r}")
        if self.pid.mode not in PID_MODES:
            raise ValueError(f"TwinParams.pid.mode: one of {PID_MODES}, got {self.pid.mode!r}")
        if self.fusion.filter not in FILTERS:
            raise ValueError(f"TwinParams.fusion.filter: one of {FILTERS}, got {self.fusion.filter!r}")
        for name in ("sim_dt", "loop_hz", "sensor_hz", "update_hz", "lowpass_hz"):
            if not getattr(self, name) > 0:
                raise ValueError(f"TwinParams.{name}: must be > 0, got {getattr(self, name)!r}")
        for name, rate in (("sensor_hz", self.sensor_hz), ("update_hz", self.update_hz)):
            ratio = self.loop_hz / rate
            if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
                raise ValueError(f"TwinParams.{name}: {rate} Hz must divide loop_hz = {self.loop_hz} Hz")
        ratio = 1.0 / (self.loop_hz * self.sim_dt)
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"TwinParams.sim_dt: {self.sim_dt} s must divide the tick 1/loop_hz")

    def theta(self) -> np.ndarray:
        """The plant parameter vector ϑ of dynamics.THETA."""
        m, c = self.motor, self.cable
        return np.array([m.torque_per_volt, m.damping, m.inertia, m.roller_radius, c.youngs_modulus, c.diameter,
                         c.series_compliance, c.damping, c.friction_n, c.friction_coef, c.friction_speed])

    @property
    def tick(self) -> float:
        """Control period 1/loop_hz (s)."""
        return 1.0 / self.loop_hz

    @property
    def latency_ticks(self) -> int:
        """Radio latency in whole control ticks, round(latency_s · loop_hz)."""
        return int(round(self.latency_s * self.loop_hz))

    def loop_delay(self) -> float:
        """Effective delay θ of the tension loop (s): motor time constant and half a tick, plus for the
        load-cell feedback half a sensor period (hold), the radio latency and the low-pass time constant."""
        theta = self.motor.time_constant + 0.5 * self.tick
        if self.feedback == "loadcell":
            theta += 0.5 / self.sensor_hz + self.latency_s + 1.0 / (2.0 * np.pi * self.lowpass_hz)
        return theta

    def pid_gains(self, self_stiffness: np.ndarray) -> PidGains:
        """Per-motor gains: SIMC from k' = k_eff r (dθ̇/dV) and θ = :meth:`loop_delay`, or the fixed ones."""
        t = self.pid
        if t.mode == "fixed":
            return PidGains(t.kp, t.ki, t.kd, t.derivative_filter_s, t.limit_v)
        m = self.motor
        k_int = np.asarray(self_stiffness) * m.roller_radius * m.speed_per_volt()
        theta = self.loop_delay()
        kp, ki = simc_pi(k_int, theta, t.tau_c_factor * theta)
        return PidGains(kp, ki, kp * t.derivative_time_factor * theta, t.derivative_filter_s, t.limit_v)


@dataclass(frozen=True)
class TwinResult:
    """Per tick (K,): t; true/desired tensions (K,m); estimator outputs by name (K,m); poses (K,6) absolute;
    NIS (K,m)/dof (K,m) per cable and (K,)/(K,) joint; voltages (K,m); the filters' σ_a (m,). Load-cell samples
    (S,): sample and arrival times (NaN arrival if lost), values (S,m) in N (NaN if missing). ``completed`` False if the
    state became non-finite or left the frame at ``stop_time``."""

    t: np.ndarray
    tension: np.ndarray
    desired: np.ndarray
    estimates: dict[str, np.ndarray]
    pose: np.ndarray
    pose_ref: np.ndarray
    pose_fk: np.ndarray
    nis: np.ndarray
    dof: np.ndarray
    nis_joint: np.ndarray
    dof_joint: np.ndarray
    volts: np.ndarray
    sample_t: np.ndarray
    arrival_t: np.ndarray
    samples: np.ndarray
    encoder_ok: np.ndarray
    fk_failures: int
    qp_failures: int
    completed: bool
    stop_time: float
    gains: PidGains
    loop_delay: float
    accel_std: np.ndarray       # (m,) the filters' floor σ_a of the white tension acceleration (N/s²; + commands' term)
    tension_cov: dict[str, np.ndarray]   # per filter (K, m, m): its covariance of τ̂ after the tick's update
    innovation: dict[str, np.ndarray]    # per filter (K, m): the load-cell innovation whitened by its S (NaN: none)


@dataclass
class _Radio:
    """Load-cell packets in flight: (arrival tick, sample index, tensions (m,))."""

    queue: list[tuple[int, int, np.ndarray]] = field(default_factory=list)

    def send(self, arrival: int, index: int, values: np.ndarray) -> None:
        self.queue.append((arrival, index, values))

    def receive(self, tick: int) -> list[tuple[int, np.ndarray]]:
        ready = [(i, v) for a, i, v in self.queue if a <= tick]
        self.queue = [item for item in self.queue if item[0] > tick]
        return ready


SHARED = ("sim_dt", "loop_hz", "sensor_hz", "latency_s")
"""TwinParams fields every run of one :func:`simulate_twins` batch shares (the loop's clock, the filters' latency)."""


def _groups(items: Sequence[Any]) -> list[tuple[Any, np.ndarray]]:
    """The distinct items (equal dataclasses) with the indices that hold each."""
    out: dict[Any, list[int]] = {}
    for i, item in enumerate(items):
        out.setdefault(item, []).append(i)
    return [(item, np.array(rows)) for item, rows in out.items()]


def simulate_twin(rig: Rig, model: PlatformModel, desired: DesiredTensions, loadcells: LoadCellArray,
                  params: TwinParams, t_ref: np.ndarray, ref: np.ndarray, rng: np.random.Generator,
                  dynamics: TwinDynamics | None = None, estimate: bool = True,
                  fk: ElasticFk | None = None) -> TwinResult:
    """One run of :func:`simulate_twins`."""
    return simulate_twins(rig, model, [desired], [loadcells], [params], t_ref, ref, [rng], dynamics, [estimate], fk)[0]


def simulate_twins(rig: Rig, model: PlatformModel, desired: Sequence[DesiredTensions],
                   loadcells: Sequence[LoadCellArray], params: Sequence[TwinParams], t_ref: np.ndarray,
                   ref: np.ndarray, rngs: Sequence[np.random.Generator], dynamics: TwinDynamics | None = None,
                   estimate: Sequence[bool] | None = None, fk: ElasticFk | None = None) -> list[TwinResult]:
    """Run R = len(params) twins in lockstep over the reference ``ref`` (N,18) = [q_d, q̇_d, q̈_d] (absolute) sampled
    at ``t_ref``; run r has its own desired-tension source, load cells, parameters and generator (its draws are the
    ones it would make alone), the runs share :data:`SHARED`. Per tick one compiled plant call, one elastic-FK call
    and one step of each filter serve all runs (the arithmetic per run is a lone run's).

    ``estimate[r]`` False skips run r's encoder FK and filters (their outputs NaN; the random draws are the same, so
    the loop of a load-cell or oracle feedback run is unchanged): for runs whose estimators nobody reads.
    ``desired[r](t, x, ref_t)`` gives the desired tensions at the update instants (desired.py). ``dynamics`` and
    ``fk`` (the rig's compiled tick and elastic kinematics) are built here if not given.
    """
    P = list(params)
    R, c, p0 = len(P), rig.m, P[0]
    for name in SHARED:
        if any(getattr(p, name) != getattr(p0, name) for p in P):
            raise ValueError(f"simulate_twins: every run of a batch needs the same {name}")
    if any(p.pid.derivative_filter_s != p0.pid.derivative_filter_s or p.pid.limit_v != p0.pid.limit_v for p in P):
        raise ValueError("simulate_twins: every run of a batch needs the same pid.derivative_filter_s and limit_v")
    est_on = np.ones(R, dtype=bool) if estimate is None else np.asarray(estimate, dtype=bool)
    tick = p0.tick
    n_sub = int(round(tick / p0.sim_dt))
    dyn = dynamics or TwinDynamics(rig, model, p0.sim_dt, n_sub)
    fk = fk or ElasticFk(rig, slack=True)
    theta = np.column_stack([p.theta() for p in P])
    K = int(np.floor((t_ref[-1] - t_ref[0]) / tick + 1e-9)) + 1
    t = t_ref[0] + tick * np.arange(K)
    R_ref = np.column_stack([np.interp(t, t_ref, ref[:, j]) for j in range(18)])
    sensor_every = int(round(p0.loop_hz / p0.sensor_hz))
    update_every = np.array([int(round(p.loop_hz / p.update_hz)) for p in P])
    lat = p0.latency_ticks
    mass = rig.mass
    motors = [p.motor for p in P]
    E = np.flatnonzero(est_on)                       # the runs whose estimators run

    # --- initial state: at the first reference pose, cables pretensioned to the first desired tensions
    x0 = R_ref[0, :12].copy()
    tau_d = np.stack([d(t[0], x0, R_ref[0]) for d in desired])
    L0 = cable_lengths(rig, x0[:3], rotation_rpy(x0[3:6]))[0]
    Lu0 = np.column_stack([cable.unstretched_length(L0, tau_d[r], p.cable.youngs_modulus, p.cable.diameter,
                                                    p.cable.series_compliance) for r, p in enumerate(P)])  # (m, R)
    z = np.tile(np.r_[x0, np.zeros(2 * c)][:, None], (1, R))
    # --- what the estimator believes: homing error on L_u0, a stiffness error per cable
    Lu0_nominal = np.stack([Lu0[:, r] + p.homing_error_m * g.standard_normal(c) for r, (p, g) in
                            enumerate(zip(P, rngs, strict=True))])                                  # (R, m)
    k_gain = np.stack([1.0 + p.stiffness_error * g.standard_normal(c) for p, g in zip(P, rngs, strict=True)])

    by_motor, by_cable = _groups(motors), _groups([p.cable for p in P])

    def k_hat(r: int, lu: np.ndarray) -> np.ndarray:
        cab = P[r].cable
        return k_gain[r] * cable.stiffness(lu, cab.youngs_modulus, cab.diameter, cab.series_compliance)

    def k_hats(runs: np.ndarray) -> np.ndarray:
        """k_hat of ``runs`` (n,) at their encoder lengths, one call per cable model: (n, m)."""
        out = np.empty((len(runs), c))
        for cab, rows in by_cable:
            at = np.isin(runs, rows)
            out[at] = k_gain[runs[at]] * cable.stiffness(lu_enc[runs[at]], cab.youngs_modulus, cab.diameter,
                                                         cab.series_compliance)
        return out

    def encoder_lengths(r: int) -> np.ndarray:
        return Lu0_nominal[r] - motors[r].reeled_length(motors[r].encoder_counts(z[12:12 + c, r]))

    def read_encoders(runs: np.ndarray) -> None:
        """lu_enc of ``runs`` from their winch angles, one call per motor model."""
        for m, rows in by_motor:
            at = runs[np.isin(runs, rows)]
            lu_enc[at] = Lu0_nominal[at] - m.reeled_length(m.encoder_counts(z[12:12 + c, at].T))

    # --- first reading at rest (the loop starts once the first packet is in)
    tau_true = dyn.tension(z, Lu0, theta).reshape(c, R).T                                          # (R, m)
    z_lc0 = np.stack([lc.tension(lc.counts(tau_true[r], g)) for r, (lc, g) in
                      enumerate(zip(loadcells, rngs, strict=True))])
    lu_enc = np.stack([encoder_lengths(r) for r in range(R)])
    w0 = np.asarray(model.inverse_dynamics(x0[:6], R_ref[0, 6:12], R_ref[0, 12:18], mass)).ravel()
    first = [fk.estimate(lu_enc[r], k_hat(r, lu_enc[r]), w0, x0[:3], x0[3:6]) for r in range(R)]
    est_pose = np.stack([e.pose for e in first])                                                    # (R, 6)
    est_ok = np.array([e.ok for e in first])
    tau_enc = np.stack([e.tension for e in first])
    offset0 = z_lc0 - tau_enc                  # load cell − encoder: the complementary filter's offset
    kps, cables, joints, gains = [], [], [], []
    for r, p in enumerate(P):
        kk = k_hat(r, lu_enc[r])
        lc_std = np.sqrt(loadcells[r].noise_n**2 + loadcells[r].resolution_n**2 / 12.0)
        q_cov = encoder_tension_covariance(fk, x0[:6], kk, np.full(c, motors[r].length_per_count**2 / 12.0))
        enc_cov = q_cov + p.fusion.encoder_model_std_n**2 * np.eye(c)
        enc_std = np.sqrt(np.diag(enc_cov))
        kp = KalmanParams(dt=tick, accel_std=motor_accel_std(motors[r], kk, p.fusion.process_voltage_v),
                          offset_walk=p.fusion.offset_walk_n_per_sqrt_s, encoder_std=enc_std, loadcell_std=lc_std,
                          latency_s=lat * tick, dynamic_std=p.fusion.dynamic_tension_std_n,
                          dynamic_time_s=p.fusion.dynamic_tension_time_s, command_share=p.fusion.command_accel_share,
                          initial_std=(float(np.max(lc_std)), 1.0, float(np.max(np.hypot(lc_std, enc_std)))))
        kps.append(kp)
        # The Kalman filters measure z_enc = τ + b, so their bias starts at b = z_enc − z_lc = −offset0.
        cables.append(PerCableKalman(kp, z_lc0[r], -offset0[r]))
        G0 = -kk[:, None] * fk.projector(x0[:6], kk)
        joints.append(JointKalman(kp, z_lc0[r], enc_cov, G0, -offset0[r], p.homing_error_m,
                                  p.fusion.offset_walk_n_per_sqrt_s / float(np.mean(kk))))
        gains.append(p.pid_gains(kk * np.diag(fk.projector(x0[:6], kk))))
    kf_cable = PerCableKalman.concat([cables[r] for r in E]) if E.size else None
    # the filters' command-driven acceleration a_k = g (V_k−1 − V̄_k−1) of the estimating runs (kalman.CommandAccel)
    commands = CommandAccel(np.array([motor_accel_std(motors[r], k_hat(r, lu_enc[r]), 1.0) for r in E.tolist()]
                                     ).reshape(E.size, c),
                            np.array([motors[r].time_constant for r in E.tolist()]).reshape(E.size, 1), tick)
    kf_joint = JointKalman.concat([joints[r] for r in E]) if E.size else None
    lpf = [LowPass(c, lowpass_alpha(p.lowpass_hz, 1.0 / p.sensor_hz)) for p in P]
    for r in range(R):
        lpf[r].update(z_lc0[r])
    comp = Complementary((E.size, c), p0.fusion.complementary_hz, 1.0 / p0.sensor_hz, lat, offset0[E])
    if any(p.fusion.complementary_hz != p0.fusion.complementary_hz for p in P):
        raise ValueError("simulate_twins: every run of a batch needs the same fusion.complementary_hz")
    hold = z_lc0.copy()
    flat = {f: np.concatenate([np.broadcast_to(np.asarray(getattr(g, f), dtype=float), (c,)) for g in gains])
            for f in ("kp", "ki", "kd")}
    pid = Pid(PidGains(flat["kp"], flat["ki"], flat["kd"], p0.pid.derivative_filter_s, p0.pid.limit_v), R * c, tick)
    pid.preload(np.concatenate([motors[r].holding_voltage(tau_d[r]) for r in range(R)]))
    radios = [_Radio() for _ in range(R)]
    bus = np.array([m.supply_voltage for m in motors], dtype=float)

    rec = {name: np.full((R, K, c), np.nan) for name in ("tension", "desired", "volts", "nis", *ESTIMATORS)}
    rec_dof = np.zeros((R, K, c), dtype=int)
    pose, pose_fk = np.empty((R, K, 6)), np.full((R, K, 6), np.nan)
    nis_j, dof_j = np.full((R, K), np.nan), np.zeros((R, K), dtype=int)
    cov = {f: np.full((R, K, c, c), np.nan) for f in ("kalman_per_cable", "kalman_joint")}
    innov = {f: np.full((R, K, c), np.nan) for f in ("kalman_per_cable", "kalman_joint")}
    enc_ok = np.ones((R, K), dtype=bool)
    n_samples = (K - 1) // sensor_every + 1
    sample_t = t[::sensor_every][:n_samples]
    arrival_t = np.full((R, n_samples), np.nan)
    samples = np.full((R, n_samples, c), np.nan)
    fk_failures = np.zeros(R, dtype=int)
    alive, stop = np.ones(R, dtype=bool), np.full(R, K)
    v_ff = np.zeros((R, K, c))
    L_ref = cable_lengths(rig, R_ref[:, :3], rotation_rpy(R_ref[:, 3:6]))
    for r, p in enumerate(P):
        if p.feedforward == "kinematic":
            v_ff[r] = -np.gradient(L_ref, tick, axis=0) / (p.motor.roller_radius * p.motor.speed_per_volt())
    feedback_of = {fb: np.array([p.feedback == fb for p in P]) for fb in FEEDBACKS}
    # the joint filter's bias map G = −K Π at the current pose estimate (re-evaluated whenever the encoders are read)
    G = np.array([-k_hat(r, lu_enc[r])[:, None] * fk.projector(est_pose[r], k_hat(r, lu_enc[r])) for r in E.tolist()]
                 ).reshape(E.size, c, c)
    wrench_maps: dict[int, Any] = {}
    for k in range(K):
        live = np.flatnonzero(alive)
        # 1. encoders → elastic FK (every estimating run at once)
        read = np.array([rngs[r].random() >= P[r].dropouts.encoder_loss if alive[r] else False for r in range(R)])
        enc_ok[:, k] = read | ~alive
        solve = E[read[E]]
        if solve.size:
            read_encoders(solve)
            kk = k_hats(solve)
            if solve.size not in wrench_maps:
                wrench_maps[solve.size] = model.inverse_dynamics.map(solve.size)
            w = np.asarray(wrench_maps[solve.size](est_pose[solve].T, R_ref[k, 6:12, None], R_ref[k, 12:18, None],
                                                   mass))
            q, tau_fk, pi, ok = fk.track(lu_enc[solve].T, kk.T, w, est_pose[solve].T)
            est_pose[solve], est_ok[solve] = q.T, ok
            fk_failures[solve] += ~ok
            fine = np.all(np.isfinite(tau_fk), axis=0)
            tau_enc[solve[fine]] = tau_fk[:, fine].T
            G[np.searchsorted(E, solve)] = -kk[:, :, None] * pi
        z_enc = np.where((read & est_ok)[:, None], tau_enc, np.nan)
        # 2. load-cell sample → radio
        if k % sensor_every == 0:
            s = k // sensor_every
            for r in live.tolist():
                d, g = P[r].dropouts, rngs[r]
                in_outage = d.outage_s > 0 and d.outage_start_s <= t[k] < d.outage_start_s + d.outage_s
                if not in_outage and g.random() >= d.packet_loss:
                    values = loadcells[r].tension(loadcells[r].counts(tau_true[r], g))
                    values[g.random(c) < d.nan_prob] = np.nan
                    radios[r].send(k + lat, s, values)
        z_lc = np.full((R, c), np.nan)
        arrived = np.zeros(R, dtype=bool)
        for r in live.tolist() if k >= lat and (k - lat) % sensor_every == 0 else ():   # a packet's arrival tick
            for s, values in radios[r].receive(k):
                arrival_t[r, s], samples[r, s] = t[k], values
                z_lc[r], arrived[r] = values, True
        # 3. estimators
        for r in np.flatnonzero(arrived).tolist():
            hold[r] = np.where(np.isfinite(z_lc[r]), z_lc[r], hold[r])
            lpf[r].update(z_lc[r])
        fused = np.full((R, c), np.nan)
        if E.size and kf_cable is not None and kf_joint is not None:
            rec["encoder"][E, k] = tau_enc[E]
            rec["complementary"][E, k] = comp.encoder(tau_enc[E])
            if arrived[E].any():
                comp.loadcell(z_lc[E])
            accel = commands.accel
            tau_kc, nis, dof = kf_cable.step(z_enc[E].ravel(), z_lc[E].ravel() if arrived[E].any() else None,
                                             None if accel is None else accel.ravel())
            tau_kj, nis_j[E, k], dof_j[E, k] = kf_joint.step(z_enc[E], z_lc[E] if arrived[E].any() else None, G,
                                                             accel)
            rec["kalman_per_cable"][E, k], rec["kalman_joint"][E, k] = tau_kc.reshape(-1, c), tau_kj
            rec["nis"][E, k], rec_dof[E, k] = nis.reshape(-1, c), dof.reshape(-1, c)
            P_cable = kf_cable.tension_var.reshape(-1, c)
            cov["kalman_per_cable"][E, k] = P_cable[:, :, None] * np.eye(c)
            cov["kalman_joint"][E, k] = kf_joint.tension_cov
            innov["kalman_per_cable"][E, k] = kf_cable.innovation.reshape(-1, c)
            innov["kalman_joint"][E, k] = kf_joint.innovation
            pose_fk[E, k] = est_pose[E]
            fused[E] = np.where(np.array([P[r].fusion.filter == "per_cable" for r in E])[:, None],
                                rec["kalman_per_cable"][E, k], tau_kj)
        lp_y = np.stack([f.y for f in lpf])
        feedback = np.where(feedback_of["loadcell"][:, None], lp_y,
                            np.where(feedback_of["fused"][:, None], fused, tau_true))
        # 4. desired tensions at the update rate
        if k > 0:
            for r in live[k % update_every[live] == 0].tolist():
                tau_d[r] = desired[r](t[k], z[:12, r], R_ref[k])
                if P[r].pid.reset_on_update:
                    pid.reset(np.repeat(np.arange(R) == r, c))
        # 5. PID → motors
        command = pid.step((tau_d - feedback).ravel()).reshape(R, c) + v_ff[:, k]
        commands.push(command[E])
        volts = np.empty((R, c))
        for m, rows in by_motor:
            volts[rows] = m.effective_voltage(command[rows], bus[rows, None])
        for name, value in (("tension", tau_true), ("desired", tau_d), ("volts", volts), ("loadcell", hold),
                            ("lowpass", lp_y)):
            rec[name][live, k] = value[live]
        pose[live, k] = z[:6, live].T
        if k == K - 1:
            break
        z_new, tau_new = dyn.step(z, volts.T, Lu0, mass, theta)
        z_new, tau_new = z_new.reshape(-1, R), tau_new.reshape(c, R)
        for m, rows in by_motor:
            bus[rows] = m.bus_voltage(command[rows], volts[rows], z_new[12 + c:, rows].T)
        pos = z_new[:3]
        bad = alive & (~np.all(np.isfinite(z_new), axis=0) | np.any(pos <= rig.bounds[:, :1], axis=0)
                       | np.any(pos >= rig.bounds[:, 1:], axis=0))
        if bad.any():
            log.warning("twin state non-finite or outside the frame at t=%.3f s in %d run(s); stopped", t[k + 1],
                        int(bad.sum()))
        stop[bad], alive[bad] = k + 1, False
        z = np.where(alive, z_new, z)
        tau_true = np.where(alive[:, None], tau_new.T, tau_true)
        if not alive.any():
            break
    out = []
    for r in range(R):
        cut = slice(0, stop[r])
        keep = sample_t <= t[stop[r] - 1] - lat * tick + 1e-12   # samples still in flight at the end are not gaps
        out.append(TwinResult(
            t=t[cut], tension=rec["tension"][r, cut], desired=rec["desired"][r, cut],
            estimates={name: rec[name][r, cut] for name in ESTIMATORS}, pose=pose[r, cut], pose_ref=R_ref[cut, :6],
            pose_fk=pose_fk[r, cut], nis=rec["nis"][r, cut], dof=rec_dof[r, cut], nis_joint=nis_j[r, cut],
            dof_joint=dof_j[r, cut], volts=rec["volts"][r, cut], sample_t=sample_t[keep],
            arrival_t=arrival_t[r, keep], samples=samples[r, keep], encoder_ok=enc_ok[r, cut],
            fk_failures=int(fk_failures[r]), qp_failures=int(desired[r].failures), completed=bool(stop[r] == K),
            stop_time=float(t[stop[r] - 1]), gains=gains[r], loop_delay=P[r].loop_delay(),
            accel_std=np.asarray(kps[r].accel_std, dtype=float),
            tension_cov={f: v[r, cut] for f, v in cov.items()}, innovation={f: v[r, cut] for f, v in innov.items()}))
    return out
