"""Desired platform motions: the periodic motion of Table 4.1 and a spectral ship-motion model (Ch. 4.1)."""
