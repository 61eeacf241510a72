import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.rig import (cable_lengths, cable_vectors, forward_kinematics, rotation_rpy, rpy_from_rotation,
                          structure_matrix)
from tests.rig.conftest import design

D0 = design("d0")
offsets = st.tuples(*[st.floats(-0.05, 0.05)] * 3)
angles = st.tuples(st.floats(-0.35, 0.35), st.floats(-0.35, 0.35), st.floats(-0.2, 0.2))


def _elementary(rpy):
    r, p, y = rpy
    Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


@given(angles)
def test_rotation_is_zyx_product(rpy):
    R = rotation_rpy(np.array(rpy))
    assert R.shape == (1, 3, 3)
    np.testing.assert_allclose(R[0], _elementary(rpy), atol=1e-15)
    np.testing.assert_allclose(rpy_from_rotation(R)[0], rpy, atol=1e-12)


def test_single_pose_promoted_and_batch_shapes():
    rng = np.random.default_rng(0)
    p = D0.home + rng.uniform(-0.05, 0.05, (5, 3))
    R = rotation_rpy(rng.uniform(-0.3, 0.3, (5, 3)))
    assert cable_vectors(D0, p, R).shape == (5, 8, 3)
    assert cable_lengths(D0, p, R).shape == (5, 8)
    J = structure_matrix(D0, p, R)
    assert J.shape == (5, 6, 8)
    np.testing.assert_allclose(structure_matrix(D0, p[2], R[2])[0], J[2])


def test_cable_vector_is_eq_1_1():
    p, R = D0.home + np.array([0.01, -0.02, 0.03]), _elementary((0.1, -0.2, 0.05))
    l = cable_vectors(D0, p, R)[0]
    for i in range(8):
        np.testing.assert_allclose(l[i], D0.pulleys[i] - R @ D0.attachments[i] - p, atol=1e-15)


@settings(max_examples=40, deadline=None)
@given(offsets, angles, st.lists(st.floats(0.0, 30.0), min_size=8, max_size=8))
def test_J_tau_is_resultant_force_and_moment(dp, rpy, tau):
    """f = J tau equals the sum of cable forces tau_i u_i and of their moments about the CoM, built from scratch."""
    p, R, tau = D0.home + np.array(dp), _elementary(rpy), np.array(tau)
    force, moment = np.zeros(3), np.zeros(3)
    for i in range(8):
        attach = p + R @ D0.attachments[i]
        u = (D0.pulleys[i] - attach) / np.linalg.norm(D0.pulleys[i] - attach)
        force += tau[i] * u
        moment += np.cross(attach - p, tau[i] * u)
    np.testing.assert_allclose(structure_matrix(D0, p, R)[0] @ tau, np.r_[force, moment], atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(offsets, angles)
def test_ik_fk_round_trip(dp, rpy):
    p, rpy = D0.home + np.array(dp), np.array(rpy)
    lengths = cable_lengths(D0, p, rotation_rpy(rpy))[0]
    p_fk, rpy_fk = forward_kinematics(D0, lengths)
    assert np.max(np.abs(p_fk - p)) < 1e-9
    assert np.max(np.abs(rpy_fk - rpy)) < 1e-9


def test_fk_round_trip_every_design(any_rig):
    p, rpy = any_rig.home + np.array([0.03, -0.02, 0.04]), np.array([0.2, -0.1, 0.05])
    p_fk, rpy_fk = forward_kinematics(any_rig, cable_lengths(any_rig, p, rotation_rpy(rpy))[0])
    np.testing.assert_allclose(np.r_[p_fk, rpy_fk], np.r_[p, rpy], atol=1e-9)


def test_fk_noisy_lengths_give_least_squares_pose():
    rng = np.random.default_rng(3)
    p, rpy = D0.home + np.array([0.01, 0.0, -0.02]), np.array([0.05, 0.1, 0.0])
    lengths = cable_lengths(D0, p, rotation_rpy(rpy))[0] + rng.normal(0.0, 1e-5, 8)
    p_fk, _ = forward_kinematics(D0, lengths)
    assert np.max(np.abs(p_fk - p)) < 1e-4


@pytest.mark.parametrize("lengths", [np.full(8, 0.05), np.r_[np.full(7, 0.3), -0.1], np.r_[np.full(7, 0.3), np.nan]])
def test_fk_rejects_impossible_lengths(lengths):
    with pytest.raises(ValueError, match="forward_kinematics"):
        forward_kinematics(D0, lengths)
