"""The motion model's names, apart from its numerics: the config schemas validate with them, importing neither
scipy nor pandas (every process, each SLURM job included, validates its config)."""

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
TRANSLATIONS = DOFS[:3]
RANGE_KEYS = ("surge_m", "sway_m", "heave_m", "roll_deg", "pitch_deg", "yaw_deg")
SPECTRA = ("bretschneider", "jonswap")
"""The kinds of :class:`pipeline.motion.spectrum.WaveSpectrum`."""
