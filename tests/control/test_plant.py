"""The plant: rigid-body dynamics against Pinocchio's free flyer and pipeline.rig, and the RK4 integrator."""
import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.control.plant import Plant
from pipeline.rig import GRAVITY, rotation_rpy, structure_matrix
from pipeline.rig.dynamics import inverse_dynamics as rig_inverse_dynamics
from tests.control.conftest import D0


def _Eb(e):
    r, p = e[0], e[1]
    return np.array([[1, 0, -np.sin(p)], [0, np.cos(r), np.sin(r) * np.cos(p)], [0, -np.sin(r), np.cos(r) * np.cos(p)]])


def _Eb_dot(e, ed):
    r, p = e[0], e[1]
    sr, cr, sp, cp = np.sin(r), np.cos(r), np.sin(p), np.cos(p)
    return np.array([[0, 0, -cp * ed[1]],
                     [0, -sr * ed[0], cr * cp * ed[0] - sr * sp * ed[1]],
                     [0, -cr * ed[0], -sr * cp * ed[0] - cr * sp * ed[1]]])


def _pinocchio(mass):
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -GRAVITY]), np.zeros(3))
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "platform")
    model.appendBodyToJoint(joint, pin.Inertia(mass, np.zeros(3), D0.inertia.copy()), pin.SE3.Identity())
    return model, model.createData()


def _random_state(rng):
    q = np.r_[D0.home + rng.uniform(-0.05, 0.05, 3), rng.uniform(-0.6, 0.6, 3)]
    return q, rng.normal(size=6), rng.uniform(2.0, 30.0, 8)


@pytest.mark.parametrize("mass", [0.858, 1.858])
def test_matches_pinocchio_free_flyer(model, mass):
    """M, nonlinear effects and accelerations agree with Pinocchio to 1e-9 at random states.

    Pinocchio's free-flyer velocity is v = [Rᵀ ṗ ; ω_b] = T(q) q̇ with T = blkdiag(Rᵀ, E_b), so
    M_ours = Tᵀ M_pin T, h_ours = Tᵀ (M_pin Ṫ q̇ + nle_pin) and v̇ = T q̈ + Ṫ q̇ with Ṫ q̇ = [−ω_b × Rᵀ ṗ ; Ė_b η̇].
    """
    pmodel, data = _pinocchio(mass)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q, qd, tau = _random_state(rng)
        R = rotation_rpy(q[3:])[0]
        T = np.zeros((6, 6))
        T[:3, :3], T[3:, 3:] = R.T, _Eb(q[3:])
        v = T @ qd
        Tdqd = np.r_[-np.cross(v[3:], v[:3]), _Eb_dot(q[3:], qd[3:]) @ qd[3:]]
        q_pin = np.r_[q[:3], pin.Quaternion(R).coeffs()]
        Mp = pin.crba(pmodel, data, q_pin)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        nle = pin.nonLinearEffects(pmodel, data, q_pin, v)
        M, h, _ = (np.asarray(a) for a in model.lagrangian(q, qd, mass))
        np.testing.assert_allclose(M, T.T @ Mp @ T, rtol=0, atol=1e-9 * (1 + np.abs(M).max()))
        np.testing.assert_allclose(h.ravel(), T.T @ (Mp @ Tdqd + nle), rtol=0, atol=1e-9 * (1 + np.abs(h).max()))
        w = structure_matrix(D0, q[:3], R)[0] @ tau
        fext = pin.StdVec_Force()
        fext.append(pin.Force.Zero())
        fext.append(pin.Force(R.T @ w[:3], R.T @ w[3:]))
        a_pin = pin.aba(pmodel, data, q_pin, v, np.zeros(6), fext)
        qdd = model.accel(np.r_[q, qd], tau, mass)
        vdot = T @ qdd + Tdqd
        np.testing.assert_allclose(vdot, a_pin, rtol=0, atol=1e-9 * (1 + np.abs(a_pin).max()))


def test_structure_matrix_and_inverse_dynamics_agree_with_the_rig_model(model):
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, qd, tau = _random_state(rng)
        R = rotation_rpy(q[3:])[0]
        np.testing.assert_allclose(np.asarray(model.structure(q)), structure_matrix(D0, q[:3], R)[0], atol=1e-14)
        qdd = model.accel(np.r_[q, qd], tau, D0.mass)
        w = np.asarray(model.inverse_dynamics(q, qd, qdd, D0.mass)).ravel()
        np.testing.assert_allclose(w, structure_matrix(D0, q[:3], R)[0] @ tau, atol=1e-9)
        np.testing.assert_allclose(w, rig_inverse_dynamics(D0, q, qd, qdd).ravel(), atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-0.5, 0.5), min_size=6, max_size=6), st.lists(st.floats(-2, 2), min_size=6, max_size=6),
       st.floats(0.5, 3.0))
def test_lagrangian_form_is_consistent_with_the_affine_form(model, rpy_p, qd, mass):
    """M q̈ + h = Q τ with q̈ = a₀ + B τ; M symmetric positive definite."""
    q = np.r_[D0.home + 0.1 * np.array(rpy_p[:3]), rpy_p[3:]]
    tau = np.linspace(3.0, 25.0, 8)
    M, h, Q = (np.asarray(a) for a in model.lagrangian(q, np.array(qd), mass))
    qdd = model.accel(np.r_[q, qd], tau, mass)
    np.testing.assert_allclose(M @ qdd + h.ravel(), Q @ tau, atol=1e-9 * (1 + np.abs(Q @ tau).max()))
    np.testing.assert_allclose(M, M.T, atol=1e-15)
    assert np.linalg.eigvalsh(M).min() > 0


def test_zero_tension_is_free_fall_and_the_gyroscopic_term_conserves_energy(model):
    x = np.r_[D0.home, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    np.testing.assert_allclose(model.accel(x, np.zeros(8), D0.mass), [0, 0, -GRAVITY, 0, 0, 0], atol=1e-12)
    # torque-free tumbling (no cables, gravity only): rotational kinetic energy ½ η̇ᵀ M_rot η̇ is conserved
    plant = Plant(model, 1e-4)
    x = np.r_[D0.home, 0.2, -0.3, 0.1, 0.0, 0.0, 0.0, 3.0, -2.0, 5.0]

    def rot_energy(s):
        M = np.asarray(model.lagrangian(s[:6], s[6:], D0.mass)[0])
        return 0.5 * s[9:] @ M[3:, 3:] @ s[9:]

    X = plant.advance(x, np.zeros(8), np.full(2000, D0.mass))
    assert rot_energy(X[-1]) == pytest.approx(rot_energy(x), rel=1e-8)


def test_rk4_is_fourth_order(model):
    x0 = np.r_[D0.home, 0.1, -0.1, 0.05, 0.05, 0.0, 0.0, 1.0, 0.5, -0.5]
    tau = np.array([17.0, 18.0, 16.0, 17.5, 15.0, 14.0, 15.5, 14.5])
    ref = Plant(model, 1e-4).advance(x0, tau, np.full(1000, D0.mass))[-1]
    errs = [np.abs(Plant(model, dt).advance(x0, tau, np.full(int(round(0.1 / dt)), D0.mass))[-1] - ref).max()
            for dt in (4e-3, 2e-3)]
    assert 12 < errs[0] / errs[1] < 20
    assert Plant(model, 1e-3).advance(x0, tau, np.full(3, D0.mass)).shape == (3, 12)


def test_plant_rejects_a_non_positive_step(model):
    with pytest.raises(ValueError, match="dt"):
        Plant(model, 0.0)
