"""The actuator model in the MPC's prediction (pipeline/control/lag_model.py) against independent solutions: scipy's
ODE solver on ṡ = (g u(t − d) − s) / T with the held, delayed commands, the closed-form first-order step with dead
time (actuator.first_order), and the MPC's augmented prediction against the same simulation."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pipeline.control.actuator import first_order
from pipeline.control.lag_model import LagModel, augment

GAIN, TC = np.array([0.31, 0.5]), np.array([0.30, 0.12])


def _ode(model: LagModel, period: float, u: np.ndarray, s0: np.ndarray, u_before: np.ndarray):
    """s at every period's end and its mean over each period, by scipy (RK45, tight tolerances), commands u (N, m)
    held per period from t = 0 (u_before before)."""
    def cmd(t):
        j = int(np.floor((t - model.delay_s) / period + 1e-12))
        return u_before if j < 0 else u[min(j, len(u) - 1)]

    ends, means, s = [], [], s0.copy()
    for k in range(len(u)):
        # the delayed command switches inside the period: integrate its two pieces separately (no kink in a step)
        cut = sorted({k * period, min(max(k * period + model.delay_s % period, k * period), (k + 1) * period),
                      (k + 1) * period})
        integral = np.zeros_like(s)
        for a, b in zip(cut[:-1], cut[1:], strict=True):
            if b - a < 1e-12:
                continue
            uc = cmd(0.5 * (a + b))
            sol = solve_ivp(lambda t, y, uc=uc: np.r_[(GAIN * uc - y[:2]) / TC, y[:2]], (a, b),
                            np.r_[s, np.zeros(2)], rtol=1e-11, atol=1e-12)
            s, integral = sol.y[:2, -1], integral + sol.y[2:, -1]
        ends.append(s.copy())
        means.append(integral / period)
    return np.array(ends), np.array(means)


@pytest.mark.parametrize("period,delay", [(0.1, 0.042), (0.01, 0.042), (0.01, 0.0), (0.05, 0.1)])
def test_the_discretisation_is_the_ode(period, delay):
    model = LagModel(GAIN, TC, delay)
    act = model.discrete(period)
    rng = np.random.default_rng(3)
    u = 10.0 + 8.0 * rng.random((12, 2))
    u0 = np.array([12.0, 9.0])
    xa, anchor = act.start(u0, GAIN)
    ends, means = _ode(model, period, u, GAIN * u0, u0)
    A, B, C, D = act.matrices(0)
    x = xa.copy()
    for k in range(len(u)):
        mean = C @ x + D @ u[k]
        np.testing.assert_allclose(mean, means[k], rtol=1e-8, atol=1e-9)
        x_next = A @ x + B @ u[k]
        np.testing.assert_allclose(x_next, act.advance(x, u[k]), rtol=1e-13, atol=1e-12)
        x = x_next
        np.testing.assert_allclose(x[:2], ends[k], rtol=1e-8, atol=1e-9)
    assert np.allclose(anchor + GAIN * u0, u0)          # at rest the realised tension is the first command


def test_a_step_through_the_augmented_prediction_is_the_closed_form():
    """A desired step Δ at t = 0 through augment() (a platform part of zero size) gives, at every period's end,
    τ − τ⁰ = Δ g (1 − exp(−(t − d)/T)) after d, as actuator.first_order."""
    period, delay = 0.01, 0.042
    model = LagModel(GAIN, TC, delay)
    act = model.discrete(period)
    u0, step = np.array([10.0, 10.0]), np.array([4.0, -2.0])
    xa, anchor = act.start(u0, GAIN)
    K = 200
    Pa, Ba, wa, C, D = augment(np.zeros((K, 0, 0)), np.zeros((K, 0, 2)), np.zeros((K, 0)), act, anchor)
    x, tau = xa, []
    for k in range(K):
        x = Pa[k] @ x + Ba[k] @ (u0 + step) + wa[k]
        tau.append(anchor + x[:2])
    t = period * np.arange(1, K + 1)
    want = u0 + step * np.column_stack([first_order(t, delay, TC[i], GAIN[i]) for i in range(2)])
    np.testing.assert_allclose(np.array(tau), want, rtol=1e-12, atol=1e-10)


@pytest.mark.parametrize("hz", [100.0, 10.0])
def test_an_identity_actuator_model_is_the_plain_mpc(model, hz):
    """Through an actuator model that is the identity (unit gain, a 1 µs lag, no dead time) the MPC is the plain MPC
    (the independent reference): the augmented state, its LQR pre-stabilisation and its terminal cost change nothing
    but the 1 µs lag's O(1e-4) share of each period's mean tension. Measured on the ideal plant, 1 s sinusoid: the
    tensions within 1.5e-5 N (100 Hz) and 2.6e-5 N (10 Hz), S within 0.1 %."""
    from pipeline.control.cases import at_rate
    from pipeline.control.mpc import Mpc
    from pipeline.control.plant import Plant
    from pipeline.control.simulate import simulate
    from tests.control.conftest import D0, params, sinusoid

    ref, p = sinusoid(1.0), at_rate(params("mpc"), hz)
    identity = LagModel(np.ones(D0.m), np.full(D0.m, 1e-6), 0.0)
    plain, through = (simulate(Plant(model, 1e-3), Mpc(model, p, actuator=lag), ref, None) for lag in (None, identity))
    assert plain.ok.all() and through.ok.all()
    np.testing.assert_allclose(through.tau, plain.tau, rtol=0, atol=1e-4)


@pytest.mark.slow
def test_the_mpc_that_knows_its_actuators_tracks_through_them(model):
    """On a plant whose tensions follow the model (tests/control/lagged_plant.py: unit gain, 0.3 s lag, 42 ms dead
    time, 100 Hz), the MPC predicting through it tracks the 2 s sinusoid (S < a tenth of a motionless platform's),
    while the MPC that assumes exact tensions and es_clf_qp are driven unstable by the lag (S above it). Measured:
    0.11 vs 8470 and 15503 on 3 s (at rest 74.6)."""
    from pipeline.control import yardstick
    from pipeline.control.base import pose_error
    from pipeline.control.cases import at_rate
    from pipeline.control.factory import make_controller
    from pipeline.control.mpc import Mpc
    from pipeline.control.plant import Plant
    from tests.control.conftest import D0, params, sinusoid
    from tests.control.lagged_plant import S, run_lagged

    stick = yardstick.yardstick_si(yardstick.PROJECT / "data/paper/control.csv", "periodic")
    lag = LagModel(np.ones(D0.m), np.full(D0.m, 0.3), 0.042)
    ref = sinusoid(2.0)
    plant = Plant(model, 1e-3)
    rest = S(pose_error(np.tile(ref.pose[0], (len(ref.t), 1)), ref.pose), stick)
    knows = run_lagged(plant, Mpc(model, at_rate(params("mpc"), 100.0), actuator=lag), ref, lag)
    assert S(knows["err"], stick) < 0.1 * rest
    assert np.all(knows["felt"] >= D0.tension_min - 1e-6) and np.all(knows["felt"] <= D0.tension_max + 1e-6)
    for name in ("mpc", "es_clf_qp"):
        blind = run_lagged(plant, make_controller(params(name), D0, model), ref, lag)
        assert S(blind["err"], stick) > rest


def test_the_load_cells_correct_the_mpc_tension_state(model):
    """Mpc.correct_actuators: s ← s + L (y − τ̂(t_s)), τ̂ the model's true tension c + s replayed here from the
    commands the MPC returned (lag_model.start / advance), linear between steps; a sample once only; a NaN cable
    left as predicted."""
    from pipeline.control.cases import at_rate
    from pipeline.control.mpc import Mpc
    from tests.control.conftest import D0, params, sinusoid

    lag = LagModel(np.full(D0.m, 0.8), np.full(D0.m, 0.3), 0.042)
    mpc = Mpc(model, at_rate(params("mpc"), 10.0), actuator=lag)
    ref = sinusoid(2.0)
    mpc.preview(ref)
    act = lag.discrete(0.1)
    felt, cmds, hold = [], [], mpc._initial_hold(ref.pose[0])    # at rest at the hold before the first step
    for k in range(3):
        t = 0.1 * k
        cmds.append(mpc.step(t, np.r_[ref.pose[100 * k], ref.vel[100 * k]], ref.stacked[100 * k]))
    xa, anchor = act.start(hold, lag.gain)
    for u in cmds:
        felt.append(anchor + xa[:D0.m])
        xa = act.advance(xa, u)
    np.testing.assert_allclose(mpc._xa, xa, rtol=0, atol=1e-12)
    y = 0.5 * (felt[1] + felt[2]) + np.linspace(-1.0, 1.0, D0.m)     # τ̂(0.15) + a known error
    y[3] = np.nan
    before = mpc._xa.copy()
    t_s = np.full(D0.m, 0.15)
    mpc.correct_actuators(0.3, t_s, y, 0.4)
    want = np.linspace(-1.0, 1.0, D0.m) * 0.4
    want[3] = 0.0
    np.testing.assert_allclose(mpc._xa[:D0.m] - before[:D0.m], want, atol=1e-12)
    np.testing.assert_array_equal(mpc._xa[D0.m:], before[D0.m:])       # the command buffer is untouched
    after = mpc._xa.copy()
    mpc.correct_actuators(0.3, t_s, y + 5.0, 0.4)                       # the same sample again: taken in once
    np.testing.assert_array_equal(mpc._xa, after)
    # a later call where only cable 0 has a new sample (taken at 0.25 s) and the others still hold their old one (a
    # lost packet): only cable 0 moves, by L (y − τ̂(0.25)), τ̂ halfway between the 0.2 s state and now
    y2 = y + 5.0
    mpc.correct_actuators(0.3, np.r_[0.25, t_s[1:]], y2, 0.4)
    tau_hat = 0.5 * (felt[2] + anchor + after[:D0.m])                 # c + s at 0.2 s and now (corrected above)
    moved = mpc._xa[:D0.m] - after[:D0.m]
    assert moved[0] == pytest.approx(0.4 * (y2[0] - tau_hat[0]), abs=1e-12)
    np.testing.assert_array_equal(moved[1:], 0.0)
    # every cable sampled at 0.25 s: only the 0.2 s step is still needed (0.25 s lies between it and now), the
    # history before it is dropped and the correction is the one of the whole history
    y3, before = np.linspace(20.0, 10.0, D0.m), mpc._xa.copy()
    mpc.correct_actuators(0.3, np.full(D0.m, 0.25), y3, 0.4)
    assert [h[0] for h in mpc._felt] == [0.2]
    tau_hat = 0.5 * (felt[2] + anchor + before[:D0.m])
    new = np.arange(D0.m) != 0                                         # cable 0 took its 0.25 s sample above
    np.testing.assert_allclose(mpc._xa[:D0.m] - before[:D0.m], np.where(new, 0.4 * (y3 - tau_hat), 0.0), atol=1e-12)
