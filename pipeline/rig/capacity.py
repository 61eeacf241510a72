"""Static feasibility, wrench feasibility with capacity margin, and wrench closure for any m >= 6 cables.

Pure numpy over batches of structure matrices J (N, 6, m) (column i = [u_i; b_i x u_i], eq. (1.3)),
exact (no LP), built on the hyperplane-shifting facets of pipeline.rig.facets:

* capacity margin, in tension space (N): the required set is the box W = {w0 + diag(h) e : |e|_inf <= 1};
  the margin is the largest delta such that every w in W is J tau for some tau with
  lo + delta <= tau <= hi - delta, i.e. the largest tension change every cable can absorb in either
  direction, at every required wrench, without leaving its limits (delta < 0: by how much the limits
  would have to widen). Its computation: shrinking every limit by delta moves each facet's shifted
  offsets by delta |p_S|_1 (p_S = J^T n_S, pipeline.rig.facets) and leaves the normals alone (they depend
  on J only), and W lies in a zonotope iff its support n_S . w0 + sum_r |n_S,r| h_r clears every slab, so

      delta = min_S min( d+_S - n_S . w0 - sum|n_S| h,   n_S . w0 - d-_S - sum|n_S| h ) / |J^T n_S|_1.

  Each term is a ratio of two quantities that scale alike with n_S, so the normalisation of n_S drops
  out and delta does not depend on the length unit (moment rows in N m or N mm give the same N) -- unlike
  the wrench-space distance of Guay et al. 2014 (the same numerator over |n_S|_2), which adds N and N m
  as numbers. It equals the LP  max delta s.t. J tau = w, lo + delta <= tau <= hi - delta  (checked in
  tests/rig/test_capacity.py against HiGHS and, through pycapacity's half-spaces, against pycapacity).
  With hi = inf (the cone) it is the largest uniform tension above lo; +inf for a wrench-closed J. The shrink
  argument needs delta <= min_k (hi_k - lo_k) / 2; each facet's ratio is at most a |p|-weighted mean of the
  half-ranges, so this holds whenever the cables share their limits, and for m = 6 (each facet is one cable's
  own range); every shipped rig is one or the other.
* static feasibility: tau >= lo with J tau = w exists iff w lies in the cone {J tau : tau >= lo}, the
  same slabs with hi = inf (only subsets whose other columns all lie on one side bound it: the cone's
  facets, Minkowski-Weyl/Farkas); a closed form, not an LP.
* wrench closure: rank J = 6 and J tau = 0 for some tau > 0, i.e. the columns positively span R^6, i.e.
  no rank-5 subset has all other columns on one side of its hyperplane (the cone has no facet).

m = 6 (J square) needs no special case: the facets are the rows r_k of J^-1, p_S = e_k, and the margin
tests tau = J^-1 w0 against the limits, delta = min_k min(hi_k - tau_k, tau_k - lo_k) - sum_r |r_k,r| h_r.

Tolerance band: a pose is feasible when every facet's slack is >= -RTOL times that facet's magnitudes
(|n_S . w0| + sum_k |p_k| max(|lo_k|, |hi_k| finite) + sum_r |n_S,r| h_r, again unit-free); poses with
rank J < 6 (decided as in pipeline.rig.facets._basis) are infeasible and not wrench-closed, and their
margin is NaN (the zonotope is flat: no interior). Near-degenerate subsets and columns on a facet
hyperplane follow the band of pipeline.rig.facets.

References: M. Gouttefarde, S. Krut, "Characterization of parallel manipulator available wrench set
facets", Advances in Robot Kinematics, 2010. S. Bouchard, C. Gosselin, B. Moore, "On the ability of a
cable-driven robot to generate a prescribed set of wrenches", J. Mechanisms Robotics 2(1), 2010 (the
hyperplane shifting and the box's support function used above). Guay, Cardou, Ruiz-Sandoval & Gosselin,
"Measuring how well a structure supports varying external wrenches", 2014 (the wrench-space capacity
margin this tension-space margin replaces).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.rig.facets import FacetBlock, facet_block, shifted_offsets, subsets

RTOL = 1e-9
"""Relative tolerance of the facet slack sign test (scaled as in the module docstring)."""

CHUNK_ENTRIES = 1 << 17
"""Subset-projection entries (subsets x (m - 5) x poses) per block: bounds the temporaries (~1 MB each;
measured fastest: ~780 poses for m = 8, ~100 for m = 10)."""


@dataclass(frozen=True)
class Capacity:
    """Per-pose capacity margin (N, tension space; NaN where rank J < 6), the feasibility verdict and, when
    asked for, wrench closure (from the same facet blocks)."""

    margin: np.ndarray                  # (N,) N
    feasible: np.ndarray                # (N,) bool
    closure: np.ndarray | None = None   # (N,) bool, :func:`wrench_closure`, if requested


def _stack(J: np.ndarray) -> np.ndarray:
    J = np.asarray(J, dtype=float)
    J = J[None] if J.ndim == 2 else J
    if J.ndim != 3 or J.shape[1] != 6 or J.shape[2] < 6:
        raise ValueError(f"J must have shape (N, 6, m) with m >= 6 cables, got {J.shape}")
    return J


def _blocks(n: int, m: int, chunk: int | None) -> list[slice]:
    size = chunk or max(64, CHUNK_ENTRIES // (len(subsets(m).columns) * (m - 5)))
    return [slice(s, min(s + size, n)) for s in range(0, n, size)]


def _limits(tension_min, tension_max, m: int) -> tuple[np.ndarray, np.ndarray]:
    lo = np.broadcast_to(np.asarray(tension_min, dtype=float), (m,))
    hi = np.broadcast_to(np.asarray(tension_max, dtype=float), (m,))
    if not np.all(np.isfinite(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
        raise ValueError(f"tension limits must be finite minima <= maxima (max may be inf), got {lo}, {hi}")
    return lo, hi


def capacity_margin(J: np.ndarray, center: np.ndarray, tension_min: np.ndarray | float,
                    tension_max: np.ndarray | float, half_widths: np.ndarray | None = None,
                    chunk: int | None = None, closure: bool = False) -> Capacity:
    """Signed capacity margin of the box {center +- half_widths} against {J tau : lo <= tau <= hi}.

    J (N, 6, m) or (6, m); center (6,) or (N, 6) -- the wrench the cables must supply (e.g. gravity with
    the CoM offset, computed by the caller); limits scalars or (m,) (hi may be inf); half_widths (6,) >= 0,
    default zeros. Returns the margin delta (N,) in N (module docstring) and feasible = delta >= 0 up to the
    round-off band; with ``closure`` also :func:`wrench_closure` of J, read off the same facet blocks (no second
    enumeration)."""
    J = _stack(J)
    N, _, m = J.shape
    lo, hi = _limits(tension_min, tension_max, m)
    h = np.zeros(6) if half_widths is None else np.asarray(half_widths, dtype=float)
    if h.shape != (6,) or np.any(h < 0) or not np.all(np.isfinite(h)):
        raise ValueError(f"half_widths must be 6 finite values >= 0, got {h}")
    w0 = np.broadcast_to(np.asarray(center, dtype=float), (N, 6))
    bound = np.maximum(np.abs(lo), np.where(np.isfinite(hi), np.abs(hi), 0.0))
    margin = np.empty(N)
    feasible = np.empty(N, dtype=bool)
    closed = np.empty(N, dtype=bool) if closure else None
    sub = subsets(m)
    for s in _blocks(N, m, chunk):
        b = facet_block(J[s])
        assert b.normal is not None   # facet_block(normals=True)
        if closed is not None:
            closed[s] = _closed(b)
        d_minus, d_plus = shifted_offsets(b, lo, hi)
        w = np.ascontiguousarray(w0[s].T)                                   # (6, n)
        c = np.einsum("rsn,rn->sn", b.normal, w)
        l1 = np.abs(b.p).sum(axis=1)                                        # |J^T n_S|_1 (s, n)
        size = np.abs(c) + np.einsum("sin,si->sn", np.abs(b.p), bound[sub.complement])
        with np.errstate(invalid="ignore", divide="ignore"):
            slack = np.minimum(d_plus - c, c - d_minus)
            if h.any():
                spread = np.einsum("rsn,r->sn", np.abs(b.normal), h)
                slack -= spread
                size += spread
            ok = np.where(b.valid, slack >= -RTOL * size, True).all(axis=0)
            slack = np.where(b.valid, slack / l1, np.inf)
        margin[s] = np.where(b.full_rank, slack.min(axis=0), np.nan)
        feasible[s] = ok & b.full_rank
    return Capacity(margin, feasible, closed)


def static_feasible(J: np.ndarray, wrench: np.ndarray, tension_min: np.ndarray | float = 0.0,
                    chunk: int | None = None) -> np.ndarray:
    """(N,) bool: some tau >= tension_min with J tau = wrench exists (the cone test, hi = inf)."""
    return capacity_margin(J, wrench, tension_min, np.inf, chunk=chunk).feasible


def wrench_closure(J: np.ndarray, chunk: int | None = None) -> np.ndarray:
    """(N,) bool: rank J = 6 and J tau = 0 for some tau > 0 (the columns positively span R^6)."""
    J = _stack(J)
    N, _, m = J.shape
    out = np.empty(N, dtype=bool)
    for s in _blocks(N, m, chunk):
        out[s] = _closed(facet_block(J[s], normals=False))
    return out


def _closed(b: FacetBlock) -> np.ndarray:
    """Wrench closure of one facet block: full rank and no valid subset with all other columns on one side."""
    two_sided = (b.p > 0).any(axis=1) & (b.p < 0).any(axis=1)
    return b.full_rank & ~(b.valid & ~two_sided).any(axis=0)
