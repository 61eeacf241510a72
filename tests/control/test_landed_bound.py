"""The bound with a rigid drone landing (pipeline/control/landed_model.py): after the landing its dynamics are the
plant's loaded rig (Pinocchio's ABA of the combined body, the plant's RK4 step), before it the platform's; the
optimum replayed on the plant with the same landing costs S* (within 1 %, as the point-mass bound's test)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from pipeline.control.base import pose_error
from pipeline.control.bound import Problem, TrackingBound, step_functions
from pipeline.control.landed_model import LandedModel
from pipeline.control.plant import Plant, PlatformModel
from pipeline.control.replay import replay
from pipeline.control.simulate import Reference, plant_mass
from pipeline.engine.config import compose_typed
from pipeline.rig import rotation_rpy, structure_matrix
from tests.control.conftest import D0
from tests.control.test_bound import _hover
from tests.control.test_plant import _Eb, _Eb_dot

LANDING = compose_typed("landing", "drone_1kg")
PERIOD, DT, SUBSTEPS, T_LAND = 0.02, 1e-3, 4, 0.1
SCALE = np.array([1e-3, 1e-3, 1e-3, 1e-2, 1e-2, 1e-2])


@pytest.fixture(scope="module")
def landing():
    out = replace(LANDING, payload="rigid", time_s=T_LAND).active(D0)
    assert out is not None and out.loaded is not None
    return out


def _combined_pinocchio():
    """D0's cuboid and the drone (1 kg, CoM 4 cm above the 12.5 mm top face, its own inertia) on one free flyer,
    whose joint frame is D0's body frame (independent of pipeline.rig.parts)."""
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -D0.gravity]), np.zeros(3))
    j = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "platform")
    model.appendBodyToJoint(j, pin.Inertia(D0.mass, np.zeros(3), D0.inertia.copy()), pin.SE3.Identity())
    drone = np.asarray(LANDING.drone.inertia_kgm2, float)
    model.appendBodyToJoint(j, pin.Inertia(1.0, np.array([0, 0, 0.0125 + 0.04]), drone), pin.SE3.Identity())
    return model, model.createData()


def test_after_the_landing_the_accelerations_are_pinocchios_combined_body(landing):
    """The bound's model at the loaded mass against ABA of the combined body (v = T q̇ as tests/control/test_plant.py);
    at the platform's mass it is the platform alone."""
    lm = LandedModel(D0, landing.loaded)
    pmodel, data = _combined_pinocchio()
    rng = np.random.default_rng(11)
    for _ in range(10):
        q = np.r_[D0.home + rng.uniform(-0.05, 0.05, 3), rng.uniform(-0.6, 0.6, 3)]
        qd, tau = rng.normal(size=6), rng.uniform(2.0, 30.0, 8)
        R = rotation_rpy(q[3:])[0]
        T = np.zeros((6, 6))
        T[:3, :3], T[3:, 3:] = R.T, _Eb(q[3:])
        v = T @ qd
        Tdqd = np.r_[-np.cross(v[3:], v[:3]), _Eb_dot(q[3:], qd[3:]) @ qd[3:]]
        w = structure_matrix(D0, q[:3], R)[0] @ tau
        fext = pin.StdVec_Force()
        fext.append(pin.Force.Zero())
        fext.append(pin.Force(R.T @ w[:3], R.T @ w[3:]))
        a_pin = pin.aba(pmodel, data, np.r_[q[:3], pin.Quaternion(R).coeffs()], v, np.zeros(6), fext)
        x = np.r_[q, qd]
        qdd = np.asarray(lm.xdot(x, tau, D0.mass + 1.0)).ravel()[6:]
        np.testing.assert_allclose(T @ qdd + Tdqd, a_pin, rtol=0, atol=1e-9 * (1 + np.abs(a_pin).max()))
        before = np.asarray(lm.xdot(x, tau, D0.mass)).ravel()
        np.testing.assert_array_equal(before, np.asarray(PlatformModel(D0).xdot(x, tau, D0.mass)).ravel())


def test_the_bounds_step_and_its_derivatives_are_the_plants(landing):
    """One RK4 step of the NLP (and its Jacobian and Lagrangian Hessian) after the landing equals the plant's step on
    the loaded rig (Plant(PlatformModel(loaded))); before it, the platform's."""
    h = PERIOD / SUBSTEPS
    ours = step_functions(LandedModel(D0, landing.loaded), h, None, None)
    after = step_functions(PlatformModel(landing.loaded), h, None, None)
    rng = np.random.default_rng(2)
    x = np.r_[D0.home, 0.1, -0.05, 0.2, rng.normal(0, 0.1, 6)]
    tau, lam = rng.uniform(2.0, 30.0, 8), rng.normal(size=12)
    m1 = D0.mass + 1.0
    plant_after = Plant(PlatformModel(landing.loaded), h).advance(x, tau, [m1])[-1]
    np.testing.assert_array_equal(np.asarray(ours.step(x, tau, m1)).ravel(), plant_after)
    plant_before = Plant(PlatformModel(D0), h).advance(x, tau, [D0.mass])[-1]
    np.testing.assert_array_equal(np.asarray(ours.step(x, tau, D0.mass)).ravel(), plant_before)
    xf = ours.step(x, tau, m1)
    for a, b in zip(ours.jac_step(x, tau, m1, xf)[:2], after.jac_step(x, tau, m1, xf)[:2], strict=True):
        np.testing.assert_allclose(a.full(), b.full(), rtol=0, atol=1e-12 * (1 + np.abs(b.full()).max()))
    np.testing.assert_allclose(ours.hess_step(x, tau, m1, lam).full(), after.hess_step(x, tau, m1, lam).full(),
                               rtol=0, atol=1e-10)


def test_rigid_landing_bound_replays_on_the_plant_within_one_percent(landing):
    """A 2 cm sway step with the drone landing on deck at 0.1 s: the bound's tensions, replayed on the 1 ms plant
    through the control stage's replay with the same landing (the loaded rig from then on), cost S* within 1 %."""
    pose = np.tile(np.r_[D0.home, 0, 0, 0], (15 * 20 + 1, 1))
    pose[150:, 1] += 0.02
    t = DT * np.arange(len(pose))
    p = Problem(t, pose, plant_mass(D0.mass, t[:-1], landing), PERIOD, SUBSTEPS, SCALE, 1.0)
    x, tau = _hover()
    nlp = TrackingBound(LandedModel(D0, landing.loaded), p, compose_typed("bound", "default").ipopt_options())
    b = nlp.solve(np.tile(x, (p.intervals * SUBSTEPS + 1, 1)), np.tile(tau, (p.intervals, 1)))
    assert b.converged and b.sum_sq > 0.01
    zeros = np.zeros_like(pose)
    sim = replay(Plant(PlatformModel(D0), DT), Reference(t, pose, zeros, zeros), b.tension, 1.0 / PERIOD,
                 b.state[0], landing)
    err = pose_error(sim.x[:, :6], pose)
    achieved = np.sum((err / SCALE) ** 2) * DT
    assert sim.completed and abs(achieved / b.sum_sq - 1.0) < 0.01
    # the point-mass NLP (the drone's mass only) finds another S* on this problem (measured 1.209 vs 1.226): the
    # landed inertia and CoM matter here
    point = TrackingBound(PlatformModel(D0), p, compose_typed("bound", "default").ipopt_options())
    bp = point.solve(np.tile(x, (p.intervals * SUBSTEPS + 1, 1)), np.tile(tau, (p.intervals, 1)))
    assert abs(bp.sum_sq / b.sum_sq - 1.0) > 0.01
