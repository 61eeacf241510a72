"""One source for every config value: the schema dataclasses give types only, the YAML gives every value."""
from __future__ import annotations

import pytest
from omegaconf import DictConfig, ListConfig, OmegaConf

from pipeline import schemas
from pipeline.engine.config import missing_keys
from tests.reliability import harness

GROUPS = ("bound", "calibration", "camera", "controller", "landing", "plant", "report", "rig", "s4", "sensors",
          "ship", "trajectory", "workspace")


def _leaves(node, prefix=""):
    """(dotted key, is missing) of every leaf of a structured config."""
    for key in node:
        path = f"{prefix}{key}"
        if OmegaConf.is_missing(node, key):
            yield path, True
            continue
        value = node[key]
        if isinstance(value, DictConfig):
            yield from _leaves(value, f"{path}.")
        elif not isinstance(value, ListConfig):
            yield path, False


@pytest.mark.parametrize("group", GROUPS)
def test_schema_holds_no_default(group):
    module = next(m for m in schemas.modules() if m.GROUP == group)
    for name, schema in schemas.schemas(module).items():
        given = [key for key, missing in _leaves(OmegaConf.structured(schema)) if not missing]
        assert given == [], f"{group}/{name} defaults {given}: put the value in conf/{group}/*.yaml"


@pytest.mark.parametrize("group", GROUPS)
def test_every_option_sets_every_key(group):
    for option in sorted(p.stem for p in (harness.CONF / group).glob("*.yaml")):
        cfg = harness.base(**{group: option})[group]
        module = next(m for m in schemas.modules() if m.GROUP == group)
        assert missing_keys(module, cfg) == [], f"conf/{group}/{option}.yaml"   # the controller: its kind's keys


def test_a_key_left_out_of_the_yaml_is_missing_not_defaulted():
    """With no schema default to fall back on, a key deleted from the YAML stays ``???`` (validate reports it)."""
    schema = next(m.Schema for m in schemas.modules() if m.GROUP == "sensors")
    raw = OmegaConf.load(harness.CONF / "sensors" / "hardware.yaml")
    raw.pop("defaults")
    del raw.pid["kp"]
    assert OmegaConf.missing_keys(OmegaConf.merge(OmegaConf.structured(schema), raw)) == {"pid.kp"}


def test_shipped_workspace_cases_are_table_3_1():
    """The workspace default maps the seed's Table 3.1 (data/paper/workspace_table_3_1.csv), so its Table 3.2 rows
    apply; the CSV is the paper's copy, the YAML the configurable one."""
    from pipeline.rig.workspace_report import table_3_1

    cases = OmegaConf.to_container(harness.base().workspace.cases)
    assert [[float(v) for v in c] for c in cases] == table_3_1()
    assert len(table_3_1()) == 8 and table_3_1()[4] == [30.0, 0.0, 0.0]


def _fields(cls, prefix=""):
    """(dotted key, field, its nested dataclass or None) of every field of ``cls``, nested dataclasses walked."""
    import dataclasses
    import types
    import typing

    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        tp = hints[f.name]
        union = typing.get_origin(tp) in (typing.Union, types.UnionType)
        args = [a for a in typing.get_args(tp) if a is not type(None)] if union else []
        sub = tp if dataclasses.is_dataclass(tp) else (args[0] if len(args) == 1 and dataclasses.is_dataclass(args[0])
                                                        else None)
        yield f"{prefix}{f.name}", f, sub
        if sub is not None:
            yield from _fields(sub, f"{prefix}{f.name}.")


def _yaml_keys(node, prefix=""):
    for key, value in node.items():
        yield f"{prefix}{key}", value
        if isinstance(value, DictConfig):
            yield from _yaml_keys(value, f"{prefix}{key}.")


@pytest.mark.parametrize("group", sorted(m.GROUP for m in schemas.modules()))
def test_every_yaml_key_has_a_field_every_field_a_value_and_no_default_repeats_one(group):
    """Walks every option file of conf/<group>/ and every field of the dataclass it is built on."""
    import dataclasses

    problems = []
    for path in sorted((harness.CONF / group).glob("*.yaml")):
        raw = OmegaConf.load(path)
        raw.pop("defaults", None)
        composed = harness.base(**{group: path.stem})[group]
        cls = OmegaConf.get_type(composed)      # its <kind>_schema (or its parent option's)
        assert dataclasses.is_dataclass(cls), f"{path}: built on no dataclass"
        fields = {key: (f, sub) for key, f, sub in _fields(cls)}
        for key, value in _yaml_keys(raw):
            if key not in fields and not any(key.startswith(k + ".") for k, (f, sub) in fields.items() if sub is None):
                problems.append(f"{path.name}: {key} has no field in {cls.__name__}")
        for key, (f, sub) in fields.items():
            default = f.default if f.default is not dataclasses.MISSING else None
            if default not in (None, "???") and OmegaConf.select(raw, key) == default:
                problems.append(f"{cls.__name__}.{key}: its default {default!r} repeats {path.name}")
        problems += [f"{path.name}: field {k} has no value" for k in OmegaConf.missing_keys(composed)]
    assert problems == []
