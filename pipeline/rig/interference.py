"""Cable-cable (eq. (3.4), §3.1.2) and cable-platform (§3.1.3) interference, exact and vectorised.

Cable i is the segment from its attachment A_i = p + R b_i to its pulley a_i (eq. (1.1)).

Cable-cable: two cables interfere when the distance between the *segments* is <= the cable diameter
(two capsules of radius d/2 touch). The paper's eq. (3.4) measures the distance between the infinite
lines through a_i along u_i; since a segment lies on its line, line distance <= segment distance, so the
line test is only ever more pessimistic: it serves here as an exact prefilter, and both verdicts are
reported. Pairs whose attachment points coincide (within d) share a node by design -- e.g. W1, where
w = 2c puts two lower attachments on the same edge midpoint. Two straight segments from a common point
meet nowhere else unless collinear, so such pairs are not tested (counting the node would make W1 0 %).

Cable-platform: the cable leaves the convex platform box from a point on its surface. It stays outside
the box iff its body-frame direction u_b has a positive component along the outward normal of at least
one face containing the attachment (a corner: three faces, an edge point: two); by convexity nothing
further along the cable can re-enter. We count grazing as contact: the clearance
sqrt(sum_f max(0, n_f.u_b)^2) must exceed GRAZE = GAP_M / TRIM_M. This equals, for a centreline starting
TRIM_M after the attachment, its distance to the box divided by TRIM_M -- exactly what the FCL reference
(pipeline.rig.collision) measures, so both agree away from the 1 mrad boundary.
"""
from __future__ import annotations

import itertools

import numpy as np

from pipeline.rig.geometry import Rig


def pairs(m: int) -> np.ndarray:
    """The m(m-1)/2 cable pairs (i, j), i < j; (P,2)."""
    return np.array(list(itertools.combinations(range(m), 2)), dtype=np.intp).reshape(-1, 2)

TRIM_M = 1e-3
"""Length of cable next to the attachment (and the pulley) that FCL ignores: it touches by construction."""

GAP_M = 1e-6
"""A trimmed cable centreline closer than this to a solid is in contact."""

TOUCH_M = 1e-9
"""Round-off allowance of the box tests: solids within this distance touch (grid poses can put a platform
face exactly on a frame face)."""

BOX_SLACK_M = 1e-12
"""Bounding boxes of two cables farther apart than d + this are not tested further (the slack keeps the
skip exact beyond the segment distance's round-off)."""

GRAZE = GAP_M / TRIM_M
"""Clearance (rad, small-angle) at or below which a cable leaving the platform counts as touching it."""


def shared_nodes(rig: Rig) -> np.ndarray:
    """(P,) bool over :func:`pairs`: pairs whose body-frame attachments lie within one cable diameter (a shared
    node)."""
    b, ij = rig.attachments, pairs(rig.m)
    return np.linalg.norm(b[ij[:, 0]] - b[ij[:, 1]], axis=1) <= rig.cable_diameter


def cable_pairs(rig: Rig) -> np.ndarray:
    """The pairs that can interfere: all but those sharing a node; (P',2)."""
    return pairs(rig.m)[~shared_nodes(rig)]


def segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Minimum distance between segments [p1, q1] and [p2, q2]; arrays (..., 3) -> (...).

    Closest points s, t in [0, 1] of p1 + s d1 and p2 + t d2 (Ericson, Real-Time Collision Detection
    §5.1.9): the unconstrained line solution clamped to the unit square, one edge at a time.
    """
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.einsum("...i,...i->...", d1, d1)
    e = np.einsum("...i,...i->...", d2, d2)
    f = np.einsum("...i,...i->...", d2, r)
    c = np.einsum("...i,...i->...", d1, r)
    b = np.einsum("...i,...i->...", d1, d2)
    denom = a * e - b * b
    tiny = np.finfo(float).tiny
    a_, e_ = np.maximum(a, tiny), np.maximum(e, tiny)      # a = 0 or e = 0: a segment is a point
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > 1e-15 * a * e, np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        t = (b * s + f) / e_
        s = np.where(t < 0.0, np.clip(-c / a_, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / a_, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    point2, point1 = e <= tiny, a <= tiny
    s = np.where(point2, np.clip(-c / a_, 0.0, 1.0), np.where(point1, 0.0, s))
    t = np.where(point2, 0.0, np.where(point1, np.clip(f / e_, 0.0, 1.0), t))
    gap = r + d1 * s[..., None] - d2 * t[..., None]
    return np.sqrt(np.einsum("...i,...i->...", gap, gap))


def line_distance(a_i: np.ndarray, u_i: np.ndarray, a_j: np.ndarray, u_j: np.ndarray) -> np.ndarray:
    """Distance between the infinite lines a + lambda u, eq. (3.4): |(a_i - a_j).(u_i x u_j)| / |u_i x u_j|.

    Parallel lines (|u_i x u_j| ~ 0, where (3.4) is 0/0) get their perpendicular distance |(a_i - a_j) x u_i|.
    """
    da = a_i - a_j
    n = np.cross(u_i, u_j)
    nn = np.linalg.norm(n, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        skew = np.abs(np.einsum("...i,...i->...", da, n)) / nn
    return np.where(nn > 1e-12, skew, np.linalg.norm(np.cross(da, u_i), axis=-1))


def cable_cable(rig: Rig, start: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(segment verdict, line verdict (3.4)) per pose: some non-shared pair within the cable diameter.

    start (N,m,3) attachment points A_i (world), u (N,m,3) unit directions towards the pulleys.
    Eq. (3.4) for all pairs at once from the Pluecker moments w_i = a_i x u_i: the triple product
    (a_i - a_j).(u_i x u_j) = w_i.u_j + w_j.u_i and |u_i x u_j|^2 = 1 - (u_i.u_j)^2, so the line test
    d_ij <= d reads (w_i.u_j + w_j.u_i)^2 <= d^2 (1 - (u_i.u_j)^2). Pairs passing it (the line distance
    is a lower bound of the segment distance) and whose bounding boxes come within d (another lower bound:
    coplanar cables, e.g. two to one frame edge, always pass the line test) get the exact segment distance.
    """
    d = rig.cable_diameter
    pulleys = rig.pulleys
    ij = cable_pairs(rig)
    N = u.shape[0]
    ux, uy, uz = np.ascontiguousarray(u.transpose(2, 1, 0))        # (m, N) each: poses contiguous
    ax, ay, az = (pulleys[:, k, None] for k in range(3))
    wx, wy, wz = ay * uz - az * uy, az * ux - ax * uz, ax * uy - ay * ux
    ends = np.ascontiguousarray(start.transpose(2, 1, 0)), pulleys.T[:, :, None]
    box_lo, box_hi = np.minimum(*ends), np.maximum(*ends)          # (3, m, N) bounding box of each cable
    reach = d + BOX_SLACK_M
    line_hit = np.empty((len(ij), N), dtype=bool)
    seg_hit = np.zeros(N, dtype=bool)
    triple, cos, term = np.empty(N), np.empty(N), np.empty(N)
    for k, (i, j) in enumerate(ij):                                 # row views, no gathered copies
        np.multiply(wx[i], ux[j], out=triple)
        for a, b in ((wy[i], uy[j]), (wz[i], uz[j]), (wx[j], ux[i]), (wy[j], uy[i]), (wz[j], uz[i])):
            triple += np.multiply(a, b, out=term)
        np.multiply(ux[i], ux[j], out=cos)
        cos += np.multiply(uy[i], uy[j], out=term)
        cos += np.multiply(uz[i], uz[j], out=term)
        sin2 = np.subtract(1.0, np.multiply(cos, cos, out=cos), out=cos)
        hit = np.less_equal(np.multiply(triple, triple, out=triple), d * d * sin2, out=line_hit[k])
        parallel = np.nonzero(sin2 <= 1e-12)[0]
        if len(parallel):
            hit[parallel] = line_distance(pulleys[i], u[parallel, i], pulleys[j], u[parallel, j]) <= d
        n = np.nonzero(hit)[0]
        # exact broad phase: cables whose bounding boxes are more than d apart along an axis are too
        every = 2 * len(n) > N                                      # most poses pass: test all, no gather
        at = slice(None) if every else n
        apart = np.zeros(N if every else len(n), dtype=bool)
        for a in range(3):
            apart |= box_lo[a, i, at] - box_hi[a, j, at] > reach
            apart |= box_lo[a, j, at] - box_hi[a, i, at] > reach
        n = np.nonzero(hit & ~apart)[0] if every else n[~apart]
        seg_hit[n[segment_distance(start[n, i], pulleys[i], start[n, j], pulleys[j]) <= d]] = True
    return seg_hit, np.asarray(line_hit.any(axis=0))


def face_signs(rig: Rig) -> np.ndarray:
    """(m,3) outward normal sign of the platform-box faces containing each attachment (0: face not active)."""
    half = rig.platform_box
    assert half is not None, "face_signs needs the platform box"
    b = rig.attachments
    on = np.isclose(np.abs(b), half, rtol=0.0, atol=1e-9 * np.ptp(rig.bounds, axis=1).max())
    if not np.all(on.any(axis=1)):
        raise ValueError("cable_platform: every attachment must lie on the platform surface")
    return np.where(on, np.sign(b), 0.0)


def platform_points(rig: Rig) -> np.ndarray:
    """Body-frame points whose convex hull holds the platform: the 8 box corners, or the attachments."""
    if rig.platform_box is None:
        return rig.attachments
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    return signs * rig.platform_box


def platform_clearance(rig: Rig, u_body: np.ndarray) -> np.ndarray:
    """(N,m) sqrt(sum_f max(0, n_f.u_b)^2) over the faces containing each attachment, §3.1.3.

    u_body (N,m,3): cable directions (attachment -> pulley) in the body frame.
    """
    s = face_signs(rig)
    return np.sqrt(np.sum(np.maximum(s[None] * u_body, 0.0) ** 2, axis=-1))


def cable_platform(rig: Rig, u_body: np.ndarray) -> np.ndarray:
    """(N,) bool: some cable enters or grazes the platform at its attachment (clearance <= GRAZE)."""
    return np.any(platform_clearance(rig, u_body) <= GRAZE, axis=-1)


def member_boxes(bounds: np.ndarray, section: float) -> tuple[np.ndarray, np.ndarray]:
    """The 12 edge members of the frame box ``bounds`` (3,2) as axis-aligned boxes (lower (12,3), upper (12,3)).

    Square tubes of side ``section`` just outside the box: their inner faces are the box's faces, so anchors
    at the corners (the paper's pulleys) sit on them.
    """
    bounds = np.asarray(bounds, dtype=float)
    mid, half_box, s = bounds.mean(axis=1), np.ptp(bounds, axis=1) / 2.0, section
    lo, hi = [], []
    for axis in range(3):
        others = [k for k in range(3) if k != axis]
        for su in (-1, 1):
            for sv in (-1, 1):
                centre = mid.copy()
                for k, sign in zip(others, (su, sv), strict=True):
                    centre[k] += sign * (half_box[k] + s / 2)
                half = np.full(3, s / 2)
                half[axis] = half_box[axis] + s
                lo.append(centre - half)
                hi.append(centre + half)
    return np.array(lo), np.array(hi)


def segment_box_contact(p0: np.ndarray, p1: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Whether segments [p0, p1] (...,3) meet any of the boxes [lo_b, hi_b] (B,3) (slab test); (...)."""
    d = (p1 - p0)[..., None, :]
    q = p0[..., None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - q) / d, (hi - q) / d
    flat = d == 0
    inside = (q >= lo) & (q <= hi)
    t_in = np.where(flat, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2)).max(axis=-1)
    t_out = np.where(flat, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2)).min(axis=-1)
    return np.any((t_in <= t_out) & (t_out >= 0.0) & (t_in <= 1.0), axis=-1)


def box_box_slack(p: np.ndarray, R: np.ndarray, half: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Separating-axis slack of oriented boxes (centre p (N,3), axes R (N,3,3) or (1,3,3), half extents (3,)) against
    axis-aligned boxes [lo_b, hi_b] (B,3): min over boxes of the largest gap along the 15 face and
    edge-cross axes; > 0 separated, <= 0 overlapping or touching; (N,)."""
    centre, ext = (lo + hi) / 2.0, (hi - lo) / 2.0
    Rt = np.swapaxes(R, 1, 2)                                            # rows: the box axes
    eye = np.broadcast_to(np.eye(3), R.shape)
    cross = np.cross(eye[:, :, None, :], Rt[:, None, :, :]).reshape(-1, 9, 3)
    norm = np.linalg.norm(cross, axis=-1, keepdims=True)
    cross = np.where(norm > 1e-9, cross / np.maximum(norm, 1e-300), 0.0)  # parallel edges: no axis
    axes = np.concatenate([eye, Rt, cross], axis=1)                      # (N,15,3) unit or zero
    gap = centre[None, :, :] - p[:, None, :]                             # (N,B,3)
    dist = np.abs(np.einsum("nab,nkb->nka", axes, gap))                  # (N,B,15)
    r_obb = np.abs(axes @ R) @ half                                      # (N,15)
    r_aabb = np.abs(axes) @ ext.T                                        # (N,15,B)
    slack = dist - r_obb[:, None, :] - np.swapaxes(r_aabb, 1, 2)
    return slack.max(axis=-1).min(axis=-1)


def box_box_contact(p: np.ndarray, R: np.ndarray, half: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Whether oriented boxes touch any of the axis-aligned boxes (:func:`box_box_slack` <= TOUCH_M); (N,)."""
    return box_box_slack(p, R, half, lo, hi) <= TOUCH_M


def frame_contact(rig: Rig, section: float, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """(N,) bool: the platform box (where the rig has one), or a cable centreline without its first and last
    TRIM_M, meets a frame member (closed boxes: touching, to within TOUCH_M of round-off, counts);
    p (N,3), R (N,3,3) or one (1,3,3) shared by all poses."""
    lo, hi = member_boxes(rig.bounds, section)
    start = p[:, None, :] + np.einsum("nij,kj->nki", R, rig.attachments)
    ell = rig.pulleys[None] - start
    u = ell / np.linalg.norm(ell, axis=-1, keepdims=True)
    p0, p1 = start + TRIM_M * u, rig.pulleys[None] - TRIM_M * u
    # a thread with both ends inside the box shrunk by GAP_M stays there (convexity): only test the others
    test = ~(in_box(p0, rig.bounds, GAP_M) & in_box(p1, rig.bounds, GAP_M))
    threads = np.zeros(p0.shape[:2], dtype=bool)
    threads[test] = segment_box_contact(p0[test], p1[test], lo - TOUCH_M, hi + TOUCH_M)
    hit = np.asarray(threads.any(axis=-1))
    if rig.platform_box is not None:
        hit |= box_box_contact(p, R, rig.platform_box, lo, hi)
    return hit


def in_box(x: np.ndarray, bounds: np.ndarray, margin: float) -> np.ndarray:
    """Points (...,3) strictly inside the box ``bounds`` (3,2) shrunk by ``margin``."""
    return np.all((x > bounds[:, 0] + margin) & (x < bounds[:, 1] - margin), axis=-1)
