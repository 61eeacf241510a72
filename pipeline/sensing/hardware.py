"""The seed's hardware loop as a plant (Fig. 4.12a, §4.2–4.3), batched over R runs: desired tensions in at an
interface rate, true tensions, load-cell samples and encoder counts out. No estimator runs inside it.

Per control tick (1/``loop_hz``), every run r in lockstep:

1. every 1/``sensor_hz`` the load cells sample the true tension as raw counts (loadcell_model.py); the packet
   arrives ``latency_s`` later unless lost (``dropouts.packet_loss``, the outage window) and feeds the
   paper's first-order low-pass (complementary.LowPass);
2. every 1/``update_hz`` the desired tensions are updated, ``desired(t, x, reading)`` with x (R, 12) the true
   platform states and ``reading`` what the rig itself measures at that tick (Reading: encoder counts, the
   unstretched lengths they give from the homed ones, the low-passed and the last arrived load-cell samples) —
   a model profile ignores both, a controller fed back as on the real rig uses the reading only;
3. PID on (desired − low-passed load cell) (pid.py; its integral and derivative restarted at each update where
   ``pid.reset_on_update``), plus the kinematic feed-forward if configured; the
   driver turns the command into a duty of the bus voltage, which sags under the motors' current
   (motor.bus_voltage), and removes its dead band (motor.effective_voltage);
4. the continuous plant (dynamics.py, compiled) advances one tick with the voltages held.

The encoders are read every tick (motor.encoder_counts). Every draw comes from the run's own generator.

A ``payload`` (:class:`Payload`, e.g. the drone-landing experiment's rigid drone) lands at the first tick at or after
its time: there the platform's state is mapped by its impact (the plastic impact's velocity jump, the pose kept), the
tensions are re-evaluated on the jumped state, and from that tick on the plant is the tick compiled on the platform
carrying it (its mass, CoM and inertia). The controller is not told: it sees the landing only through the rig's
measurements.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from pipeline.control.base import TensionController
from pipeline.control.plant import PlatformModel
from pipeline.report.paper import paper_rows, paper_value
from pipeline.rig.geometry import Rig
from pipeline.rig.kinematics import cable_lengths, rotation_rpy
from pipeline.sensing import cable
from pipeline.sensing.complementary import lowpass_alpha
from pipeline.sensing.dynamics import TwinDynamics
from pipeline.sensing.evaluate import (
    HARDWARE_KEYS,
    STATE_KEYS,
    hardware_scores,
    hardware_spans,
    motion_rms,
    still_nrmse_pct,
)
from pipeline.sensing.fk_estimate import ElasticFk
from pipeline.sensing.loadcell_model import LoadCellArray
from pipeline.sensing.pid import Pid, PidGains
from pipeline.sensing.twin import TwinParams


@dataclass(frozen=True)
class Reading:
    """What the rig measures at one tick, per run (R, m): encoder counts; lengths_u, the unstretched cable lengths
    the rig computes from them, L̂_u0 − reeled_length(counts), with L̂_u0 the homed lengths as the rig believes them
    (the true ones plus its homing error, σ ``cable.homing_error_m`` per cable); stiffness, the cable stiffness it
    computes at lengths_u (N/m, eq. of sensing/cable.py ``stiffness`` times its calibration error, 1 + σ ε with σ
    ``cable.stiffness_error``); loadcell_lp, the low-passed load cells the PID feeds back (N); loadcell, the last
    sample that arrived per cable (N, NaN until one has) and loadcell_t the instant it was taken (s, −inf until
    then; a lost sample leaves both as they were). At t = 0 the counts are 0 and no sample has arrived yet
    (loadcell_lp NaN), L_u0 unknown yet: lengths_u is then the reference's first pose's lengths (the rig starts
    homed there). The homing and calibration errors are drawn once per run from a child of its generator
    (``Generator.spawn``), so the plant's own draws do not depend on them."""

    encoder: np.ndarray
    lengths_u: np.ndarray
    stiffness: np.ndarray
    loadcell_lp: np.ndarray
    loadcell: np.ndarray
    loadcell_t: np.ndarray


@dataclass(frozen=True)
class Payload:
    """A rigid body that lands on the platform at ``t`` and stays: from the first tick at or after ``t`` the twin runs
    on ``dyn`` (TwinDynamics compiled on the rig carrying it, same cables), of mass ``mass``, its platform state first
    mapped by ``impact`` ((12,) -> (12,), per run)."""

    t: float
    dyn: TwinDynamics
    mass: float
    impact: Callable[[np.ndarray], np.ndarray]


Desired = Callable[[float, np.ndarray, Reading], np.ndarray]
"""desired(t, x (R, 12) true state, reading) -> desired tensions (R, m) (N), called at t = 0 and at every update
instant."""

SHARED = ("sim_dt", "loop_hz", "sensor_hz", "update_hz", "feedforward")
"""TwinParams fields every run of one batch shares (the loop's timing); the rest may differ per run."""


@dataclass(frozen=True)
class PlantRun:
    """R runs over K ticks: t (K,); true tension, desired (R, K, m); pose (R, K, 6) absolute; pose_ref (K, 6);
    volts (R, K, m) at the motors; bus (R, K) supply voltage; encoder counts (R, K, m); load-cell samples
    (R, S, m) in N at sample_t (S,) (NaN: lost, or still in flight at the end); completed (R,) False if the state left
    the frame or became non-finite (then frozen from that tick on); velocity (R, K, 6) the platform's Euler-rate
state; landed the tick at which a payload landed (-1: none)."""

    t: np.ndarray
    tension: np.ndarray
    desired: np.ndarray
    pose: np.ndarray
    pose_ref: np.ndarray
    volts: np.ndarray
    bus: np.ndarray
    encoder: np.ndarray
    samples: np.ndarray
    sample_t: np.ndarray
    completed: np.ndarray
    velocity: np.ndarray
    landed: int


def pid_gains_at(fk: ElasticFk, p: TwinParams, x0: np.ndarray, Lu: np.ndarray) -> PidGains:
    """The PID gains of run p at the state x0 with unstretched lengths Lu: tuned on each cable's stiffness with the
    platform free to yield, diag(K Π) (fk_estimate.ElasticFk.projector)."""
    k = cable.stiffness(Lu, p.cable.youngs_modulus, p.cable.diameter, p.cable.series_compliance)
    return p.pid_gains(k * np.diag(fk.projector(x0[:6], k)))


def run_plant(rig: Rig, model: PlatformModel, dyn: TwinDynamics, params: Sequence[TwinParams],
              loadcells: Sequence[LoadCellArray], desired: Desired, t_ref: np.ndarray, ref: np.ndarray,
              rngs: Sequence[np.random.Generator], mass: Callable[[float], float] | None = None,
              observe: Callable[[float, np.ndarray], None] | None = None,
              payload: Payload | None = None) -> PlantRun:
    """Run R = len(params) twins of the seed's loop along ``ref`` (N, 18) = [q_d, q̇_d, q̈_d] (absolute) at t_ref.
    ``mass(t)``: the platform's mass during the tick starting at t (e.g. with a landed drone; default rig.mass).
    ``observe(t, pose)``: called at every tick, before that tick's update, with the true poses (R, 6) (a sensor
    outside the twin samples them, e.g. motion capture: pipeline/control/mocap.py). ``payload``: a rigid body landing
(module docstring; ``mass`` is then ignored from its tick on)."""
    R, c = len(params), rig.m
    p0 = params[0]
    for name in SHARED:
        if any(getattr(p, name) != getattr(p0, name) for p in params):
            raise ValueError(f"run_plant: every run of a batch needs the same {name}")
    if any(p.feedback != "loadcell" for p in params):
        raise ValueError("run_plant: the plant's PID feeds back the low-passed load cell (feedback=loadcell)")
    tick = p0.tick
    K = int(np.floor((t_ref[-1] - t_ref[0]) / tick + 1e-9)) + 1
    t = t_ref[0] + tick * np.arange(K)
    R_ref = np.column_stack([np.interp(t, t_ref, ref[:, j]) for j in range(18)])
    sensor_every, update_every = int(round(p0.loop_hz / p0.sensor_hz)), int(round(p0.loop_hz / p0.update_hz))
    lat = np.array([p.latency_ticks for p in params])
    motors = [p.motor for p in params]
    theta = np.column_stack([p.theta() for p in params])
    x0 = R_ref[0, :12]
    L0 = cable_lengths(rig, x0[:3], rotation_rpy(x0[3:6]))[0]
    nothing = np.full((R, c), np.nan)
    beliefs = [g.spawn(1)[0] for g in rngs]
    Lu0_error = np.stack([p.homing_error_m * b.standard_normal(c) for p, b in zip(params, beliefs, strict=True)])
    k_gain = np.stack([1.0 + p.stiffness_error * b.standard_normal(c) for p, b in zip(params, beliefs, strict=True)])

    def rig_stiffness(lengths_u: np.ndarray) -> np.ndarray:
        """The stiffness (R, m) the rig computes at its lengths_u (R, m)."""
        return k_gain * np.stack([cable.stiffness(lengths_u[r], p.cable.youngs_modulus, p.cable.diameter,
                                                  p.cable.series_compliance) for r, p in enumerate(params)])

    L0s = np.tile(L0, (R, 1))
    tau_d = np.asarray(desired(t[0], np.tile(x0, (R, 1)),
                               Reading(np.zeros((R, c)), L0s, rig_stiffness(L0s), nothing, nothing,
                                       np.full((R, c), -np.inf))), dtype=float)
    Lu0 = np.column_stack([cable.unstretched_length(L0, tau_d[r], p.cable.youngs_modulus, p.cable.diameter,
                                                    p.cable.series_compliance) for r, p in enumerate(params)])
    Lu0_rig = Lu0.T + Lu0_error                                                  # (R, m), what the rig believes
    z = np.tile(np.r_[x0, np.zeros(2 * c)][:, None], (1, R))
    fk = ElasticFk(rig)
    gains = [pid_gains_at(fk, p, x0, Lu0[:, r]) for r, p in enumerate(params)]
    kp, ki, kd = (np.concatenate([np.broadcast_to(np.asarray(getattr(g, f), dtype=float), (c,)) for g in gains])
                  for f in ("kp", "ki", "kd"))
    flat = PidGains(kp, ki, kd, p0.pid.derivative_filter_s, p0.pid.limit_v)
    if any(p.pid.derivative_filter_s != p0.pid.derivative_filter_s or p.pid.limit_v != p0.pid.limit_v for p in params):
        raise ValueError("run_plant: every run of a batch needs the same pid.derivative_filter_s and pid.limit_v")
    pid = Pid(flat, R * c, tick)
    reset = np.repeat([p.pid.reset_on_update for p in params], c)   # runs whose firmware restarts its PID per update
    pid.preload(np.concatenate([m.holding_voltage(tau_d[r]) for r, m in enumerate(motors)]))
    alpha = np.array([lowpass_alpha(p.lowpass_hz, 1.0 / p.sensor_hz) for p in params])[:, None]
    if p0.feedforward == "kinematic":
        L_ref = cable_lengths(rig, R_ref[:, :3], rotation_rpy(R_ref[:, 3:6]))
        v_ff = -np.gradient(L_ref, tick, axis=0)[:, None, :] / np.array(
            [m.roller_radius * m.speed_per_volt() for m in motors])[None, :, None]
    else:
        v_ff = np.zeros((K, 1, c))
    # the first packet is in before the loop starts (the loop waits for it)
    tau = dyn.tension(z, Lu0, theta)                                             # (m, R)
    lp = np.stack([lc.tension(lc.counts(tau[:, r], g)) for r, (lc, g) in enumerate(zip(loadcells, rngs, strict=True))])
    n_samples = (K - 1) // sensor_every + 1
    samples = np.full((R, n_samples, c), np.nan)
    sampled = np.full((R, n_samples, c), np.nan)        # as sent; samples[r, s] once it has arrived
    out = {name: np.empty((R, K, c)) for name in ("tension", "desired", "volts", "encoder")}
    pose, vel, bus_rec = np.empty((R, K, 6)), np.empty((R, K, 6)), np.empty((R, K))
    bus = np.array([m.supply_voltage for m in motors])
    alive = np.ones(R, dtype=bool)
    d = p0.dropouts
    lo, hi = rig.bounds[:, 0][:, None], rig.bounds[:, 1][:, None]
    tau = tau.T                                                                  # (R, m), the tick's tensions
    last = np.full((R, c), np.nan)                       # the last arrived load-cell sample per cable
    last_t = np.full((R, c), -np.inf)                    # the instant it was taken
    landed = -1
    for k in range(K):
        if payload is not None and landed < 0 and t[k] >= payload.t - 1e-12:
            landed, dyn = k, payload.dyn
            z[:12] = np.column_stack([payload.impact(z[:12, r]) for r in range(R)])
            tau = np.where(alive[:, None], dyn.tension(z, Lu0, theta).reshape(c, R).T, tau)
        if observe is not None:
            observe(float(t[k]), z[:6].T.copy())
        if k % sensor_every == 0:
            s = k // sensor_every
            in_outage = d.outage_s > 0 and d.outage_start_s <= t[k] < d.outage_start_s + d.outage_s
            values = np.stack([lc.tension(lc.counts(tau[r], g))
                               for r, (lc, g) in enumerate(zip(loadcells, rngs, strict=True))])
            lost = np.array([in_outage or g.random() < d.packet_loss for g in rngs])
            nan = np.stack([g.random(c) < d.nan_prob for g in rngs])
            values[lost] = np.nan
            values[nan] = np.nan
            sampled[:, s] = values
        due = k - lat                                      # the tick whose sample arrives now, per run
        arrive = (due >= 0) & (due % sensor_every == 0)
        if arrive.any():
            rows = np.flatnonzero(arrive)
            values = sampled[rows, due[rows] // sensor_every]
            samples[rows, due[rows] // sensor_every] = values
            ok = np.isfinite(values)
            last[rows] = np.where(ok, values, last[rows])
            last_t[rows] = np.where(ok, t[due[rows]][:, None], last_t[rows])
            lp[rows] = np.where(ok, lp[rows] + alpha[rows] * (np.where(ok, values, 0.0) - lp[rows]), lp[rows])
        counts = np.stack([m.encoder_counts(z[12:12 + c, r]) for r, m in enumerate(motors)])
        if k % update_every == 0 and k > 0:
            reeled = np.stack([m.reeled_length(counts[r]) for r, m in enumerate(motors)])
            lu = Lu0_rig - reeled
            reading = Reading(counts, lu, rig_stiffness(lu), lp.copy(), last.copy(), last_t.copy())
            tau_d = np.asarray(desired(t[k], z[:12].T, reading), dtype=float)
            if reset.any():
                pid.reset(reset)
        command = pid.step((tau_d - lp).ravel()).reshape(R, c) + v_ff[k]
        volts = np.stack([m.effective_voltage(command[r], bus[r]) for r, m in enumerate(motors)])
        out["tension"][:, k], out["desired"][:, k], out["volts"][:, k] = tau, tau_d, volts
        out["encoder"][:, k] = counts
        pose[:, k], vel[:, k], bus_rec[:, k] = z[:6].T, z[6:12].T, bus
        if k == K - 1:
            break
        m_k = payload.mass if payload is not None and landed >= 0 else rig.mass if mass is None else mass(float(t[k]))
        z_new, tau_new = dyn.step(z, volts.T, Lu0, m_k, theta)
        bus = np.array([m.bus_voltage(command[r], volts[r], z_new[12 + c:, r]) for r, m in enumerate(motors)])
        alive &= np.all(np.isfinite(z_new), axis=0) & np.all((z_new[:3] > lo) & (z_new[:3] < hi), axis=0)
        z = np.where(alive, z_new, z)
        tau = np.where(alive[:, None], tau_new.T, tau)
    return PlantRun(t=t, tension=out["tension"], desired=out["desired"], pose=pose, pose_ref=R_ref[:, :6],
                    volts=out["volts"], bus=bus_rec, encoder=out["encoder"], samples=samples,
                    sample_t=t[::sensor_every][:n_samples], completed=alive, velocity=vel, landed=landed)


@dataclass(frozen=True)
class SeedScores:
    """The seed's test per parameter set and noise seed (P, S, ·): ``rmse`` its eight numbers
    (evaluate.HARDWARE_KEYS), ``nrmse_pct`` each over its span (evaluate.hardware_spans, the seed's normaliser),
    ``motion_ratio`` (P, S, 6) the platform's RMS motion about home over the reference's; ``still_nrmse_pct`` (6,) the
    NRMSE of a platform that stays at home (evaluate.still_nrmse_pct). Home is the reference's first pose (the rig
    starts homed there)."""

    rmse: np.ndarray
    nrmse_pct: np.ndarray
    motion_ratio: np.ndarray
    still_nrmse_pct: np.ndarray


def seed_scores(rig: Rig, model: PlatformModel, dyn: TwinDynamics, params: Sequence[TwinParams],
                loadcells: LoadCellArray, profile: Callable[[float], np.ndarray], t_ref: np.ndarray, ref: np.ndarray,
                seeds: Sequence[int], closed: Callable[[int], Desired] | None = None) -> SeedScores:
    """The seed's test (§4.2.4) for each parameter set and noise seed, one batched plant call (:class:`SeedScores`).
    The desired tensions are the model profile ``profile(t)`` (m,), the same for every run, or with ``closed`` the
    callback ``closed(R)`` for the batch's R runs (:func:`state_feedback`). A run that did not complete scores inf."""
    runs = [p for p in params for _ in seeds]
    rngs = [np.random.default_rng(s) for _ in params for s in seeds]
    desired = closed(len(runs)) if closed is not None else (
        lambda t, x, *_: np.tile(profile(t), (x.shape[0], 1)))
    res = run_plant(rig, model, dyn, runs, [loadcells] * len(runs), desired, t_ref, ref, rngs)
    idx = np.clip(np.searchsorted(res.t, res.sample_t - 1e-9), 0, len(res.t) - 1)
    upper = rig.groups["upper"]
    scores = hardware_scores(res.samples, res.desired[:, idx], res.pose, res.pose_ref, upper)
    nrmse = 100.0 * scores / hardware_spans(res.samples, res.desired[:, idx], res.pose_ref, upper)
    home = res.pose_ref[0]
    ratio = motion_rms(res.pose, home) / motion_rms(res.pose_ref, home)
    for a in (scores, nrmse, ratio):
        a[~res.completed] = np.inf
    shape = (len(params), len(seeds))
    return SeedScores(scores.reshape(*shape, -1), nrmse.reshape(*shape, -1), ratio.reshape(*shape, -1),
                      still_nrmse_pct(res.pose_ref, home))


def seed_test(rig: Rig, model: PlatformModel, dyn: TwinDynamics, params: Sequence[TwinParams], loadcells: LoadCellArray,
              profile: Callable[[float], np.ndarray], t_ref: np.ndarray, ref: np.ndarray,
              seeds: Sequence[int], closed: Callable[[int], Desired] | None = None) -> np.ndarray:
    """The seed's eight numbers of :func:`seed_scores`, (len(params), len(seeds), 8)."""
    return seed_scores(rig, model, dyn, params, loadcells, profile, t_ref, ref, seeds, closed).rmse


def scaled_reference(ref: np.ndarray, home: np.ndarray, translation: float, rotation: float) -> np.ndarray:
    """The reference (N, 18) = [q, q̇, q̈] with its motion about ``home`` (6,) scaled per DOF, s = [s_t (3), s_r (3)]:
    [home + s (q − home), s q̇, s q̈] (exact for roll-pitch-yaw too: the trajectory is defined in them)."""
    s = np.r_[np.full(3, translation), np.full(3, rotation)]
    out = np.array(ref, dtype=float)
    out[:, :6] = home + s * (out[:, :6] - home)
    out[:, 6:12] *= s
    out[:, 12:] *= s
    return out


def paper_numbers(hz: int) -> np.ndarray:
    """The seed's eight numbers of its ``hz`` Hz test (data/paper/fusion.csv, the sensors=paper_hardware rows)."""
    rows = paper_rows("fusion")
    return np.array([paper_value(rows, f"hardware.hz{hz}.{q}.ours", fitted_on="hz1") for q in HARDWARE_KEYS])


NRMSE_NOT_GIVEN = frozenset({(1, "roll_deg")})
"""(rate, number) pairs whose NRMSE the seed does not give (§4.2.4: "Roll 4.41°" at 1 Hz, without a percentage)."""


def paper_nrmse(hz: int) -> np.ndarray:
    """The seed's NRMSE (%) of its ``hz`` Hz test's eight numbers (data/paper/fusion.csv, the sensors=paper_hardware
    rows; NaN where it gives none, :data:`NRMSE_NOT_GIVEN`)."""
    rows = paper_rows("fusion")
    return np.array([np.nan if (hz, q) in NRMSE_NOT_GIVEN else
                     paper_value(rows, f"hardware.hz{hz}.{q}.nrmse_pct.ours", fitted_on="hz1") for q in HARDWARE_KEYS])


def hardware_tests(rig: Rig, model: PlatformModel, dyn: TwinDynamics, base: TwinParams, loadcells: LoadCellArray,
                   profile: Callable[[float], np.ndarray], t_ref: np.ndarray, ref: np.ndarray, seeds: Sequence[int],
                   fitted: bool, closed: Callable[[float], Callable[[int], Desired]] | None = None) -> dict[str, Any]:
    """The seed's two tests on the plant alone (:func:`seed_scores`), means over ``seeds``, beside the seed's numbers:
    ``hz<n>.<q>.{paper, ours, rel_err}`` and ``hz<n>.<q>.nrmse_pct.{paper, ours}`` (NRMSE, %; paper None where the
    seed gives none), per pose DOF also ``nrmse_pct.still`` (a platform staying at home) and ``motion_ratio`` (the
    platform's RMS motion about home over the reference's), and at 10 Hz whether the number is worse than at 1 Hz
    (``worse_than_hz1``; ``paper_worse_than_hz1`` for the seed); ``fitted_on`` hz1 when the parameters were identified.
    ``closed(hz)``: the state-feedback desired tensions at that rate (:func:`state_feedback`) instead of the profile."""
    out: dict[str, Any] = {"fitted_on": "hz1" if fitted else "none", "seeds": list(seeds)}
    for hz in (1, 10):
        got = seed_scores(rig, model, dyn, [replace(base, update_hz=float(hz), feedback="loadcell")], loadcells,
                          profile, t_ref, ref, seeds, closed(float(hz)) if closed else None)
        ours, nrmse, ratio = (a.mean(axis=1)[0] for a in (got.rmse, got.nrmse_pct, got.motion_ratio))
        out[f"hz{hz}"] = {q: {"paper": float(p), "ours": float(o), "rel_err": float(o / p - 1.0),
                              "nrmse_pct": {"paper": float(pn), "ours": float(on)}}
                          for q, p, o, pn, on in zip(HARDWARE_KEYS, paper_numbers(hz), ours, paper_nrmse(hz), nrmse,
                                                     strict=True)}
        for j, q in enumerate(STATE_KEYS):
            out[f"hz{hz}"][q]["nrmse_pct"]["still"] = float(got.still_nrmse_pct[j])
            out[f"hz{hz}"][q]["motion_ratio"] = float(ratio[j])
    for q in HARDWARE_KEYS:          # the seed found every number worse at 10 Hz than at 1 Hz
        out["hz10"][q]["worse_than_hz1"] = bool(out["hz10"][q]["ours"] > out["hz1"][q]["ours"])
        out["hz10"][q]["paper_worse_than_hz1"] = bool(out["hz10"][q]["paper"] > out["hz1"][q]["paper"])
    return out


def state_feedback(make: Callable[[], TensionController], t_ref: np.ndarray,
                   ref: np.ndarray) -> Callable[[int], Desired]:
    """R -> the desired-tension callback of R runs each with its own controller ``make()`` stepped on its run's
    platform state at the update instants (the CLF-QP fed back by a perfect motion capture: seed §4.2.4 measured the
    platform by motion capture; whether its CLF-QP used it is not stated)."""
    def batch(runs: int) -> Desired:
        ctrls = [make() for _ in range(runs)]
        for c in ctrls:
            c.reset()

        def desired(t: float, x: np.ndarray, *_: object) -> np.ndarray:
            r = np.array([np.interp(t, t_ref, ref[:, j]) for j in range(ref.shape[1])])
            return np.stack([c.step(t, x[i], r) for i, c in enumerate(ctrls)])
        return desired
    return batch
