"""Forecasting the deck attitude over the descent from the camera estimates (quiescent-period prediction).

Each angle y (roll, pitch) is a linear Gaussian state-space model x_{k+1} = A x_k + w_k (w ~ N(0, Q)),
z_k = H x_k + v_k (v ~ N(0, r)), run through the Kalman filter at the camera rate; the h-step forecast is
H Aʰ x̂ with variance H (Aʰ P Aʰᵀ + Σ_{j<h} Aʲ Q Aʲᵀ) Hᵀ. Two models, p states each:

- ``spectral`` — the ship's spectral model: the deck angle's spectrum (the wave components' response amplitudes A_i
  at encounter frequencies |ω_e,i|: a spectrum through the RAOs, no phases) cut into p/2 bands of equal variance,
  each a damped oscillator ÿ + 2ζω ẏ + ω² y = white noise with the band's variance σ² (q_c = 4ζω³σ²),
  ω its variance-weighted RMS frequency and ζ half its relative width; discretised exactly (Van Loan 1978);
- ``ar`` — an AR(p) model y_k = Σ a_i y_{k−i} + w fitted online (Yule–Walker on the sample autocovariance of the
  estimate history, once it has ``min_frames`` frames, refitted every 10 frames), in companion form.
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import expm, solve_discrete_lyapunov, solve_toeplitz

from pipeline.errors import ConfigError

REFIT_FRAMES = 10
"""The online AR model is refitted every this many frames."""


def yule_walker(acov: np.ndarray, p: int) -> tuple[np.ndarray, float]:
    """AR(p) coefficients and innovation variance from autocovariances R(0..p): R a = r, q = R(0) − aᵀ r."""
    a = solve_toeplitz(acov[:p], acov[1:p + 1])
    return a, float(max(acov[0] - a @ acov[1:p + 1], 1e-12 * acov[0]))


def sample_acov(y: np.ndarray, p: int) -> np.ndarray:
    """Biased sample autocovariance R(0..p) of the finite values' mean-removed series (missing frames dropped)."""
    y = y[np.isfinite(y)]
    y = y - y.mean()
    n = len(y)
    return np.array([y[: n - k] @ y[k:] / n for k in range(p + 1)])


def ar_model(a: np.ndarray, q: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Companion form (A, Q, H) of an AR model."""
    p = len(a)
    A = np.zeros((p, p))
    A[0] = a
    A[1:, :-1] = np.eye(p - 1)
    Q = np.zeros((p, p))
    Q[0, 0] = q
    H = np.zeros(p)
    H[0] = 1.0
    return A, Q, H


def bands(amp: np.ndarray, omega_e: np.ndarray, n: int) -> list[tuple[float, float, float]]:
    """(ω, ζ, σ²) of ``n`` equal-variance bands of the line spectrum Σ ½ A_i² δ(ω − |ω_e,i|)."""
    w = np.abs(omega_e)
    order = np.argsort(w)
    w, var = w[order], 0.5 * amp[order] ** 2
    cum = np.cumsum(var) / var.sum()
    edges = np.searchsorted(cum, np.linspace(0, 1, n + 1)[1:-1])
    out = []
    for idx in np.split(np.arange(len(w)), edges):
        if idx.size == 0 or var[idx].sum() <= 0:
            continue
        v = var[idx]
        om = float(np.sqrt((v * w[idx] ** 2).sum() / v.sum()))
        width = float(w[idx].max() - w[idx].min()) if idx.size > 1 else 0.02 * om
        out.append((om, float(np.clip(0.5 * width / om, 0.01, 0.5)), float(v.sum())))
    return out


def oscillators(modes: list[tuple[float, float, float]], dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact discretisation (A, Q, H) of independent oscillators [y, ẏ] driven by white noise (module docstring)."""
    m = len(modes)
    A, Q, H = np.zeros((2 * m, 2 * m)), np.zeros((2 * m, 2 * m)), np.zeros(2 * m)
    for i, (om, z, var) in enumerate(modes):
        F = np.array([[0.0, 1.0], [-om * om, -2 * z * om]])
        G = np.array([[0.0, 0.0], [0.0, 4 * z * om**3 * var]])
        M = expm(np.block([[-F, G], [np.zeros((2, 2)), F.T]]) * dt)      # Van Loan
        Ad = M[2:, 2:].T
        s = slice(2 * i, 2 * i + 2)
        A[s, s], Q[s, s] = Ad, Ad @ M[:2, 2:]
        H[2 * i] = 1.0
    return A, 0.5 * (Q + Q.T), H


def stationary(A: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The state covariance P = A P Aᵀ + Q of the stationary process (the prior before any frame)."""
    return np.asarray(solve_discrete_lyapunov(A, Q))


class Kalman:
    """The Kalman filter and h-step predictor of one angle's model (A, Q, H), measurement variance r."""

    def __init__(self, A: np.ndarray, Q: np.ndarray, H: np.ndarray, r: float, P0: np.ndarray | None = None) -> None:
        self.r = float(r)
        self.set_model(A, Q, H)
        self.x = np.zeros(len(H))
        self.P = stationary(A, Q) if P0 is None else P0.copy()

    def set_model(self, A: np.ndarray, Q: np.ndarray, H: np.ndarray) -> None:
        self.A, self.Q, self.H = A, Q, H
        self._ahead: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._path: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def update(self, z: float) -> None:
        """Predict one step, then correct with the measurement z (skipped when NaN: a frame without an estimate)."""
        self.x = self.A @ self.x
        self.P = self.A @ self.P @ self.A.T + self.Q
        if np.isfinite(z):
            Ph = self.P @ self.H
            k = Ph / (self.H @ Ph + self.r)
            self.x = self.x + k * (z - self.H @ self.x)
            self.P = self.P - np.outer(k, Ph)

    def predict(self, h: int) -> tuple[float, float]:
        """Forecast of y_{k+h} and its standard deviation."""
        if h not in self._ahead:
            Ah, S = np.eye(len(self.H)), np.zeros_like(self.Q)
            for _ in range(h):
                S = self.A @ S @ self.A.T + self.Q
                Ah = self.A @ Ah
            self._ahead[h] = (Ah, S)
        Ah, S = self._ahead[h]
        g = self.H @ Ah
        return float(g @ self.x), float(np.sqrt(max(g @ self.P @ g + self.H @ S @ self.H, 0.0)))


    def path(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Joint forecast of y_k … y_{k+n} (k: now): mean C x̂ and covariance C P Cᵀ + N, C_j = H Aʲ,
        N_jl = H A^{l−j} S_j Hᵀ for l ≥ j, S_j = Σ_{i<j} Aⁱ Q Aⁱᵀ (the process noise between k and k + j)."""
        if n not in self._path:
            C = np.empty((n + 1, len(self.H)))
            C[0] = self.H
            for j in range(n):
                C[j + 1] = C[j] @ self.A
            N = np.zeros((n + 1, n + 1))
            S = np.zeros_like(self.Q)
            for j in range(1, n + 1):
                S = self.A @ S @ self.A.T + self.Q
                N[j, j:] = C[: n + 1 - j] @ S @ self.H
            self._path[n] = (C, np.triu(N) + np.triu(N, 1).T)
        C, N = self._path[n]
        return C @ self.x, C @ self.P @ C.T + N


def normalised_errors(fc: Forecaster, y: np.ndarray, n: int) -> np.ndarray:
    """Feed fc the series y (K, 2) frame by frame; at each frame k with a model and n frames ahead, the path
    forecast's errors over y_k … y_{k+n} divided by their predicted standard deviations: (frames, 2, n + 1). Frame 0
    of a path is the filtered present (variance from the measurement noise only) and is left NaN where σ = 0."""
    out = []
    for k in range(len(y) - n):
        fc.update(y[k])
        paths = fc.path(n)
        if paths is None:
            continue
        e = np.empty((2, n + 1))
        for i, (m, c) in enumerate(paths):
            sd = np.sqrt(np.clip(np.diag(c), 0.0, None))
            e[i] = np.where(sd > 0, (y[k:k + n + 1, i] - m) / np.where(sd > 0, sd, 1.0), np.nan)
        out.append(e)
    return np.array(out).reshape(-1, 2, n + 1)


def calibration(z: np.ndarray) -> np.ndarray:
    """The covariance scale (2, n + 1) from normalised errors z (frames, 2, n + 1): their RMS per angle and horizon
    (σ × scale is then the RMS error on those frames: normalised errors of RMS 1). Where σ = 0 on every frame (no
    normalised error: the filtered present without measurement noise) the scale is 1: it multiplies a zero σ, and a
    NaN there would turn the path covariance's whole row NaN. No frame at all: ConfigError naming
    landing.forecast.ar_min_frames (the only forecaster without a path from the first frame is the online AR)."""
    if z.shape[0] == 0:      # pipeline.landing.setup.build refuses this first (an AR wait < ar_min_frames)
        raise ConfigError("landing.forecast.ar_min_frames: the forecast calibration has no frame with a forecast "
                          "path (the hover's frames are fewer than the forecaster's start-up); lower it or wait "
                          "longer (landing.hover.max_wait_s)")
    n = np.sum(np.isfinite(z), axis=0)
    return np.where(n > 0, np.sqrt(np.nansum(z * z, axis=0) / np.maximum(n, 1)), 1.0)


Model = tuple[tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
"""((A, Q, H), the stationary P) of one angle."""
_SPECTRAL: dict[tuple, list[Model]] = {}


def spectral_models(spectral: tuple[np.ndarray, np.ndarray], p: int, dt: float) -> list[Model]:
    """The roll and pitch oscillator models ((A, Q, H), stationary P) of the spectral model, built once per process
    for a given spectrum, p and dt (they depend on nothing else)."""
    key = (spectral[0].tobytes(), spectral[1].tobytes(), p, dt)
    if key not in _SPECTRAL:
        amp, omega_e = spectral
        models = [oscillators(bands(amp[:, i], omega_e, max(1, p // 2)), dt) for i in range(2)]
        _SPECTRAL[key] = [(m, stationary(m[0], m[1])) for m in models]
    return _SPECTRAL[key]


class Forecaster:
    """Roll and pitch forecasters fed one frame estimate at a time: ``update(rpy)``, ``predict(h) -> (mean (2,),
    std (2,))``, or None while the online AR model has too little history."""

    def __init__(self, kind: str, p: int, r: float, min_frames: int, spectral: tuple[np.ndarray, np.ndarray],
                 dt: float, scale: np.ndarray | None = None) -> None:
        self.kind, self.p, self.r, self.min_frames = kind, p, r, min_frames
        self.scale = scale
        self.history: list[np.ndarray] = []
        self.filters: list[Kalman] | None = None
        if kind == "spectral":
            self.filters = [Kalman(A, Q, H, r, P0) for (A, Q, H), P0 in spectral_models(spectral, p, dt)]

    def _fit(self) -> None:
        H = np.array(self.history)
        models = [ar_model(*yule_walker(sample_acov(H[:, i], self.p), self.p)) for i in range(2)]
        if self.filters is None:
            self.filters = [Kalman(*m, self.r) for m in models]
            for z in H:                                                      # filter the history once
                for f, zi in zip(self.filters, z, strict=False):
                    f.update(zi)
        else:
            for f, m in zip(self.filters, models, strict=True):
                f.set_model(*m)

    def update(self, rpy: np.ndarray) -> None:
        z = np.asarray(rpy, float)[:2]
        self.history.append(z)
        if self.kind == "ar":
            n = len(self.history)
            if n >= self.min_frames and (self.filters is None or n % REFIT_FRAMES == 0):
                fresh = self.filters is None
                self._fit()
                if fresh:
                    return
        if self.filters is not None:
            for f, zi in zip(self.filters, z, strict=True):
                f.update(zi)

    def path(self, n: int) -> list[tuple[np.ndarray, np.ndarray]] | None:
        """Roll's and pitch's joint forecasts over the next n frames (Kalman.path), None without a model yet; with
        ``scale`` (2, n + 1) the covariance calibrated, D Σ D with D = diag(scale[angle]) (calibrate)."""
        if self.filters is None:
            return None
        out = [f.path(n) for f in self.filters]
        if self.scale is None:
            return out
        return [(m, c * np.outer(s, s)) for (m, c), s in zip(out, self.scale, strict=True)]

    def predict(self, h: int) -> tuple[np.ndarray, np.ndarray] | None:
        if self.filters is None:
            return None
        out = [f.predict(h) for f in self.filters]
        return np.array([o[0] for o in out]), np.array([o[1] for o in out])
