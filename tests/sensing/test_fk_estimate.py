import numpy as np
import pytest
from scipy.optimize import lsq_linear

from pipeline.rig.kinematics import cable_lengths, rotation_rpy, structure_matrix
from pipeline.rig.statics import gravity_wrench, min_std_tensions
from pipeline.sensing.cable import stiffness
from pipeline.sensing.fk_estimate import ElasticFk
from tests.rigs import preset

RIG = preset("d0")
FK = ElasticFk(RIG)


def stretched(pose):
    """Unstretched lengths that hold ``pose`` in equilibrium under the weight, and the tensions."""
    R = rotation_rpy(pose[3:])
    J = structure_matrix(RIG, pose[:3], R)
    tau = min_std_tensions(J, gravity_wrench(RIG), 2.0, 30.0)[0]
    L = cable_lengths(RIG, pose[:3], R)[0]
    k = stiffness(L, 76e9, 0.001, 1e-4)
    return L - tau / k, k, tau


@pytest.mark.parametrize("offset", [np.zeros(6), np.array([0.02, -0.01, 0.03, 0.1, -0.15, 0.05])])
def test_pose_and_tension_recovered_from_encoder_lengths(offset):
    pose = np.r_[RIG.home, 0, 0, 0] + offset
    lu, k, tau = stretched(pose)
    guess = pose + np.array([2e-3, -2e-3, 1e-3, 0.01, 0.01, -0.01])
    est = FK.estimate(lu, k, gravity_wrench(RIG), guess[:3], guess[3:])
    assert est.ok
    assert np.allclose(est.pose, pose, atol=1e-6)
    assert np.allclose(est.tension, tau, atol=1e-3)
    # the FK fit alone (no elasticity) misses the load-carrying part of the tension
    fk_only = FK.estimate(lu, k, gravity_wrench(RIG), pose[:3], pose[3:], use_fk=True)
    assert np.allclose(fk_only.tension, tau, atol=1e-3)


def test_without_fk_newton_from_a_close_guess():
    pose = np.r_[RIG.home, 0.01, 0.0, 0.0]
    lu, k, tau = stretched(pose)
    est = FK.estimate(lu, k, gravity_wrench(RIG), pose[:3] + 1e-4, pose[3:], use_fk=False)
    assert np.allclose(est.tension, tau, atol=1e-3)


def test_a_newton_that_leaves_the_basin_is_redone_from_the_fk():
    """From a guess 40° off, the four unguarded Newton steps land far from the root (checked here, so the test can
    fail); the estimate notices the move beyond NEWTON_MAX_MOVE, redoes it from the rig's FK and recovers the pose
    that holds the weight (the control stage's encoder state jumped so once, to −54° roll, measured)."""
    pose = np.r_[RIG.home, 0.07, -0.05, 0.035]
    lu, k, tau = stretched(pose)
    far = pose + np.r_[0.0, 0.0, 0.0, np.radians([40.0, -20.0, 40.0])]
    raw, _ = FK.equilibrium(lu, k, gravity_wrench(RIG), far[:3], far[3:])
    assert np.abs(raw - pose).max() > 0.5
    est = FK.estimate(lu, k, gravity_wrench(RIG), far[:3], far[3:], use_fk=False)
    assert est.ok
    assert np.allclose(est.pose, pose, atol=1e-6)
    assert np.allclose(est.tension, tau, atol=1e-3)



def test_the_batched_track_refuses_a_newton_that_leaves_the_basin():
    """ElasticFk.track (the fusion twin's batched solve) from the same 40°-off start beside a close one: the far
    column's move beyond NEWTON_MAX_MOVE is a failed solve (its start kept, τ NaN, ok False); the close one recovers
    the pose."""
    pose = np.r_[RIG.home, 0.07, -0.05, 0.035]
    lu, k, tau = stretched(pose)
    far = pose + np.r_[0.0, 0.0, 0.0, np.radians([40.0, -20.0, 40.0])]
    close = pose + np.r_[1e-3, 0.0, 0.0, 0.0, 0.01, 0.0]
    starts = np.c_[far, close]
    q, t, _, ok = FK.track(np.c_[lu, lu], np.c_[k, k], np.c_[gravity_wrench(RIG), gravity_wrench(RIG)], starts)
    assert ok.tolist() == [False, True]
    assert np.array_equal(q[:, 0], far) and np.isnan(t[:, 0]).all()
    assert np.allclose(q[:, 1], pose, atol=1e-6) and np.allclose(t[:, 1], tau, atol=1e-3)

def test_projector_errors_stay_in_the_null_space():
    pose = np.r_[RIG.home, 0.1, 0.05, 0.0]
    _, k, _ = stretched(pose)
    Pi = FK.projector(pose, k)
    J = structure_matrix(RIG, pose[:3], rotation_rpy(pose[3:]))[0]
    assert np.allclose(J @ (k[:, None] * Pi), 0.0, atol=1e-6 * k.max())
    assert np.linalg.matrix_rank(k[:, None] * Pi, tol=1e-6 * k.max()) == 2


def test_bad_lengths_do_not_crash():
    lu, k, _ = stretched(np.r_[RIG.home, 0, 0, 0])
    est = FK.estimate(np.r_[lu[:7], -1.0], k, gravity_wrench(RIG), RIG.home, np.zeros(3))
    assert not est.ok


def test_a_slack_cable_carries_nothing_with_the_slack_law():
    """A cable whose unstretched length exceeds its span: with ``slack=True`` the equilibrium the other seven hold is
    found (that cable at 0 N, J τ = w); the taut law makes it push and moves every other tension."""
    pose = np.r_[RIG.home, 0.0, 0.0, 0.0]
    R = rotation_rpy(pose[3:])
    J = structure_matrix(RIG, pose[:3], R)
    L = cable_lengths(RIG, pose[:3], R)[0]
    k = stiffness(L, 76e9, 0.001, 1e-4)
    # seven taut cables (tensions near the weight's, >= 0.5 N) and the wrench w they hold, cable 2 slack
    keep = np.arange(8) != 2
    tau = np.zeros(8)
    tau[keep] = lsq_linear(J[0][:, keep], np.asarray(gravity_wrench(RIG)).ravel(), bounds=(0.5, 60.0)).x
    w = J[0] @ tau
    lu = L - tau / k
    lu[2] = L[2] + 2e-3                                  # 2 mm of slack
    q, t_slack = ElasticFk(RIG, slack=True).equilibrium(lu, k, w, pose[:3] + 1e-4, pose[3:])
    assert np.allclose(q, pose, atol=1e-6) and t_slack[2] == 0.0 and np.allclose(t_slack, tau, atol=1e-3)
    _, t_taut = FK.equilibrium(lu, k, w, pose[:3] + 1e-4, pose[3:])
    assert t_taut[2] < -1.0 and np.max(np.abs(np.delete(t_taut - tau, 2))) > 0.5
