"""Tension sensing and fusion on the hardware twin (seed §4.2–4.3, §8.1): gearmotors, elastic cables, load cells,
encoder forward kinematics, complementary and Kalman tension estimators, per-motor PID."""
