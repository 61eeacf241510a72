"""Config validation of the controller and landing groups: one error naming the key."""
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from pipeline.errors import ConfigError
from pipeline.schemas import controller, landing


def _cfg(option="es_clf_qp", **kw):
    """The shipped ``conf/controller/<option>.yaml`` on its schema, with ``kw`` set."""
    shipped = OmegaConf.load(Path(__file__).resolve().parents[2] / "conf" / "controller" / f"{option}.yaml")
    shipped.pop("defaults")
    return OmegaConf.merge(OmegaConf.structured(controller.Schema), shipped, kw)


def _landing(**kw):
    shipped = OmegaConf.load(Path(__file__).resolve().parents[2] / "conf" / "landing" / "drone_1kg.yaml")
    shipped.pop("defaults")
    return OmegaConf.merge(OmegaConf.structured(landing.Schema), shipped, kw)


@pytest.mark.parametrize("option", controller.KINDS)
def test_shipped_options_are_valid_and_set_exactly_their_kind_s_keys(option):
    cfg = _cfg(option)
    controller.validate(cfg)
    assert set(OmegaConf.missing_keys(cfg)) == controller.unused(cfg)
    assert controller.unused(cfg).isdisjoint(controller.USES[option])


def test_landing_shipped_is_valid():
    landing.validate(_landing())


@pytest.mark.parametrize("option,key,value", [
    ("es_clf_qp", "rate_hz", 0.0), ("es_clf_qp", "rate_hz", -10.0), ("es_clf_qp", "plant_dt_s", 0.0),
    ("pd_tension_distribution", "kp", 0.0), ("pd_tension_distribution", "kd", -1.0),
    ("clf_qp_paper", "decay_rate", 0.0), ("es_clf_qp", "epsilon", 0.0), ("es_clf_qp", "q_pos", -1.0),
    ("es_clf_qp", "r_input", 0.0), ("clf_qp_paper", "penalty", 0.0), ("es_clf_qp", "observer_bandwidth_rad_s", 0.0)])
def test_non_positive_values_name_the_key(option, key, value):
    with pytest.raises(ConfigError, match=rf"^controller\.{key}: must be > 0"):
        controller.validate(_cfg(option, **{key: value}))


def test_a_key_of_the_kind_left_unset_is_named():
    """Keys of other kinds may stay ``???``; a key the kind reads may not (config.validate names it)."""
    from pipeline.config import validate
    from tests.reliability import harness

    cfg = harness.base(controller="pd_tension_distribution").copy()   # base() is cached: never edit it in place
    cfg.controller.kd = "???"
    with pytest.raises(ConfigError, match=r"^controller\.kd: missing mandatory value"):
        validate(cfg)


def test_rate_must_divide_the_plant_rate():
    with pytest.raises(ConfigError, match=r"^controller\.rate_hz: must divide"):
        controller.validate(_cfg(rate_hz=300.0))
    controller.validate(_cfg(rate_hz=1000.0))


@pytest.mark.parametrize("key,value,msg", [("kind", "lqr", "must be one of"), ("solver", "cvx", "must be one of"),
                                           ("tracking_weights", [1.0, 2.0], "must be 6 positive"),
                                           ("margin_weight", -1.0, "must be >= 0")])
def test_bad_choices_name_the_key(key, value, msg):
    with pytest.raises(ConfigError, match=rf"^controller\.{key}: {msg}"):
        controller.validate(_cfg(**{key: value}))


def test_landing_validation():
    with pytest.raises(ConfigError, match=r"^landing\.mass_kg: must be >= 0"):
        landing.validate(_landing(mass_kg=-1.0))
    with pytest.raises(ConfigError, match=r"^landing\.time_s: must be >= 0"):
        landing.validate(_landing(time_s=-1.0))


def test_factory_builds_each_kind(model):
    from pipeline.control.factory import make_controller
    from tests.control.conftest import D0, params

    for kind in controller.KINDS:
        stick = (0.0034,) * 3 + (0.02,) * 3 if kind == "mpc" else None
        c = make_controller(params(kind, yardstick=stick), D0, model)
        assert c.rate_hz == _cfg(kind).rate_hz
    with pytest.raises(ValueError, match="unknown kind"):
        make_controller(params("es_clf_qp", kind="lqr"), D0, model)
