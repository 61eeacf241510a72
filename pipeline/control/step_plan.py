"""The actuator identification's desired-tension steps at home (pipeline/control/actuator.py), numpy only: the plant
group's config check (plant_config.PlantConfig, check_twin) refuses steps the fit or the rig cannot take, before any
stage, with the numbers the step test itself uses (one source).

At home the platform rests under τ₀, the seed's tension distribution of its weight (eq. 1.11, within the rig's
[τ_min, τ_max]); the steps go to τ₀ + a n and τ₀ + ``SLEW_FACTOR`` a n, n the internal-force direction (J n = 0,
every n_i > 0, max 1). Every desired tension of both steps must stay within [τ_min, τ_max] (the range every controller
keeps its commands in: no identification commands what the rig is not rated for), and the small step must move every
cable's desired tension by at least ``NOISE_SIGMAS`` standard deviations of its load cell (noise and quantisation):
the PID feeds back the load cell, and a step within its noise identifies the noise.
"""
from __future__ import annotations

import numpy as np

from pipeline.errors import ConfigError, require
from pipeline.rig.geometry import Rig
from pipeline.rig.kinematics import structure_matrix
from pipeline.rig.rotation import rotation_rpy
from pipeline.rig.statics import gravity_wrench, min_std_tensions, null_space

SLEW_FACTOR = 3.0
"""The large step is this many times the small one (with it the slew, if the actuators have one, shows). 3, not 4:
at the default 4 N a 4× step's desired tension reached 32.66 N at home on D0, above τ_max = 30 N (the twin does not
clip desired tensions); 3× peaks at 28.81 N. The small step, and with it the identified delay, lag and gain, is
unchanged."""
FIT_S = 2.0
"""The lag is fitted over this long after the step (s); each step response must be recorded at least this long."""
NOISE_SIGMAS = 3.0
"""The small step must move every cable's desired tension by at least this many σ of its load cell."""
KEY = "plant.step_amplitude_n"


def home_structure(rig: Rig) -> np.ndarray:
    """J (6, m) at home (kinematics.structure_matrix, eq. 1.3)."""
    return structure_matrix(rig, rig.home, rotation_rpy(rig.home_rpy))[0]


def internal_direction(rig: Rig) -> np.ndarray:
    """n (m,) in null(J) at home with every component > 0, max 1 (the projection of the ones onto null(J)).
    ValueError if the rig has none (then no step leaves the platform's wrench unchanged)."""
    V = null_space(home_structure(rig)[None])[0][0]
    n = V @ (V.T @ np.ones(rig.m))
    if not np.all(n > 1e-6 * np.max(np.abs(n))):
        raise ValueError(f"rig {rig.name}: no all-positive internal-force direction at home")
    return n / np.max(n)


def home_tensions(rig: Rig) -> np.ndarray:
    """τ₀ (m,): the tension distribution of the platform's weight at home (eq. 1.11)."""
    return min_std_tensions(home_structure(rig)[None], gravity_wrench(rig, rig.mass)[None], rig.tension_min,
                            rig.tension_max)[0]


def amplitudes(amplitude: float) -> np.ndarray:
    """The two step amplitudes (N): a and ``SLEW_FACTOR`` a."""
    return np.array([amplitude, SLEW_FACTOR * amplitude])


def check_amplitude(rig: Rig, amplitude: float, sigma: np.ndarray, sigma_source: str) -> None:
    """ConfigError naming plant.step_amplitude_n (module docstring) if a step's desired tension leaves
    [τ_min, τ_max] at home, or the small step moves some cable by less than ``NOISE_SIGMAS`` σ (sigma (m,) N, the
    load cells' standard deviation, named ``sigma_source`` in the message)."""
    try:
        n = internal_direction(rig)
    except ValueError as exc:
        raise ConfigError(f"{KEY}: {exc}: no identification step leaves the platform's wrench unchanged") from None
    tau0 = home_tensions(rig)
    lo, hi = np.broadcast_to(rig.tension_min, (rig.m,)), np.broadcast_to(rig.tension_max, (rig.m,))
    big = tau0 + SLEW_FACTOR * amplitude * n
    i = int(np.argmax(big - hi))
    most = float(np.min((hi - tau0) / (SLEW_FACTOR * n)))
    require(bool(np.all(big <= hi + 1e-9) and np.all(tau0 + amplitude * n >= lo - 1e-9)), KEY,
            f"{amplitude:g} N: the identification's large step ({SLEW_FACTOR:g} × it along null(J)) takes cable "
            f"{i + 1}'s desired tension to {big[i]:.2f} N at home (τ₀ {tau0[i]:.2f} N), above τ_max = {hi[i]:g} N; "
            f"at most {most:.3g} N on rig {rig.name}")
    floor = NOISE_SIGMAS * np.asarray(sigma, dtype=float) / n
    j = int(np.argmax(floor))
    require(amplitude >= floor[j], KEY,
            f"{amplitude:g} N moves cable {j + 1}'s desired tension by {amplitude * n[j]:.3g} N, under "
            f"{NOISE_SIGMAS:g} σ of its load cell (σ = {float(sigma[j]):.3g} N, {sigma_source}): the fit would "
            f"identify the noise; at least {floor[j]:.3g} N")
