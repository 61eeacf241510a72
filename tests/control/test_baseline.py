"""Computed-torque PD + feasible tension distribution."""
from dataclasses import replace

import numpy as np

from pipeline.control.factory import make_controller
from pipeline.control import metrics as M
from pipeline.control.plant import Plant
from pipeline.control.simulate import simulate
from tests.control.conftest import D0, params, sinusoid

PD = params("pd_tension_distribution")


def test_the_distribution_delivers_the_pd_wrench(model):
    c = make_controller(PD, D0, model)
    ref = sinusoid(1.0)
    j = 300
    x = np.r_[ref.pose[j] + [1e-3, 0, 0, 0, 0.01, 0], ref.vel[j]]
    tau = c.step(ref.t[j], x, ref.stacked[j])
    e = np.r_[x[:6] - ref.pose[j]]
    qdd_cmd = ref.acc[j] - 400.0 * e - 40.0 * (x[6:] - ref.vel[j])
    w = np.asarray(model.inverse_dynamics(x[:6], x[6:], qdd_cmd, D0.mass)).ravel()
    np.testing.assert_allclose(np.asarray(model.structure(x[:6])) @ tau, w, atol=1e-6)
    np.testing.assert_allclose(model.accel(x, tau, D0.mass), qdd_cmd, atol=1e-5)
    assert c.last.ok and np.all((tau >= 2 - 1e-9) & (tau <= 30 + 1e-9))


def test_closed_loop_tracks(model):
    ref = sinusoid(2.0)
    sim = simulate(Plant(model, 1e-3), make_controller(PD, D0, model), ref)
    rmse = M.tracking(M.tracking_error(sim, ref), ref)["rmse"]
    assert rmse["heave_m"] < 1e-3 and rmse["pitch_deg"] < 0.2
    assert sim.ok.all()


def test_gains_are_used(model):
    ref = sinusoid(2.0)
    soft = simulate(Plant(model, 1e-3), make_controller(replace(PD, kp=25.0, kd=10.0), D0, model), ref)
    stiff = simulate(Plant(model, 1e-3), make_controller(PD, D0, model), ref)
    e = lambda s: np.abs(M.tracking_error(s, ref)).max()  # noqa: E731
    assert e(stiff) < e(soft)
