"""Desired platform motions: the periodic motion of Table 4.1 and a spectral ship-motion model (Ch. 4.1)."""
from pipeline.motion.params import Generated, check, from_params, generate
from pipeline.motion.trajectory import DOFS, Trajectory

__all__ = ["DOFS", "Generated", "Trajectory", "check", "from_params", "generate"]
