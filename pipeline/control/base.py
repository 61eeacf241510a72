"""What every tension controller shares: the per-step record and the hold-on-failure step.

A controller maps (t, state x = [q, q̇] (12,), reference r = [q_d, q̇_d, q̈_d] (18,)) to the m cable tensions.
All poses are absolute (world frame, the platform CoM), angles in rad, velocities Euler-angle rates.
When its QP fails the controller returns the last feasible tensions (initially the tension distribution
of eq. (1.11) for the platform's weight at the first pose) and counts the failure.
"""
from __future__ import annotations

import logging
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from pipeline.control.observer import DisturbanceObserver
from pipeline.control.plant import PlatformModel
from pipeline.control.qp import DenseQP
from pipeline.rig.kinematics import wrap_angle
from pipeline.rig.rotation import rotation_rpy
from pipeline.rig.statics import gravity_wrench, min_std_tensions

if TYPE_CHECKING:   # simulate imports this module
    from pipeline.control.simulate import Reference

log = logging.getLogger(__name__)

@dataclass(frozen=True)
class StepInfo:
    """Record of one control step: QP success, CLF value and model derivative, relaxation, solve time."""

    ok: bool
    V: float
    Vdot: float
    delta: float
    solve_us: float


def angle_error(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a − b wrapped to (−π, π]."""
    return wrap_angle(np.asarray(a) - np.asarray(b))


def pose_error(q: np.ndarray, q_d: np.ndarray) -> np.ndarray:
    """q − q_d with the angle part wrapped; works on (6,) or (N,6)."""
    e = np.array(q, dtype=float) - q_d
    e[..., 3:] = angle_error(np.asarray(q)[..., 3:], np.asarray(q_d)[..., 3:])
    return e


def pose_error_sx(q: ca.SX, q_d: ca.SX) -> ca.SX:
    """CasADi q − q_d (6,) with the angle part wrapped as atan2(sin e, cos e) ∈ (−π, π]."""
    e = q - q_d
    return ca.vertcat(e[:3], ca.atan2(ca.sin(e[3:]), ca.cos(e[3:])))


class TensionController(ABC):
    """Base class: ``step(t, x, ref) -> τ`` with hold-last-feasible on QP failure.

    Subclasses implement ``_solve(t, x, ref) -> (τ, StepInfo)`` and, if their V is not |e|², ``lyapunov``;
    ``clf_rate`` is the λ of the condition V̇ + λ V ≤ δ the controller imposes; ``qp`` is their DenseQP
    (warm start forgotten on :meth:`reset`); ``observer`` their DisturbanceObserver (:meth:`_observer`), reset
    with them and told an announced mass.
    """

    clf_rate: float = 0.0
    qp: DenseQP | None = None
    observer: DisturbanceObserver | None = None

    def __init__(self, model: PlatformModel, params: Any, model_mass: float | None = None) -> None:
        """``params``: the kind's config (pipeline/control/config.py), or anything with its ``rate_hz``."""
        self.model, self.params = model, params
        self.rig = model.rig
        self.rate_hz = float(params.rate_hz)
        self.period = 1.0 / self.rate_hz
        self.nominal_mass = float(model.rig.mass if model_mass is None else model_mass)
        self.model_mass = self.nominal_mass
        self.m = self.rig.m
        self.lo, self.hi = self.rig.tension_min.copy(), self.rig.tension_max.copy()  # (m,) per cable
        self.tau_mid = 0.5 * (self.lo + self.hi)
        self.failures = 0
        self.last = StepInfo(True, 0.0, 0.0, 0.0, 0.0)
        self._hold: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the past (warm starts, held tensions, estimates, counters); model mass back to nominal."""
        self.failures = 0
        self._hold = None
        self.model_mass = self.nominal_mass
        if self.qp is not None:
            self.qp.reset()
        if self.observer is not None:
            self.observer.reset(self.nominal_mass)

    def _observer(self) -> DisturbanceObserver:
        """The observer the params describe (``disturbance_observer``, ``observer_*``)."""
        p = self.params
        return DisturbanceObserver(self.nominal_mass, p.observer_bandwidth_rad_s, bool(p.observer_rotations),
                                   bool(p.disturbance_observer), bool(p.observer_mass))

    def _tension_box(self, n_free: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Variable bounds (lbz, ubz): τ_min ≤ τ ≤ τ_max on the m tensions, then ``n_free`` unbounded (δ)."""
        lbz = np.r_[self.lo, np.full(n_free, -np.inf)]
        ubz = np.r_[self.hi, np.full(n_free, np.inf)]
        return lbz, ubz

    def set_model_mass(self, mass: float) -> None:
        """Tell the controller's model the platform mass (e.g. a drone landing that is announced)."""
        self.model_mass = float(mass)
        if self.observer is not None:
            self.observer.set_mass(mass)

    def _initial_hold(self, q: np.ndarray) -> np.ndarray:
        J = np.asarray(self.model.structure(q))
        tau = min_std_tensions(J, gravity_wrench(self.rig, self.model_mass, R=rotation_rpy(q[3:])[0]), self.lo,
                               self.hi)[0]
        return tau if np.all(np.isfinite(tau)) else self.tau_mid.copy()

    def preview(self, ref: Reference) -> None:  # noqa: B027 (an optional hook: the default ignores the preview)
        """Called once by simulate() with the whole reference before the run; a controller that looks ahead
        (mpc) stores what it needs, the others ignore it."""

    def step(self, t: float, x: np.ndarray, ref: np.ndarray) -> np.ndarray:
        """Tensions (m,) for state x (12,) and reference ref (18,) at time t; see :attr:`last`."""
        x = np.asarray(x, dtype=float)
        ref = np.asarray(ref, dtype=float)
        if self._hold is None:
            self._hold = self._initial_hold(x[:6])
        tau, info = self._solve(float(t), x, ref)
        if info.ok:
            self._hold = tau
        else:
            self.failures += 1
            log.debug("QP failure at t=%.4f s; holding the last feasible tensions", t)
        self.last = info
        return self._hold.copy()

    @abstractmethod
    def _solve(self, t: float, x: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, StepInfo]:
        """One QP: tensions and the step record (``ok`` False on failure)."""

    def lyapunov(self, e: np.ndarray, e_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """V and its true time derivative from errors e = x − x_d (N,12) and ė = ẋ − ẋ_d (N,12).

        Default V = |e|², V̇ = 2 eᵀ ė (the V of eq. (2.7) and of the PD baseline).
        """
        return np.einsum("ni,ni->n", e, e), 2.0 * np.einsum("ni,ni->n", e, e_dot)
