"""controller=mpc: its prediction against the RK4 plant, the limits it keeps, its fallback and its bad-input errors."""
import itertools
from dataclasses import replace

import numpy as np
import pytest

from pipeline.control.factory import make_controller
from pipeline.control import metrics as M
from pipeline.control.base import pose_error
from pipeline.control.mpc import node_map, node_weights, zoh4
from pipeline.control.plant import Plant
from pipeline.control.qp import QPResult
from pipeline.control.simulate import Landing, Reference, simulate
from pipeline.errors import ConfigError
from pipeline.control.yardstick import yardstick_si
from tests.control.conftest import D0, params, sinusoid
from tests.helpers import ROOT, cli_error

S = tuple(yardstick_si(ROOT / "data" / "paper" / "control.csv", "periodic"))   # Table 4.2, periodic (m, rad)
MPC = params("mpc", horizon_s=0.3, node_dt_s=0.05, margin_weight=1e-4, rate_weight=1e-2)  # cost scales: S


def test_node_map_holds_the_first_period_alone():
    c = make_controller(MPC, D0)
    assert c.K == 30 and list(c.blk[:7]) == [0, 1, 1, 1, 1, 1, 2] and c.N == 7     # 1 + ceil(29 / 5)
    np.testing.assert_allclose(c.h, [0.01] + [0.05] * 5 + [0.04])


def test_the_plan_is_linear_between_node_starts():
    """v(k) = E_k v: the node's own value at its first sample, linear to the next node's, held over the last."""
    blk = node_map(0.3, 0.05, 0.01)                      # starts at samples 0, 1, 6, 11, 16, 21, 26
    W = node_weights(blk)
    starts = [0, 1, 6, 11, 16, 21, 26]
    np.testing.assert_allclose(W[starts], np.eye(7))
    values = np.array([3.0, -1.0, 4.0, 1.0, -5.0, 9.0, 2.0])
    np.testing.assert_allclose(W @ values, np.r_[3.0, np.interp(np.arange(1, 30), starts[1:], values[1:])])


def test_discretisation_of_a_ramped_input_against_van_loan():
    """zoh4's (Φ, Γ, Γ₁) against the matrix exponential of the augmented system (Van Loan 1978): ż = A z + a + b s,
    ȧ = ḃ = 0 gives z(T) = Φ z(0) + Γ ū + Γ₁ Δu with ū = a + bT/2, Δu = bT. Truncation O(|A T|⁵) ≈ 3e-6 here."""
    from scipy.linalg import expm
    T, n = 0.01, 4
    A = np.random.default_rng(0).normal(size=(n, n)) * 10.0           # |eig| ≈ 20 rad/s: |A T| ≈ 0.2
    Z = np.zeros((3 * n, 3 * n))
    Z[:n, :n], Z[:n, n:2 * n], Z[n:2 * n, 2 * n:] = A, np.eye(n), np.eye(n)
    X = expm(Z * T)
    Phi, Gam, Gam1 = zoh4(A, T)
    Ga, Gb = X[:n, n:2 * n], X[:n, 2 * n:]                           # coefficients of a and of b
    np.testing.assert_allclose(Phi, X[:n, :n], atol=1e-5)
    np.testing.assert_allclose(Gam, Ga, atol=1e-5 * T)
    np.testing.assert_allclose(Gam1, Gb / T - Ga / 2, atol=1e-5 * T)
    assert np.abs(Gam1).max() > 1e-2 * T                                # the ramp term is not negligible


@pytest.mark.parametrize("mass", [D0.mass, D0.mass + 1.0])
def test_condensed_prediction_equals_the_rk4_plant(model, mass):
    """z̄ + S v of the QP (the pre-stabilised prediction, τ_k = τ̄_k + T_k v) against a direct 1 ms RK4
    simulation with the same tensions, a perturbed start and the model mass set (the 1/m interpolation): within
    2 % of the deviation the tensions cause (0.1-10 mm, 0.01-3°)."""
    c = make_controller(MPC, D0, model)
    ref = sinusoid(1.0)
    c.reset()
    c.set_model_mass(mass)
    c.preview(ref)
    j = 300
    x = np.r_[ref.pose[j] + [1e-5, -1.5e-5, 1e-5, 1e-4, -1e-4, 1.5e-4], ref.vel[j]]
    hold = c._initial_hold(ref.pose[j])
    rng = np.random.default_rng(1)
    guess = np.tile(hold, (c.K, 1))
    data, (z0, Phi, Bd, w, G, _, zbar, Sm, taubar, Tv) = c.qp_data(ref.t[j], x, hold, guess)
    v = (hold + rng.normal(0.0, 0.05, (c.N, c.m))).ravel()
    tau = taubar + Tv @ v
    assert np.all(tau >= D0.tension_min) and np.all(tau <= D0.tension_max)
    pred = zbar[1:] + Sm[1:] @ v
    plant = Plant(model, 1e-3)
    X, true = x.copy(), []
    for k in range(c.K):
        X = plant.advance(X, tau[k], np.full(10, mass))[-1]
        jj = j + 10 * (k + 1)
        true.append(np.r_[pose_error(X[:6], ref.pose[jj]), X[6:] - ref.vel[jj]])
    true = np.array(true)
    scale = np.abs(true).max(axis=0)
    assert np.all(scale[:6] > 1e-4)                          # the tensions do move the platform off the reference
    assert np.all(np.abs(pred - true).max(axis=0)[:6] <= 0.02 * scale[:6])
    # the feedback acts within a node: the plan's tensions are not piecewise constant
    assert np.abs(np.diff(tau[1:6], axis=0)).max() > 1e-6
    H = data[0]
    np.testing.assert_allclose(H, H.T, atol=1e-9 * np.abs(H).max())
    assert np.linalg.eigvalsh(H).min() > 0


@pytest.mark.parametrize("change", [{}, {"node_dt_s": 0.1}, {"velocity_weight": 1e-3}, {"terminal_weight": 0.0},
                                    {"rate_weight": 1e-4, "margin_weight": 1e-6}])
def test_unconstrained_loop_at_home_is_stable_for_other_weights(model, change):
    """The MPC's first tensions as a linear feedback τ_0 = F z_0 (unconstrained QP, at rest at home, by finite
    differences) closing the loop on the model's own one-period map: every |eigenvalue| of Φ + Γ B F below 1.
    With held tensions instead of the pre-stabilised prediction node_dt 0.1 s and w_v = 1e-3 gave 1.07 and 1.016."""
    c = make_controller(replace(MPC, horizon_s=0.5, **change), D0, model)
    t = np.arange(0.0, 1.0 + 1e-9, 1e-3)
    home = np.r_[D0.home, D0.home_rpy]
    c.reset()
    c.preview(Reference(t, np.tile(home, (len(t), 1)), np.zeros((len(t), 6)), np.zeros((len(t), 6))))
    hold = c._initial_hold(home)
    guess = np.tile(hold, (c.K, 1))

    def first(z):
        data, pr = c.qp_data(0.0, np.r_[home + z[:6], z[6:]], hold, guess)
        return pr[-2][0] + pr[-1][0] @ (c.Dn * np.linalg.solve(data[0], -data[1]))   # τ̄_0 + T_0 v

    F = np.column_stack([(first(1e-6 * e) - first(-1e-6 * e)) / 2e-6 for e in np.eye(12)])
    Phi, Bd = c.discretise(0, guess)[:2]
    assert np.abs(np.linalg.eigvals(Phi[0] + Bd[0] @ F)).max() < 0.98
    if "margin_weight" not in change:       # the internal forces are held by w_m alone: tiny w_m, large condition
        assert np.linalg.cond(c.qp_data(0.0, np.r_[home, np.zeros(6)], hold, guess)[0][0]) < 1e8   # held: ~4e8


def test_closed_loop_keeps_limits_and_rate_and_rejects_the_landing(model):
    ref = sinusoid(1.5)
    c = make_controller(MPC, D0, model)
    sim = simulate(Plant(model, 1e-3), c, ref, Landing(1.0, 0.7, announced=False))
    err = M.tracking_error(sim, ref)
    assert sim.completed and sim.ok.all()
    assert M.tensions(sim, D0.cable_groups(), D0.tension_min, D0.tension_max)["tension_violations"] == 0
    steps = np.abs(np.diff(sim.tau, axis=0))
    assert steps.max() <= MPC.tension_rate_max / MPC.rate_hz + 1e-6
    # the unannounced 1 kg (+117 % of the platform) is rejected: heave error back under 0.5 mm by 0.5 s after
    late = sim.t >= 1.2
    assert np.abs(err[late, 2]).max() < 5e-4
    rmse = np.sqrt(np.mean(err**2, axis=0))
    assert np.all(rmse[:3] < 5e-4) and np.all(np.rad2deg(rmse[3:]) < 0.15)   # measured 0.09 mm, 0.005°
    assert c.model_mass == pytest.approx(D0.mass + 1.0, rel=1e-3)             # the observer found the drone


def test_a_failed_solve_applies_the_last_good_plan(model, monkeypatch):
    ref = sinusoid(0.5)
    c = make_controller(MPC, D0, model)
    c.reset()
    c.preview(ref)
    j = 100
    x = np.r_[ref.pose[j], ref.vel[j]]
    c.step(ref.t[j], x, ref.stacked[j])
    plan = c.plan.copy()
    applied = c._hold.copy()

    def fail(*args):
        return QPResult(np.full(c.N * c.m, np.nan), np.zeros(c.N * c.m), np.zeros((c.N - 1) * c.m), False, 1.0)

    monkeypatch.setattr(c.qp, "solve", fail)
    tau = c.step(ref.t[j + 10], x, ref.stacked[j + 10])
    step = MPC.tension_rate_max / MPC.rate_hz
    np.testing.assert_allclose(tau, np.clip(plan[1], applied - step, applied + step))
    assert not c.last.ok and c.failures == 1
    tau2 = c.step(ref.t[j + 20], x, ref.stacked[j + 20])        # still failing: the plan keeps advancing
    np.testing.assert_allclose(tau2, np.clip(plan[2], tau - step, tau + step))


def test_a_late_solve_is_dropped_when_asked(model, monkeypatch):
    ref = sinusoid(0.5)
    c = make_controller(replace(MPC, drop_late_solves=True), D0, model)
    c.reset()
    c.preview(ref)
    x = np.r_[ref.pose[100], ref.vel[100]]
    monkeypatch.setattr("pipeline.control.mpc.time.perf_counter", lambda: 0.0)   # on time whatever the load
    c.step(ref.t[100], x, ref.stacked[100])
    plan, applied = c.plan.copy(), c._hold.copy()
    late, failures = c.late, c.failures     # the first solve may itself run late on a loaded machine
    clock = itertools.count(0.0, 1.0)                          # every reading 1 s later: the solve "takes" seconds
    monkeypatch.setattr("pipeline.control.mpc.time.perf_counter", lambda: next(clock))
    tau = c.step(ref.t[110], x, ref.stacked[110])
    assert (c.late, c.failures) == (late + 1, failures + 1)
    step = MPC.tension_rate_max / MPC.rate_hz
    np.testing.assert_allclose(tau, np.clip(plan[1], applied - step, applied + step))


@pytest.mark.parametrize("change, key", [
    ({"horizon_s": 0.0}, "controller.horizon_s"),
    ({"horizon_s": -0.5}, "controller.horizon_s"),
    ({"node_dt_s": 0.015}, "controller.node_dt_s"),
    ({"tension_rate_max": 1.0}, "controller.tension_rate_max"),
])
def test_bad_mpc_parameters_name_their_key(model, change, key):
    with pytest.raises(ConfigError, match=f"^{key}: "):
        make_controller(replace(MPC, **change), D0, model)


def test_a_horizon_longer_than_the_reference_is_refused(model):
    c = make_controller(replace(MPC, horizon_s=1.0), D0, model)
    with pytest.raises(ConfigError, match="^controller.horizon_s: .*longer than the reference"):
        c.preview(sinusoid(0.5))


@pytest.mark.parametrize("override, key", [
    ("controller.horizon_s=0", "controller.horizon_s"),
    ("controller.node_dt_s=0.015", "controller.node_dt_s"),
])
def test_cli_bad_input_is_one_line(tmp_path, override, key):
    """Refused when the controller is built (not by the schema): the CLI's main() in this process."""
    assert cli_error("stages=[control]", "controller=mpc", override, cache_dir=tmp_path / "cache").startswith(f"{key}: ")


def test_comparison_figures_draw_every_run():
    from pipeline.control.figures import comparison_errors_figure, comparison_tensions_figure

    t = np.linspace(0.0, 1.0, 11)
    runs = {"a": (t, np.zeros((11, 6))), "b": (t, np.ones((11, 6))), "bound": (t[:5], np.ones((5, 6)))}
    fig = comparison_errors_figure(runs, [[0.2, 0.4]], "x")
    assert len(fig.axes) == 6 and all(len(ax.get_lines()) == 3 for ax in fig.axes)
    tau = np.tile(np.arange(11.0)[:, None], (1, D0.m))
    fig = comparison_tensions_figure({"a": (t, tau), "b": (t, tau)}, D0, [], "y")
    assert len(fig.axes) == 2 and fig.axes[0].get_title() == f"a: total variation {10.0 * D0.m:.0f} N"


def test_cost_scales_are_the_configured_table_4_2_rows(model):
    """The MPC reads its s_j from controller.yardstick_file / yardstick_trajectory (the bound's loader)."""
    assert make_controller(MPC, D0, model).s.tolist() == list(S)


@pytest.mark.parametrize("T", [0.1, 0.3])
def test_a_long_interval_is_halved_to_the_matrix_exponential(T):
    """At D0's 10 Hz the platform's A_c T is far outside the 4th-order series' range (|eig| up to ~7); halved and
    composed, zoh4 meets Van Loan's matrix exponential (scipy.linalg.expm) of the ramped input to 1e-4 of its scale."""
    from scipy.linalg import expm
    n = 4
    rng = np.random.default_rng(2)
    K = rng.normal(size=(n // 2, n // 2)) * 400.0                      # stiffness-like: |eig| up to ~30 rad/s
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-(K @ K.T) / 400.0 - 100 * np.eye(2), -0.5 * np.eye(2)]])
    Z = np.zeros((3 * n, 3 * n))
    Z[:n, :n], Z[:n, n:2 * n], Z[n:2 * n, 2 * n:] = A, np.eye(n), np.eye(n)
    X = expm(Z * T)
    Phi, Gam, Gam1 = zoh4(A, T)
    Ga, Gb = X[:n, n:2 * n], X[:n, 2 * n:]
    scale = lambda a: np.abs(a).max()  # noqa: E731
    np.testing.assert_allclose(Phi, X[:n, :n], atol=1e-4 * scale(X[:n, :n]))
    np.testing.assert_allclose(Gam, Ga, atol=1e-4 * scale(Ga))
    np.testing.assert_allclose(Gam1, Gb / T - Ga / 2, atol=1e-4 * scale(Gb / T - Ga / 2))
