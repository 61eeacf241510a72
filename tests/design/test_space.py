"""The design space reproduces the paper's family exactly and builds the other patterns as stated."""
from __future__ import annotations

import numpy as np
import pytest

from pipeline.design import space
from pipeline.rig.cube import variant
from pipeline.rig.geometry import explicit_rig
from pipeline.rig.trends import VARIANTS
from tests.design.tiny import d0

ARRAYS = ("pulleys", "attachments", "tension_min", "tension_max", "com", "inertia", "home", "home_rpy", "bounds",
          "platform_box")


@pytest.mark.parametrize("name", ["d0", *VARIANTS])
def test_cube_designs_are_reproduced_exactly(name):
    ref = d0() if name == "d0" else variant(d0(), **{VARIANTS[name][0]: VARIANTS[name][1]})
    rig = space.design_rig(name, space.of_cube(ref), space.Base.of(ref))
    for key in ARRAYS:
        assert np.array_equal(getattr(rig, key), getattr(ref, key)), key
    assert (rig.mass, rig.cable_diameter, rig.youngs_modulus, rig.floor_z) == \
        (ref.mass, ref.cable_diameter, ref.youngs_modulus, ref.floor_z)
    assert rig.params == ref.params
    assert {g: m.tolist() for g, m in rig.groups.items()} == {g: m.tolist() for g, m in ref.groups.items()}


def test_straight_pattern_attaches_on_the_near_faces():
    d = space.from_choices(0.1, 0.02, 0.5, space.pattern_kinds("straight"))
    b, a = space.attachment_points(d), space.pulley_points(0.45, d)
    # each cable's platform point is on the face toward its pulley: z has the sign of (pulley z - frame centre)
    assert np.all(np.sign(b[:, 2]) == np.sign(a[:, 2] - 0.225))
    assert np.allclose(np.abs(b[:, 2]), 0.01)
    # upper: corners; lower: on the edge, c = 0.025 in from the corner along x
    assert np.allclose(np.abs(b[:4, :2]), 0.05)
    assert np.allclose(np.abs(b[4:, 0]), 0.025) and np.allclose(np.abs(b[4:, 1]), 0.05)


@pytest.mark.parametrize("kind", space.KINDS)
def test_every_kind_lies_on_the_platform_box(kind):
    b = space.attachment_points(space.from_choices(0.08, 0.03, 0.4, (kind,) * space.cables()))
    half = np.array([0.04, 0.04, 0.015])
    assert np.all(np.abs(b) <= half + 1e-15)
    assert np.all(np.any(np.isclose(np.abs(b), half), axis=1))   # on the hull surface
    assert np.allclose(np.abs(b[0]), {"corner": [0.04, 0.04, 0.015], "edge_x": [0.024, 0.04, 0.015],
                                      "edge_y": [0.04, 0.024, 0.015], "face": [0.024, 0.024, 0.015],
                                      "mid": [0.04, 0.04, 0.0]}[kind.rsplit("_", 1)[0] if kind != "mid" else "mid"])


def test_pulley_travel_moves_along_one_member_into_the_frame():
    d = space.from_choices(0.1, 0.025, 0.5, space.pattern_kinds("cross"), {"upper": ("z", 0.1), "lower": ("x", 0.05)})
    a, corners = space.pulley_points(0.45, d), space.pulley_points(0.45, space.of_cube(d0()))
    step = a - corners
    assert np.allclose(np.linalg.norm(step, axis=1), [0.1] * 4 + [0.05] * 4)
    assert np.allclose(step[:4, :2], 0) and np.allclose(step[:4, 2], -0.1)         # down the uprights
    assert np.allclose(step[4:, 1:], 0) and np.allclose(np.abs(a[4:, 0]), 0.175)   # inward along x
    assert np.all(np.abs(a[:, :2]) <= 0.225) and np.all((a[:, 2] >= 0) & (a[:, 2] <= 0.45))


def test_rig_config_is_cube_for_the_family_and_explicit_otherwise():
    rig = d0()
    cfg = space.rig_config("x", space.of_cube(rig), rig)
    assert cfg["family"] == "cube" and cfg["platform"]["attach_offset"] == pytest.approx(0.025)
    d = space.from_choices(0.07, 0.02, 0.3, ("edge_y_far",) * 4 + ("corner_near",) * 4)
    r = space.design_rig("y", d, space.Base.of(rig))
    cfg = space.rig_config("y", d, r)
    assert cfg["family"] == "explicit"
    back = explicit_rig(cfg)
    for key in ARRAYS:
        assert np.allclose(getattr(back, key), getattr(r, key)), key


def test_a_parts_model_cube_finalist_config_rebuilds_its_rig():
    """A paper-family design under the base's parts model is written as a cube config of the design's own sizes
    and ``mass_model: parts``, which builds the rig the search scored (same points, mass, CoM, inertia)."""
    from omegaconf import OmegaConf

    from pipeline.engine.config import compose_group, typed
    from pipeline.rig import rig_from_dict

    ref = d0()
    platform = compose_group("rig", "d0")["platform"]
    base = space.Base.of(ref, {**platform, "deck": {**platform["deck"], "thickness_m": 0.005}})
    d = space.from_choices(0.15, 0.05, 0.5, space.pattern_kinds("cross"))
    rig = space.design_rig("p", d, base)
    cfg = space.rig_config("p", d, rig, base.parts)
    assert cfg["defaults"][0] == "cube_schema" and cfg["platform"]["mass_model"] == "parts"
    assert (cfg["platform"]["width"], cfg["platform"]["height"]) == (0.15, 0.05)
    plain = {k: v for k, v in cfg.items() if k != "defaults"}
    typed("rig", OmegaConf.create(plain))          # every key of CubeRig, valid
    back = rig_from_dict(plain)
    for key in ARRAYS:
        assert np.allclose(getattr(back, key), getattr(rig, key), rtol=1e-12, atol=1e-15), key
    assert back.mass == pytest.approx(rig.mass, rel=1e-12) and back.mass != pytest.approx(ref.mass)
