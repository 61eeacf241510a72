"""The ship group's config checks (pipeline/ship/config.py) that need no mesh: one line naming the key."""
from __future__ import annotations

import pytest

from pipeline.engine.config import compose_group
from pipeline.errors import ConfigError


@pytest.mark.parametrize("heading", ["0.0", "90.0", "180.0", "270.0"])
def test_a_long_wave_heading_on_an_axis_is_refused(heading):
    """At a multiple of 90° the pitch limit i k cos μ or the roll limit −i k sin μ is 0, so |H/H_∞ − 1| is
    undefined (0°: NaN from a duplicate heading grid; 90°, 180°: ≈ 1e12)."""
    with pytest.raises(ConfigError, match=r"^ship\.bem\.long_wave_heading_deg: must not be a multiple of 90") as e:
        compose_group("ship", "ffg7", f"bem.long_wave_heading_deg={heading}")
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("heading", ["1.0", "135.0", "225.0", "315.0", "359.0"])
def test_long_wave_headings_off_the_axes_are_accepted(heading):
    assert compose_group("ship", "ffg7", f"bem.long_wave_heading_deg={heading}")["bem"]["long_wave_heading_deg"] \
        == float(heading)


def test_a_frequency_grid_from_zero_is_refused():
    """capytaine's diffraction at ω = 0 is NaN: the grid must start above 0 (0.2 rad/s by default)."""
    with pytest.raises(ConfigError, match=r"^ship\.bem\.omega_rad_s: must be \[min, max, count\] with 0\.0 < min") as e:
        compose_group("ship", "ffg7", "bem.omega_rad_s=[0.0,2.0,46]")
    assert "\n" not in str(e.value)
    assert compose_group("ship", "ffg7", "bem.omega_rad_s=[0.01,2.0,46]")["bem"]["omega_rad_s"][0] == 0.01


def test_the_hydro_grid_refuses_a_zero_frequency_but_not_a_zero_heading():
    from pipeline.ship import hydro

    with pytest.raises(ConfigError, match=r"^ship\.bem\.omega_rad_s: must be \[min, max, count\] with 0 < min"):
        hydro.grid([0.0, 2.0, 46], "ship.bem.omega_rad_s", positive=True)
    assert hydro.grid([0.0, 180.0, 13], "ship.bem.heading_deg")[1] == 15.0


@pytest.mark.parametrize("dt, ok", [("7.2", True), ("7.3", False), ("7200.0", False), ("10000", False)])
def test_the_rms_record_needs_1000_samples(dt, ok):
    """rms_record_s 7200 s: 7.2 s gives 1000 samples (np.arange(0, 7200, 7.2)), 7.3 s 987, dt >= the record one."""
    override = f"deck.rms_dt_s={dt}"
    if ok:
        assert compose_group("ship", "ffg7", override)["deck"]["rms_dt_s"] == float(dt)
        return
    with pytest.raises(ConfigError, match=r"^ship\.deck\.rms_dt_s: .* fewer than 1000") as e:
        compose_group("ship", "ffg7", override)
    assert "\n" not in str(e.value)


def test_the_ffg7_displacement_is_4100_long_tons_in_tonnes():
    """Jane's 4,100 long tons: 1 long ton = 2240 lb × 0.45359237 kg/lb = 1016.05 kg, so 4165.8 t (the key is in t)."""
    assert compose_group("ship", "ffg7")["hull"]["displacement_t"] == pytest.approx(4100 * 2240 * 0.45359237 / 1000,
                                                                                     abs=0.5)
