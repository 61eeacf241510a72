"""The Pinocchio equilibrium against the closed forms (6.5)–(6.8): within 0.5 % over the whole angle range."""
import math

import numpy as np
import pytest

from pipeline.s4.model import build_model, split_masses
from pipeline.s4.pinocchio_statics import relative_gap, sweep
from pipeline.s4.statics import half_statics, pitch_statics, roll_statics

D = 0.1016
ANGLES = np.radians(np.linspace(0, 90, 46))
ROLL = np.radians(np.linspace(0, 180, 46))


@pytest.fixture(scope="module")
def pitch(point):
    return sweep(point, ANGLES, np.zeros_like(ANGLES), D)


@pytest.fixture(scope="module")
def roll(point):
    return sweep(point, np.zeros_like(ROLL), ROLL, D)


def test_driving_torque(pitch, params):
    ref = pitch_statics(params, ANGLES).tau_drive
    for k in (0, 1):
        assert relative_gap(pitch.tau_drive[:, k], ref) < 1e-9


def test_control_torque_to_180(roll, params):
    ref = roll_statics(params, ROLL).tau_control
    for k in (0, 1):
        assert relative_gap(roll.tau_control[:, k], ref) < 1e-9


def test_reactions_within_half_percent(pitch, params):
    s = pitch_statics(params, ANGLES)
    assert relative_gap(pitch.r_drive[:, 0], s.r1) < 5e-3
    assert relative_gap(pitch.r_control[:, 0], s.r3) < 5e-3
    up = half_statics(params, ANGLES, 1)
    assert relative_gap(pitch.r_drive[:, 1], up.r_drive) < 5e-3
    np.testing.assert_allclose(pitch.traction, np.column_stack([s.traction, s.traction]), atol=1e-12)


def test_sea_torque_within_half_percent(pitch, params):
    for k, side in ((0, -1), (1, 1)):
        assert relative_gap(pitch.tau_sea[:, k], half_statics(params, ANGLES, side).tau_sea) < 5e-3


def test_exact_with_geometric_levers(pitch, params):
    """The only gap left is d2 of Table 6.4 (53.93 mm) vs the 53.97 mm the other dimensions imply."""
    g = params.with_geometric_levers()
    assert relative_gap(pitch.r_drive[:, 0], pitch_statics(g, ANGLES).r1) < 1e-9
    assert relative_gap(pitch.tau_sea[:, 0], half_statics(g, ANGLES, -1).tau_sea) < 1e-9


def test_printed_tau_s_is_not_a_joint_torque(pitch, params):
    printed = pitch_statics(params, ANGLES).tau_sea
    assert relative_gap(pitch.tau_sea[:, 0], printed) > 0.5


def test_pitch_plane_is_balanced(pitch, roll):
    assert pitch.unbalanced.max() < 1e-12
    assert roll.unbalanced.max() > 0.1    # the roll moment the paper leaves out


def test_distributed_mass_changes_sea_not_wheels(params, pitch, roll):
    m = build_model(params, split_masses(params.mass, 0.03, 0.15, 0.08, 0.05, 0.04))
    dp = sweep(m, ANGLES, np.zeros_like(ANGLES), D)
    dr = sweep(m, np.zeros_like(ROLL), ROLL, D)
    np.testing.assert_allclose(dp.tau_drive, pitch.tau_drive, atol=1e-12)
    np.testing.assert_allclose(dr.tau_control, roll.tau_control, atol=1e-12)
    assert np.max(np.abs(dp.tau_sea - pitch.tau_sea)) > 0.1


def test_sweep_shapes(point):
    with pytest.raises(ValueError, match="same shape"):
        sweep(point, ANGLES, ANGLES[:3], D)


def test_relative_gap():
    assert relative_gap(np.array([1.0, 2.1]), np.array([1.0, 2.0])) == pytest.approx(0.05)
    assert relative_gap(np.zeros(2), np.zeros(2)) == 0.0
    assert math.isclose(relative_gap(np.array([0.1]), np.zeros(1)), 0.1)
