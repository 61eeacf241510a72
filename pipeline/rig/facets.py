"""Facet normals of the available-wrench set from the rank-5 column subsets of J, batched over poses.

Hyperplane shifting (Gouttefarde & Krut 2010; Bouchard, Gosselin & Moore 2010): for the structure matrix
J (6 x m, m >= 6, rank 6) every facet of the zonotope Z = {J tau : lo <= tau <= hi} (and of the cone
{J tau : tau >= lo}) is parallel to some 5 columns J_S of rank 5; its normal n_S spans null(J_S^T), and
with the projections p_k = n_S . j_k the zonotope lies between the two shifted hyperplanes

    d-_S = sum_k min(p_k lo_k, p_k hi_k)  <=  n_S . w  <=  d+_S = sum_k max(p_k lo_k, p_k hi_k).

Z is the intersection of these slabs over all rank-5 subsets S (C(m, 5) of them).

The normals are found in the Gale dual instead of by 5 x 5 cofactors of J's columns: with V (m x k,
k = m - 6) a basis of null(J), p = J^T n ranges over the vectors with V^T p = 0, so the p with p_S = 0
is, on the complement S^c = {c_0 < ... < c_k}, the generalized cross product of the rows V[S^c]
((k+1) x k):

    p_{c_i} = (-1)^i det V[S^c \\ {c_i}],      p_S = 0,

and rank J_S = 5 exactly when this p is nonzero (p_k = n_S . j_k are, up to one factor per pose, the
6 x 6 minors det[J_S, j_k] -- Grassmann-Plucker duality). All C(m, k) minors det V[T] are computed once
per pose and shared by the subsets; the normal is then n = J_B^-T p_B for a basis B of 6 columns (see
_basis). For m = 6 (k = 0, every minor is 1) this gives p = e_k and n = row k of J^-1: the facets of the
parallelotope.

Tolerance band (round-off, relative): J has rank 6 when the basis solve is well conditioned (else by the
QR test min |R_ii| > RANK_RTOL max |R_ii|); a subset is degenerate (rank J_S < 5, skipped) when
max |p| <= DEGENERATE (sum_T det V[T]^2)^1/2 -- for an orthonormal V the minors have unit sum of squares
(Cauchy-Binet), so genuine subsets are O(C(m, 6)^-1/2); a projection with |p_k| <= SNAP max |p| counts as
zero (the column lies on the facet's hyperplane).
"""
from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np
import scipy.linalg

RANK_RTOL = 1e-10
"""J is rank-deficient when the smallest |R_ii| of J^T = Q R is below this times the largest."""

DEGENERATE = 1e-10
"""A column subset whose dual cross product has max |p| at or below this is rank-deficient (skipped)."""

COND_MAX = 1e5
"""Frobenius condition number of the 6-column basis J_B above which a pose takes the QR path."""

SNAP = 1e-9
"""Projections |p_k| <= SNAP max |p| of a subset are set to zero (columns on the facet hyperplane)."""


@dataclass(frozen=True)
class Subsets:
    """Index tables for the rank-5 subsets S of m columns (pose-independent)."""

    columns: np.ndarray     # (s, 5) S, ascending
    complement: np.ndarray  # (s, m - 5) S^c, ascending
    minor: np.ndarray       # (s, m - 5) index into rows_k of S^c minus its i-th element
    rows_k: np.ndarray      # (C(m, k), k) the k-subsets T of rows whose minors det V[T] are needed
    sign: np.ndarray        # (m - 5,) (-1)^i


@functools.lru_cache(maxsize=16)
def subsets(m: int) -> Subsets:
    """All 5-column subsets of m >= 6 cables with the dual-minor lookup tables."""
    if m < 6:
        raise ValueError(f"subsets: need m >= 6 cables for a 6-DOF platform, got {m}")
    k = m - 6
    rows_k = list(itertools.combinations(range(m), k))
    where = {t: i for i, t in enumerate(rows_k)}
    cols = list(itertools.combinations(range(m), 5))
    comp = [tuple(c for c in range(m) if c not in s) for s in cols]
    minor = [[where[sc[:i] + sc[i + 1:]] for i in range(len(sc))] for sc in comp]
    out = Subsets(np.array(cols), np.array(comp), np.array(minor),
                  np.array(rows_k, dtype=int).reshape(len(rows_k), k), (-1.0) ** np.arange(m - 5))
    for a in (out.columns, out.complement, out.minor, out.rows_k, out.sign):
        a.setflags(write=False)
    return out


def _det(a: np.ndarray) -> np.ndarray:
    """Determinants of (..., k, k, n) stacks, pose axis last: Laplace expansion along the first row
    (elementwise over the contiguous pose axis, cheaper than one LAPACK call per tiny matrix up to k = 4)."""
    k = a.shape[-2]
    if k == 0:
        return np.ones(a.shape[:-3] + a.shape[-1:])
    if k == 1:
        return a[..., 0, 0, :].copy()
    if k == 2:
        return a[..., 0, 0, :] * a[..., 1, 1, :] - a[..., 0, 1, :] * a[..., 1, 0, :]
    if k > 4:
        return np.linalg.det(np.moveaxis(a, -1, -3))
    out = np.zeros(a.shape[:-3] + a.shape[-1:])
    for j in range(k):
        rest = np.delete(a[..., 1:, :, :], j, axis=-2)
        out += (-1.0) ** j * a[..., 0, j, :] * _det(rest)
    return out


def _basis(J: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(full_rank (n,), V (m, k, n) a basis of null(J), G (6, m, n) with J^T (sum_c G[:, c] p_c) = p for
    every p in the row space of J supported on the columns c with G[:, c] != 0).

    Fast path: one 6 x 6 solve per pose with a basis B of 6 columns (a column-pivoted QR of the block's
    first pose picks it): C = J_B^-1 [J_N | I], V = [-C_N ; I] (rows B ; N), and n = J_B^-T p_B, i.e.
    G[:, B] = J_B^-T, G[:, N] = 0. Poses where cond_F(J_B) > COND_MAX use the complete QR of J^T = Q R
    instead: V = Q[:, 6:], G = R1^-1 Q1^T, and rank 6 iff min |R_ii| > RANK_RTOL max |R_ii|.
    """
    n, _, m = J.shape
    B = np.sort(scipy.linalg.qr(J[0], pivoting=True)[2][:6]) if n else np.arange(6)
    N_ = np.setdiff1d(np.arange(m), B)
    JB = J[:, :, B]
    rhs = np.concatenate([J[:, :, N_], np.broadcast_to(np.eye(6), (n, 6, 6))], axis=2)
    try:
        C = np.linalg.solve(JB, rhs)
        ok = np.ones(n, dtype=bool)
    except np.linalg.LinAlgError:   # an exactly singular J_B in the block: solve the others
        ok = np.linalg.slogdet(JB)[0] != 0
        C = np.zeros_like(rhs)
        C[ok] = np.linalg.solve(JB[ok], rhs[ok])
    inv = C[:, :, m - 6:]
    cond = np.sqrt(np.einsum("nij,nij->n", JB, JB) * np.einsum("nij,nij->n", inv, inv))
    ok &= np.isfinite(cond) & (cond < COND_MAX)
    V = np.zeros((m, m - 6, n))
    V[B] = -C[:, :, :m - 6].transpose(1, 2, 0)
    V[N_] = np.eye(m - 6)[:, :, None]
    G = np.zeros((6, m, n))
    G[:, B] = inv.transpose(2, 1, 0)                                      # G[:, B] = J_B^-T
    full_rank = ok.copy()
    bad = np.nonzero(~ok)[0]
    if len(bad):
        q, r = np.linalg.qr(J[bad].transpose(0, 2, 1), mode="complete")  # J^T = Q R
        diag = np.abs(np.diagonal(r[:, :6, :], axis1=1, axis2=2))
        full_rank[bad] = diag.min(axis=1) > RANK_RTOL * diag.max(axis=1)
        V[:, :, bad] = q[:, :, 6:].transpose(1, 2, 0)
        R1 = r[:, :6, :].copy()
        R1[~full_rank[bad]] = np.eye(6)                                   # masked later; keeps solve defined
        G[:, :, bad] = np.linalg.solve(R1, q[:, :, :6].transpose(0, 2, 1)).transpose(1, 2, 0)
    return full_rank, V, G


@dataclass(frozen=True)
class FacetBlock:
    """Dual projections (and optionally normals) of every subset for one block of n poses, pose axis last."""

    full_rank: np.ndarray        # (n,) bool, rank J == 6
    p: np.ndarray                # (s, m - 5, n) p on S^c (zero on S); snapped; common per-pose scale
    valid: np.ndarray            # (s, n) bool, rank J_S == 5 and rank J == 6
    normal: np.ndarray | None    # (6, s, n) n with J^T n = p (same scale as p), if requested
    norm: np.ndarray | None      # (s, n) |n|


def facet_block(J: np.ndarray, normals: bool = True) -> FacetBlock:
    """Subset projections p = J^T n_S for one block J (n, 6, m); see the module docstring. The minors are
    those of any null-space basis, i.e. the orthonormal basis' times one per-pose factor, removed for the
    DEGENERATE test by Cauchy-Binet (sum_T det V[T]^2 = det V^T V)."""
    n, _, m = J.shape
    sub = subsets(m)
    full_rank, V, G = _basis(J)
    minors = _det(V[sub.rows_k])                                          # (C(m,k), n)
    unit = np.sqrt(np.einsum("tn,tn->n", minors, minors))
    p = minors[sub.minor] * sub.sign[None, :, None]                       # (s, m-5, n)
    mag = np.abs(p)
    amax = mag.max(axis=1)
    p *= mag > SNAP * amax[:, None, :]
    valid = (amax > DEGENERATE * unit) & full_rank
    if not normals:
        return FacetBlock(full_rank, p, valid, None, None)
    normal = G[:, sub.complement[:, 0]] * p[:, 0]
    for i in range(1, m - 5):
        normal += G[:, sub.complement[:, i]] * p[:, i]
    norm = np.sqrt(np.einsum("rsn,rsn->sn", normal, normal))
    return FacetBlock(full_rank, p, valid, normal, norm)


def shifted_offsets(block: FacetBlock, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """d-_S, d+_S (s, n) on the scale of block.normal: sum_k min / max(p_k lo_k, p_k hi_k), computed as
    sum_k p_k mid_k -/+ sum_k |p_k| rad_k (mid, rad the centre and half-range of [lo_k, hi_k]); a cable
    with hi_k = inf contributes p_k lo_k and makes d+ = inf where p_k > 0 (d- = -inf where p_k < 0)."""
    sub = subsets(block.p.shape[1] + 5)
    finite = np.isfinite(hi)
    mid = np.where(finite, 0.5 * (lo + np.where(finite, hi, 0.0)), lo)[sub.complement]
    rad = np.where(finite, 0.5 * (np.where(finite, hi, 0.0) - lo), 0.0)[sub.complement]
    p = block.p
    centre = np.einsum("sin,si->sn", p, mid)
    spread = np.einsum("sin,si->sn", np.abs(p), rad)
    d_minus, d_plus = centre - spread, centre + spread
    if not finite.all():
        open_ = ~finite[sub.complement][..., None]
        d_plus[(open_ & (p > 0)).any(axis=1)] = np.inf
        d_minus[(open_ & (p < 0)).any(axis=1)] = -np.inf
    return d_minus, d_plus


@dataclass(frozen=True)
class Facets:
    """Unit-normal slabs d_minus <= n . w <= d_plus of every rank-5 subset, pose-first (for inspection/tests)."""

    columns: np.ndarray    # (s, 5) the subsets S
    normals: np.ndarray    # (N, s, 6) unit normals n_S (NaN where not valid)
    d_minus: np.ndarray    # (N, s)
    d_plus: np.ndarray     # (N, s)
    valid: np.ndarray      # (N, s) bool
    full_rank: np.ndarray  # (N,) bool


def facets(J: np.ndarray, tension_min: np.ndarray | float, tension_max: np.ndarray | float) -> Facets:
    """Hyperplane-shifting facets of {J tau : tension_min <= tau <= tension_max}; J (N, 6, m) or (6, m)."""
    J = np.asarray(J, dtype=float)
    J = J[None] if J.ndim == 2 else J
    m = J.shape[2]
    lo = np.broadcast_to(np.asarray(tension_min, float), (m,))
    hi = np.broadcast_to(np.asarray(tension_max, float), (m,))
    b = facet_block(J)
    assert b.normal is not None and b.norm is not None   # facet_block(normals=True)
    d_minus, d_plus = shifted_offsets(b, lo, hi)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(b.valid, 1.0 / b.norm, np.nan)
    return Facets(subsets(m).columns, (b.normal * scale).transpose(2, 1, 0), (d_minus * scale).T,
                  (d_plus * scale).T, b.valid.T, b.full_rank)
