"""Platform pose and cable tensions from the encoders: forward kinematics (1.2) plus the cables' elasticity.

The encoders give the unstretched lengths L_u (m,). The rig's forward kinematics finds the pose q₀ whose
eq. (1.1) lengths best match them; with m > 6 cables and 6 DOF that fit leaves the stretches L(q₀) − L_u only
in the 2-D complement of the range of ∂L/∂q — it cannot see the part of the tension that carries the load.
The platform actually sits where the elastic tensions τ = K max(0, L(q) − L_u), K = diag(k), balance the wrench
w = M q̈ + C q̇ + G the cables must supply (eq. (1.4)–(1.6), corrected):

    F(q) = J(q) K max(0, L(q) − L_u) − w = 0,      ∂L/∂q = −Jᵀ blkdiag(I, E(η)),

a slack cable carrying nothing, as in the twin's cables (cable.py) — with ``ElasticFk(rig, slack=True)``, what the
fusion twin uses: with the taut law K (L − L_u) a cable going slack (the default twin's cable 2 at t ≈ 2.1–2.35 s)
read as pushing −2.3 N and moved every other cable's encoder tension by up to 2.7 N (measured, README "Kalman
consistency"). The default ``slack=False`` keeps the taut law for the control stage's encoder state
(control/twin_loop.py): with the slack law its plant=twin test's heave estimate missed its bound (0.018 m against
0.014 m), not investigated.

solved by Newton from q₀ with the exact Jacobian (CasADi): the geometric-stiffness part τ ∂J/∂q matters —
for yaw the elastic stiffness is only a few times larger. The encoder-derived tension is then
τ_e = K max(0, L(q̂) − L_u) — the IK length of the estimated pose against the encoder length, times the
stiffness (seed §4.3, §8.1).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from pipeline.rig.geometry import Rig
from pipeline.rig.kinematics import cable_vectors_sx, forward_kinematics, structure_matrix_sx
from pipeline.rig.rotation import rotation_sx


@dataclass(frozen=True)
class EncoderEstimate:
    """Pose estimate (p (3,) world, rpy (3,)), encoder-derived tensions (8,), and whether FK converged."""

    p: np.ndarray
    rpy: np.ndarray
    tension: np.ndarray
    ok: bool

    @property
    def pose(self) -> np.ndarray:
        return np.r_[self.p, self.rpy]


FK_GRAD_TOL = 1e-9
"""Gradient tolerance for the rig's FK on encoder lengths: quantised lengths are inconsistent at the µm level."""
FK_MAX_RESIDUAL = 0.01
"""Largest length mismatch accepted (m): the unstretched lengths differ from eq. (1.1) by the stretch (~1 mm)."""

NEWTON_STEPS = 4
"""Newton steps of the elastic-equilibrium solve, unrolled into one CasADi function (warm-started a tick apart, it
converges in 2-3; one call of the unrolled four took 0.24 ms against 1.14 ms for the Python loop over the same steps
with a 1e-12 stop, the same pose to 1e-15 and tensions to 5e-13 N)."""


NEWTON_MAX_MOVE = (0.02, 0.1)
"""Largest move (m, rad) of the Newton solve from its start that is taken as converged: from the rigid FK the
elastic correction is the cables' stretch (sub-mm, hundredths of a degree); from a previous estimate up to
FK_EVERY_S = 0.05 s old (control/twin_loop.py) the platform moves a few mm and hundredths of a radian. Beyond, the
unguarded steps have left the root's basin (measured: sensors=hardware, the plain MPC at 100 Hz, draw 4: a jump to
−54° roll, −76° pitch in one update)."""


def converged(q: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Per column of (6, ...) poses: finite and within NEWTON_MAX_MOVE of ``start``."""
    moved = np.abs(q - start)
    return np.all(np.isfinite(q), axis=0) & (moved[:3].max(axis=0) <= NEWTON_MAX_MOVE[0]) \
        & (moved[3:].max(axis=0) <= NEWTON_MAX_MOVE[1])


class ElasticFk:
    """The rig's elastic kinematics as CasADi functions built once per rig (the caller keeps the object).

    ``projector(q, k)``: Π (m,m) = I − A (J K A)⁻¹ J K with A = ∂L/∂q (CasADi's exact Jacobian of eq. (1.1)), J the
    structure matrix: a length perturbation n changes the tensions by K Π n once the platform has settled, and
    diag(K Π) is each cable's stiffness with the platform free to yield (0.085 ms a call against ~0.65 ms for the
    numpy products it replaced; the same Π to 5e-14).
    ``equilibrium(L_u, k, w, p, rpy)``: NEWTON_STEPS Newton steps q ← q − (∂F/∂q)⁻¹ F on F = J K max(0, L(q) − L_u) − w
    from (p, rpy), and τ = K max(0, L(q) − L_u) at the result (``slack`` False: the taut law, no max)."""

    def __init__(self, rig: Rig, slack: bool = False) -> None:
        self.rig = rig
        m = rig.m
        q, k, lu, w = ca.SX.sym("q", 6), ca.SX.sym("k", m), ca.SX.sym("lu", m), ca.SX.sym("w", 6)
        R = rotation_sx(q[3:])
        lv, _ = cable_vectors_sx(rig, q[:3], R)
        L = ca.sqrt(ca.sum1(lv * lv)).T
        J = structure_matrix_sx(rig, q[:3], R)
        JK = J @ ca.diag(k)
        A = ca.jacobian(L, q)
        self._projector = ca.Function("elastic_projector", [q, k], [ca.DM.eye(m) - A @ ca.solve(JK @ A, JK)])
        tau = k * (ca.fmax(L - lu, 0) if slack else L - lu)
        F = J @ tau - w
        step = ca.Function("newton_step", [q, lu, k, w], [q - ca.solve(ca.jacobian(F, q), F), tau])
        x = q
        for _ in range(NEWTON_STEPS):
            x = step(x, lu, k, w)[0]
        self._equilibrium = ca.Function("elastic_equilibrium", [q, lu, k, w], [ca.vertcat(x, step(x, lu, k, w)[1])])
        sol = self._equilibrium(q, lu, k, w)
        self._track = ca.Function("elastic_track", [q, lu, k, w], [sol, self._projector(sol[:6], k)], {"cse": True})
        self._tracks: dict[int, ca.Function] = {}

    def projector(self, pose: np.ndarray, k: np.ndarray) -> np.ndarray:
        return np.asarray(self._projector(np.asarray(pose, dtype=float), np.asarray(k, dtype=float)))

    def equilibrium(self, lengths_u: np.ndarray, k: np.ndarray, wrench: np.ndarray, p: np.ndarray,
                    rpy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q (6,), τ (m,)) of the Newton solve from (p, rpy)."""
        out = np.asarray(self._equilibrium(np.r_[p, rpy], lengths_u, k, wrench)).ravel()
        return out[:6], out[6:]

    def track(self, lengths_u: np.ndarray, k: np.ndarray, wrench: np.ndarray,
              pose: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """R runs at once, one call (columns): the Newton solve of :meth:`equilibrium` from ``pose`` (6, R) and Π of
        :meth:`projector` at its result. Returns (q (6, R), τ (m, R), Π (R, m, m), ok (R,)); where the solve did not
        give a finite pose within NEWTON_MAX_MOVE of ``pose``, q is ``pose``, τ NaN and Π taken at ``pose`` (as
        :meth:`estimate` keeps its start)."""
        R, m = pose.shape[1], self.rig.m
        if R not in self._tracks:
            self._tracks[R] = self._track.map(R) if R > 1 else self._track
        sol, pi = self._tracks[R](pose, lengths_u, k, wrench)
        sol, pi = np.asarray(sol), np.asarray(pi).reshape(m, R, m).transpose(1, 0, 2)
        q, tau = sol[:6], sol[6:]
        ok = converged(q, pose)
        if not ok.all():
            q, tau = np.where(ok, q, pose), np.where(ok, tau, np.nan)
            for r in np.flatnonzero(~ok):
                pi[r] = self.projector(pose[:, r], k[:, r])
        return q, tau, pi, ok

    def estimate(self, lengths_u: np.ndarray, k: np.ndarray, wrench: np.ndarray, guess_p: np.ndarray,
                 guess_rpy: np.ndarray, use_fk: bool = True) -> EncoderEstimate:
        """FK pose from the encoder lengths (warm-started at the guess), corrected to elastic equilibrium.

        ``use_fk`` False skips the rig's FK and starts the Newton correction at the guess (a previous estimate a tick
        ago is close enough: the twin's Newton from it lands on the FK-started root to 1e-12 N); if that solve moves
        further than NEWTON_MAX_MOVE it is redone from the rig's FK. If the FK does not converge, the solve starts at
        the guess (``ok`` False); if the solve from the FK pose (or that guess) does not give a finite pose within
        NEWTON_MAX_MOVE, its start is kept without the elastic correction (``ok`` False, tensions NaN), so a caller
        coasts instead of crashing."""
        lengths_u = np.asarray(lengths_u, dtype=float)
        guess = np.r_[guess_p, guess_rpy].astype(float)
        start, fk_ok = guess, True
        if use_fk:
            try:
                start = np.r_[forward_kinematics(self.rig, lengths_u, guess_p, guess_rpy, grad_tol=FK_GRAD_TOL,
                                                 max_residual=FK_MAX_RESIDUAL)]
            except ValueError:
                fk_ok = False
        q, tau = self.equilibrium(lengths_u, k, wrench, start[:3], start[3:])
        if converged(q, start):
            return EncoderEstimate(q[:3], q[3:], tau, fk_ok)
        if not use_fk:
            return self.estimate(lengths_u, k, wrench, guess_p, guess_rpy, use_fk=True)
        return EncoderEstimate(start[:3], start[3:], np.full(self.rig.m, np.nan), False)
