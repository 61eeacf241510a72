"""Platform mass properties from parts (pipeline/rig/parts.py), checked against Pinocchio's spatial-inertia sum,
closed forms and the seed's 0.858 kg; the one payload model; bad parts refused in one line naming the key."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pipeline.engine.config import compose_group
from pipeline.errors import ConfigError
from pipeline.rig import RigError, rig_from_dict
from pipeline.rig.cube import cuboid_inertia
from pipeline.rig.families import described_parts
from pipeline.rig.parts import (
    Body,
    Drone,
    Part,
    PartsError,
    check_inertia,
    combine,
    loaded,
    overlap_m,
    overlap_violation,
)

SEED_MASS = 0.858   # seed §4.2: "The platform has a total mass of 0.858 kg"


def _pinocchio_sum(cfg: dict, points=None, size=None) -> pin.Inertia:
    """The D0 parts as Pinocchio box inertias placed by SE3 and summed (independent of pipeline.rig.parts);
    ``points``/``size``: an explicit platform's attachment points and box (default: the cube family's)."""
    p = cfg["platform"]
    w, h = size[:2] if size is not None else (p["width"], p["width"]), size[2] if size is not None else p["height"]
    t, rho = p["deck"]["thickness_m"], p["deck"]["density_kg_m3"]
    total = pin.Inertia.FromBox(rho * w[0] * w[1] * t, w[0], w[1], t).se3Action(
        pin.SE3(np.eye(3), np.array([0, 0, h / 2 - t / 2])))
    hw = p["hardware"]
    if points is None:   # the cube family's cross-connected points (pipeline/rig/cube.py)
        c, half = p["attach_offset"], w[0] / 2
        points = [b for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))
                  for b in ((sx * half, sy * half, -h / 2), (sx * (half - c), sy * half, h / 2))]
    for b in points:
        total += pin.Inertia.FromBox(hw["mass_kg"], *hw["size_m"]).se3Action(pin.SE3(np.eye(3), np.array(b)))
    for part in p["parts"]:
        total += pin.Inertia.FromBox(part["mass_kg"], *part["size_m"]).se3Action(
            pin.SE3(np.eye(3), np.array(part["position_m"], float) + [0, 0, h / 2 - t]))
    return total


def test_d0_parts_match_pinocchio_and_the_seeds_mass():
    cfg = compose_group("rig", "d0")
    body, ref = described_parts(cfg), _pinocchio_sum(cfg)
    assert body.mass == pytest.approx(ref.mass, rel=1e-12)
    np.testing.assert_allclose(body.com, ref.lever, atol=1e-12)
    np.testing.assert_allclose(body.inertia, ref.inertia, atol=1e-12)
    assert abs(body.mass / SEED_MASS - 1) < 0.05          # the 5 % on D0
    assert body.com[2] < 0                                 # electronics hang below the block: CoM drops


def test_fixed_model_keeps_the_paper_platform():
    rig = rig_from_dict(compose_group("rig", "d0"))
    assert rig.mass == SEED_MASS
    np.testing.assert_array_equal(rig.com, 0.0)
    np.testing.assert_array_equal(rig.inertia, cuboid_inertia(SEED_MASS, 0.10, 0.025))


def test_combine_closed_forms():
    # two point-like masses m at ±d on x: CoM 0, I_yy = I_zz = 2 m d², I_xx = 0 (+ their own tiny boxes)
    m, d = 0.3, 0.2
    tiny = np.eye(3) * 1e-9
    b = combine([Body(m, np.array([d, 0, 0]), tiny), Body(m, np.array([-d, 0, 0]), tiny)])
    np.testing.assert_allclose(b.com, 0.0, atol=1e-15)
    np.testing.assert_allclose(b.inertia, np.diag([0, 2 * m * d * d, 2 * m * d * d]) + 2 * tiny, atol=1e-15)
    # a box split into two halves along z recombines to the whole box (m/12 (a² + b²) etc.)
    M, (a, bb, c) = 2.0, (0.1, 0.2, 0.3)
    half = lambda z: Body(M / 2, np.array([0, 0, z]), M / 2 / 12 * np.diag([bb**2 + (c / 2)**2, a**2 + (c / 2)**2,  # noqa: E731
                                                                             a**2 + bb**2]))
    whole = combine([half(c / 4), half(-c / 4)])
    np.testing.assert_allclose(whole.inertia, M / 12 * np.diag([bb**2 + c**2, a**2 + c**2, a**2 + bb**2]), rtol=1e-12)


def test_rigid_payload_against_pinocchio():
    """The landed drone: the combined spatial inertia about the combined CoM, as Pinocchio sums them."""
    cfg = compose_group("rig", "d0", "platform.mass_model=fixed")
    rig = rig_from_dict(cfg)
    I_d = np.diag([0.010, 0.010, 0.018])
    drone = Drone(1.0, I_d, 0.04, np.array([[0.06, 0.06], [-0.06, 0.06], [-0.06, -0.06], [0.06, -0.06]]))
    both = loaded(rig, drone, "rigid")
    ref = pin.Inertia(rig.mass, np.zeros(3), rig.inertia) + pin.Inertia(1.0, np.array([0, 0, 0.0125 + 0.04]), I_d)
    assert both.mass == pytest.approx(ref.mass)
    np.testing.assert_allclose(both.com, ref.lever, atol=1e-15)
    np.testing.assert_allclose(both.inertia, ref.inertia, atol=1e-15)
    point = loaded(rig, drone, "point_mass")
    assert point.mass == rig.mass + 1.0 and point.inertia is rig.inertia and point.com is rig.com


def test_inertia_checks():
    with pytest.raises(PartsError, match="^k: must be positive definite"):
        check_inertia(np.diag([1.0, -1.0, 1.0]), "k")
    with pytest.raises(PartsError, match="^k: principal moments .* triangle"):
        check_inertia(np.diag([0.01, 0.01, 0.05]), "k")
    check_inertia(np.diag([0.010, 0.010, 0.018]), "k")   # a quadrotor's (I_zz <= I_xx + I_yy)


@pytest.mark.parametrize("override, key", [
    ("platform.parts.0.position_m=[0.2,0.0,-0.01]", "rig.platform.parts[0].position_m"),
    ("platform.parts.0.mass_kg=-0.01", "rig.platform.parts[0].mass_kg"),
    ("platform.deck.density_kg_m3=0", "rig.platform.deck.density_kg_m3"),
    ("platform.mass_model=parts", "rig.platform.height"),         # D0's electronics hang below its block
    ("platform.mass_model=lead", "rig.platform.mass_model"),
])
def test_bad_parts_one_line(override, key):
    model = [] if "mass_model" in override else ["platform.mass_model=parts", "platform.height=0.08"]
    with pytest.raises(ConfigError) as err:
        compose_group("rig", "d0", *model, override)
    msg = str(err.value)
    assert msg.startswith(key) and "\n" not in msg


def test_explicit_inertia_triangle_refused():
    with pytest.raises(ConfigError, match=r"^rig.platform.inertia: principal moments"):
        compose_group("rig", "explicit_d0", "platform.inertia=[[0.001,0.0,0.0],[0.0,0.001,0.0],[0.0,0.0,0.005]]")


def test_parts_platform_with_room_builds_and_is_buildable():
    rig = rig_from_dict(compose_group("rig", "d0", "platform.mass_model=parts", "platform.height=0.08",
                                      "platform.deck.thickness_m=0.01"))
    # the parts hang from the deck's underside z = 0.04 - 0.01; the body origin stays at the box centre
    assert rig.mass == pytest.approx(2700 * 0.1 * 0.1 * 0.01 + 0.154, rel=1e-12)
    assert np.all(np.linalg.eigvalsh(rig.inertia) > 0)


def test_a_deck_smaller_than_the_rigid_drone_is_refused_in_one_line(tmp_path):
    from tests.helpers import cli_error

    built = ("stages=[workspace]", "rig.platform.mass_model=parts", "rig.platform.height=0.06",
             "rig.platform.deck.thickness_m=0.006", "landing.payload=rigid")
    line = cli_error(*built, cache_dir=tmp_path)   # D0's 0.10 m deck; the drone's feet 0.12 m + 2 x 0.01 m
    assert line.startswith("rig.platform.width: the [0.1, 0.1] m deck is smaller than the drone's feet") \
        and "\n" not in line
    from tests.reliability.harness import outcome_of

    assert outcome_of(*built, "rig.platform.width=0.15", "rig.platform.attach_offset=0.0375") is None   # 0.15 m fits


def test_eyelets_too_close_refused():
    # the lower points of cables 4 and 5 are (±(w/2 - c), w/2): 2 (w/2 - c) apart; w = 0.1, c = 0.047: 6 mm < 8 mm
    with pytest.raises(ConfigError, match=r"^rig.platform.attach_offset: attachment points 4 and 5 are 6 mm apart"):
        compose_group("rig", "d0", "platform.mass_model=parts", "platform.height=0.06",
                      "platform.deck.thickness_m=0.006", "platform.attach_offset=0.047")


def test_explicit_family_parts_match_pinocchio():
    """An explicit platform with D0's parts on a 6 cm box (deck 6 mm): the rig's mass, CoM, inertia are the parts'."""
    d0 = compose_group("rig", "d0")
    cfg = compose_group("rig", "explicit_d0")
    parts = {k: d0["platform"][k] for k in ("deck", "hardware", "parts")}
    parts["deck"] = {**parts["deck"], "thickness_m": 0.006}
    cfg["platform"] = {**cfg["platform"], **parts, "mass_model": "parts", "box": [0.1, 0.1, 0.06]}
    # D0's points moved onto the 6 cm box's faces (z = ±0.03): at D0's ±0.0125 the lower eye screws would sit
    # inside the box, in the electronics (refused: tests below)
    cfg["cables"]["attachments"] = [[x, y, 0.03 * np.sign(z)] for x, y, z in cfg["cables"]["attachments"]]
    rig = rig_from_dict(cfg)
    ref = _pinocchio_sum({"platform": {**d0["platform"], **parts}}, cfg["cables"]["attachments"], (0.1, 0.1, 0.06))
    assert rig.mass == pytest.approx(ref.mass, rel=1e-12)
    np.testing.assert_allclose(rig.com, ref.lever, atol=1e-12)
    np.testing.assert_allclose(rig.inertia, ref.inertia, atol=1e-12)
    cfg["platform"]["box"] = [0.1, 0.1, 0.03]   # no room under the deck for the 37.5 mm of electronics
    with pytest.raises(RigError, match=r"^rig.platform.box: 0.03 m leaves 0.024 m under the 0.006 m deck"):
        rig_from_dict(cfg)


# --- layout: no two boxes intersect, every part on the deck (hand-computed boxes) ---

def test_box_overlap_by_hand():
    a = Part("a", 1.0, (0.02, 0.02, 0.02), (0.0, 0.0, 0.0))        # [-10, 10] mm on every axis
    b = Part("b", 1.0, (0.02, 0.01, 0.04), (0.015, 0.005, 0.0))    # x [5, 25], y [0, 10], z [-20, 20] mm
    np.testing.assert_allclose(overlap_m(a, b), [0.005, 0.010, 0.020], atol=1e-15)
    touching = Part("c", 1.0, (0.02, 0.02, 0.02), (0.02, 0.0, 0.0))  # shares the face x = 10 mm with a
    assert overlap_violation([a], [touching], ["k.c"]) is None
    msg = overlap_violation([a], [a, b], ["k.a", "k.b"], key="k")
    assert msg == ("k.parts[0].position_m: part 'a' overlaps 'b' (k.b) by 5 x 10 x 20 mm (x, y, z); move one of "
                   "them (boxes may touch, not intersect)")


def _interval(centre, size):
    return [(c - s / 2, c + s / 2) for c, s in zip(centre, size, strict=True)]


def test_d0_layout_boxes_do_not_intersect_and_lie_on_the_deck():
    """D0's shipped parts as intervals in the body frame (the deck's bottom face at z = -h/2 since the deck is the
    whole block), the eye screws on the cube family's points: no pair of boxes overlaps on all three axes."""
    cfg = compose_group("rig", "d0")
    p = cfg["platform"]
    w, h, c = p["width"], p["height"], p["attach_offset"]
    boxes = {f"parts[{i}]": _interval(np.add(q["position_m"], [0, 0, -h / 2]), q["size_m"])
             for i, q in enumerate(p["parts"])}
    lumped = list(boxes)
    points = [b for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))
              for b in ((sx * w / 2, sy * w / 2, -h / 2), (sx * (w / 2 - c), sy * w / 2, h / 2))]
    boxes |= {f"screw {i}": _interval(b, p["hardware"]["size_m"]) for i, b in enumerate(points)}
    boxes["deck"] = _interval((0, 0, 0), (w, w, h))
    for k in lumped:
        for other, box in boxes.items():
            if other != k:
                depth = [min(a[1], b[1]) - max(a[0], b[0]) for a, b in zip(boxes[k], box, strict=True)]
                assert min(depth) <= 1e-12, (k, other, depth)
        (x0, x1), (y0, y1), _ = boxes[k]
        assert max(abs(x0), abs(x1), abs(y0), abs(y1)) <= w / 2 + p["deck"]["overhang_m"] + 1e-12, k
    # the one overhang allowed is the Mega's: 101.5 mm on a 100 mm deck
    assert abs(described_parts(cfg).mass / SEED_MASS - 1) < 0.05


PARTS = ["platform.mass_model=parts", "platform.height=0.08", "platform.deck.thickness_m=0.01"]


@pytest.mark.parametrize("override, line", [
    # the first HX711 stack moved 11.5 mm to +y onto the radio: x [8, 42] ∩ [-14.5, 14.5], y [16, 37] ∩ [30.5, 45.5],
    # z [-25, -5] ∩ [-17, -5] mm (from the deck's bottom face)
    ("platform.parts.3.position_m=[0.025,0.0265,-0.015]",
     "rig.platform.parts[3].position_m: part 'HX711 amplifiers, 4 boards' overlaps 'NRF24L01 radio module (HiLetgo)' "
     "(rig.platform.parts[5]) by 6.5 x 6.5 x 12 mm (x, y, z)"),
    # the Mega up against the deck, through the 5 mm wiring layer: x 80, y [-40, 40] ∩ [-50, 3.3], z 5 mm
    ("platform.parts.1.position_m=[0.0,-0.02335,-0.0075]",
     "rig.platform.parts[0].position_m: part 'wiring and mounting screws' overlaps 'Arduino Mega 2560 Rev3' "
     "(rig.platform.parts[1]) by 80 x 43.3 x 5 mm (x, y, z)"),
    # the wiring layer 0.5 mm up into the deck: z [-4.5, 0.5] mm
    ("platform.parts.0.position_m=[0.0,0.0,-0.002]",
     "rig.platform.parts[0].position_m: part 'wiring and mounting screws' overlaps 'deck (6061-T6 aluminium)' "
     "(rig.platform.deck) by 80 x 80 x 0.5 mm (x, y, z)"),
    # the Mega 1 mm to +x: it reaches 51.75 mm, past the 50 mm edge + the 1 mm overhang
    ("platform.parts.1.position_m=[0.001,-0.02335,-0.0125]",
     "rig.platform.parts[1].position_m: part 'Arduino Mega 2560 Rev3' at [0.001, -0.02335, -0.0125]"),
    ("platform.deck.overhang_m=-0.001", "rig.platform.deck.overhang_m: must be a number >= 0"),
])
def test_layout_refused_one_line(override, line):
    with pytest.raises(ConfigError) as err:
        compose_group("rig", "d0", *PARTS, override)
    msg = str(err.value)
    assert msg.startswith(line) and "\n" not in msg, msg


def test_a_part_on_an_eye_screw_is_refused():
    """D0's points on a 6 cm explicit box with a 6 mm deck: the lower eye screw 6 at (-25, -50, 12.5) mm, 8 mm box,
    sits in the Mega (x [-50.75, 50.75], y [-50, 3.3], z [24 - 20, 24 - 5] mm): 8 x 4 x 8 mm."""
    d0 = compose_group("rig", "d0")
    cfg = compose_group("rig", "explicit_d0")
    cfg["platform"] = {**cfg["platform"], **{k: d0["platform"][k] for k in ("deck", "hardware", "parts")},
                       "mass_model": "parts", "box": [0.1, 0.1, 0.06]}
    cfg["platform"]["deck"] = {**cfg["platform"]["deck"], "thickness_m": 0.006}
    with pytest.raises(RigError) as err:
        rig_from_dict(cfg)
    assert str(err.value).startswith("rig.platform.parts[1].position_m: part 'Arduino Mega 2560 Rev3' overlaps "
                                     "'eye screw 6' (rig.platform.hardware (at attachment 6)) by 8 x 4 x 8 mm")
