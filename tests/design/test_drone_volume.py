"""The landed drone as an obstacle of the cables (pipeline.design.objectives.cable_box_contact) against closed-form
cases and python-fcl (pipeline.rig.collision, the reference), and the seven Table 3.2 designs scored under the
finalists' conditions (parts-based mass of their own geometry)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import trimesh
from omegaconf import OmegaConf

from pipeline.design import objectives, search, space, study
from pipeline.engine.artifacts import ROOT
from pipeline.rig.collision import CollisionScene, Obstacle
from pipeline.rig.parts import drone_from_dict
from pipeline.rig.rotation import rotation_rpy
from pipeline.rig.workspace import grid_positions
from tests.design.tiny import d0, table_4_1


def _conf(path: str) -> dict:
    return OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / path), resolve=True)


DECK_T = 0.006


def _base() -> space.Base:
    platform = _conf("rig/d0.yaml")["platform"]
    return space.Base.of(d0(), {**platform, "deck": {**platform["deck"], "thickness_m": DECK_T}})


def _drone():
    return drone_from_dict({**_conf("landing/drone_1kg.yaml"), "payload": "rigid"})


def _rig(offset_frac: float, upper: str, lower: str = "edge_x_far", width: float = 0.16, height: float = 0.05):
    d = space.from_choices(width, height, offset_frac, [upper] * 4 + [lower] * 4)
    return d, space.design_rig("hand", d, _base(), check_builder=False)


def test_drone_box_spans_the_feet_and_twice_the_com_height_above_the_deck():
    lo, hi = objectives.drone_box(_drone(), np.array([0.08, 0.08, 0.025]))
    np.testing.assert_allclose(lo, [-0.06, -0.06, 0.025])   # feet at +-0.06 m (conf/landing/drone_1kg.yaml)
    np.testing.assert_allclose(hi, [0.06, 0.06, 0.025 + 2 * 0.04])


def test_closed_form_cases_at_home():
    """Upper cables from the top face inside the 0.12 m footprint rise into the drone; from the top corners of a
    0.16 m deck (outside the footprint) they leave outward and clear it. The upper cable from (0.04, 0.04, 0.025)
    to its pulley (0.225, 0.225, 0.225) (body frame at home) leaves |x|, |y| <= 0.06 at the fraction
    s = 0.02/0.185 of its length, at z* = 0.025 + 0.2 s: a box over the footprint whose bottom is below z* meets
    it, one whose bottom is above z* does not."""
    drone = _drone()
    _, inside = _rig(0.5, "face_near")       # c = 0.04 m: the upper attachments at (+-0.04, +-0.04, h/2)
    lo, hi = objectives.drone_box(drone, inside.platform_box)
    home, eye = inside.home[None], np.eye(3)
    assert objectives.cable_box_contact(inside, home, eye, lo, hi)[0].tolist() == [True] * 4 + [False] * 4
    _, outside = _rig(0.5, "corner_near")    # upper attachments at (+-0.08, +-0.08, h/2)
    assert not objectives.cable_box_contact(outside, home, eye, lo, hi).any()
    z_star = 0.025 + 0.2 * 0.02 / 0.185
    for bottom, hit in ((z_star - 1e-4, True), (z_star + 1e-4, False)):
        raised = np.r_[lo[:2], bottom]
        assert objectives.cable_box_contact(inside, home, eye, raised, hi)[0, :4].tolist() == [hit] * 4


def test_contact_agrees_with_fcl_on_random_poses():
    """The slab test against python-fcl's triangle test of the same trimmed centrelines (collision.CollisionScene
    with the drone's box as a platform-carried mesh) on 400 seeded poses around home."""
    _, rig = _rig(0.7, "edge_x_near", "edge_y_near", width=0.15)   # c = 0.0525: x inside, y on the footprint edge
    lo, hi = objectives.drone_box(_drone(), rig.platform_box)
    mesh = trimesh.creation.box(extents=hi - lo, transform=trimesh.transformations.translation_matrix((lo + hi) / 2))
    scene = CollisionScene(rig, (Obstacle("drone", np.asarray(mesh.vertices), np.asarray(mesh.faces), True),))
    rng = np.random.default_rng(30)
    n = 400
    p = rig.home + rng.uniform(-0.1, 0.1, (n, 3))
    R = rotation_rpy(np.deg2rad(rng.uniform(-35, 35, (n, 3))))
    fast = objectives.cable_box_contact(rig, p, R, lo, hi).any(axis=1)
    ref = scene.check(p, R, which=("obstacle",))["obstacle"]
    assert 0.1 < fast.mean() < 0.9        # both verdicts well represented
    assert fast.tolist() == ref.tolist()


def test_a_cable_through_the_drone_is_refused_and_charged_in_the_cases():
    drone = _drone()
    setup = search.Setup(_base(), grid_positions(d0().bounds, 0.09), [[0, 0, 0], [20, 5, 2]], 0.02, table_4_1(1.5),
                         4.0, 28.0, 400, (1.0, 5.0), drone, "rigid", True, 0.01)
    through, _ = _rig(0.5, "face_near")
    bad = search.evaluate(through, setup)
    assert bad["error"].startswith("design.patterns: at home cable 0") and bad["worst_case_pct"] == 0.0
    scored = search.evaluate(through, replace(setup, builder=False))
    assert scored["buildable"] is False and scored["worst_case_pct"] < scored["worst_case_ignoring_drone_pct"]
    clear, _ = _rig(0.5, "corner_near")
    good = search.evaluate(clear, setup)
    assert good["buildable"] and "error" not in good
    ignoring = search.evaluate(clear, replace(setup, drone_volume=False))
    assert ignoring["feasible_pct"] == ignoring["feasible_ignoring_drone_pct"]
    assert all(a <= b for a, b in zip(good["feasible_pct"], good["feasible_ignoring_drone_pct"], strict=True))


@pytest.mark.parametrize("name, width", [("d0", 0.10), ("w1", 0.05)])
def test_the_seven_under_the_same_conditions_carry_their_own_parts(name, width):
    """Same conditions: the seven get the parts-based mass of their own deck (6 mm aluminium w x w plate, 8 eye
    screws, D0's electronics, summed here from conf/rig/d0.yaml), also W1 whose deck the electronics overhang."""
    platform = _conf("rig/d0.yaml")["platform"]
    expected = (platform["deck"]["density_kg_m3"] * width * width * DECK_T + 8 * platform["hardware"]["mass_kg"]
                + sum(p["mass_kg"] for p in platform["parts"]))
    setup = search.Setup(_base(), grid_positions(d0().bounds, 0.15), [[0, 0, 0]], 0.02, table_4_1(1.5), 4.0, 28.0,
                         2000, (1.0, 5.0), _drone(), "rigid", False, 0.01, outline=False)
    r = search.evaluate(study.paper_designs(d0())[name], setup)
    assert r["mass_model"] == "parts" and r["mass_kg"] == pytest.approx(expected, abs=1e-6)
    assert r["buildable"] is False and "error" not in r
