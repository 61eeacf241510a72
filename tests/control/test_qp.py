"""DenseQP: every available conic plugin finds the same optimum; failures are reported, not raised."""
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
    assert res.solve_us > 0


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


def test_warm_start_gives_the_same_answer_over_a_sequence():
    qp_warm, qp_cold = DenseQP(8, 6, "daqp"), DenseQP(8, 6, "daqp", warm_start=False)
    for seed in range(5):
        H, g, A, b = _problem(seed)
        lo, hi = np.full(8, 12.0), np.full(8, 30.0)
        a, c = qp_warm.solve(H, g, A, b, b, lo, hi), qp_cold.solve(H, g, A, b, b, lo, hi)
        assert a.ok == c.ok
        if a.ok:
            np.testing.assert_allclose(a.z, c.z, atol=1e-7)


def test_unknown_plugin_is_refused():
    with pytest.raises(ValueError, match="unknown plugin"):
        DenseQP(2, 1, "cvx")
