import math

import pytest

from pipeline.s4.spring import TorsionSpring, active_coils, readings, solve_for, spring_rate

TABLE_6_2 = TorsionSpring(2.0684e11, 0.0029, 0.0219, 5.25, 0.1016)


def test_active_coils():
    assert active_coils(TABLE_6_2) == pytest.approx(5.25 + 0.1016 / (3 * math.pi * 0.0029))


def test_rate_as_printed_is_not_the_papers():
    assert spring_rate(TABLE_6_2) == pytest.approx(1.1640, abs=5e-5)
    assert spring_rate(TABLE_6_2) / 1.2005 - 1 == pytest.approx(-0.0304, abs=5e-4)


def test_readings():
    rates = {r.name: r.rate for r in readings(TABLE_6_2)}
    assert rates["no end correction: N_a = N"] == pytest.approx(1.988, abs=1e-3)
    assert rates["Shigley 10.8 per turn ÷ 2π, N_a as printed"] == pytest.approx(1.0978, abs=1e-4)
    closest = min(rates.items(), key=lambda kv: abs(kv[1] - 1.2005))
    assert closest[0].startswith("wire d = 0.115 in") and closest[1] == pytest.approx(1.2005, rel=1e-3)


@pytest.mark.parametrize("field", ["youngs_modulus", "wire_diameter", "mean_diameter", "coils", "leg_length"])
def test_solve_for_reproduces_the_target(field):
    from dataclasses import replace
    value = solve_for(TABLE_6_2, field, 1.2005)
    assert spring_rate(replace(TABLE_6_2, **{field: value})) == pytest.approx(1.2005, rel=1e-9)


def test_solve_for_unknown_field():
    with pytest.raises(ValueError, match="unknown spring field"):
        solve_for(TABLE_6_2, "colour", 1.0)
