"""Series elastic actuator: spring torque (6.1) with servo saturation, and the test-rig torque (6.3).

τ = k Δθ (6.1), capped at the servo's stall torque (the torque the servo can hold the spring at);
τ_m = r f = a cos φ f (6.3): force f at the arm tip of length a, initial arm angle φ.
The tip force is read with the load-cell line Y = a_s X + b_s (4.1) of the calibration stage (X in kg).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.sensing.loadcell import LineFit


@dataclass(frozen=True)
class SeaRig:
    """A Type A / Type B test rig for (6.3): arm length a (m) and initial arm angle φ (rad)."""

    name: str
    arm_length: float
    arm_angle: float

    @property
    def lever(self) -> float:
        """r = a cos φ (Fig. 6.5)."""
        return self.arm_length * float(np.cos(self.arm_angle))


def sea_torque(deflection: np.ndarray, rate: float, stall_torque: float) -> np.ndarray:
    """Eq. (6.1) with saturation: τ = min(k Δθ, τ_stall) for Δθ ≥ 0 (rad → N·m)."""
    return np.minimum(rate * np.asarray(deflection, dtype=float), stall_torque)


def saturation_deflection(rate: float, stall_torque: float) -> float:
    """Deflection (rad) at which k Δθ reaches the stall torque."""
    return stall_torque / rate


def tip_force(torque: np.ndarray, rig: SeaRig) -> np.ndarray:
    """Force at the arm tip that (6.3) turns into ``torque``: f = τ / (a cos φ)."""
    return np.asarray(torque, dtype=float) / rig.lever


def measured_torque(raw: np.ndarray, sensor: LineFit, rig: SeaRig, gravity: float) -> np.ndarray:
    """Eq. (6.3) from raw load-cell readings: X = (Y − b)/a (kg), f = X g, τ_m = a cos φ f."""
    return rig.lever * sensor.invert(raw) * gravity


def expected_reading(torque: np.ndarray, sensor: LineFit, rig: SeaRig, gravity: float) -> np.ndarray:
    """Raw reading Y = a_s X + b_s the load cell would show under the tip force of ``torque``."""
    return sensor.predict(tip_force(torque, rig) / gravity)


def nrmse(rmse: float, torque_range: float) -> float:
    """RMSE normalised by the range (max − min) of the estimated torque, as in §6.1.2."""
    return rmse / torque_range


def published_line(a: float, b: float, rmse_x: float) -> LineFit:
    """The load-cell line from published parameters only (no raw data: no residuals).

    ``rmse_x`` is the published RMSE in X units (kg); LineFit holds it in Y units (counts), rmse = rmse_x |a|.
    """
    return LineFit(a=float(a), b=float(b), rmse=float(rmse_x) * abs(a), residuals=np.empty(0))
