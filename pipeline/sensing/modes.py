"""The names of the twin's options (pipeline/sensing/twin.py), shared with the config schema without importing
the simulator."""
from __future__ import annotations

FEEDBACKS = ("loadcell", "fused", "oracle")
PID_MODES = ("simc", "fixed")
FILTERS = ("per_cable", "joint")
FEEDFORWARDS = ("kinematic", "none")
ESTIMATORS = ("loadcell", "lowpass", "encoder", "complementary", "kalman_per_cable", "kalman_joint")
