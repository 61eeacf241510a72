from pathlib import Path

import pytest
from omegaconf import OmegaConf

from pipeline.errors import ConfigError
from pipeline.rig import rig_from_dict
from pipeline.engine.config import typed
from pipeline.rig import config as schema

CONF = Path(__file__).resolve().parents[2] / "conf"
DESIGN_VALUES = {"d0": {}, "h1": {"height": 0.0125}, "h2": {"height": 0.0375}, "w1": {"width": 0.05},
                 "w2": {"width": 0.15}, "c1": {"attach_offset": 0.0125}, "c2": {"attach_offset": 0.0375}}


def _load(option: str):
    """conf/rig/<option>.yaml over its family's dataclass (its defaults line dropped)."""
    data = OmegaConf.load(CONF / "rig" / f"{option}.yaml")
    data.pop("defaults")
    return OmegaConf.merge(OmegaConf.structured(schema.KINDS[data.family]), data)


def _cfg(**changes):
    cfg = _load("d0")
    for key, value in changes.items():
        OmegaConf.update(cfg, key.replace("__", "."), value)
    return cfg


def _fails(match, **changes):
    with pytest.raises(ConfigError, match=match):
        typed("rig", _cfg(**changes))


@pytest.mark.parametrize("family,own", [
    ("cube", {"frame.size", "platform.width", "platform.height", "platform.attach_offset", "tension.min",
              "tension.max"}),
    ("explicit", {"cables.anchors", "cables.attachments", "cables.tension_min", "cables.tension_max", "cables.groups",
                  "platform.com", "platform.inertia", "platform.box", "tension.min", "tension.max", "frame.bounds",
                  "frame.floor_z", "home.position", "home.rpy_deg"}),
    ("caspr", {"file", "cable_set", "platform.box", "tension.min", "tension.max", "frame.bounds", "frame.floor_z",
               "home.position", "home.rpy_deg"})])
def test_each_family_holds_its_own_keys_and_no_default_values(family, own):
    """One source: every value comes from conf/rig/*.yaml, each family's dataclass has only its keys (no flat
    union with unused keys), all left missing."""
    common = {"name", "family", "gravity", "cable.diameter", "cable.youngs_modulus_pa"}
    mass_model = {f"platform.{k}" for k in ("mass_model", "mass", "deck", "hardware", "parts")}
    expected = common | own | (mass_model if family != "caspr" else set())
    assert set(OmegaConf.missing_keys(OmegaConf.structured(schema.KINDS[family]))) == expected


def test_d0_config_is_valid():
    typed("rig", _cfg())


@pytest.mark.parametrize("key", ["frame.size", "platform.width", "platform.height", "platform.mass",
                                 "cable.diameter", "cable.youngs_modulus_pa", "tension.max"])
def test_non_positive_values_rejected(key):
    _fails(rf"^rig\.{key}: must be > 0", **{key.replace(".", "__"): 0.0})


def test_empty_name_rejected():
    _fails(r"^rig\.name: ", name="")


def test_negative_min_tension_rejected():
    _fails(r"^rig\.tension\.min: must be >= 0", tension__min=-1.0)


def test_min_tension_must_be_below_max():
    _fails(r"^rig\.tension\.min: must be below rig\.tension\.max \(30\.0\); ", tension__min=30.0)


def test_platform_wider_than_frame_rejected():
    _fails(r"^rig\.platform\.width: must be smaller than rig\.frame\.size", platform__width=0.5)


def test_platform_taller_than_frame_rejected():
    _fails(r"^rig\.platform\.height: must be smaller than rig\.frame\.size", platform__height=0.5)


def test_platform_without_margin_rejected():
    _fails(r"^rig\.platform\.width: platform diagonal .* leaves less than 10%", platform__width=0.3)


def test_negative_attach_offset_rejected():
    _fails(r"^rig\.platform\.attach_offset: must be >= 0", platform__attach_offset=-0.001)


def test_attach_offset_beyond_half_width_rejected():
    _fails(r"^rig\.platform\.attach_offset: must be in \[0, rig\.platform\.width/2", platform__attach_offset=0.06)


def test_cable_thicker_than_platform_rejected():
    _fails(r"^rig\.cable\.diameter: must be smaller than rig\.platform\.width", cable__diameter=0.2)


def _compose(config_dir: Path, option: str):
    from hydra import compose, initialize_config_dir

    from pipeline.engine.config import register

    register()
    with initialize_config_dir(config_dir=str(config_dir), version_base="1.3"):
        return compose("config", overrides=[f"rig={option}"])


@pytest.mark.parametrize("option", sorted(DESIGN_VALUES))
def test_rig_options_compose_and_inherit_d0(tmp_path, option):
    (tmp_path / "rig").symlink_to(CONF / "rig")
    (tmp_path / "config.yaml").write_text("defaults:\n  - rig: d0\n  - _self_\n")
    cfg = _compose(tmp_path, option).rig
    typed("rig", cfg)
    assert cfg.name == option
    expected = {"width": 0.10, "height": 0.025, "attach_offset": 0.025, **DESIGN_VALUES[option]}
    assert {k: cfg.platform[k] for k in expected} == expected
    assert (cfg.frame.size, cfg.platform.mass, cfg.tension.min, cfg.tension.max) == (0.45, 0.858, 2.0, 30.0)
    rig = rig_from_dict(OmegaConf.to_container(cfg, resolve=True))
    assert rig.platform_box[0] == expected["width"] / 2 and rig.platform_box[2] == expected["height"] / 2


def test_project_config_composes_rig_h1():
    top = CONF / "config.yaml"
    if not top.exists():
        pytest.skip("conf/config.yaml not written yet")
    groups = [line.split(":")[0].strip(" -") for line in top.read_text().splitlines()
              if line.strip().startswith("- ") and ":" in line and "_self_" not in line]
    missing = [g for g in groups if g != "experiment" and not (CONF / g).is_dir()]
    if missing:
        pytest.skip(f"config groups not written yet: {missing}")
    cfg = _compose(CONF, "h1")
    assert cfg.rig.name == "h1" and cfg.rig.platform.height == 0.0125


def test_unknown_family_rejected():
    _fails(r"^rig\.family: must be one of cube, explicit, caspr", family="sphere")


def _explicit(**changes):
    cfg = _load("explicit_d0")
    for key, value in changes.items():
        OmegaConf.update(cfg, key.replace("__", "."), value, force_add=True)
    return cfg


def _explicit_fails(match, **changes):
    with pytest.raises(ConfigError, match=match):
        typed("rig", _explicit(**changes))


def test_explicit_rig_is_valid():
    typed("rig", _explicit())


def test_fewer_than_six_cables_rejected():
    cfg = _explicit()
    cfg.cables.anchors, cfg.cables.attachments = cfg.cables.anchors[:5], cfg.cables.attachments[:5]
    with pytest.raises(ConfigError, match=r"^rig: 5 cables; a spatial 6-DOF rig needs at least 6"):
        typed("rig", cfg)


def test_inconsistent_array_lengths_rejected():
    cfg = _explicit()
    cfg.cables.attachments = cfg.cables.attachments[:7]
    with pytest.raises(ConfigError, match=r"^rig: 8 anchors but 7 attachments"):
        typed("rig", cfg)


def test_duplicate_cables_rejected():
    cfg = _explicit()
    cfg.cables.anchors[1], cfg.cables.attachments[1] = cfg.cables.anchors[0], cfg.cables.attachments[0]
    with pytest.raises(ConfigError, match=r"^rig: cables 0 and 1 are duplicates"):
        typed("rig", cfg)


def test_rank_deficient_home_rejected():
    """All cables to one platform point: no moment about it, rank J <= 3 at home."""
    cfg = _explicit()
    cfg.cables.attachments = [[0.0, 0.0, 0.0]] * 8
    cfg.platform.box = None
    with pytest.raises(ConfigError, match=r"^rig\.cables: the structure matrix J is rank-deficient at the home pose"):
        typed("rig", cfg)


def test_platform_point_outside_the_hull_rejected():
    cfg = _explicit()
    cfg.cables.attachments[3] = [0.2, 0.0, 0.0]
    with pytest.raises(ConfigError, match=r"^rig\.cables\.attachments: platform point 3 .* lies outside the platform hull"):
        typed("rig", cfg)


def test_negative_and_inverted_per_cable_limits_rejected():
    _explicit_fails(r"^rig\.cables\.tension_min: cable 2 has a negative limit", tension__min=None,
                    cables__tension_min=[1.0, 1.0, -1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    _explicit_fails(r"^rig\.cables\.tension_min: cable 0 has min 40.0 >= max 30.0", tension__min=None,
                    cables__tension_min=[40.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    _explicit_fails(r"^rig\.cables\.tension_min: 3 values for 8 cables", tension__min=None, cables__tension_min=[1.0, 1.0, 1.0])


def test_rig_wide_limits_override_per_cable_limits():
    cfg = _explicit(cables__tension_min=[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    rig = rig_from_dict(OmegaConf.to_container(cfg, resolve=True))
    assert list(rig.tension_min) == [2.0] * 8           # rig.tension.min = 2 is set in the preset
    cfg.tension.min = None
    assert list(rig_from_dict(OmegaConf.to_container(cfg, resolve=True)).tension_min) == [1.0] * 8


def test_cube_design_singular_at_home_is_refused():
    """c = 0 puts each lower cable on a platform corner: at home the eight cables then span only five wrench
    directions (rank 5, checked here by SVD independently of the rig check)."""
    import numpy as np

    from pipeline.rig.cube import attachment_points, pulley_positions

    a, b = pulley_positions(0.45), attachment_points(0.10, 0.025, 0.0)
    u = a - b - [0.0, 0.0, 0.225]
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    assert np.linalg.matrix_rank(np.vstack([u.T, np.cross(b, u).T])) == 5
    _fails(r"^rig\.platform: the structure matrix J is rank-deficient at the home pose", platform__attach_offset=0.0)


def test_a_family_other_than_the_options_is_refused_by_name():
    _fails(r"^rig\.family: must be cube for an option built on cube_schema; got 'explicit'", family="explicit")


@pytest.mark.parametrize("parent,extra,key", [
    ("d0", "cables:\n  anchors: [[0.0, 0.0, 0.45]]\n", "rig.cables"),
    ("d0", "home:\n  position: [0.0, 0.0, 0.2]\n", "rig.home"),
    ("explicit_d0", "frame:\n  size: 0.45\n", "rig.frame.size"),
    ("ipanema_2", "platform:\n  mass_model: parts\n", "rig.platform.mass_model"),
    ("ipanema_2", "cables:\n  groups: {upper: [0]}\n", "rig.cables")])
def test_a_key_of_another_family_in_a_rig_yaml_is_refused_in_one_line(tmp_path, parent, extra, key):
    """No flat union: a rig option file with a key its family's dataclass lacks stops composition, naming it."""
    from pipeline.__main__ import user_error

    rig = tmp_path / "rig"
    rig.mkdir()
    for path in (CONF / "rig").glob("*.yaml"):
        (rig / path.name).symlink_to(path)
    (rig / "bad.yaml").write_text(f"defaults:\n  - {parent}\n  - _self_\n\nname: bad\n{extra}")
    (tmp_path / "config.yaml").write_text("defaults:\n  - rig: d0\n  - _self_\n")
    with pytest.raises(Exception) as err:
        _compose(tmp_path, "bad")
    message = user_error(err.value)
    assert message is not None and message.startswith(f"{key}: ") and "\n" not in message, message


def test_a_key_of_another_family_on_the_command_line_is_refused_by_name():
    from tests.reliability import harness

    message = harness.outcome({"rig": "d0"}, ["+rig.file=data/caspr/IPAnema_2/IPAnema_2_cables.xml"])
    assert message is not None and message.startswith("rig.file: "), message
