"""Irregular-sea ship motion by superposition of N regular wave components (linear seakeeping).

Discretisation: N log-spaced bins [ω_i⁻, ω_i⁺] over the spectrum's band (:meth:`WaveSpectrum.band`); one
frequency per bin, uniformly random inside it when ``jitter`` (so the record never repeats), with
amplitude a_i = √(2 S(ω_i) Δω_i), Δω_i = ω_i⁺ − ω_i⁻, and a random phase ε_i ~ U[0, 2π). H_s = 4 √(Σ a_i²/2).
Short-crested seas use the single-summation method: component i travels in the mean direction plus θ_i
drawn from the cos-2s spreading function, so each frequency carries all its energy in one direction and
the point spectrum is kept exactly.

Response (Price & Bishop 1974; Fossen 2011 ch. 8; Lloyd 1989): DOF j is
    x_j(t) = Σ_i A_ij cos(ω_e,i t + φ_ij),  A_ij = s_j a_i |H_j(ω_i, μ_i)|,  φ_ij = ε_i + arg H_j,
with the signed encounter frequencies ω_e,i (:mod:`pipeline.motion.rao`) and s_j the model scale (1/100 for
translations, 1 for rotations in the paper). Velocity −Σ A ω_e sin(·) and acceleration −Σ A ω_e² cos(·)
are analytic. The record is multiplied by the C² fade of :mod:`pipeline.motion.window` (motion starts and
ends at the home pose at rest) and followed by the rest. The component table (ω, Δω, ω_e, μ, a, ε and
A_ij, φ_ij) reproduces the output exactly through :func:`realise`.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np
import pandas as pd

from pipeline.motion import window
from pipeline.motion.rao import encounter_frequency
from pipeline.motion.spectrum import WaveSpectrum, sample_cos2s
from pipeline.motion.trajectory import DOFS, Trajectory, time_grid


class Responder(Protocol):
    """Anything with a speed (m/s) and complex RAOs ``response(omega, heading) -> (n, 6)``."""

    @property
    def speed(self) -> float: ...

    def response(self, omega: np.ndarray, heading: np.ndarray) -> np.ndarray: ...


_SCALARS = ("omega", "d_omega", "omega_e", "heading", "wave_amp", "wave_phase")


@dataclass(frozen=True)
class Components:
    """The N components: wave frequency, bin width, encounter frequency (rad/s), direction μ (rad), wave
    amplitude (m) and phase (rad), and per DOF amplitude ``amp`` (N, 6) (m or rad) and phase (N, 6)."""

    omega: np.ndarray
    d_omega: np.ndarray
    omega_e: np.ndarray
    heading: np.ndarray
    wave_amp: np.ndarray
    wave_phase: np.ndarray
    amp: np.ndarray
    phase: np.ndarray

    @property
    def hs(self) -> float:
        """Significant wave height recovered from the amplitudes, 4 √(Σ a²/2)."""
        return float(4.0 * np.sqrt(0.5 * np.sum(self.wave_amp**2)))

    def std(self) -> np.ndarray:
        """Standard deviation of each DOF of the (unfaded) realisation, √(Σ A²/2) (6,)."""
        return np.sqrt(0.5 * np.sum(self.amp**2, axis=0))

    def to_frame(self) -> pd.DataFrame:
        data = {name: getattr(self, name) for name in _SCALARS}
        for j, dof in enumerate(DOFS):
            data[f"amp_{dof}"] = self.amp[:, j]
            data[f"phase_{dof}"] = self.phase[:, j]
        return pd.DataFrame(data)

    @classmethod
    def from_frame(cls, df: pd.DataFrame) -> Components:
        amp = df[[f"amp_{d}" for d in DOFS]].to_numpy(dtype=float)
        phase = df[[f"phase_{d}" for d in DOFS]].to_numpy(dtype=float)
        return cls(**{name: df[name].to_numpy(dtype=float) for name in _SCALARS}, amp=amp, phase=phase)


def frequencies(band: tuple[float, float], n: int, u: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Component frequencies and bin widths over log-spaced bins; ``u`` ∈ [0,1) places ω_i in its bin
    (uniformly in ω, so that E[S(ω_i)] Δω_i = ∫_bin S dω), None at the bin's midpoint."""
    edges = np.geomspace(band[0], band[1], n + 1)
    width = np.diff(edges)
    return edges[:-1] + (np.full(n, 0.5) if u is None else u) * width, width


def components(spectrum: WaveSpectrum, ship: Responder, heading: float, n: int, seed: int,
               spreading_s: float | None = None, jitter: bool = True,
               scale: np.ndarray | None = None) -> Components:
    """Draw the N components for ``seed`` (independent streams for frequencies, phases, directions); ``ship``
    gives the RAOs (``ship.response(ω, μ)``: the closed-form :class:`~pipeline.motion.rao.Ship`, or a BEM model's
    point response, pipeline.ship.deck) and the speed of the encounter frequency; ``scale`` (6,): factors on the
    responses per DOF (None: 1)."""
    scale = np.ones(6) if scale is None else scale
    if n < 1:
        raise ValueError(f"components: need n >= 1, got {n}")
    r_freq, r_phase, r_dir = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3))
    omega, d_omega = frequencies(spectrum.band(), n, r_freq.random(n) if jitter else None)
    wave_amp = np.sqrt(2.0 * spectrum(omega) * d_omega)
    wave_phase = r_phase.uniform(0.0, 2.0 * np.pi, n)
    mu = np.full(n, float(heading))
    if spreading_s is not None:
        mu = mu + sample_cos2s(r_dir.random(n), spreading_s)
    h = ship.response(omega, mu) * np.asarray(scale, dtype=float)
    return Components(omega, d_omega, encounter_frequency(omega, ship.speed, mu), mu, wave_amp, wave_phase,
                      wave_amp[:, None] * np.abs(h), wave_phase[:, None] + np.angle(h))


def realise(comp: Components, t: np.ndarray, chunk: int = 4096) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x, ẋ, ẍ (len(t), 6) of Σ_i A_ij cos(ω_e,i t + φ_ij), without fade, in blocks of ``chunk`` samples:
    e^{iω(t_s + τ)} = e^{iω t_s} e^{iωτ}, the offsets' phasors e^{iωτ} computed once and reused by every block
    whose offsets t − t_s are the first block's (a uniform grid, to 64 ulp of the largest |t|: a phase error
    below 64 ε ω_max max|t|), else computed for that block."""
    t = np.asarray(t, dtype=float)
    c = comp.amp * np.exp(1j * comp.phase)
    we = comp.omega_e[:, None]
    coef = np.concatenate([c, 1j * we * c, -(we**2) * c], axis=1)
    out = np.empty((t.size, 18))
    if t.size == 0:
        return out[:, :6], out[:, 6:12], out[:, 12:]
    tau = t[:chunk] - t[0]
    rotor = np.exp(1j * np.outer(tau, comp.omega_e))
    atol = 64.0 * np.finfo(float).eps * float(np.max(np.abs(t)))
    for start in range(0, t.size, chunk):
        offsets = t[start:start + chunk] - t[start]
        n = offsets.size
        phasors = rotor[:n] if np.allclose(offsets, tau[:n], rtol=0.0, atol=atol) \
            else np.exp(1j * np.outer(offsets, comp.omega_e))
        out[start:start + n] = (phasors @ (np.exp(1j * comp.omega_e * t[start])[:, None] * coef)).real
    return out[:, :6], out[:, 6:12], out[:, 12:]


def elevation(comp: Components, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Wave elevation η and η̇ at a fixed point (the earth-frame origin) — for checking the spectrum."""
    arg = np.outer(np.asarray(t, dtype=float), comp.omega) + comp.wave_phase
    return np.cos(arg) @ comp.wave_amp, -np.sin(arg) @ (comp.wave_amp * comp.omega)


def faded(comp: Components, duration: float, rest: float, dt: float, ramp: float,
          name: str) -> Trajectory:
    """The trajectory of a component table: realisation × fade on [0, duration], then rest."""
    t = time_grid(duration, rest, dt)
    pose, vel, acc = window.apply(window.fade(t, duration, ramp), *realise(comp, t))
    return Trajectory(t, pose, vel, acc, name)


def ship_motion(comp: Components, duration: float, rest: float, dt: float, ramp: float, name: str,
                target_range: np.ndarray | None = None) -> tuple[Trajectory, Components, np.ndarray]:
    """Trajectory of ``comp``; with ``target_range`` (6,) every DOF is rescaled so that its peak-to-peak
    equals the target (the gain is returned and folded into the returned table's amplitudes)."""
    traj = faded(comp, duration, rest, dt, ramp, name)
    gains = np.ones(6)
    if target_range is not None:
        ptp = traj.peak_to_peak()
        if np.any(ptp <= 0):
            raise ValueError(f"ship_motion: cannot rescale a DOF that does not move (peak-to-peak {ptp})")
        gains = np.asarray(target_range, dtype=float) / ptp
        comp = replace(comp, amp=comp.amp * gains)
        traj = faded(comp, duration, rest, dt, ramp, name)
    return traj, comp, gains
