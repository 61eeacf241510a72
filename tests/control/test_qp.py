"""DenseQP: every available solver finds the same optimum; failures are reported, not raised; warm starts."""
import numpy as np
import pytest

from pipeline.control.qp import DenseQP, available_plugins


def _problem(seed=0):
    """A tension-distribution-like QP: min |τ − 16|² s.t. A τ = b, 2 ≤ τ ≤ 30 (feasible by construction)."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(6, 8))
    tau_true = rng.uniform(5.0, 25.0, 8)
    return 2 * np.eye(8), -32.0 * np.ones(8), A, A @ tau_true


@pytest.mark.parametrize("plugin", available_plugins())
def test_plugins_agree_with_the_closed_form(plugin):
    H, g, A, b = _problem()
    qp = DenseQP(8, 6, plugin)
    res = qp.solve(H, g, A, b, b, np.full(8, 2.0), np.full(8, 30.0))
    # no bound active here, so the optimum is the closed form τ = τ_mid + A⁺ (b − A τ_mid)
    closed = 16.0 + np.linalg.pinv(A) @ (b - A @ np.full(8, 16.0))
    assert np.all((closed > 2) & (closed < 30))
    assert res.ok
    np.testing.assert_allclose(res.z, closed, atol=1e-5)


def test_active_bounds_and_an_inequality_row():
    """min |z − c|² s.t. sum(z) ≤ 1, 0 ≤ z ≤ 0.4: z = clip(c − ν, 0, 0.4) with ν = 0.2."""
    c = np.array([0.9, 0.5, 0.5])
    qp = DenseQP(3, 1, "daqp")
    res = qp.solve(2 * np.eye(3), -2 * c, np.ones((1, 3)), np.array([-np.inf]), np.array([1.0]),
                   np.zeros(3), np.full(3, 0.4))
    assert res.ok
    np.testing.assert_allclose(res.z, [0.4, 0.3, 0.3], atol=1e-9)


@pytest.mark.parametrize("plugin", ["daqp", "qpoases"])
def test_infeasible_problem_is_a_reported_failure(plugin):
    H, g, A, b = _problem()
    qp = DenseQP(8, 6, plugin)
    res = qp.solve(H, g, A, 100 * b + 1e3, 100 * b + 1e3, np.full(8, 2.0), np.full(8, 30.0))
    assert not res.ok


PULL = -2.0 * np.r_[np.full(4, 40.0), np.full(4, 1.0)]   # half the cables pulled above HI, half below LO
LO, HI = 4.0, 26.0


def _sequence(qp):
    """Solutions of five different tension QPs in turn, each with bounds active at its optimum."""
    out = []
    for seed in range(5):
        H, _, A, b = _problem(seed)
        out.append(qp.solve(H, PULL, A, b, b, np.full(8, LO), np.full(8, HI)))
    return out


def test_casadi_daqp_ignores_the_warm_start():
    """CasADi's daqp interface never reads x0/lam (qp.py): warm and cold solutions are bitwise equal. If a CasADi
    update starts using them, this fails and qp.py's account of the warm start must be rewritten."""
    warm = _sequence(DenseQP(8, 6, "daqp", via_casadi=True))
    cold = _sequence(DenseQP(8, 6, "daqp", warm_start=False, via_casadi=True))
    assert all(r.ok for r in warm + cold)
    assert all(np.any(np.isclose(r.z, LO) | np.isclose(r.z, HI)) for r in warm)   # not the unconstrained case
    for a, c in zip(warm, cold):
        assert np.array_equal(a.z, c.z) and np.array_equal(a.lam_x, c.lam_x)


def test_daqp_uses_the_warm_start_and_finds_the_same_optimum():
    """DAQP's package reads dual_start: solving the same QP again from its own multipliers takes no more than one
    iteration (more from none), a warm sequence ends where the cold one does, and both equal CasADi's daqp."""
    H, _, A, b = _problem(0)
    args = (H, PULL, A, b, b, np.full(8, LO), np.full(8, HI))
    qp = DenseQP(8, 6, "daqp")
    first = qp.solve(*args)
    again = qp.solve(*args)
    assert first.ok and again.ok and again.iterations <= 1 < first.iterations
    warm, cold = _sequence(DenseQP(8, 6, "daqp")), _sequence(DenseQP(8, 6, "daqp", warm_start=False))
    other = _sequence(DenseQP(8, 6, "daqp", via_casadi=True))
    assert all(r.ok for r in warm + cold)
    for a, c, o in zip(warm, cold, other):
        np.testing.assert_allclose(a.z, c.z, atol=1e-9)
        np.testing.assert_allclose(a.z, o.z, atol=1e-9)


def test_qrqp_uses_the_warm_start_and_finds_the_same_optimum():
    """qrqp reads x0/lam: started at the optimum it stops in at most one iteration (more from zeros), and a warm
    sequence ends where the cold one does."""
    H, _, A, b = _problem(0)
    args = dict(h=H, g=PULL, a=A, lba=b, uba=b, lbx=np.full(8, LO), ubx=np.full(8, HI))
    qp = DenseQP(8, 6, "qrqp")
    sol = qp.conic(**args)
    from_zero = qp.conic.stats()["iter_count"]
    qp.conic(**args, x0=sol["x"], lam_x0=sol["lam_x"], lam_a0=sol["lam_a"])
    assert qp.conic.stats()["iter_count"] <= 1 < from_zero
    warm, cold = _sequence(DenseQP(8, 6, "qrqp")), _sequence(DenseQP(8, 6, "qrqp", warm_start=False))
    assert all(r.ok for r in warm + cold)
    for a, c in zip(warm, cold):
        np.testing.assert_allclose(a.z, c.z, atol=1e-7)


def test_unknown_plugin_is_refused():
    with pytest.raises(ValueError, match="unknown plugin"):
        DenseQP(2, 1, "cvx")
