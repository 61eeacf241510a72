"""The seed's loop as a plant (hardware.py) and its compiled dynamics (dynamics.py): batching, integration accuracy
against an independent integrator, the drive's supply sag, and the seed-test scores."""
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pipeline.rig.kinematics import cable_lengths, rotation_rpy
from pipeline.sensing import cable
from pipeline.sensing import evaluate as ev
from pipeline.sensing.dynamics import TwinDynamics
from pipeline.sensing.hardware import run_plant, seed_scores, seed_test


def _seed_loop(params):
    return replace(params, feedforward="none", update_hz=1.0)


def _desired(profile):
    return lambda t, x, _: np.tile(profile(t, None, None), (x.shape[0], 1))


@pytest.fixture(scope="module")
def variants(params):
    """Three different plants: the shipped one, one with dead band + friction + sag, one with a softer cable and a
    slower PID and a longer radio latency."""
    p = _seed_loop(params)
    return [p,
            replace(p, motor=replace(p.motor, deadband_v=2.0, supply_resistance=1.5),
                    cable=replace(p.cable, friction_n=1.0, friction_coef=0.05)),
            replace(p, cable=replace(p.cable, series_compliance=3e-4), pid=replace(p.pid, tau_c_factor=4.0),
                    latency_s=0.08, lowpass_hz=0.8)]


def test_a_batch_is_its_runs_alone(rig, model, dynamics, profile, loadcells, variants, reference):
    """Every run of a batch is exactly the run made alone (no coupling through the mapped, compiled tick)."""
    t, ref = reference
    together = run_plant(rig, model, dynamics, variants, [loadcells] * 3, _desired(profile), t, ref,
                         [np.random.default_rng(s) for s in (5, 6, 7)])
    for r, (p, s) in enumerate(zip(variants, (5, 6, 7), strict=True)):
        alone = run_plant(rig, model, dynamics, [p], [loadcells], _desired(profile), t, ref, [np.random.default_rng(s)])
        for name in ("tension", "pose", "volts", "encoder", "samples", "bus"):
            np.testing.assert_array_equal(getattr(together, name)[r], getattr(alone, name)[0], err_msg=name)
    assert not np.allclose(together.tension[0], together.tension[1])     # the variants do differ


def test_compiled_tick_equals_the_virtual_machine(rig, model, params, dynamics, variants):
    vm = TwinDynamics(rig, model, params.sim_dt, dynamics.n_sub, jit=False)
    z = np.r_[rig.home, 0.01, -0.02, 0.03, 0.01 * np.ones(6), 0.1 * np.ones(8), 0.05 * np.ones(8)]
    L = cable_lengths(rig, z[:3], rotation_rpy(z[3:6]))[0] - 0.002
    for p in variants:
        V = np.linspace(-6.0, 6.0, 8)
        np.testing.assert_allclose(dynamics.advance(z, V, L, rig.mass, p.theta()),
                                   vm.advance(z, V, L, rig.mass, p.theta()), rtol=1e-12, atol=1e-12)


def test_rk4_at_the_default_step_matches_an_adaptive_integrator(rig, model, dynamics, profile, loadcells, variants,
                                                                 reference):
    """The plant's voltages of a 2.3 s run replayed through scipy's RK45 at tight tolerance (an independent
    integrator of the same ODE): poses within 10 µm / 1 mrad, tensions within 0.05 N over the whole run."""
    import casadi as ca

    from pipeline.sensing.dynamics import tension_sx, winch_accel_sx

    t, ref = reference
    p = variants[1]                      # with friction (the stiffest right-hand side) and sag
    res = run_plant(rig, model, dynamics, [p], [loadcells], _desired(profile), t, ref, [np.random.default_rng(0)])
    c, th = rig.m, p.theta()
    z, V, Lu0 = ca.SX.sym("z", 12 + 2 * c), ca.SX.sym("V", c), ca.SX.sym("Lu0", c)
    tau = tension_sx(rig, z, Lu0, ca.DM(th))
    a0, B = model.affine(z[:6], z[6:12], rig.mass)
    f = ca.Function("f", [z, V, Lu0], [ca.vertcat(z[6:12], a0 + B @ tau, z[12 + c:],
                                                  winch_accel_sx(V, z[12 + c:], tau, ca.DM(th)))])
    x0 = res.pose_ref[0]
    tau_d0 = res.desired[0, 0]
    Lu = cable.unstretched_length(cable_lengths(rig, x0[:3], rotation_rpy(x0[3:6]))[0], tau_d0, p.cable.youngs_modulus,
                                  p.cable.diameter, p.cable.series_compliance)
    state = np.r_[x0, np.zeros(6), np.zeros(2 * c)]
    tick = res.t[1] - res.t[0]
    worst_pose, worst_tau = 0.0, 0.0
    for k in range(len(res.t) - 1):
        sol = solve_ivp(lambda _, x, v=res.volts[0, k]: np.asarray(f(x, v, Lu)).ravel(), (0.0, tick), state,
                        rtol=1e-10, atol=1e-12, method="RK45")
        state = sol.y[:, -1]
        worst_pose = max(worst_pose, np.max(np.abs(state[:6] - res.pose[0, k + 1])))
        worst_tau = max(worst_tau, np.max(np.abs(dynamics.tension(state, Lu, th) - res.tension[0, k + 1])))
    assert worst_pose < 1e-5 and worst_tau < 0.05


def test_supply_sag_is_the_source_resistance_times_the_drawn_current(params):
    m = replace(params.motor, supply_resistance=0.8)
    command = np.array([12.0, -6.0, 0.0, 24.0, 30.0, -3.0, 1.0, 2.0])
    volts = m.effective_voltage(command)
    speed = np.linspace(-0.5, 0.5, 8)
    # by hand: duty d = clip(u/V_s, ±1), I = I_s (V/V_s − θ̇/ω₀), V_bus = V_s − R_s Σ|d I|
    d = np.clip(command / 24.0, -1, 1)
    current = m.stall_current * (volts / 24.0 - speed / m.no_load_speed)
    assert m.bus_voltage(command, volts, speed) == pytest.approx(24.0 - 0.8 * np.sum(np.abs(d * current)))
    assert replace(m, supply_resistance=0.0).bus_voltage(command, volts, speed) == 24.0
    # at a sagged bus the driver's full duty gives the bus, less the dead band
    assert m.effective_voltage(np.array([48.0]), 20.0)[0] == pytest.approx(20.0 - m.deadband_v)


def test_seed_test_scores_are_the_rmse_of_the_runs(rig, model, dynamics, profile, loadcells, variants, reference):
    """seed_test's eight numbers recomputed from the run by hand (plain loops, not evaluate.hardware_scores)."""
    t, ref = reference
    got = seed_test(rig, model, dynamics, variants[:1], loadcells, lambda tt: profile(tt, None, None), t, ref, [3])
    res = run_plant(rig, model, dynamics, variants[:1], [loadcells], _desired(profile), t, ref,
                    [np.random.default_rng(3)])
    upper = rig.groups["upper"]
    for g, cols in enumerate((~upper, upper)):
        sq = []
        for s, ts in enumerate(res.sample_t):
            k = int(np.argmin(np.abs(res.t - ts)))
            for i in np.flatnonzero(cols):
                if np.isfinite(res.samples[0, s, i]):
                    sq.append((res.samples[0, s, i] - res.desired[0, k, i]) ** 2)
        assert got[0, 0, g] == pytest.approx(np.sqrt(np.mean(sq)), rel=1e-12)
    err = res.pose[0] - res.pose_ref
    for j in range(6):
        scale = 1.0 if j < 3 else 180.0 / np.pi
        assert got[0, 0, 2 + j] == pytest.approx(scale * np.sqrt(np.mean(err[:, j] ** 2)), rel=1e-9)
    assert ev.HARDWARE_KEYS[0] == "tension_lower_n" and len(ev.HARDWARE_KEYS) == 8


def test_seed_scores_nrmse_is_the_rmse_over_the_desired_range(rig, model, dynamics, profile, loadcells, variants,
                                                              reference):
    """The NRMSE of seed_scores recomputed by hand: each number over max − min of the desired tension at the arrived
    samples of its group, or of the reference per DOF; the motion ratio from the poses about the first reference pose;
    a still platform's NRMSE from the reference alone."""
    t, ref = reference
    got = seed_scores(rig, model, dynamics, variants[:1], loadcells, lambda tt: profile(tt, None, None), t, ref, [3])
    res = run_plant(rig, model, dynamics, variants[:1], [loadcells], _desired(profile), t, ref,
                    [np.random.default_rng(3)])
    upper = rig.groups["upper"]
    for g, cols in enumerate((~upper, upper)):
        want = [res.desired[0, int(np.argmin(np.abs(res.t - ts))), i] for s, ts in enumerate(res.sample_t)
                for i in np.flatnonzero(cols) if np.isfinite(res.samples[0, s, i])]
        assert got.nrmse_pct[0, 0, g] == pytest.approx(100 * got.rmse[0, 0, g] / (max(want) - min(want)), rel=1e-12)
    home = res.pose_ref[0]
    for j in range(6):
        scale = 1.0 if j < 3 else 180.0 / np.pi
        span = scale * (res.pose_ref[:, j].max() - res.pose_ref[:, j].min())
        assert got.nrmse_pct[0, 0, 2 + j] == pytest.approx(100 * got.rmse[0, 0, 2 + j] / span, rel=1e-9)
        own, its = (np.sqrt(np.mean((x[:, j] - home[j]) ** 2)) for x in (res.pose[0], res.pose_ref))
        assert got.motion_ratio[0, 0, j] == pytest.approx(own / its, rel=1e-9)
        assert got.still_nrmse_pct[j] == pytest.approx(100 * its * scale / span, rel=1e-9)
    np.testing.assert_array_equal(got.rmse, seed_test(rig, model, dynamics, variants[:1], loadcells,
                                                      lambda tt: profile(tt, None, None), t, ref, [3]))


def _read(rig, model, dynamics, profile, loadcells, p, reference):
    t, ref = reference
    seen = []

    def desired(tt, x, reading):
        seen.append((tt, x.copy(), reading))
        return np.tile(profile(tt, None, None), (x.shape[0], 1))

    return run_plant(rig, model, dynamics, [p], [loadcells], desired, t, ref, [np.random.default_rng(0)]), seen


@pytest.mark.parametrize("believed", ["exact", "with errors"])
def test_the_callback_reads_what_the_rig_measures(rig, model, dynamics, profile, loadcells, variants, reference,
                                                  believed):
    """desired(t, x, reading): the reading's counts are the recorded encoder counts of that tick, its lengths_u the
    homed unstretched lengths (recomputed from the first desired tensions) less the counts' mid-bin reeled length,
    its stiffness eq. (cable.stiffness) at lengths_u, its last load-cell sample one the run recorded as arrived, the
    low-passed value within the arrived extremes. With the homing and calibration errors (shipped: σ 0.1 mm, 3 %),
    lengths_u is off by a constant per cable and the stiffness by a constant factor, within 5 σ, and the plant
    itself runs the same draws as the rig that knows the truth."""
    p = variants[0]
    exact = replace(p, homing_error_m=0.0, stiffness_error=0.0)
    q = exact if believed == "exact" else replace(p, homing_error_m=1e-4, stiffness_error=0.03)
    res, seen = _read(rig, model, dynamics, profile, loadcells, q, reference)
    assert np.isnan(seen[0][2].loadcell_lp).all() and (seen[0][2].encoder == 0).all()
    x0 = res.pose_ref[0]
    np.testing.assert_allclose(seen[0][2].lengths_u[0], cable_lengths(rig, x0[:3], rotation_rpy(x0[3:6]))[0])
    Lu0 = cable.unstretched_length(cable_lengths(rig, x0[:3], rotation_rpy(x0[3:6]))[0], res.desired[0, 0],
                                   p.cable.youngs_modulus, p.cable.diameter, p.cable.series_compliance)
    arrived = res.samples[0][np.isfinite(res.samples[0]).all(axis=1)]
    offsets, gains = [], []
    for tt, _, reading in seen[1:]:
        k = int(np.argmin(np.abs(res.t - tt)))
        np.testing.assert_array_equal(reading.encoder[0], res.encoder[0, k])
        theta = (res.encoder[0, k] + 0.5) * 2 * np.pi / p.motor.counts_per_rev     # the counts' mid-bin angle
        offsets.append(reading.lengths_u[0] - (Lu0 - p.motor.roller_radius * theta))
        gains.append(reading.stiffness[0] / cable.stiffness(reading.lengths_u[0], p.cable.youngs_modulus,
                                                            p.cable.diameter, p.cable.series_compliance))
        assert any(np.allclose(reading.loadcell[0], a) for a in arrived)
        assert np.all(reading.loadcell_lp[0] >= arrived.min(axis=0) - 1e-9)
        assert np.all(reading.loadcell_lp[0] <= arrived.max(axis=0) + 1e-9)
    np.testing.assert_allclose(offsets, np.tile(offsets[0], (len(offsets), 1)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(gains, np.tile(gains[0], (len(gains), 1)), rtol=1e-12)
    if believed == "exact":
        np.testing.assert_allclose(offsets[0], 0.0, atol=1e-12)
        np.testing.assert_allclose(gains[0], 1.0, rtol=1e-12)
    else:
        assert np.all(np.abs(offsets[0]) < 5e-4) and np.all(offsets[0] != 0.0)
        assert np.all(np.abs(gains[0] - 1.0) < 0.15) and np.all(gains[0] != 1.0)
        truth, _ = _read(rig, model, dynamics, profile, loadcells, exact, reference)
        for name in ("tension", "pose", "encoder", "samples"):
            np.testing.assert_array_equal(getattr(res, name), getattr(truth, name), err_msg=name)


def test_a_mass_schedule_changes_the_plant_from_its_time_on(rig, model, dynamics, profile, loadcells, variants,
                                                            reference):
    """mass(t): identical runs until the step, then the heavier platform sits lower (heave down)."""
    t, ref = reference
    p, t_land = variants[0], 1.0
    rngs = lambda: [np.random.default_rng(0)]  # noqa: E731
    base = run_plant(rig, model, dynamics, [p], [loadcells], _desired(profile), t, ref, rngs())
    heavy = run_plant(rig, model, dynamics, [p], [loadcells], _desired(profile), t, ref, rngs(),
                      mass=lambda tt: rig.mass + (1.0 if tt >= t_land - 1e-12 else 0.0))
    before = base.t <= t_land
    np.testing.assert_array_equal(base.pose[0, before], heavy.pose[0, before])
    after = base.t > t_land + 0.5
    assert np.mean(heavy.pose[0, after, 2] - base.pose[0, after, 2]) < -1e-4


def test_state_feedback_steps_one_controller_per_run_on_its_own_state():
    """hardware.state_feedback: run i's desired tensions come from controller i, fed run i's state and the reference
    interpolated at t (a fake controller returning what it was given)."""
    from pipeline.sensing.hardware import state_feedback

    class Echo:
        def __init__(self):
            self.resets = 0

        def reset(self):
            self.resets += 1

        def step(self, t, x, ref):
            return np.r_[t, x[:2], ref[:1]]

    t_ref = np.array([0.0, 1.0])
    ref = np.array([[0.0] * 18, [2.0] * 18])
    made = []
    desired = state_feedback(lambda: made.append(Echo()) or made[-1], t_ref, ref)(3)
    x = np.arange(36.0).reshape(3, 12)
    out = desired(0.25, x, None)
    assert len(made) == 3 and all(c.resets == 1 for c in made)
    assert out.tolist() == [[0.25, 0.0, 1.0, 0.5], [0.25, 12.0, 13.0, 0.5], [0.25, 24.0, 25.0, 0.5]]
