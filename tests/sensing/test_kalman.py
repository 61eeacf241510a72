"""The Kalman filters on data drawn from their own model: consistent NIS, better than either sensor, coasting; the
per-cable filter's Gauss–Markov shaping state against the Ornstein–Uhlenbeck closed form and its delayed load-cell
update against a filter that gets the same sample without latency."""
from dataclasses import replace

import numpy as np
import pytest

from pipeline.sensing.evaluate import averaged_nis, rmse
from pipeline.sensing.kalman import (
    CommandAccel,
    JointKalman,
    KalmanParams,
    PerCableKalman,
    motor_accel_std,
    nis_bounds,
)
from pipeline.sensing.motor import GearMotor

DT, LAT, N = 0.01, 0.03, 3000
ACC, WALK, ENC, LC = 20.0, 0.05, 0.03, 0.15
DYN, DYN_T = 0.1, 0.1          # σ_d (N) and T_d (s) of the Gauss–Markov tension share the encoder misses


def scenario(seed=0, gap=None, dyn=DYN):
    """τ = τ_s + d: τ̈_s piecewise-constant white (σ ACC, filterpy's discrete model), d a first-order Gauss–Markov
    process (σ ``dyn``, T DYN_T, drawn with the exact Ornstein–Uhlenbeck transition); encoder = τ_s + b + noise every
    tick, load cell = τ(t − LAT) + noise every 10 ticks."""
    rng = np.random.default_rng(seed)
    acc = ACC * rng.standard_normal((N, 8))
    rate = np.cumsum(acc * DT, axis=0)
    tau_s = 15 + np.cumsum(rate * DT - 0.5 * acc * DT**2, axis=0)
    a = np.exp(-DT / DYN_T)
    d = np.empty((N, 8))
    d[0] = dyn * rng.standard_normal(8)
    for k in range(1, N):
        d[k] = a * d[k - 1] + dyn * np.sqrt(1 - a * a) * rng.standard_normal(8)
    tau = tau_s + d
    bias = 1.0 + np.cumsum(WALK * np.sqrt(DT) * rng.standard_normal((N, 8)), axis=0)
    enc = tau_s + bias + ENC * rng.standard_normal((N, 8))
    lag = int(round(LAT / DT))
    lc = np.full((N, 8), np.nan)
    for k in range(lag, N, 10):
        lc[k] = tau[k - lag] + LC * rng.standard_normal(8)
    if gap is not None:
        lc[gap] = np.nan
    return tau, enc, lc


def params(latency=LAT, dyn=DYN):
    return KalmanParams(dt=DT, accel_std=np.full(8, ACC), offset_walk=WALK, encoder_std=np.full(8, ENC),
                        loadcell_std=np.full(8, LC), latency_s=latency, dynamic_std=dyn, dynamic_time_s=DYN_T,
                        command_share=1.0, initial_std=(0.5, 5.0, 1.5))


def run(f, enc, lc):
    est, nis, dof = np.empty((N, 8)), [], []
    for k in range(N):
        z_lc = lc[k] if np.isfinite(lc[k]).any() else None
        est[k], n, d = f.step(enc[k], z_lc)
        nis.append(n)
        dof.append(d)
    return est, np.array(nis, dtype=float), np.array(dof)


def test_per_cable_filter_is_consistent_and_beats_both_sensors():
    tau, enc, lc = scenario()
    f = PerCableKalman(params(), tau0=lc[3], offset0=np.zeros(8))
    est, nis, dof = run(f, enc, lc)
    assert 0.85 < averaged_nis(nis, dof)["value"] < 1.15     # data drawn from the filter's own model
    held = np.array([np.where(np.isfinite(lc[: k + 1]).all(axis=1))[0][-1] for k in range(3, N)])
    lc_alone = rmse(lc[held], tau[3:])
    enc_alone = rmse(enc, tau)
    assert rmse(est[500:], tau[500:]) <= 0.6 * min(lc_alone, enc_alone)


def test_joint_filter_with_identity_bias_map_matches_per_cable():
    """Without a dynamic share (d ≡ 0 in the data, σ_d → 0 in the per-cable filter) the two filters model the same
    thing; they differ only in the load cell's latency (the joint filter's τ − d τ̇ against the exact delay)."""
    tau, enc, lc = scenario(seed=1, dyn=0.0)
    p = params(dyn=1e-6)
    joint = JointKalman(p, lc[3], np.diag(np.full(8, ENC**2)), np.eye(8), np.zeros(8), length_std=1.5,
                        length_walk=WALK)
    per = PerCableKalman(p, lc[3], np.zeros(8))
    est_j, nis_j, dof_j = run(joint, enc, lc)
    est_p, _, _ = run(per, enc, lc)
    assert np.max(np.abs(est_j - est_p)) < 0.05
    assert 0.85 < averaged_nis(nis_j, dof_j)["value"] < 1.15


def test_filter_coasts_through_a_load_cell_outage_and_counts_it():
    gap = slice(1000, 1500)
    tau, enc, lc = scenario(seed=2, gap=gap)
    enc[1200:1250] = np.nan                       # encoders lost too: pure prediction
    f = PerCableKalman(params(), lc[3], np.zeros(8))
    est, nis, dof = run(f, enc, lc)
    assert np.all(np.isfinite(est))
    assert (dof[1200:1250] == 0).all() and np.isnan(nis[1200:1250]).all()
    assert averaged_nis(nis, dof)["coasting_steps"] == 50 * 8
    assert rmse(est[1600:], tau[1600:]) < 0.2     # recovers after the gap


def test_gauss_markov_state_is_the_ornstein_uhlenbeck_process():
    """The shaping state d in the assembled filter: its transition over one tick is the closed form of ḋ = −d/T + w
    with stationary variance σ² (E[d_k+1 | d_k] = e^(−Δt/T) d_k, Var = σ² (1 − e^(−2Δt/T)))."""
    f = PerCableKalman(params(), np.full(8, 15.0))
    assert f.F[3, 3] == pytest.approx(np.exp(-DT / DYN_T), rel=1e-12)
    assert f.Q[0, 3, 3] == pytest.approx(DYN**2 * (1 - np.exp(-2 * DT / DYN_T)), rel=1e-12)


def test_delayed_load_cell_update_equals_the_update_without_latency():
    """The load-cell sample arriving L ticks late, folded in through the delayed-state shift register, gives once it
    has arrived the same estimate and variance as a filter that got the same sample at its sampling tick (linear
    Gaussian: the posterior depends on the measurements, not on their order)."""
    _, enc, lc = scenario(seed=3)
    lag = int(round(LAT / DT))
    late = PerCableKalman(params(), np.full(8, 15.0), np.ones(8))
    prompt = PerCableKalman(params(latency=0.0), np.full(8, 15.0), np.ones(8))
    worst = 0.0
    for k in range(600):
        z_late = lc[k] if np.isfinite(lc[k]).all() else None
        z_now = lc[k + lag] if k + lag < N and np.isfinite(lc[k + lag]).all() else None
        t_late, _, _ = late.step(enc[k], z_late)
        t_now, _, _ = prompt.step(enc[k], z_now)
        if k >= lag and (k - lag) % 10 < 10 - lag:            # both have seen the same samples
            worst = max(worst, float(np.max(np.abs(t_late - t_now))),
                        float(np.max(np.abs(late.tension_var - prompt.tension_var))))
    assert worst < 1e-9


def test_command_acceleration_is_the_no_load_winch_response_to_a_voltage_step():
    """After a command step ΔV the no-load motor J θ̈ = T_s V / V_s − (T_s / ω₀) θ̇ accelerates as
    θ̈(t) = (T_s ΔV / (J V_s)) e^(−t/τ_m), τ_m = J ω₀ / T_s (integrated here by scipy); CommandAccel gives k r θ̈ at
    the ticks after the step from the commands alone."""
    from scipy.integrate import solve_ivp
    motor = GearMotor(stall_torque=4.81, no_load_speed=68.0 * 2 * np.pi / 60, stall_current=3.0, supply_voltage=24.0, gear_ratio=150.0,
                      encoder_cpr=64.0, rotor_inertia=1.5e-6, roller_radius=0.01, deadband_v=0.0,
                      supply_resistance=0.0)
    k, dv, v0 = np.array([9000.0, 4000.0]), 2.0, 3.0
    cmd = CommandAccel(motor_accel_std(motor, k, 1.0), np.array([motor.time_constant]), DT)
    assert cmd.accel is None
    J, Ts, Vs = motor.inertia, motor.torque_per_volt * motor.supply_voltage, motor.supply_voltage
    w0 = Ts / motor.damping

    def rhs(t, y, v):
        return [(Ts * v / Vs - Ts / w0 * y[0]) / J]

    speed0 = solve_ivp(rhs, (0, 5.0), [0.0], args=(v0,), rtol=1e-10, atol=1e-12).y[0, -1]   # settled at v0
    got, want = [], []
    cmd.push(np.full(2, v0))
    for n in range(1, 30):                            # the step is sent at tick 1, held over each tick
        cmd.push(np.full(2, v0 + dv))
        a = cmd.accel
        assert a is not None
        got.append(a)
        t = (n - 1) * DT                              # time since the step at the start of the next tick
        sol = solve_ivp(rhs, (0, t + 1e-12), [speed0], args=(v0 + dv,), rtol=1e-10, atol=1e-12)
        want.append(k * motor.roller_radius * rhs(t, sol.y[:, -1], v0 + dv)[0])
    assert np.allclose(np.array(got), np.array(want), rtol=1e-5, atol=1e-6)


def test_nis_bounds():
    lo, hi = nis_bounds(np.array([0, 1, 2]))
    assert np.isnan(lo[0]) and lo[1] == pytest.approx(0.000982, rel=1e-3) and hi[2] == pytest.approx(7.378, rel=1e-3)


def test_bad_parameters_refused():
    with pytest.raises(ValueError, match="encoder_std"):
        KalmanParams(dt=DT, accel_std=np.full(8, ACC), offset_walk=WALK, encoder_std=np.zeros(8),
                     loadcell_std=np.full(8, LC), latency_s=LAT, dynamic_std=DYN, dynamic_time_s=DYN_T,
                     command_share=1.0)
    with pytest.raises(ValueError, match="dt"):
        KalmanParams(dt=0.0, accel_std=np.full(8, ACC), offset_walk=WALK, encoder_std=np.full(8, ENC),
                     loadcell_std=np.full(8, LC), latency_s=LAT, dynamic_std=DYN, dynamic_time_s=DYN_T,
                     command_share=1.0)
    with pytest.raises(ValueError, match="dynamic_std"):
        KalmanParams(dt=DT, accel_std=np.full(8, ACC), offset_walk=WALK, encoder_std=np.full(8, ENC),
                     loadcell_std=np.full(8, LC), latency_s=LAT, dynamic_std=0.0, dynamic_time_s=DYN_T,
                     command_share=1.0)


def test_joint_filter_s_process_noise_is_the_white_acceleration_discretisation():
    """Q's tension block per cable: σ² [[dt⁴/4, dt³/2], [dt³/2, dt²]] (τ̈ piecewise-constant white, written out
    here), no coupling between cables; δ's block σ_δ² dt I."""
    p = params()
    joint = JointKalman(p, np.full(8, 15.0), np.eye(8), np.eye(8), np.zeros(8), length_std=1.0, length_walk=WALK)
    Q, m, q = joint.Q[0], 8, ACC**2
    for i, j, v in ((0, 0, DT**4 / 4), (0, 1, DT**3 / 2), (1, 0, DT**3 / 2), (1, 1, DT**2)):
        np.testing.assert_allclose(Q[i * m:(i + 1) * m, j * m:(j + 1) * m], q * v * np.eye(m), rtol=1e-12, atol=0)
    np.testing.assert_allclose(Q[2 * m:, 2 * m:], WALK**2 * DT * np.eye(m), rtol=1e-12)
    assert not Q[:2 * m, 2 * m:].any()


def test_joint_filters_with_different_command_shares_do_not_batch():
    """The batch steps with one command share (its first filter's): filters that differ in it are refused."""
    def mk(p):
        return JointKalman(p, np.full(8, 15.0), np.eye(8), np.eye(8), np.zeros(8), length_std=1.0, length_walk=WALK)

    a, b = mk(params()), mk(replace(params(), command_share=params().command_share + 0.5))
    assert JointKalman.concat([a, mk(params())]).x.shape == (2, 24)
    with pytest.raises(ValueError, match="command_share"):
        JointKalman.concat([a, b])
