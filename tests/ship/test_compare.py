"""pipeline.ship.compare: the BEM model beside the closed-form box-hull model, both at the ship's speed."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate

from pipeline.engine.config import compose_group
from pipeline.motion.params import ship_model
from pipeline.motion.rao import Ship, rao
from pipeline.ship import compare
from pipeline.ship.response import Coefficients, ShipModel

FINE = np.linspace(0.2, 2.0, 361)


def _toy() -> ShipModel:
    """Any well-posed 6-DOF model (the BEM side is not under test here): constant A, B, F, springs on every DOF."""
    w, mu = np.linspace(0.2, 2.0, 10), np.array([0.0, np.pi])
    eye = np.broadcast_to(np.eye(6), (w.size, 6, 6))
    c = Coefficients(w, mu, 1e5 * eye, 1e5 * eye, np.full((w.size, mu.size, 6), 1e5 + 0j))
    return ShipModel(c, 1e6 * np.eye(6), 1e6 * np.eye(6), 1e5 * np.eye(6))


def test_the_closed_form_is_evaluated_at_the_given_speed_not_the_presets():
    """perry_ss6 carries its own vessel speed (5.14 m/s); the comparison must be at the ship config's speed_mps.
    At 0 m/s the closed form's roll σ is √∫|H_φ(ω, μ)|² S(ω) dω of the box RAO at zero speed (pipeline.motion.rao,
    scipy quad over ω), whatever speed the preset holds."""
    preset = compose_group("trajectory", "perry_ss6")
    assert preset["ship"]["vessel"]["speed_mps"] > 0
    spectrum, box, mu = ship_model(preset)
    still = Ship(box.length, box.beam, box.draft, 0.0, box.modes)

    def roll2(w: float) -> float:
        return abs(rao(np.array([w]), np.array([mu]), still)[0, 3]) ** 2 * float(spectrum(np.array([w]))[0])

    var, _ = integrate.quad(roll2, 1e-3, 20.0, limit=400, points=[spectrum.omega_p, 2 * np.pi / 10.0])
    expected = float(np.rad2deg(np.sqrt(var)))
    at_rest = compare.per_dof(_toy(), preset, FINE, 0.0)
    assert at_rest["roll"]["closed_form_std"] == pytest.approx(expected, rel=0.01)
    moving = compare.per_dof(_toy(), preset, FINE, 5.14)["roll"]["closed_form_std"]
    assert abs(moving / expected - 1.0) > 0.05       # the speed matters: the test can tell the two apart
    assert compare.closed_form(preset, 0.0)[1].speed == 0.0
