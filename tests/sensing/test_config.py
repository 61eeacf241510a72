"""The sensors group's typed config (pipeline/sensing/config.py): the object the stages get, its checks."""
import pytest

from pipeline.engine.config import compose_group, compose_typed
from pipeline.errors import ConfigError
from pipeline.sensing.config import Schema, Uncertain, with_values


def test_the_stages_get_the_typed_object_with_the_yaml_values():
    s = compose_typed("sensors", "paper_hardware")
    assert isinstance(s, Schema) and isinstance(s.uncertain[0], Uncertain)
    plain = compose_group("sensors", "paper_hardware")
    assert s.as_dict() == plain                      # the same values, as the twin's builders read them


@pytest.mark.parametrize(("override", "key"), [
    ("uncertain.2.high=30.0", "sensors.uncertain[2].high"),      # dead band up to 30 V on a 24 V supply
    ("uncertain.4.low=-1e-4", "sensors.uncertain[4].low"),       # a negative compliance
    ("uncertain.0.low=1.5", "sensors.uncertain[0]"),             # an empty range
    ("identify.n_trials=0", "sensors.identify.n_trials"),
    ("pid.derivative_time_factor=-1", "sensors.pid.derivative_time_factor"),
    ("fusion.dynamic_tension_std_n=0", "sensors.fusion.dynamic_tension_std_n"),
    ("fusion.dynamic_tension_time_s=-0.1", "sensors.fusion.dynamic_tension_time_s"),
    ("fusion.command_accel_share=-1", "sensors.fusion.command_accel_share"),
])
def test_a_bad_value_is_one_line_naming_its_key(override, key):
    with pytest.raises(ConfigError) as err:
        compose_group("sensors", "paper_hardware", override)
    assert str(err.value).startswith(f"{key}:") and "\n" not in str(err.value)


def test_with_values_sets_dotted_keys_on_a_copy():
    s = compose_group("sensors", "hardware")
    out = with_values(s, {"motor.deadband_v": 2.0, "pid.tau_c_factor": 3.0})
    assert out["motor"]["deadband_v"] == 2.0 and out["pid"]["tau_c_factor"] == 3.0
    assert s["motor"]["deadband_v"] != 2.0
