"""Static tension distribution: null space (3.1)-(3.2), pseudo-inverse and minimum-deviation tensions (1.11).

All functions are vectorised over a leading pose axis: J (N,6,8), wrench (6,) or (N,6), tensions (N,8).
The general solution of f = J tau is tau = J^+ f + V h, with V (8,2) an orthonormal basis of null(J).
"""
from __future__ import annotations

import itertools

import numpy as np

from pipeline.rig.geometry import GRAVITY, Rig

_CHUNK = 4096


def _batch_J(J: np.ndarray) -> np.ndarray:
    J = np.asarray(J, dtype=float)
    return J[None] if J.ndim == 2 else J


def _batch_wrench(wrench: np.ndarray, n: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(wrench, dtype=float), (n, 6))


def null_space(J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Null space of J by SVD, eq. (3.1)-(3.2): J = U S V^T, V_null = last 8 - 6 = 2 right singular vectors.

    Returns (V (N,8,2) with orthonormal columns, rank (N,) int). V spans null(J) exactly when rank == 6;
    at singular poses (rank < 6) the null space is larger and V holds only 2 of its directions.
    """
    J = _batch_J(J)
    _, s, vt = np.linalg.svd(J, full_matrices=True)
    tol = s[:, :1] * max(J.shape[1:]) * np.finfo(float).eps
    rank = np.sum(s > tol, axis=1)
    return vt[:, 6:, :].transpose(0, 2, 1), rank


def gravity_wrench(rig: Rig, mass: float | None = None) -> np.ndarray:
    """Wrench the cables must supply at rest, G = [0, 0, m g, 0, 0, 0] (the seed's M G of eq. (1.4); the CoM is
    the body origin, so gravity has no moment).

    ``mass`` overrides the platform mass (e.g. platform plus a landed drone).
    """
    m = rig.mass if mass is None else float(mass)
    return np.array([0.0, 0.0, m * GRAVITY, 0.0, 0.0, 0.0])


def pseudo_inverse_tensions(J: np.ndarray, wrench: np.ndarray) -> np.ndarray:
    """Minimum-norm solution tau = J^+ f of f = J tau, eq. (1.10) with h = 0; (N,8)."""
    J = _batch_J(J)
    return np.einsum("nij,nj->ni", np.linalg.pinv(J), _batch_wrench(wrench, J.shape[0]))


def min_std_tensions(J: np.ndarray, wrench: np.ndarray, lo: float | None = None,
                     hi: float | None = None) -> np.ndarray:
    """Tensions minimising their spread subject to J tau = f, eq. (1.11); (N,8).

    With tau = J^+ f + V h and V orthonormal, the objective is quadratic in h (2 unknowns):

    * ``lo``/``hi`` omitted: minimise the standard deviation about the tensions' own mean,
      sum_i (tau_i - mean tau)^2 = |P tau|^2 with P = I - 1 1^T / 8, closed form
      h = -(V^T P V)^+ V^T P J^+ f.
    * ``lo`` and ``hi`` given: the seed's (1.11) -- minimise sum_i (tau_i - x_ave)^2, x_ave = (lo + hi)/2,
      subject to lo <= tau <= hi. Since J^+ f is orthogonal to V, the objective is |h - h*|^2 + const with
      h* = V^T x_ave 1; the constrained optimum is the Euclidean projection of h* onto the 2-D polygon
      {h : lo <= J^+ f + V h <= hi}, computed exactly by enumerating h*, its projections onto the 16
      constraint lines and their pairwise vertices. Rows where the polygon is empty are NaN.

    Rows where f is not in the range of J (singular poses) are NaN in both modes.
    """
    J = _batch_J(J)
    n = J.shape[0]
    f = _batch_wrench(wrench, n)
    tau0 = pseudo_inverse_tensions(J, f)
    V, _ = null_space(J)
    if (lo is None) != (hi is None):
        raise ValueError("min_std_tensions: give both lo and hi (eq. 1.11) or neither (plain std)")
    if lo is None:
        P = np.eye(8) - 1.0 / 8.0
        VtP = np.einsum("nik,ij->nkj", V, P)
        h = -np.einsum("nab,nb->na", np.linalg.pinv(np.einsum("nkj,njl->nkl", VtP, V)),
                       np.einsum("nkj,nj->nk", VtP, tau0))
    else:
        if not lo < hi:
            raise ValueError(f"min_std_tensions: need lo < hi, got lo={lo}, hi={hi}")
        h_star = 0.5 * (lo + hi) * V.sum(axis=1)
        h = np.concatenate([_project_polygon(h_star[s], V[s], tau0[s], lo, hi)
                            for s in _chunks(n)]) if n else h_star
    tau = tau0 + np.einsum("nij,nj->ni", V, h)
    bad = np.linalg.norm(np.einsum("nij,nj->ni", J, tau) - f, axis=1) > 1e-8 * (1.0 + np.linalg.norm(f, axis=1))
    tau[bad] = np.nan
    return tau


def _chunks(n: int) -> list[slice]:
    return [slice(i, min(i + _CHUNK, n)) for i in range(0, n, _CHUNK)]


_PAIRS = np.array(list(itertools.combinations(range(16), 2)))


def _project_polygon(h_star: np.ndarray, V: np.ndarray, tau0: np.ndarray, lo: float,
                     hi: float) -> np.ndarray:
    """Exact projection of h* (n,2) onto {h : G h <= g}, G = [V; -V], g = [hi - tau0; tau0 - lo]; NaN if empty."""
    G = np.concatenate([V, -V], axis=1)                      # (n,16,2)
    g = np.concatenate([hi - tau0, tau0 - lo], axis=1)       # (n,16)
    gn2 = np.einsum("nkd,nkd->nk", G, G)
    safe = np.where(gn2 > 1e-24, gn2, 1.0)
    excess = np.einsum("nkd,nd->nk", G, h_star) - g
    on_line = h_star[:, None, :] - (excess / safe)[..., None] * G                  # (n,16,2)
    on_line[gn2 <= 1e-24] = np.nan
    Gj, Gk = G[:, _PAIRS[:, 0]], G[:, _PAIRS[:, 1]]                                   # (n,120,2)
    det = Gj[..., 0] * Gk[..., 1] - Gj[..., 1] * Gk[..., 0]
    gj, gk = g[:, _PAIRS[:, 0]], g[:, _PAIRS[:, 1]]
    with np.errstate(divide="ignore", invalid="ignore"):
        vx = (gj * Gk[..., 1] - gk * Gj[..., 1]) / det
        vy = (Gj[..., 0] * gk - Gk[..., 0] * gj) / det
    vertex = np.stack([vx, vy], axis=-1)
    vertex[np.abs(det) < 1e-12] = np.nan
    cand = np.concatenate([h_star[:, None, :], on_line, vertex], axis=1)             # (n,137,2)
    slack = np.einsum("nkd,ncd->nck", G, cand) - g[:, None, :]
    tol = 1e-9 * (1.0 + abs(hi))
    feasible = np.all(slack <= tol, axis=-1) & np.all(np.isfinite(cand), axis=-1)
    dist = np.where(feasible, np.sum((cand - h_star[:, None, :]) ** 2, axis=-1), np.inf)
    best = np.argmin(dist, axis=1)
    h = cand[np.arange(len(best)), best]
    h[~np.isfinite(dist[np.arange(len(best)), best])] = np.nan
    return h
