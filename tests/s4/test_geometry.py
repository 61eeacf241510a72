import math

import pytest

from pipeline.s4.geometry import arm_angle_for_pipe, params_from_dict


def test_table_6_4_in_si(params):
    assert params.mass == 0.95 and params.drive_radius == 0.05 and params.control_radius == 0.035
    assert math.degrees(params.arm_angle) == pytest.approx(0.63)
    assert math.degrees(params.control_angle) == pytest.approx(75.0)


def test_levers(params):
    assert params.c1 == pytest.approx(0.09218 * math.cos(math.radians(0.63)))
    assert params.c2 == pytest.approx(0.05 + 0.09218 * math.sin(math.radians(0.63)))
    assert params.c3 == pytest.approx(0.02292 + 0.06775)
    assert params.c4 == pytest.approx(params.c3 + params.c1)
    assert params.c5 == pytest.approx(0.06775 + 0.035 * math.cos(math.radians(75)))


def test_table_distances_vs_geometry(params):
    # d2 ≈ d4 + d sin α + r_d to 0.05 mm; d3 is 1.46 mm off n_x − r_c cos β (≈ d1 instead)
    assert params.d2_geometric == pytest.approx(params.d2, abs=5e-5)
    assert params.d3_geometric == pytest.approx(params.d1, abs=2e-5)
    assert params.d3 - params.d3_geometric == pytest.approx(1.46e-3, abs=1e-5)


def test_span_and_pipe_angle(params):
    assert params.span == pytest.approx(0.10091, abs=1e-5)
    alpha = arm_angle_for_pipe(params, 0.1016)
    assert math.degrees(alpha) == pytest.approx(1.058, abs=1e-3)
    from dataclasses import replace
    assert replace(params, arm_angle=alpha).span == pytest.approx(0.1016)


@pytest.mark.parametrize("diameter", [0.005, 0.25])
def test_unreachable_pipe(params, diameter):
    with pytest.raises(ValueError, match="the arm reaches walls"):
        arm_angle_for_pipe(params, diameter)


def test_null_arm_angle_comes_from_the_pipe(s4_dict):
    s4_dict["geometry"]["arm_angle_deg"] = None
    p = params_from_dict(s4_dict)
    assert p.span == pytest.approx(s4_dict["pipe"]["diameter_m"])


def test_with_geometric_levers(params):
    g = params.with_geometric_levers()
    assert g.d2 == params.d2_geometric and g.d3 == params.d3_geometric and g.mass == params.mass
