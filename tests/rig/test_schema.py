from pathlib import Path

import pytest
from omegaconf import OmegaConf

from pipeline.errors import ConfigError
from pipeline.rig import make_rig, rig_from_dict
from pipeline.schemas import rig as schema

CONF = Path(__file__).resolve().parents[2] / "conf"
DESIGN_VALUES = {"d0": {}, "h1": {"height": 0.0125}, "h2": {"height": 0.0375}, "w1": {"width": 0.05},
                 "w2": {"width": 0.15}, "c1": {"attach_offset": 0.0125}, "c2": {"attach_offset": 0.0375}}


def _cfg(**changes):
    cfg = OmegaConf.structured(schema.Schema)
    for key, value in changes.items():
        OmegaConf.update(cfg, key.replace("__", "."), value)
    return cfg


def _fails(match, **changes):
    with pytest.raises(ConfigError, match=match):
        schema.validate(_cfg(**changes))


def test_defaults_are_d0_and_valid():
    schema.validate(_cfg())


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

    from pipeline.config import register

    register()
    with initialize_config_dir(config_dir=str(config_dir), version_base="1.3"):
        return compose("config", overrides=[f"rig={option}"])


@pytest.mark.parametrize("option", sorted(DESIGN_VALUES))
def test_rig_options_compose_and_inherit_d0(tmp_path, option):
    (tmp_path / "rig").symlink_to(CONF / "rig")
    (tmp_path / "config.yaml").write_text("defaults:\n  - rig: d0\n  - _self_\n")
    cfg = _compose(tmp_path, option).rig
    schema.validate(cfg)
    assert cfg.name == option
    expected = {"width": 0.10, "height": 0.025, "attach_offset": 0.025, **DESIGN_VALUES[option]}
    assert {k: cfg.platform[k] for k in expected} == expected
    assert (cfg.frame.size, cfg.platform.mass, cfg.tension.min, cfg.tension.max) == (0.45, 0.858, 2.0, 30.0)
    rig = rig_from_dict(OmegaConf.to_container(cfg, resolve=True))
    assert rig.width == make_rig(0.45, expected["width"], 0.025, 0.025, 0.858, 0.001, 2, 30).width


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
