"""The landing's spectral model of the ship (pipeline.landing.setup.ship_model) against the sea's component table
drawn directly (pipeline.motion.sea.components, unscaled): on a ``kind: ship`` trajectory the roll and pitch
amplitudes move with ship.rotation_scale once (they were scaled twice: the table generate returns is already
scaled)."""
from __future__ import annotations

import numpy as np
import pytest

from pipeline.landing.setup import ship_model
from pipeline.motion import sea
from pipeline.motion.params import ship_model as motion_ship_model
from tests.motion.conftest import load_preset

SEED = 7


@pytest.mark.parametrize("k", [1.0, 0.5])
def test_spectral_amplitudes_are_scaled_once(k):
    p = load_preset("perry_ss6")
    p["ship"]["rotation_scale"] = k
    hydro, (amp, omega_e) = ship_model(p, SEED)
    s = p["ship"]
    spectrum, ship, heading = motion_ship_model(p)
    raw = sea.components(spectrum, ship, heading, s["components"], SEED, s["sea"]["spreading_s"], bool(s["jitter"]))
    assert hydro is None
    np.testing.assert_allclose(amp, k * raw.amp[:, 3:5], rtol=1e-12)
    np.testing.assert_allclose(omega_e, raw.omega_e, rtol=1e-12)


def test_half_the_rotation_scale_halves_the_spectral_sigma():
    sigma = {}
    for k in (1.0, 0.5):
        p = load_preset("perry_ss6")
        p["ship"]["rotation_scale"] = k
        amp = ship_model(p, SEED)[1][0]
        sigma[k] = np.sqrt(0.5 * np.sum(amp ** 2, axis=0))          # the line spectrum's σ per angle
    np.testing.assert_allclose(sigma[0.5], 0.5 * sigma[1.0], rtol=1e-12)
