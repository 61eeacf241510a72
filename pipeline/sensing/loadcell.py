"""Load-cell calibration by linear least squares, eqs. (4.1)–(4.4), with leave-one-out outlier flags."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LineFit:
    """Y = a X + b (4.1); ``rmse`` in Y units, ``rmse_x`` the same error expressed in X units."""

    a: float
    b: float
    rmse: float
    residuals: np.ndarray

    @property
    def rmse_x(self) -> float:
        return self.rmse / abs(self.a)

    def predict(self, x: np.ndarray | float) -> np.ndarray:
        return self.a * np.asarray(x, dtype=float) + self.b

    def invert(self, y: np.ndarray | float) -> np.ndarray:
        """X from a reading Y: (Y − b) / a."""
        return (np.asarray(y, dtype=float) - self.b) / self.a


def fit_line(x: np.ndarray, y: np.ndarray) -> LineFit:
    """Closed-form least squares (4.4): a = (nΣXY − ΣXΣY)/(nΣX² − (ΣX)²), b = (ΣY − aΣX)/n."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = x.size
    if n < 2 or x.shape != y.shape:
        raise ValueError(f"need at least two (x, y) pairs of equal length, got {x.shape} and {y.shape}")
    den = n * np.sum(x * x) - np.sum(x) ** 2
    if den == 0:
        raise ValueError("all x are equal: the slope is undetermined")
    a = (n * np.sum(x * y) - np.sum(x) * np.sum(y)) / den
    b = (np.sum(y) - a * np.sum(x)) / n
    residuals = y - (a * x + b)
    return LineFit(float(a), float(b), float(np.sqrt(np.mean(residuals**2))), residuals)


def loo_errors(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Leave-one-out error of each point in X units: X_i − (Y_i − b₋ᵢ)/a₋ᵢ, fit without point i."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    errors = np.empty_like(x)
    for i in range(x.size):
        keep = np.arange(x.size) != i
        fit = fit_line(x[keep], y[keep])
        errors[i] = fit.invert(y[i]) - x[i]
    return errors


def find_outliers(x: np.ndarray, y: np.ndarray, z: float = 3.5) -> np.ndarray:
    """Mask of points whose leave-one-out error lies more than ``z`` robust SDs (1.4826·MAD) from the median.

    One pass: with the few points of a calibration table, repeated passes shrink the MAD and flag good points.
    """
    err = loo_errors(x, y)
    dev = np.abs(err - np.median(err))
    scale = 1.4826 * np.median(dev)
    return dev > z * scale if scale > 0 else np.zeros(dev.shape, dtype=bool)
