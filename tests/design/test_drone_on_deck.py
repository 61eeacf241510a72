"""The design search's cases with the landed drone in the statics (``workspace.drone_on_deck``, Setup.on_deck):
a case's feasible share equals that of the platform alone held against a wrench written out by hand, for the
rigid drone and the point mass, and the seven's paper reading keeps the platform alone."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pipeline.design import search, space, study
from pipeline.rig.rotation import rotation_rpy
from pipeline.rig.workspace import check_poses, grid_positions
from tests.design.test_drone_volume import _conf, _drone
from tests.design.tiny import d0, table_4_1

ROLL = 30.0


def _setup(payload_model: str, on_deck: bool) -> search.Setup:
    drone = _drone()
    rig = d0()
    return search.Setup(space.Base.of(rig), grid_positions(rig.bounds, 0.03), [[ROLL, 0.0, 0.0]], 0.02,
                        table_4_1(1.5), 4.0, 28.0, 2000, (1.0, 5.0), drone, payload_model, False, 0.01,
                        drone_volume=False, on_deck=drone if on_deck else None)


@pytest.mark.parametrize("payload_model", ["rigid", "point_mass"])
def test_a_case_with_the_drone_is_the_platform_held_against_the_hand_wrench(payload_model):
    """D0 (0.858 kg, CoM at the origin, 25 mm high) + the 1 kg drone, rolled 30 deg: the cables hold
    Fz = 1.858 g and, rigid (drone CoM 4 cm above the 12.5 mm top face), Mx = -1 x g x 0.0525 x sin 30 (the
    combined CoM swings to -y); point mass: no moment. The feasible share (tensions >= 0) is that of the wrench's
    direction, so the point mass changes only the share within the 2-30 N limits."""
    rig = space.design_rig("d0", space.of_cube(d0()), space.Base.of(d0()), check_builder=False)
    assert rig.mass == 0.858 and np.allclose(rig.com, 0.0) and rig.platform_box[2] == pytest.approx(0.0125)
    g = rig.gravity
    moment = -1.0 * g * (0.0125 + _conf("landing/drone_1kg.yaml")["drone"]["com_height_m"]) * np.sin(np.deg2rad(ROLL))
    hand = np.array([0.0, 0.0, 1.858 * g, moment if payload_model == "rigid" else 0.0, 0.0, 0.0])
    setup = _setup(payload_model, on_deck=True)
    R = rotation_rpy(np.deg2rad([ROLL, 0.0, 0.0]))[0]
    shares = {}
    for name, s, wrench in (("drone", setup, hand), ("alone", _setup(payload_model, on_deck=False), None)):
        v = check_poses(rig, setup.positions, R, wrench=wrench, frame_section=0.02, floor=True)
        r = search.evaluate(space.of_cube(d0()), s)
        assert r["feasible_pct"][0] == pytest.approx(round(100.0 * v["feasible"].mean(), 3), abs=1e-9)
        assert r["feasible_wrench_pct"][0] == pytest.approx(round(100.0 * (v["feasible"] & v["wrench"]).mean(), 3),
                                                            abs=1e-9)
        shares[name] = r
    key = "feasible_pct" if payload_model == "rigid" else "feasible_wrench_pct"
    assert shares["drone"][key] != shares["alone"][key]


def test_the_seven_carry_the_drone_under_the_same_conditions_but_not_in_the_paper_reading(monkeypatch):
    """study.finals: the finalists, the seven (same conditions) and the held-out setups keep Setup.on_deck; the
    paper reading's setup is the platform alone."""
    seen = {}

    def record(setups, jobs, workers):
        seen.update(setups)
        return {(k, n): {"feasible_pct": [1.0], "worst_case_pct": 1.0, "feasible_ignoring_drone_pct": [1.0],
                         "worst_case_ignoring_drone_pct": 1.0, "reference_infeasible_pct": 0.0} for k, n, _ in jobs}

    monkeypatch.setattr(study, "reevaluate", record)
    setup = _setup("rigid", on_deck=True)
    seven = study.paper_designs(d0())
    study.finals(setup, replace(setup, cases=[[1.0, 2.0, 3.0]]), seven, {"opt": seven["d0"]}, 1)
    assert {k for k, s in seen.items() if s.on_deck is not None} == {"held", "held_seven", "final", "final_seven"}
    assert seen["paper_reading"].on_deck is None and seen["paper_reading"].base.parts is None
