"""Model S4 pipe-inspection robot (seed Ch. 6): statics, series elastic actuator, Pinocchio checks."""
