"""Eq. (2.7) as printed: the wrench equality fixes V̇, the CLF row only sets δ; infeasible wrenches fail."""
import numpy as np
import pytest

from pipeline.control.factory import make_controller
from pipeline.control.plant import Plant
from pipeline.control.simulate import Landing, simulate
from pipeline.rig.statics import min_std_tensions
from tests.control.conftest import D0, params, sinusoid

PAPER = params("clf_qp_paper")   # the seed's eq. (2.7): 10 Hz, p = 0.01, λ = 1


def test_the_wrench_equality_holds_and_delta_is_the_row_value(model):
    c = make_controller(PAPER, D0, model)
    ref = sinusoid(1.0)
    j = 400
    x = np.r_[ref.pose[j] + [2e-3, 0, -1e-3, 0.01, 0, 0], ref.vel[j] + [0.01, 0, 0, 0.05, 0, 0]]
    tau = c.step(ref.t[j], x, ref.stacked[j])
    assert c.last.ok
    w_d = np.asarray(model.inverse_dynamics(ref.pose[j], ref.vel[j], ref.acc[j], D0.mass)).ravel()
    np.testing.assert_allclose(np.asarray(model.structure(x[:6])) @ tau, w_d, atol=1e-6)
    e = x - ref.stacked[j, :12]
    row = c.last.Vdot + c.clf_rate * float(e @ e)           # L_f V + L_g V u + λ V
    assert c.last.delta == pytest.approx(max(0.0, row), abs=1e-6)


def test_every_feasible_input_gives_the_same_vdot(model):
    """With J u = w_d fixed, L_g V u is the same for the QP's u and for any other feasible u."""
    c = make_controller(PAPER, D0, model)
    ref = sinusoid(1.0)
    j = 400
    x = np.r_[ref.pose[j] + [1e-3, 1e-3, 0, 0, 0.01, 0], ref.vel[j] + [0, 0.02, 0, 0.03, 0, 0]]
    tau = c.step(ref.t[j], x, ref.stacked[j])
    J = np.asarray(model.structure(x[:6]))
    other = min_std_tensions(J, J @ tau)[0]                 # a different u with the same wrench
    assert np.abs(other - tau).max() > 0.1
    _, B = (np.asarray(a) for a in model.affine(x[:6], x[6:], D0.mass))
    e_v = x[6:] - ref.vel[j]
    assert 2 * e_v @ B @ tau == pytest.approx(2 * e_v @ B @ other, rel=1e-9, abs=1e-12)


def test_an_infeasible_wrench_is_a_counted_failure_with_the_tensions_held(model):
    c = make_controller(PAPER, D0, model)
    ref = sinusoid(1.0)
    x = np.r_[ref.pose[0], ref.vel[0]]
    first = c.step(0.0, x, ref.stacked[0])
    bad = ref.stacked[0].copy()
    bad[14] = 200.0                                         # 200 m/s² upwards
    held = c.step(0.1, x, bad)
    assert not c.last.ok and c.failures == 1
    np.testing.assert_array_equal(held, first)


def test_open_loop_nature_at_10_hz(model):
    """No feedback: tracking works only as well as the feed-forward, and an unannounced landing sags."""
    ref = sinusoid(2.0)
    told = simulate(Plant(model, 1e-3), make_controller(PAPER, D0, model), ref, Landing(1.0, 1.0, True))
    untold = simulate(Plant(model, 1e-3), make_controller(PAPER, D0, model), ref, Landing(1.0, 1.0, False))
    # the unannounced mass falls with (1 − m/m_total) g ≈ 5.3 m/s² until the platform leaves the frame
    assert not untold.completed and untold.x[-1, 2] <= 0.0 and untold.stop_time < 1.5
    assert told.completed and np.abs(told.x[:, 2] - ref.pose[:, 2]).max() < 0.05   # drifts, but stays
