"""Cable-cable (3.4) and cable-platform (§3.1.3) interference, and the frame-member test."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import lsq_linear
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pipeline.rig import rotation_rpy
from pipeline.rig.interference import (GRAZE, cable_cable, cable_platform, frame_contact, line_distance, pairs,
                                       platform_clearance, segment_distance, shared_nodes)
from tests.rigs import preset

D0 = preset("d0")
W1 = preset("w1")
points = arrays(np.float64, (4, 3), elements=st.floats(-1.0, 1.0, allow_nan=False))


def lsq_segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> float:
    """min over s, t in [0, 1] of |p1 + s (q1 − p1) − p2 − t (q2 − p2)|: a bounded least-squares problem, solved
    by scipy's BVLS (an exact active-set method), independent of the closed form under test."""
    M = np.column_stack([q1 - p1, p2 - q2])
    res = lsq_linear(M, p2 - p1, bounds=(0.0, 1.0), method="bvls", tol=1e-14)
    return float(np.linalg.norm(M @ res.x - (p2 - p1)))


@settings(max_examples=200, deadline=None)
@given(points)
@example(np.array([[7.9e-184, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]))  # two point segments
def test_segment_distance_matches_bounded_least_squares(x: np.ndarray) -> None:
    p1, q1, p2, q2 = x
    d = segment_distance(p1, q1, p2, q2)
    assert abs(d - lsq_segment_distance(p1, q1, p2, q2)) <= 1e-9
    n1, n2 = np.linalg.norm(q1 - p1), np.linalg.norm(q2 - p2)
    if min(n1, n2) > 1e-6:                           # a line through a (near-)point segment is not defined
        assert line_distance(p1, (q1 - p1) / n1, p2, (q2 - p2) / n2) <= d + 1e-9


def test_segment_distance_special_cases() -> None:
    o, x, y = np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    assert segment_distance(o, x, o + [0, 0, 1], x + [0, 0, 1]) == 1.0            # parallel
    assert segment_distance(o, x, x * 0.5 - y, x * 0.5 + y) == 0.0                 # crossing
    assert np.isclose(segment_distance(o, x, 2 * x + y, 3 * x + y), np.sqrt(2))    # collinear-ish, ends
    assert np.isclose(line_distance(o, x, [0, 0, 2.0], y), 2.0)                    # eq. (3.4)


def _state(rig, p, R):
    start = p[:, None, :] + np.einsum("nij,kj->nki", R, rig.attachments)
    l = rig.pulleys[None] - start
    return start, l / np.linalg.norm(l, axis=-1, keepdims=True)


def _poses(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    p = np.column_stack([rng.uniform(-0.2, 0.2, (n, 2)), rng.uniform(0.02, 0.43, n)])
    return p, rotation_rpy(np.deg2rad(rng.uniform(-40, 40, (n, 3))))


def test_cable_cable_segment_verdict_matches_all_pairs_and_line_is_superset() -> None:
    p, R = _poses(3000, seed=4)
    start, u = _state(D0, p, R)
    seg, line = cable_cable(D0, start, u)
    i, j = pairs(8).T
    d = segment_distance(start[:, i], D0.pulleys[i][None], start[:, j], D0.pulleys[j][None])
    assert np.array_equal(seg, (d <= D0.cable_diameter).any(axis=1))
    assert np.all(line >= seg) and line.sum() > seg.sum() > 0


@pytest.mark.parametrize("rpy_deg", [(0, 0, 0), (30, 0, 0)])
def test_cable_cable_matches_all_pairs_for_level_cases(rpy_deg) -> None:
    """Without yaw, D0's two cables to one frame edge are coplanar at every pose: their lines always meet, so
    the bounding-box skip before the segment distance decides most of them."""
    rng = np.random.default_rng(12)
    p = np.column_stack([rng.uniform(-0.22, 0.22, (4000, 2)), rng.uniform(0.0, 0.45, 4000)])
    R = np.broadcast_to(rotation_rpy(np.deg2rad(rpy_deg))[0], (4000, 3, 3))
    start, u = _state(D0, p, R)
    seg, line = cable_cable(D0, start, u)
    i, j = pairs(8).T
    d = segment_distance(start[:, i], D0.pulleys[i][None], start[:, j], D0.pulleys[j][None])
    assert np.array_equal(seg, (d <= D0.cable_diameter).any(axis=1))
    assert line.all() and seg.sum() > 0


def test_shared_node_of_w1_is_not_interference() -> None:
    assert not shared_nodes(D0).any()
    shared = pairs(8)[shared_nodes(W1)].tolist()
    assert shared == [[4, 5], [6, 7]]           # lower cables of one edge meet at its midpoint
    p, R = W1.home[None], np.eye(3)[None]
    start, u = _state(W1, p, R)
    seg, line = cable_cable(W1, start, u)
    assert not seg[0]


def test_face_test_outward_inward_grazing() -> None:
    # cable 0 leaves the bottom corner (+w/2, +w/2, -h/2): faces +x, +y, -z contain it
    def clearance(direction):
        u = np.zeros((1, 8, 3))
        u[0, :] = [0.0, 0.0, 1.0]
        u[0, 0] = np.asarray(direction, float) / np.linalg.norm(direction)
        return platform_clearance(D0, u)[0, 0]

    assert clearance([1.0, -0.2, 0.5]) > 0.5               # out through +x
    assert clearance([-1.0, -1.0, 1.0]) == 0.0             # into the box
    assert clearance([-1.0, 0.0, 1.0]) <= GRAZE            # along the +y face: grazing counts
    assert clearance([-1.0, 2e-3, 1.0]) > GRAZE


def test_home_pose_is_free_of_platform_contact() -> None:
    start, u = _state(D0, D0.home[None], np.eye(3)[None])
    assert not cable_platform(D0, u)[0]
    assert not cable_cable(D0, start, u)[0][0]


def test_frame_contact() -> None:
    R = np.broadcast_to(np.eye(3), (3, 3, 3))
    p = np.array([D0.home, [0.19, 0.19, 0.225], [0.0, 0.0, 0.01]])
    hit = frame_contact(D0, 0.02, p, np.ascontiguousarray(R))
    assert hit.tolist() == [False, True, False]     # centre | corner in the vertical member | through the floor face
