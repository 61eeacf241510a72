"""The least tracking error any controller can reach within the tension limits (trajectory optimisation).

Where the reference leaves the wrench-feasible set, every controller must deviate from it. Over a window
[t₀, t₁] = [t₀, t₀ + N T] around those spans, with the tensions held over each control period T (as every
controller of the control stage holds them) and the rigid-body plant of plant.py:

    S* = min_{x, τ}  Σ_j (r_j / s_j)²,   r_j² = (δ / T_run) Σ_i (q_j(t₀ + i δ) − q_d,j(t₀ + i δ))²,  i = 0 … N T/δ
         s.t.  x_{l+1} = Φ_h(x_l, τ_⌊l/S⌋),   τ_min ≤ τ_k ≤ τ_max,   x_0 and x_end free,

sampled like the control stage's RMSE (every plant step δ, weight δ / T_run), r_j the window's share of
DOF j's whole-run RMSE and s_j a yardstick RMSE per DOF (e.g. Table 4.2). The dynamics are multiple shooting
with S RK4 steps Φ_h of h = T / S per period (h a multiple of δ); the pose at the samples inside a step is
the cubic Hermite interpolant of its end poses and Euler rates, with s = (t − t_l)/h,

    q(t) = (2s³ − 3s² + 1) q_l + (s³ − 2s² + s) h q̇_l + (3s² − 2s³) q_{l+1} + (s³ − s²) h q̇_{l+1},

linear in the states, so the cost is a convex quadratic. The plant itself is RK4 every δ (plant.py):
:func:`replay` holds the optimal tensions on it from x_0 through ``simulate`` and reports the cost it
achieves (an open-loop cost on the true plant; tests/control/test_bound.py checks the two agree to 1 %).

Freeing the window's ends only relaxes the problem, and the errors outside the window are ≥ 0, so every
controller of period T has Σ_j (RMSE_j / s_j)² ≥ S*, up to the local optimum IPOPT finds: the problem is
non-convex, so it is solved from several starts (the control run; the reference with its tension
distribution, the control run's tensions where that is out of reach) and the least S is kept. Were every DOF's
RMSE at most s_j / F, that sum would be at most 6 / F²: no controller beats the yardstick by more than
F* = √(6 / S*) in all six DOFs at once.

The worst DOF (:func:`minimax_bound`): M* = min max_j r_j / s_j. For weights w ≥ 0, Σ w = 1,
min Σ_j w_j (r_j/s_j)² ≤ Σ_j w_j (r*_j/s_j)² ≤ M*² at the minimiser r*, so each weighted solve gives a lower
bound √(min Σ w (r/s)²) and its own max_j r_j/s_j an upper one; the weights move toward the worst DOF
(w ← w (1 + (r/s)/max(r/s)) / 2, renormalised), which tightens both.

IPOPT gets exact derivatives block by block (:class:`TrackingBound`: the step's Jacobian and Lagrangian Hessian of
rk4_derivatives.py, compiled to C, mapped over the steps and scattered into the sparse matrices), and the starts are
solved in forked processes (:func:`solve_starts`).
"""
from __future__ import annotations

import logging
import multiprocessing as mp
import signal
import tempfile
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy import sparse

from pipeline.control.base import pose_error
from pipeline.control.jit import compile_functions
from pipeline.control.plant import NX, Plant, PlatformModel
from pipeline.control.replay import replay
from pipeline.control.rk4_derivatives import StepFunctions, rk4_step_functions
from pipeline.control.simulate import Landing, Reference
from pipeline.motion.names import RANGE_KEYS
from pipeline.rig.statics import min_std_tensions

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Bound:
    """Optimum of the problem above: sample times t (M+1,) and deviation q − q_d there (M+1, 6); control
    instants ``nodes`` (N+1,), the states at every RK4 step (N S + 1, 12; x_0 first) and the tensions (N, m);
    the normalised window RMSEs r_j / s_j (6,), S*, F* (inf when S* = 0) and IPOPT's verdict."""

    t: np.ndarray
    deviation: np.ndarray
    nodes: np.ndarray
    state: np.ndarray
    tension: np.ndarray
    normalised: np.ndarray
    sum_sq: float
    factor: float
    converged: bool
    status: str
    iterations: int


@dataclass(frozen=True)
class Problem:
    """One window on the plant grid: sample times t = t₀ + i δ (M+1,), desired pose there (M+1, 6), plant mass
    per plant step (M,), the control period T, RK4 steps per period S, the yardstick s (6,; rad) and T_run."""

    t: np.ndarray
    pose: np.ndarray
    mass: np.ndarray
    period: float
    substeps: int
    scale: np.ndarray
    run_time: float

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0])

    @property
    def per_step(self) -> int:
        """Plant steps per RK4 step, r = h / δ."""
        r = self.period / self.substeps / self.dt
        if abs(r - round(r)) > 1e-6 or round(r) < 1:
            raise ValueError(f"T / S = {self.period / self.substeps:g} s is not a multiple of the plant step "
                             f"{self.dt:g} s")
        return int(round(r))

    @property
    def intervals(self) -> int:
        n = (len(self.t) - 1) / (self.per_step * self.substeps)
        if abs(n - round(n)) > 1e-9:
            raise ValueError("the window is not a whole number of control periods")
        return int(round(n))


def window(t: np.ndarray, mask: np.ndarray, pad: float) -> tuple[float, float] | None:
    """[first flagged time − pad, last flagged time + pad] clipped to t, or None if nothing is flagged."""
    if not mask.any():
        return None
    hit = t[mask]
    return max(float(t[0]), float(hit[0]) - pad), min(float(t[-1]), float(hit[-1]) + pad)


@dataclass(frozen=True)
class Window:
    """The optimisation window on the control run's grids: control steps k0..k1 (``nodes``, their times) and the
    plant samples ``samples`` between the first and last node."""

    k0: int
    k1: int
    nodes: np.ndarray
    samples: slice

    @property
    def intervals(self) -> int:
        return int(self.k1 - self.k0)


def control_window(t: np.ndarray, t_steps: np.ndarray, mask: np.ndarray, pad: float,
                   max_intervals: int) -> tuple[Window | None, tuple[float, float] | None, str | None]:
    """The padded window (:func:`window`) around the flagged plant samples ``mask`` (times ``t``) snapped to the
    control steps ``t_steps``: (window, span, None), or (None, span, why) when it is skipped — nothing flagged
    (span None), no whole control period, or more than ``max_intervals`` periods (IPOPT's time grows fast)."""
    span = window(t, mask, pad)
    if span is None:
        log.info("[bound] the reference is wrench-feasible throughout: the bound is zero")
        return None, None, "reference feasible"
    k0, k1 = np.searchsorted(t_steps, span[0]), np.searchsorted(t_steps, span[1], side="right") - 1
    n = int(k1 - k0)
    if n < 1:
        log.warning("[bound] the infeasible window %.2f–%.2f s holds no whole control period: skipped", *span)
        return None, span, "window < one period"
    if n > max_intervals:
        log.warning("[bound] window %.2f–%.2f s has %d control periods > bound.max_intervals = %d: skipped",
                    *span, n, max_intervals)
        return None, span, f"{n} intervals > bound.max_intervals"
    nodes = t_steps[k0:k1 + 1]
    j0, j1 = np.searchsorted(t, nodes[[0, -1]] - 1e-9)
    return Window(int(k0), int(k1), nodes, slice(j0, j1 + 1)), span, None


def starts(model: PlatformModel, problem: Problem, states: np.ndarray, tau_run: np.ndarray, pose: np.ndarray,
           vel: np.ndarray, acc: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The two starts (states at the RK4 nodes, tensions per period): the control run (its ``states`` (M+1, 12)
    and tensions ``tau_run``), and the reference (``pose``, ``vel``, ``acc`` (M+1, 6) on the window's samples)
    with its tension distribution (:func:`reference_tensions`, the run's tensions where out of reach)."""
    every = problem.per_step
    period = every * problem.substeps
    return {"control_run": (states[::every], tau_run),
            "reference": (np.hstack([pose, vel])[::every],
                          reference_tensions(model, pose[:-1:period], vel[:-1:period], acc[:-1:period],
                                             problem.mass[::period], tau_run))}


def hermite_samples(steps: int, per_step: int, h: float) -> tuple[sparse.csc_matrix, sparse.csc_matrix]:
    """(A_q, A_v), both sparse (steps+1, steps·per_step+1): sample poses = Q A_q + Q̇ A_v for step-end poses Q and
    rates Q̇ (6, steps+1), by the cubic Hermite interpolant of the module docstring."""
    s = np.arange(per_step) / per_step
    c = np.stack([2 * s**3 - 3 * s**2 + 1, h * (s**3 - 2 * s**2 + s), 3 * s**2 - 2 * s**3, h * (s**3 - s**2)])
    cols = (np.arange(steps)[:, None] * per_step + np.arange(per_step)).ravel()
    rows = np.repeat(np.arange(steps), per_step)
    shape = (steps + 1, steps * per_step + 1)

    def assemble(first: np.ndarray, second: np.ndarray, last: float) -> sparse.csc_matrix:
        r = np.r_[rows, rows + 1, steps]
        v = np.r_[np.tile(first, steps), np.tile(second, steps), last]
        a = sparse.csc_matrix((v, (r, np.r_[cols, cols, shape[1] - 1])), shape=shape)
        a.eliminate_zeros()
        return a

    return assemble(c[0], c[2], 1.0), assemble(c[1], c[3], 0.0)


def reference_tensions(model: PlatformModel, pose: np.ndarray, vel: np.ndarray, acc: np.ndarray,
                       mass: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """A start along the reference (K, m): the tension distribution of eq. (1.11) for its Newton–Euler wrench at
    each of the K given samples, and the rows of ``fallback`` (K, m) where that wrench is out of reach (measured on
    D0 periodic: with the limits-clipped least-spread tensions there instead, IPOPT fails in restoration)."""
    rig, k = model.rig, len(pose)
    J = np.asarray(model.structure.map(k)(pose.T)).reshape(6, k, rig.m).transpose(1, 0, 2)
    W = np.asarray(model.inverse_dynamics.map(k)(pose.T, vel.T, acc.T, np.asarray(mass, dtype=float)[None])).T
    tau = min_std_tensions(J, W, rig.tension_min, rig.tension_max)
    out = np.isnan(tau).any(axis=1)
    tau[out] = np.asarray(fallback, dtype=float)[out]
    return tau


def scatter(n_rows: int, n_cols: int, rows: np.ndarray, cols: np.ndarray) -> tuple[ca.Sparsity, ca.DM]:
    """The pattern of an n_rows × n_cols matrix with a value at each (rows[i], cols[i]), and the sparse 0/1 matrix P
    whose product P v with the values v gives the pattern's nonzeros (values at one position summed)."""
    key = np.asarray(cols, dtype=np.int64) * n_rows + np.asarray(rows, dtype=np.int64)
    unique, where = np.unique(key, return_inverse=True)
    pattern = ca.Sparsity.triplet(n_rows, n_cols, (unique % n_rows).tolist(), (unique // n_rows).tolist())
    P = ca.DM(ca.Sparsity.triplet(len(unique), len(key), where.tolist(), list(range(len(key)))), 1.0)
    return pattern, P


def step_functions(model: PlatformModel, h: float, jit_flags: list[str] | None, jit_dir: str | None) -> StepFunctions:
    """The RK4 step and its derivatives (rk4_derivatives.py), compiled to C in ``jit_dir`` with ``jit_flags`` (None:
    CasADi's virtual machine; also, with a warning, when no C compiler works)."""
    fns = rk4_step_functions(model, h)
    if jit_flags is None or jit_dir is None:
        return fns
    try:                                      # two C files compiled at once: the Hessian's is the larger
        (step, jac_step), (hess_step,) = compile_functions([[fns.step, fns.jac_step], [fns.hess_step]], jit_dir,
                                                           jit_flags)
        return StepFunctions(step, jac_step, hess_step)
    except RuntimeError as exc:
        log.warning("bound.jit: compiling the dynamics failed (%s); using CasADi's virtual machine (slower)",
                    str(exc).splitlines()[-1][:200])
        return fns


class TrackingBound:
    """The NLP of the module docstring for one :class:`Problem`, built once and solved from any start.

    Variables w = (x_0 … x_L, τ_0 … τ_{N−1}) (L = N S steps, column by column), constraints
    g_l = x_{l+1} − Φ(x_l, τ_⌊l/S⌋, m_l) = 0, the cost f(w) = Σ_j p_j² r_j² with p = 1/s a parameter. IPOPT gets its
    derivatives block by block: ∂g/∂w from Φ's Jacobian per step, and the Lagrangian's Hessian
    σ ∇²f − Σ_l ∇²(λ_lᵀ Φ)(x_l, τ_⌊l/S⌋) with ∇²f = (2 δ / T_run) Σ_j p_j² M_jᵀ M_j constant per p (M_j the Hermite
    map from DOF j's step-end poses and rates to its samples) and each step's (12 + m)² block from
    rk4_derivatives.py, summed into the sparse matrices by :func:`scatter`. ``nlp`` (x, p, f, g) and ``derivatives``
    (jac_g (w, p) -> (g, ∂g/∂w); hess_lag (w, p, σ, λ) -> its upper triangle) are what IPOPT is given; ``stats``
    IPOPT's statistics of the last solve in this process.
    """

    def __init__(self, model: PlatformModel, problem: Problem, ipopt: dict, jit_flags: list[str] | None = None) -> None:
        self.model, self.problem = model, problem
        rig, p = model.rig, problem
        n, S, r, nu = p.intervals, p.substeps, p.per_step, model.rig.m
        L, h = n * S, p.period / S
        self._jit_dir = tempfile.TemporaryDirectory(prefix="bound_jit_") if jit_flags is not None else None
        fns = step_functions(model, h, jit_flags, self._jit_dir.name if self._jit_dir else None)
        nX = NX * (L + 1)
        nw = nX + nu * n
        w, inv = ca.MX.sym("w", nw), ca.MX.sym("inv_scale", 6)
        X, U = ca.reshape(w[:nX], NX, L + 1), ca.reshape(w[nX:], nu, n)
        held = (np.arange(L) // S).tolist()                                   # τ_⌊l/S⌋ for each step l
        x, tau, mass = X[:, :-1], U[:, held], ca.DM(p.mass[::r].reshape(1, L))
        xf = fns.step.map(L)(x, tau, mass)
        Aq, Av = hermite_samples(L, r, h)
        dev = X[:6, :] @ ca.DM(Aq) + X[6:, :] @ ca.DM(Av) - p.pose.T          # pose error at every sample
        per_dof = ca.sum2(dev**2) * p.dt / p.run_time
        f, g = ca.dot(inv**2, per_dof), ca.vec(X[:, 1:] - xf)
        index = np.hstack([NX * np.arange(L)[:, None] + np.arange(NX),         # w index of (x_l, τ_⌊l/S⌋), (L, 12 + m)
                           nX + nu * np.asarray(held)[:, None] + np.arange(nu)])
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", NX * L)
        jac_g = ca.Function("jac_g", [w, inv], [g, self._jacobian(fns, x, tau, mass, xf, index, nw)])
        hess = self._hessian(fns, x, tau, mass, ca.reshape(lam_g, NX, L), lam_f, inv, index, nw, Aq, Av)
        hess_lag = ca.Function("hess_lag", [w, inv, lam_f, lam_g], [hess])
        self.nlp, self.derivatives = {"x": w, "p": inv, "f": f, "g": g}, {"jac_g": jac_g, "hess_lag": hess_lag}
        self._solver = ca.nlpsol("bound", "ipopt", self.nlp, {**self.derivatives, "print_time": False,
                                                              "ipopt": {"print_level": 0, "sb": "yes", **ipopt}})
        self._lbw = np.r_[np.full(nX, -np.inf), np.tile(rig.tension_min, n)]
        self._ubw = np.r_[np.full(nX, np.inf), np.tile(rig.tension_max, n)]
        self._out = ca.Function("out", [w], [per_dof, dev])
        self._nX = nX
        self.stats: dict = {}

    @staticmethod
    def _jacobian(fns: StepFunctions, x: ca.MX, tau: ca.MX, mass: ca.DM, xf: ca.MX, index: np.ndarray,
                  nw: int) -> ca.MX:
        """∂g/∂w: row block l holds −Φ_x at x_l, −Φ_τ at τ_⌊l/S⌋ and I at x_{l+1}."""
        L = index.shape[0]
        blocks = fns.jac_step.map(L)(x, tau, mass, xf)[:2]
        rows, cols = [], []
        values: list[ca.MX | ca.DM] = []
        for k, (block, at) in enumerate(zip(blocks, (index[:, :NX], index[:, NX:]), strict=True)):
            rb, cb = (np.asarray(v) for v in fns.jac_step.sparsity_out(k).get_triplet())
            rows.append((NX * np.arange(L)[:, None] + rb).ravel())
            cols.append(at[:, cb].ravel())
            values.append(-block.nz[:])
        rows.append(np.arange(NX * L))
        cols.append(NX + np.arange(NX * L))
        values.append(ca.DM.ones(NX * L))
        pattern, P = scatter(NX * L, nw, np.concatenate(rows), np.concatenate(cols))
        return ca.MX(pattern, P @ ca.vertcat(*values))

    def _hessian(self, fns: StepFunctions, x: ca.MX, tau: ca.MX, mass: ca.DM, lam: ca.MX, lam_f: ca.MX,
                 inv: ca.MX, index: np.ndarray, nw: int, Aq: sparse.csc_matrix, Av: sparse.csc_matrix) -> ca.MX:
        """Upper triangle of σ ∇²f − Σ_l ∇²(λ_lᵀ Φ) (class docstring)."""
        L, p = index.shape[0], self.problem
        M = sparse.vstack([Aq, Av]).T.tocsc()                                 # samples × (q_j, q̇_j at every step)
        G = sparse.triu(2.0 * p.dt / p.run_time * (M.T @ M)).tocoo()
        ends = np.arange(L + 1)
        rows, cols, dof = [], [], []
        for j in range(6):
            at = np.r_[NX * ends + j, NX * ends + 6 + j]                      # w index of q_j, then q̇_j
            a, b = at[G.row], at[G.col]
            rows.append(np.minimum(a, b))
            cols.append(np.maximum(a, b))
            dof.append(np.full(G.nnz, j))
        weight = ca.DM(ca.Sparsity.triplet(6 * G.nnz, 6, list(range(6 * G.nnz)), np.concatenate(dof).tolist()),
                       np.tile(G.data, 6))                                    # ∇²f's values = weight @ p²
        rb, cb = (np.asarray(v) for v in fns.hess_step.sparsity_out(0).get_triplet())
        rows.append(index[:, rb].ravel())
        cols.append(index[:, cb].ravel())
        blocks = fns.hess_step.map(L)(x, tau, mass, lam)
        pattern, P = scatter(nw, nw, np.concatenate(rows), np.concatenate(cols))
        return ca.MX(pattern, P @ ca.vertcat(lam_f * (weight @ inv**2), -blocks.nz[:]))

    def solve(self, x_init: np.ndarray, tau_init: np.ndarray, scale: np.ndarray | None = None) -> Bound:
        """Solve from states at every RK4 step (N S + 1, 12) and tensions per period (N, m), with the yardstick
        ``scale`` (default the problem's)."""
        p, rig = self.problem, self.model.rig
        inv = 1.0 / np.asarray(p.scale if scale is None else scale, dtype=float)
        w0 = np.r_[np.asarray(x_init, dtype=float).ravel(),
                   np.clip(tau_init, rig.tension_min, rig.tension_max).ravel()]
        sol = self._solver(x0=w0, p=inv, lbx=self._lbw, ubx=self._ubw, lbg=0.0, ubg=0.0)
        stats = self.stats = self._solver.stats()
        w = np.asarray(sol["x"]).ravel()
        per_dof, dev = (np.asarray(v) for v in self._out(w))
        r2 = per_dof.ravel() * inv**2
        total = float(r2.sum())
        return Bound(t=p.t, deviation=dev.T, nodes=p.t[::p.per_step * p.substeps],
                     state=w[:self._nX].reshape(-1, NX), tension=w[self._nX:].reshape(-1, rig.m),
                     normalised=np.sqrt(r2), sum_sq=total, factor=float(np.sqrt(6.0 / total)) if total > 0 else np.inf,
                     converged=bool(stats["success"]), status=str(stats.get("return_status", "")),
                     iterations=int(stats.get("iter_count", -1)))


_FORKED: list[TrackingBound] = []
"""The NLP the forked processes of :func:`solve_starts` inherit (set just before they are forked)."""


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)          # a Ctrl-C is the parent's: leaving the pool stops them


def _solve_forked(start: tuple[np.ndarray, np.ndarray]) -> Bound:
    return _FORKED[0].solve(*start)


def solve_starts(nlp: TrackingBound, starts: dict[str, tuple[np.ndarray, np.ndarray]],
                 processes: int) -> dict[str, Bound]:
    """``nlp.solve`` from each start (states, tensions), in up to ``processes`` processes forked after the NLP is
    built and compiled (each inherits it; IPOPT's MUMPS is not thread-safe), or one after the other."""
    k = min(processes, len(starts))
    if k <= 1 or "fork" not in mp.get_all_start_methods():
        return {name: nlp.solve(*start) for name, start in starts.items()}
    _FORKED[:] = [nlp]
    try:
        with mp.get_context("fork").Pool(k, initializer=_ignore_sigint) as pool:
            return dict(zip(starts, pool.map(_solve_forked, list(starts.values()), chunksize=1), strict=True))
    finally:
        _FORKED.clear()


def best(bounds: list[Bound]) -> Bound:
    """The least S* among the converged solves (the first solve if none converged)."""
    ok = [b for b in bounds if b.converged]
    return min(ok, key=lambda b: b.sum_sq) if ok else bounds[0]


@dataclass(frozen=True)
class Minimax:
    """Bounds lower ≤ M* ≤ upper on the worst DOF's r_j / s_j, the final weights, and whether every solve converged."""

    lower: float
    upper: float
    weights: np.ndarray
    converged: bool


def minimax_bound(nlp: TrackingBound, start: Bound, iterations: int) -> Minimax:
    """M* bracketed by ``iterations`` reweighted solves of ``nlp`` (module docstring), each from the last optimum."""
    log.info("[bound] %d more solves for the worst DOF", iterations)
    w, lower, upper, ok, b = np.full(6, 1.0 / 6.0), 0.0, float(np.inf), True, start
    for k in range(iterations + 1):
        if k:
            b = nlp.solve(b.state, b.tension, nlp.problem.scale / np.sqrt(6.0 * w))
            ok = ok and b.converged
        c = b.normalised / np.sqrt(6.0 * w)          # r_j / s_j on the yardstick itself
        lower, upper = max(lower, float(np.sqrt(np.sum(w * c**2)))), min(upper, float(c.max()))
        w = 0.5 * w * (1.0 + c / c.max())
        w = w / w.sum()
    return Minimax(lower=lower, upper=upper, weights=w, converged=ok)


def per_dof(values: np.ndarray) -> dict[str, float]:
    """Six values as {surge_m, ..., yaw_deg} (the metrics' DOF keys)."""
    return {k: float(v) for k, v in zip(RANGE_KEYS, values, strict=True)}


def summary(b: Bound, solved: dict[str, Bound], problem: Problem, replayed: np.ndarray, achieved: np.ndarray,
            controller_sum_sq: float, mm: Minimax | None, iterations: int) -> dict:
    """The bound's metrics: the best start's S*, F* and IPOPT's status, every start's, the replay on the plant
    (``replayed``: its normalised RMSEs), the controller's over the window (``achieved``), the worst DOF's bracket
    (``mm``, None when not run) and whether the controller beat S* (then S* is no bound: a local optimum)."""
    if not b.converged:
        log.warning("[bound] IPOPT did not converge (%s): the numbers are its last iterate, not a bound", b.status)
    beaten = bool(b.converged and controller_sum_sq < b.sum_sq)
    if beaten:
        log.warning("[bound] BOUND BEATEN: the controller's S = %.4g is below S* = %.4g (a local optimum of a "
                    "non-convex problem): S* is not a bound here", controller_sum_sq, b.sum_sq)
    extra = {} if mm is None else {
        "minimax": {"lower": mm.lower, "upper": mm.upper, "weights": per_dof(mm.weights), "converged": mm.converged,
                    "iterations": iterations, "worst_dof_factor": 1.0 / mm.lower if mm.lower > 0 else None}}
    return {"converged": b.converged, "status": b.status,
            "iterations": b.iterations, "sum_sq": b.sum_sq, "factor": b.factor,
            "optimum": f"local (IPOPT, best of {len(solved)} starts)", "bound_beaten": beaten,
            "starts": {name: {"sum_sq": v.sum_sq, "converged": v.converged, "status": v.status,
                              "iterations": v.iterations} for name, v in solved.items()},
            "best_start": next(name for name, v in solved.items() if v is b),
            "replay_sum_sq": float(np.sum(replayed**2)), "replay_normalised_rmse": per_dof(replayed),
            "replay_rel_diff": float(np.sum(replayed**2) / b.sum_sq - 1.0) if b.sum_sq > 0 else None,
            "samples": int(len(b.t)), "substeps": problem.substeps,
            "bound_normalised_rmse": per_dof(b.normalised),
            "controller_window_normalised_rmse": per_dof(achieved),
            "controller_window_sum_sq": float(np.sum(achieved**2)),
            "tenfold_possible": bool(b.sum_sq <= 6.0 / 100.0) if b.converged else None, **extra}


def replayed(model: PlatformModel, reference: Reference, b: Bound, problem: Problem, plant_dt: float, rate_hz: float,
             landing: Landing | None) -> np.ndarray:
    """The bound's tensions held on the plant from its first state (pipeline/control/replay.py): r_j / s_j per DOF
    over the window, weighted like the optimisation's cost (the open-loop cost on the true plant)."""
    sim = replay(Plant(model, plant_dt), reference, b.tension, rate_hz, b.state[0], landing)
    return np.sqrt(np.sum((pose_error(sim.x[:, :6], reference.pose[:len(sim.t)]) / problem.scale) ** 2, axis=0)
                   * problem.dt / problem.run_time)
