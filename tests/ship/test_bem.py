"""capytaine as pipeline/ship sets it up, against published and limiting solutions."""
from __future__ import annotations


import numpy as np
import pandas as pd
import pytest

from pipeline.engine.artifacts import ROOT
from pipeline.engine.config import compose_group
from pipeline.errors import ConfigError
from pipeline.ship import bem, hydro, vessel
from pipeline.ship.response import Coefficients

HULME = ROOT / "data" / "paper" / "hydro_hulme1982_heave.csv"


def test_hemisphere_heave_matches_hulme_1982_within_5_percent():
    """A floating hemisphere's heave added mass and damping (the stage's mesh resolution and lid) against
    Hulme's Table 1 at five tabulated ka ≤ 3 (the hull's grid reaches ka = ω²(B/2)/g = 2.8; the stage checks all
    eighteen, metrics hydro.validation.hemisphere)."""
    ship = compose_group("ship", "ffg7")
    ref = pd.read_csv(HULME, comment="#")
    ref = ref[ref["ka"].isin([0.1, 0.5, 1.0, 2.0, 3.0])]
    assert len(ref) == 5
    a, b = bem.hemisphere_heave(1.0, tuple(ship["validation"]["hemisphere_resolution"]), ref["ka"].to_numpy(),
                                1025.0, 9.80665, 2)
    assert np.max(np.abs(a / ref["added_mass"].to_numpy() - 1)) < 0.05
    assert np.max(np.abs(b / ref["damping"].to_numpy() - 1)) < 0.05


@pytest.fixture(scope="module")
def ffg7():
    ship = compose_group("ship", "ffg7")
    return ship, vessel.build(ship)


def test_long_wave_limits_within_2_percent(ffg7):
    """RAOs at ω = 0.03 rad/s (λ = 68 km): heave → 1, pitch → i k cos μ, roll → −i k sin μ (complex, so a sign or
    phase-convention error fails too)."""
    ship, v = ffg7
    err = hydro.long_wave(v, ship)
    assert max(err.values()) < 0.02, err


@pytest.mark.parametrize("heading", [135.0, 225.0, 315.0])
def test_long_wave_limits_hold_past_180_degrees(ffg7, heading):
    """The model spans [0, 180°] and mirrors headings past it, so at 225° and 315° the check must solve 135° and
    45° and compare the mirrored response with the limits at μ itself (pitch i k cos μ, roll −i k sin μ): within
    2 % as at 45°. Before, it solved [0, μ] and the model read that grid as [0, π]: largest error 1.6 at 225°, 1.1
    at 315°."""
    ship, v = ffg7
    ship = {**ship, "bem": {**ship["bem"], "long_wave_heading_deg": heading}}
    err = hydro.long_wave(v, ship)
    assert max(err.values()) < 0.02, err


def test_the_hemisphere_table_below_its_first_ka_is_refused():
    """Hulme's table starts at ka = 0.05 and has 18 entries up to ka = 3: ka_max below 0.05 leaves nothing to
    compare, refused (naming the key) before any BEM solve."""
    assert len(hydro.hemisphere_reference(HULME, 3.0)) == 18
    assert hydro.hemisphere_reference(HULME, 0.05)["ka"].tolist() == [0.05]
    with pytest.raises(ConfigError, match=r"^ship\.validation\.ka_max: 0\.01 is below the first tabulated ka 0\.05"):
        hydro.hemisphere_reference(HULME, 0.01)


def test_a_grid_missing_the_roll_resonance_is_refused(ffg7):
    """Lightly damped roll (ζ_v = 0.01) needs a spacing ≤ ζω_φ ≈ 0.006 rad/s there: a 6-point grid is refused, and
    so is a grid above the resonance."""
    ship, v = ffg7
    ship = {**ship, "hull": {**ship["hull"], "roll_damping_ratio": 0.01}}
    c = bem.coefficients(bem.solve(v.body, np.linspace(0.2, 2.0, 6), np.deg2rad([0.0, 180.0]), v.rho, v.g, 2))
    with pytest.raises(ConfigError, match=r"^ship\.bem\.omega_rad_s: spacing .* roll resonance"):
        hydro.check_roll_resolved(hydro._model(v, c, ship))
    above = Coefficients(c.omega[2:], c.heading, c.added_mass[2:], c.damping[2:], c.excitation[2:])
    with pytest.raises(ConfigError, match=r"^ship\.bem\.omega_rad_s: the grid .* does not contain the roll"):
        hydro.check_roll_resolved(hydro._model(v, above, ship))


def test_headings_past_180_are_the_mirror_of_a_direct_solve(ffg7):
    """The model's excitation at μ = 300° (mirrored from 60°: sway, roll, yaw reversed) against capytaine solving
    μ = 300° itself."""
    ship, v = ffg7
    w = np.array([0.5, 0.9])
    direct = bem.coefficients(bem.solve(v.body, w, np.deg2rad([60.0, 300.0]), v.rho, v.g, 2))
    mirrored = hydro._model(v, direct, ship).excitation(w, np.deg2rad([300.0, 300.0]))
    np.testing.assert_allclose(mirrored, direct.excitation[:, 1], rtol=1e-3, atol=1e-4 * np.abs(direct.excitation).max())
