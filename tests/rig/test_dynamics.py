import numpy as np
import pinocchio as pin
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.rig import GRAVITY, gravity_wrench, rotation_rpy
from pipeline.rig.dynamics import (angular_velocity, euler_rate_matrix, euler_rate_matrix_dot, forward_dynamics,
                                   inverse_dynamics)
from tests.rig.conftest import design

D0 = design("d0")
vec3 = lambda lim: st.tuples(*[st.floats(-lim, lim)] * 3)  # noqa: E731


@settings(max_examples=30, deadline=None)
@given(vec3(1.0), vec3(2.0))
def test_euler_rate_matrix_matches_finite_difference_of_R(rpy, rate):
    rpy, rate, h = np.array(rpy), np.array(rate), 1e-6
    Rdot = (rotation_rpy(rpy + h * rate)[0] - rotation_rpy(rpy - h * rate)[0]) / (2 * h)
    W = Rdot @ rotation_rpy(rpy)[0].T
    np.testing.assert_allclose(angular_velocity(rpy, rate)[0], [W[2, 1], W[0, 2], W[1, 0]], atol=1e-8)
    Edot = (euler_rate_matrix(rpy + h * rate) - euler_rate_matrix(rpy - h * rate)) / (2 * h)
    np.testing.assert_allclose(euler_rate_matrix_dot(rpy, rate), Edot, atol=1e-8)


def test_at_rest_the_wrench_is_gravity():
    pose = np.r_[D0.home, 0.3, -0.2, 0.1]
    np.testing.assert_allclose(inverse_dynamics(D0, pose, np.zeros(6), np.zeros(6))[0], gravity_wrench(D0))


def _pinocchio_wrench(pose, vel, acc):
    """Cable wrench (world axes, about the CoM) from Pinocchio's RNEA on a free-flying cuboid."""
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -GRAVITY]), np.zeros(3))
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "platform")
    model.appendBodyToJoint(joint, pin.Inertia(D0.mass, np.zeros(3), D0.inertia.copy()), pin.SE3.Identity())
    data = model.createData()
    R = rotation_rpy(pose[3:])[0]
    E, Ed = euler_rate_matrix(pose[3:])[0], euler_rate_matrix_dot(pose[3:], vel[3:])[0]
    omega = E @ vel[3:]
    omega_dot = E @ acc[3:] + Ed @ vel[3:]
    q = np.r_[pose[:3], pin.Quaternion(R).coeffs()]
    w_l = R.T @ omega
    v = np.r_[R.T @ vel[:3], w_l]
    a = np.r_[R.T @ acc[:3] - np.cross(w_l, R.T @ vel[:3]), R.T @ omega_dot]
    tau = pin.rnea(model, data, q, v, a)
    return np.r_[R @ tau[:3], R @ tau[3:]]


@settings(max_examples=30, deadline=None)
@given(vec3(0.05), vec3(0.6), vec3(0.5), vec3(3.0), vec3(2.0), vec3(10.0))
def test_inverse_dynamics_matches_pinocchio(dp, rpy, v, w, a, alpha):
    pose = np.r_[D0.home + np.array(dp), rpy]
    vel, acc = np.r_[v, w], np.r_[a, alpha]
    np.testing.assert_allclose(inverse_dynamics(D0, pose, vel, acc)[0], _pinocchio_wrench(pose, vel, acc),
                               atol=1e-10)


def test_forward_dynamics_inverts_inverse_dynamics_in_batch():
    rng = np.random.default_rng(4)
    pose = np.c_[D0.home + rng.uniform(-0.05, 0.05, (20, 3)), rng.uniform(-0.6, 0.6, (20, 3))]
    vel, acc = rng.normal(size=(20, 6)), rng.normal(size=(20, 6))
    wrench = inverse_dynamics(D0, pose, vel, acc)
    np.testing.assert_allclose(forward_dynamics(D0, pose, vel, wrench), acc, atol=1e-9)


def test_payload_override_changes_gravity_only_at_rest():
    pose = np.r_[D0.home, 0.0, 0.0, 0.0]
    w = inverse_dynamics(D0, pose, np.zeros(6), np.zeros(6), mass=D0.mass + 1.0)[0]
    np.testing.assert_allclose(w, [0, 0, (D0.mass + 1.0) * GRAVITY, 0, 0, 0])
