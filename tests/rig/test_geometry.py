import numpy as np
import pytest

from pipeline.rig import make_rig, rig_from_dict
from tests.rig.conftest import D0


def test_pulleys_at_frame_corners(d0):
    assert d0.pulleys.shape == (8, 3)
    np.testing.assert_allclose(np.abs(d0.pulleys[:, :2]), 0.225)
    np.testing.assert_allclose(d0.pulleys[:4, 2], 0.45)
    np.testing.assert_allclose(d0.pulleys[4:, 2], 0.0)
    np.testing.assert_array_equal(d0.upper, [True] * 4 + [False] * 4)
    np.testing.assert_allclose(d0.home, [0.0, 0.0, 0.225])


def test_attachment_reading_is_cross_connected(d0):
    b = d0.attachments
    # upper cables -> bottom corners, same quadrant as their pulley
    np.testing.assert_allclose(b[:4], np.c_[np.sign(d0.pulleys[:4, :2]) * 0.05, np.full(4, -0.0125)])
    # lower cables -> top face, c in from the corner along x
    np.testing.assert_allclose(b[4:], np.c_[np.sign(d0.pulleys[4:, 0]) * 0.025, np.sign(d0.pulleys[4:, 1]) * 0.05,
                                            np.full(4, 0.0125)])


def test_cuboid_inertia(d0):
    m, w, h = 0.858, 0.10, 0.025
    np.testing.assert_allclose(np.diag(d0.inertia), [m * (w**2 + h**2) / 12, m * (w**2 + h**2) / 12, m * w**2 / 6])


def test_rig_arrays_are_read_only(d0):
    with pytest.raises(ValueError):
        d0.pulleys[0, 0] = 1.0


def test_rig_from_dict_matches_make_rig():
    cfg = {"name": "d0", "frame": {"size": 0.45},
           "platform": {"width": 0.1, "height": 0.025, "attach_offset": 0.025, "mass": 0.858},
           "cable": {"diameter": 0.001, "youngs_modulus_pa": 76e9}, "tension": {"min": 2.0, "max": 30.0}}
    a, b = rig_from_dict(cfg), make_rig(**D0)
    np.testing.assert_array_equal(a.attachments, b.attachments)
    assert a.youngs_modulus == 76e9 and a.tension_max == 30.0
