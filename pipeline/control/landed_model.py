"""The platform's dynamics across a rigid-drone landing, as one CasADi model the bound's NLP can use.

The plant (pipeline/control/simulate.py) integrates the platform alone before the landing and, from it, the rig
carrying the drone (``Landing.loaded``, pipeline.rig.parts.loaded: combined mass, CoM and inertia). The bound's
NLP passes one model and the mass m of every RK4 step; :class:`LandedModel` is that model with

    ẋ = f_loaded(x, τ, m)  if m ≥ (m_platform + m_loaded) / 2,  else  f_platform(x, τ, m)

(CasADi's if_else: exactly one branch's value, so every step, and its first and second derivatives in x and τ,
is the plant's on either side of the landing). Everything else (the structure matrix, the inverse dynamics of the
starts) is the platform's.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca

from pipeline.rig.dynamics import NX, PlatformModel
from pipeline.rig.geometry import Rig


@dataclass(frozen=True)
class LandedModel(PlatformModel):
    """The platform ``rig`` before the landing and ``loaded`` (the rig carrying the drone) from it, told apart by
    the step's mass (module docstring)."""

    loaded: Rig | None = None

    @cached_property
    def xdot(self) -> ca.Function:
        """(x, τ, m) -> ẋ of the platform, or of the loaded rig where m is its mass."""
        if self.loaded is None:
            raise ValueError("LandedModel: needs the loaded rig")
        x, tau, m = ca.SX.sym("x", NX), ca.SX.sym("tau", self.rig.m), ca.SX.sym("m")
        before, after = PlatformModel(self.rig).xdot(x, tau, m), PlatformModel(self.loaded).xdot(x, tau, m)
        landed = m >= 0.5 * (self.rig.mass + self.loaded.mass)
        return ca.Function("xdot", [x, tau, m], [ca.if_else(landed, after, before)])


def bound_model(model: PlatformModel, loaded: Rig | None) -> PlatformModel:
    """The model of the bound's NLP: the platform's ``model``, or with a rigid drone landed (``loaded``, the
    Landing's) the :class:`LandedModel` of its rig."""
    return model if loaded is None else LandedModel(model.rig, loaded)
