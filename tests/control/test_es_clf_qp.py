"""RES-CLF-QP: the CARE CLF, the QP's guarantees at a step, and closed-loop tracking with the landing."""
from dataclasses import replace

import numpy as np
import pytest

from pipeline.control.factory import make_controller
from pipeline.control.es_clf_qp import care_clf
from pipeline.control.plant import Plant
from pipeline.control.qp import QPResult
from pipeline.control.simulate import Landing, Reference, simulate
from pipeline.control import metrics as M
from tests.control.conftest import D0, params, sinusoid

ES = params("es_clf_qp")


def test_care_solution_and_decay_rate():
    P, K, gamma = care_clf(16.0, 8.0, 1.0)
    F = np.block([[np.zeros((6, 6)), np.eye(6)], [np.zeros((6, 6)), np.zeros((6, 6))]])
    G = np.vstack([np.zeros((6, 6)), np.eye(6)])
    Q = np.diag(np.r_[np.full(6, 16.0), np.full(6, 8.0)])
    np.testing.assert_allclose(F.T @ P + P @ F - P @ G @ G.T @ P + Q, 0, atol=1e-9)
    assert np.linalg.eigvalsh(P).min() > 0 and gamma == pytest.approx(8.0 / np.linalg.eigvalsh(P).max())
    np.testing.assert_allclose(K[:, :6], 4.0 * np.eye(6), atol=1e-9)    # K_p = sqrt(q_pos / r)
    np.testing.assert_allclose(K[:, 6:], 4.0 * np.eye(6), atol=1e-9)    # K_d = sqrt(2 K_p + q_vel / r)
    # the LQR law meets the CLF condition with rate γ for any error
    A = F - G @ K
    rng = np.random.default_rng(0)
    for eta in rng.normal(size=(20, 12)):
        assert eta @ (A.T @ P + P @ A) @ eta <= -gamma * eta @ P @ eta + 1e-12


def test_one_step_near_the_reference_needs_no_relaxation(model):
    c = make_controller(ES, D0, model)
    ref = sinusoid(1.0)
    j = 300
    x = np.r_[ref.pose[j] + [1e-4, -2e-4, 1e-4, 1e-3, -1e-3, 2e-3], ref.vel[j]]
    tau = c.step(ref.t[j], x, ref.stacked[j])
    info = c.last
    assert info.ok and info.delta == pytest.approx(0.0, abs=1e-9)
    assert np.all(tau >= D0.tension_min - 1e-9) and np.all(tau <= D0.tension_max + 1e-9)
    assert info.Vdot + c.clf_rate * info.V <= 1e-9          # the model-side CLF row at the mid-point
    assert info.V > 0


def test_closed_loop_tracking_without_landing(model):
    ref = sinusoid(2.0)
    c = make_controller(ES, D0, model)
    sim = simulate(Plant(model, 1e-3), c, ref)
    rmse = M.tracking(M.tracking_error(sim, ref), ref)["rmse"]
    assert max(rmse[k] for k in ("surge_m", "sway_m", "heave_m")) < 2e-5
    assert max(rmse[k] for k in ("roll_deg", "pitch_deg", "yaw_deg")) < 0.01
    assert sim.ok.all() and np.all(np.abs(sim.delta) <= 1e-9)
    assert M.tensions(sim, D0.cable_groups(), D0.tension_min, D0.tension_max)["tension_violations"] == 0


@pytest.mark.parametrize("announced", [True, False])
def test_the_landing_is_rejected(model, announced):
    ref = sinusoid(1.5)
    land = Landing(1.0, 0.5, announced)
    sim = simulate(Plant(model, 1e-3), make_controller(ES, D0, model), ref, land)
    err = M.tracking_error(sim, ref)
    late = sim.t > 1.0
    assert np.abs(err[late, 2]).max() < 1e-4            # heave back within 0.1 mm half a second later
    resp = M.landing_response(err, sim.t, land)
    assert resp["peak_position_error_m"] < (1e-4 if announced else 5e-3)
    assert resp["recovery_time_s"] < 0.5


def test_without_the_observer_an_unannounced_landing_leaves_an_offset(model):
    ref = sinusoid(1.5)
    c = make_controller(replace(ES, disturbance_observer=False), D0, model)
    sim = simulate(Plant(model, 1e-3), c, ref, Landing(1.0, 0.5, False))
    err = M.tracking_error(sim, ref)
    assert np.abs(err[sim.t > 1.0, 2]).min() > 1e-3     # a steady sag of millimetres


def test_an_unreachable_reference_relaxes_the_clf_instead_of_failing(model):
    ref = sinusoid(0.3)
    w, a = 2 * np.pi * 20.0, 0.01                       # 1 cm heave at 20 Hz: 158 m/s², beyond the cables
    pose, vel, acc = ref.pose.copy(), ref.vel.copy(), ref.acc.copy()
    pose[:, 2] += a * np.sin(w * ref.t)
    vel[:, 2] += a * w * np.cos(w * ref.t)
    acc[:, 2] += -a * w**2 * np.sin(w * ref.t)
    bad = Reference(ref.t, pose, vel, acc)
    sim = simulate(Plant(model, 1e-3), make_controller(ES, D0, model), bad)
    assert sim.ok.all()                                 # never infeasible: δ takes the slack
    assert (sim.delta > 0).mean() > 0.5
    assert np.all(sim.tau >= D0.tension_min - 1e-9) and np.all(sim.tau <= D0.tension_max + 1e-9)
    assert np.isclose(sim.tau, D0.tension_min, atol=1e-6).any()


def test_a_failed_qp_holds_the_last_feasible_tensions(model, monkeypatch):
    ref = sinusoid(0.5)
    c = make_controller(ES, D0, model)
    x = np.r_[ref.pose[0], ref.vel[0]]
    first = c.step(0.0, x, ref.stacked[0])
    monkeypatch.setattr(c.qp, "solve", lambda *a, **k: QPResult(np.full(9, np.nan), np.zeros(9), np.zeros(1),
                                                                 False, 1.0))
    held = c.step(0.01, x, ref.stacked[10])
    assert not c.last.ok and c.failures == 1
    np.testing.assert_array_equal(held, first)
