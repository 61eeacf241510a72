"""Closed loop: controller at its rate (zero-order hold), RK4 plant every dt, the drone landing.

Times: the plant grid t_j = t_0 + j dt covers the reference; the controller acts at every n-th plant
step, n = round(1/(rate dt)) (the rate must divide the plant rate). The landing adds ``mass_kg`` to the
plant from the first plant step with t_j ≥ time_s; an announced landing also switches the controller's
model mass at its first step with t ≥ time_s (seed §4.1.1: the paper's model carried the drone's mass).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from pipeline.control.base import TensionController
from pipeline.control.landing import Landing
from pipeline.control.plant import Plant, PlatformModel

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Reference:
    """Desired motion on the plant grid: t (N,), absolute pose q_d, Euler rates q̇_d, q̈_d (N,6 each)."""

    t: np.ndarray
    pose: np.ndarray
    vel: np.ndarray
    acc: np.ndarray

    @property
    def stacked(self) -> np.ndarray:
        """[q_d, q̇_d, q̈_d] (N,18)."""
        return np.hstack([self.pose, self.vel, self.acc])

    def resample(self, dt: float) -> Reference:
        """Linear interpolation onto t_0 + j dt (exact when the grids agree)."""
        n = int(np.floor((self.t[-1] - self.t[0]) / dt + 1e-9)) + 1
        t = self.t[0] + dt * np.arange(n)
        if len(t) == len(self.t) and np.allclose(t, self.t, atol=1e-12):
            return self
        col = lambda a: np.column_stack([np.interp(t, self.t, a[:, i]) for i in range(a.shape[1])])  # noqa: E731
        return Reference(t, col(self.pose), col(self.vel), col(self.acc))


@dataclass(frozen=True)
class SimResult:
    """Plant trajectory on the plant grid and the per-control-step record.

    t (N,), x (N,12), mass (N,) plant mass during the step starting at t_j; control steps k at plant
    index idx (K,): tau (K,m) applied, ok (K,) QP success, V, Vdot (model), delta, solve_us (K,);
    ``completed`` False if the platform left the frame (the run stops there, N shortened).
    """

    t: np.ndarray
    x: np.ndarray
    mass: np.ndarray
    idx: np.ndarray
    tau: np.ndarray
    ok: np.ndarray
    V: np.ndarray
    Vdot: np.ndarray
    delta: np.ndarray
    solve_us: np.ndarray
    completed: bool
    stop_time: float


def plant_mass(mass: float, t: np.ndarray, landing: Landing | None) -> np.ndarray:
    """Platform mass (N,) on the grid t: ``mass``, plus the drone from t ≥ landing.time_s."""
    out = np.full(len(t), float(mass))
    if landing is not None:
        out[t >= landing.time_s - 1e-12] += landing.mass_kg
    return out


def _advance(plant: Plant, after: Plant | None, land: int, x: np.ndarray, tau: np.ndarray, mass: np.ndarray,
             j: int, end: int) -> np.ndarray:
    """Steps j..end-1 from x: on ``plant`` before plant index ``land``, on ``after`` (the loaded rig) from it."""
    if after is None or end <= land:
        return plant.advance(x, tau, mass[j:end])
    if j >= land:
        return after.advance(x, tau, mass[j:end])
    first = plant.advance(x, tau, mass[j:land])
    return np.vstack([first, after.advance(first[-1], tau, mass[land:end])])


def simulate(plant: Plant, controller: TensionController, ref: Reference, landing: Landing | None = None,
             x0: np.ndarray | None = None) -> SimResult:
    """Run the closed loop over the whole reference (see module docstring)."""
    dt = plant.dt
    ref = ref.resample(dt)
    n_sub = int(round(1.0 / (controller.rate_hz * dt)))
    if n_sub < 1 or abs(n_sub * controller.rate_hz * dt - 1.0) > 1e-9:
        raise ValueError(f"simulate: controller rate {controller.rate_hz} Hz must divide the plant rate "
                         f"{1.0 / dt:g} Hz")
    N = len(ref.t)
    rig = plant.model.rig
    mass = plant_mass(rig.mass, ref.t, landing)
    rigid = landing is not None and landing.loaded is not None
    after = Plant(PlatformModel(landing.loaded), dt) if rigid else None   # type: ignore[union-attr]
    land = int(np.searchsorted(ref.t, landing.time_s - 1e-12)) if rigid else N   # type: ignore[union-attr]
    R = ref.stacked
    X = np.empty((N, 12))
    X[0] = np.r_[ref.pose[0], ref.vel[0]] if x0 is None else x0
    idx = np.arange(0, N - 1, n_sub)
    K = len(idx)
    tau = np.empty((K, rig.m))
    rec = np.empty((K, 5))
    controller.reset()
    controller.preview(ref)
    completed, stop = True, N
    for k, j in enumerate(idx.tolist()):
        if landing is not None and landing.announced and ref.t[j] >= landing.time_s - 1e-12:
            controller.set_model_mass(rig.mass + landing.mass_kg)
        tau[k] = controller.step(ref.t[j], X[j], R[j])
        info = controller.last
        rec[k] = (info.ok, info.V, info.Vdot, info.delta, info.solve_us)
        end = min(j + n_sub, N - 1)
        X[j + 1:end + 1] = _advance(plant, after, land, X[j], tau[k], mass, j, end)
        p = X[end, :3]
        if not np.all(np.isfinite(X[end])) or np.any(p <= rig.bounds[:, 0]) or np.any(p >= rig.bounds[:, 1]):
            completed, stop = False, end + 1
            log.info("platform left the frame (or the state became non-finite) at t=%.3f s; run stopped",
                        ref.t[end])
            idx, tau, rec = idx[:k + 1], tau[:k + 1], rec[:k + 1]
            break
    return SimResult(t=ref.t[:stop], x=X[:stop], mass=mass[:stop], idx=idx, tau=tau, ok=rec[:, 0].astype(bool),
                     V=rec[:, 1], Vdot=rec[:, 2], delta=rec[:, 3], solve_us=rec[:, 4], completed=completed,
                     stop_time=float(ref.t[stop - 1]))
