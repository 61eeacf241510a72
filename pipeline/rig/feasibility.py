"""Static and wrench feasibility, eqs. (3.1)-(3.3), solved exactly in the 2-D null space of J.

With 8 cables and 6 DOF every tension solving f = J tau is tau = tau0 + V h, h in R^2, where tau0 is any
particular solution and the columns of V any basis of null(J) (eq. (3.2) uses tau0 = J^+ f and the SVD
basis of eq. (3.1); the solution *set* does not depend on that choice). A pose is feasible when the polygon

    P = {h : lo <= tau0 + V h <= hi}

is nonempty. V has full column rank, so P contains no line and, if nonempty, has a vertex: the intersection
of two constraint lines that satisfies every constraint. The test below enumerates those pairwise
intersections for all poses at once (28 pairs for tau >= lo alone, 112 with upper limits), which is exact
up to a round-off tolerance and needs no LP solver.

For speed the particular solution and basis come from one batched LU inversion with J partitioned as
[J_6 | J_2] (six cables | two "free" cables, PARTITIONS): tau0 = [J_6^-1 f; 0], V = [-J_6^-1 J_2; I_2],
i.e. h = the two free tensions. Poses where J_6 is ill-conditioned try the next partition, then fall
back to the SVD of eq. (3.1) (pipeline.rig.statics), which also decides the rank: a rank-deficient J
(rank < 6) is infeasible.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.rig.statics import null_space, pseudo_inverse_tensions

COND_MAX = 1e8
"""Frobenius condition estimate of J_6 above which the SVD path is used instead of the LU partition."""

RTOL = 1e-9
"""Relative round-off tolerance of the constraint checks (scaled by the tension magnitudes of the pose)."""


@dataclass(frozen=True)
class TensionSpace:
    """All solutions of f = J tau, eq. (3.2): tau = tau0 + V h for the poses where ``full_rank``."""

    tau0: np.ndarray       # (N,8) particular solution
    V: np.ndarray          # (N,8,2) basis of null(J)
    full_rank: np.ndarray  # (N,) bool, rank J == 6


PARTITIONS = ((0, 3), (1, 2))
"""Cables whose tensions serve as h in the LU partition, tried in order. (Two upper cables: with the
lower cables 6, 7 free instead, J_6 is singular at every pose without roll.)"""


def _partition(J: np.ndarray, f: np.ndarray, free: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """tau0, V, ok for h = tau[free]: tau0[keep] = J_6^-1 f, V[keep] = -J_6^-1 J_free, V[free] = I."""
    n = J.shape[0]
    keep = [k for k in range(8) if k not in free]
    J6 = np.ascontiguousarray(J[:, :, keep])
    inv = np.zeros((n, 6, 6))
    ok = np.ones(n, dtype=bool)
    try:
        inv[:] = np.linalg.inv(J6)
    except np.linalg.LinAlgError:  # an exactly singular J_6 in the batch: invert the others
        ok = np.linalg.slogdet(J6)[0] != 0
        inv[ok] = np.linalg.inv(J6[ok])
    cond = np.sqrt(np.einsum("nij,nij->n", J6, J6) * np.einsum("nij,nij->n", inv, inv))
    ok &= np.isfinite(cond) & (cond < COND_MAX)
    tau0 = np.zeros((n, 8))
    V = np.zeros((n, 8, 2))
    tau0[:, keep] = (inv @ f[:, :, None])[..., 0]
    V[:, keep, :] = -(inv @ J[:, :, list(free)])
    V[:, list(free), :] = np.eye(2)
    return tau0, V, ok


def tension_space(J: np.ndarray, wrench: np.ndarray) -> TensionSpace:
    """Particular solution and null-space basis of f = J tau for every pose; J (N,6,8), wrench (6,) or (N,6)."""
    J = np.asarray(J, dtype=float)
    n = J.shape[0]
    f = np.broadcast_to(np.asarray(wrench, dtype=float), (n, 6))
    tau0, V, good = _partition(J, f, PARTITIONS[0])
    for free in PARTITIONS[1:]:
        if good.all():
            break
        todo = ~good
        t, v, ok = _partition(J[todo], f[todo], free)
        idx = np.nonzero(todo)[0][ok]
        tau0[idx], V[idx], good[idx] = t[ok], v[ok], True
    full_rank = good.copy()
    bad = ~good
    if bad.any():
        Vb, rank = null_space(J[bad])
        tau0[bad] = pseudo_inverse_tensions(J[bad], f[bad])
        V[bad] = Vb
        full_rank[bad] = rank == 6
    return TensionSpace(tau0=tau0, V=V, full_rank=full_rank)


def polygon_nonempty(A: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Whether {h in R^2 : lo <= A h <= hi} is nonempty, per pose; A (N,m,2), lo, hi (N,m) (hi may be inf).

    Exact, by eliminating h1 (Fourier-Motzkin). With s_k = sign(a_k1), row k bounds h1 from below by
    its s_k-side limit and from above by the other one. A lower bound from row k and an upper bound
    from row l can both hold iff c_kl h0 <= d_kl, with c_kl = -s_k s_l det[a_k; a_l] and
    d_kl = -(|a_l1| b_k + |a_k1| B_l) (b_k the lower-side, B_l the negated upper-side right-hand side):
    h0 lies on one side of the intersection d_kl / c_kl of the two constraint lines. Rows with
    a_k1 = 0 bound h0 directly. The set is nonempty iff the resulting h0 interval is, up to a
    round-off tolerance RTOL relative to the magnitudes involved.
    """
    out = np.zeros(A.shape[0], dtype=bool)
    for s in range(0, A.shape[0], _CHUNK):
        block = slice(s, s + _CHUNK)   # pose axis last: every operation below runs over contiguous poses
        out[block] = _nonempty(np.ascontiguousarray(A[block].transpose(2, 1, 0)),
                               np.ascontiguousarray(lo[block].T), np.ascontiguousarray(hi[block].T))
    return out


_CHUNK = 2048
"""Poses per vectorised block: keeps the (m, m, block) temporaries cache-sized."""


def _nonempty(A: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """polygon_nonempty on one block in pose-last layout: A (2,m,n), lo, hi (m,n)."""
    a0, a1 = A
    m, n = lo.shape
    sign = np.sign(a1)
    up = sign > 0
    b = np.where(up, lo, -hi)          # s_k a_k . h >= b_k      (the bound below h1)
    B = np.where(up, -hi, lo)          # -s_k a_k . h >= B_k     (the bound above h1)
    mag = np.abs(a1)
    c = a0[:, None] * a1[None, :]
    c -= a1[:, None] * a0[None, :]
    c *= -(sign[:, None] * sign[None, :])
    with np.errstate(divide="ignore", invalid="ignore"):  # rows with a_k1 = 0 give 0 * inf; c = 0 masks them
        d = mag[None, :] * b[:, None]
        d += mag[:, None] * B[None, :]
        x = np.negative(d, out=d)
        x /= c
    h0_lo = np.where(c < 0, x, -np.inf).reshape(m * m, n).max(axis=0)
    h0_hi = np.where(c > 0, x, np.inf).reshape(m * m, n).min(axis=0)
    ok = np.ones(n, dtype=bool)
    parallel = (c == 0) & (sign[:, None] != 0) & (sign[None, :] != 0) & ~np.eye(m, dtype=bool)[:, :, None]
    if parallel.any():
        with np.errstate(invalid="ignore"):
            dd = -(mag[None, :] * b[:, None] + mag[:, None] * B[None, :])
            tol = RTOL * (mag[None, :] * np.abs(b[:, None]) + mag[:, None] * np.abs(B[None, :]))
        ok &= ~np.any(parallel & (dd < -np.nan_to_num(tol, posinf=0.0)), axis=(0, 1))
    flat = sign == 0
    if flat.any():
        with np.errstate(divide="ignore", invalid="ignore"):
            lo_a, hi_a = lo / a0, hi / a0
        h0_lo = np.maximum(h0_lo, np.where(flat & (a0 > 0), lo_a, np.where(flat & (a0 < 0), hi_a, -np.inf)).max(0))
        h0_hi = np.minimum(h0_hi, np.where(flat & (a0 > 0), hi_a, np.where(flat & (a0 < 0), lo_a, np.inf)).min(0))
        zero = flat & (a0 == 0)
        ok &= ~np.any(zero & ((lo > RTOL * (1.0 + np.abs(lo))) | (hi < -RTOL * (1.0 + np.abs(hi)))), axis=0)
    finite = np.isfinite(h0_lo) & np.isfinite(h0_hi)
    slack = np.where(finite, RTOL * (1.0 + np.abs(h0_lo) + np.abs(h0_hi)), 0.0)
    return ok & (h0_lo <= h0_hi + slack)


def feasible_in(space: TensionSpace, lo: float = 0.0, hi: float = np.inf) -> np.ndarray:
    """Whether some tau = tau0 + V h satisfies lo <= tau <= hi, eq. (3.3) (hi = inf: the paper's tau >= 0 test)."""
    return polygon_nonempty(space.V, lo - space.tau0, hi - space.tau0) & space.full_rank


def static_feasible(J: np.ndarray, wrench: np.ndarray, lo: float = 0.0, hi: float = np.inf) -> np.ndarray:
    """(N,) bool: exists h with lo <= J^+ f + V h <= hi, eqs. (3.1)-(3.3); rank-deficient J is infeasible."""
    return feasible_in(tension_space(J, wrench), lo, hi)
