"""Read-sets: changing one config key changes the cache key of exactly the stages that read it and of their
dependents, no other (the expected sets below are written from what each stage computes, not from its
``@stage(reads=...)``), and a stage sees nothing of the config its key does not cover."""
from __future__ import annotations

import copy
import functools

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf

from pipeline.control.config import EsClfQp
from pipeline.engine import config, runner
from pipeline.engine.runner import cache_key, plan, registry, resolve, view
from pipeline.errors import ConfigError
from tests.helpers import ROOT

DOWNSTREAM_OF_TRAJECTORY = {"trajectory", "control", "bound", "fusion", "identify"}
CHANGES = [
    # (override, the stages whose key must change; every other stage's must not)
    ("seed=1", set(registry())),
    ("rig.tension.max=150", {"workspace", "design", "landing"} | DOWNSTREAM_OF_TRAJECTORY),
    ("rig.cable.diameter=0.002", {"workspace", "design", "landing"} | DOWNSTREAM_OF_TRAJECTORY),
    ("rig.gravity=9.80665", {"workspace", "design", "landing"} | DOWNSTREAM_OF_TRAJECTORY),
    # the trajectory's feasibility check reads these two workspace keys, and nothing else of the group
    ("workspace.floor=false", {"workspace"} | DOWNSTREAM_OF_TRAJECTORY),
    ("workspace.conditions=[static,floor]", {"workspace"} | DOWNSTREAM_OF_TRAJECTORY),
    ("workspace.grid_step_m=0.02", {"workspace"}),
    ("workspace.fcl_sample=10", {"workspace"}),
    ("workspace.grid=nodes", {"workspace", "design"}),
    ("workspace.frame_member_m=0.03", {"workspace", "design"}),
    ("workspace.drone_on_deck=true", {"workspace", "design"}),   # the maps' gravity wrench, not the trajectory's check
    ("workspace.threads=1", set()),          # settings: cannot change an output, key nothing
    ("workspace.chunk=1000", set()),
    ("trajectory.duration_s=8", {"design", "landing"} | DOWNSTREAM_OF_TRAJECTORY),
    ("controller.penalty=50", {"control", "bound", "fusion", "identify", "landing"}),
    ("controller.rate_hz=50", {"control", "bound", "fusion", "identify", "landing"}),
    ("landing.mass_kg=2", {"control", "bound", "design", "landing"}),
    ("landing.announced=true", {"control", "bound", "landing"}),   # the design search's landing is a wrench, never announced
    ("landing.payload=rigid", {"control", "bound", "design", "landing"}),
    ("landing.drone.com_height_m=0.05", {"control", "bound", "design", "landing"}),
    # the experiment's keys share the landing group; control and bound read only the drone's five keys of it
    ("landing.hover.altitude_m=0.5", {"landing"}),
    # the workspace reads the drone's keys only for workspace.drone_on_deck (reads_if): test below
    ("landing.processes=1", set()),
    ("bound.pad_s=0.3", {"bound"}),
    ("bound.processes=1", set()),
    # the control stage reads sensors and needs calibration only for plant=twin (reads_if, needs_if: test below)
    ("sensors.seed=3", {"fusion", "identify"}),
    ("calibration.outlier_z=3.0", {"calibration", "fusion", "identify"}),
    ("plant.kind=twin", {"control", "bound"}),
    ("plant.compare.mpc.horizon_s=0.3", {"control", "bound"}),
    ("camera.altitude_m=6", {"camera", "landing"}),
    ("s4.mass=1.0", {"s4"}),
    # the trajectory stage reads the ship only for kind ship_bem (reads_if): not a periodic trajectory
    ("ship.hull.kg_m=5.0", {"hydro", "landing"}),
    ("design.n_trials=10", {"design"}),
    ("report.metrics_max_rows=10", {"report"}),
]


@pytest.fixture(autouse=True, scope="module")
def _memoised_digests():
    """Source and file digests and the stage registry once per module (no test here changes them; the config is
    what varies)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(runner, "code_digest", functools.cache(runner.code_digest))
        mp.setattr(runner, "_sha256", functools.cache(runner._sha256))
        mp.setattr(runner, "registry", functools.cache(runner.registry))
        yield


@functools.cache
def _composed(*overrides: str) -> DictConfig:
    config.register()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("config", list(overrides))


@functools.cache
def _cfg(*overrides: str) -> DictConfig:
    """The config of ``overrides``: a group selection (``trajectory=perry_ss6_bem``) composed by Hydra, a value
    (``rig.gravity=9.80665``) parsed by Hydra's override parser and set on a copy of the composed default (one
    compose instead of one per row; ``test_values_set_on_the_default_equal_hydra_s_compose`` checks the two agree)."""
    base = _composed()
    parsed = OverridesParser.create().parse_overrides(list(overrides))
    if any(isinstance(base.get(o.key_or_group), DictConfig) for o in parsed):
        return _composed(*overrides)
    cfg = copy.deepcopy(base)
    for o in parsed:
        OmegaConf.update(cfg, o.key_or_group, o.value(), merge=False)
    return cfg


@pytest.mark.parametrize("override", ["seed=1", "rig.gravity=9.80665", "workspace.conditions=[static,floor]",
                                      "landing.announced=true", "plant.kind=twin"])
def test_values_set_on_the_default_equal_hydra_s_compose(override):
    assert OmegaConf.to_container(_cfg(override), resolve=True) == \
        OmegaConf.to_container(_composed(override), resolve=True)


@functools.cache
def keys(*overrides: str) -> dict[str, str]:
    """Every registered stage's cache key for the config of ``overrides``, upstream keys chained as the runner
    chains them."""
    cfg = _cfg(*overrides)
    known = resolve(runner.registry(), cfg)
    out: dict[str, str] = {}
    for st in plan(list(known), known):
        out[st.name] = cache_key(st, cfg, {n: out[n] for n in st.needs})
    return out


def test_every_group_has_a_row():
    groups = {line.split(".")[0].split("=")[0] for line, _ in CHANGES} - {"seed"}
    assert groups == set(_cfg()) - {"stages", "rerun", "seed", "cache"}


@pytest.mark.parametrize("override, expected", CHANGES, ids=[line for line, _ in CHANGES])
def test_changing_one_key_recomputes_exactly_its_readers(override, expected):
    before, after = keys(), keys(override)
    assert {name for name in before if before[name] != after[name]} == expected


def test_the_workspace_reads_the_drone_only_when_it_carries_it():
    on = "workspace.drone_on_deck=true"
    before, after = keys(on), keys(on, "landing.drone.com_height_m=0.05")
    assert {name for name in before if before[name] != after[name]} == {"workspace", "control", "bound", "design",
                                                                         "landing"}


@pytest.mark.parametrize("override, expected", [
    ("sensors.seed=3", {"fusion", "identify", "control", "bound"}),
    ("calibration.outlier_z=3.0", {"calibration", "fusion", "identify", "control", "bound"}),
])
def test_on_plant_twin_the_control_stage_reads_the_sensors_and_needs_the_calibration(override, expected):
    before, after = keys("plant.kind=twin"), keys("plant.kind=twin", override)
    assert {name for name in before if before[name] != after[name]} == expected


@pytest.mark.parametrize("override, expected", [
    ("sensors.seed=3", {"fusion", "identify", "landing"}),
    ("calibration.outlier_z=3.0", {"calibration", "fusion", "identify", "landing"}),
    ("plant.state_source=mocap", {"control", "bound", "landing"}),
    ("plant.mocap.latency_s=0.02", {"control", "bound", "landing"}),
    ("plant.step_amplitude_n=5", {"control", "bound"}),          # the control stage's comparison only
])
def test_on_a_twin_landing_the_landing_stage_reads_the_sensors_and_the_state_source(override, expected):
    before, after = keys("landing.plant=twin"), keys("landing.plant=twin", override)
    assert {name for name in before if before[name] != after[name]} == expected


def test_every_key_keys_some_stage_unless_it_is_a_setting():
    """No config key is invisible to the cache: changing any leaf of the default config changes some stage's key,
    except the ``setting()`` fields (threads, chunk, processes)."""
    known = registry()

    def keyed(cfg):   # the config part of every stage's key (cheaper than the whole key, 200 times)
        return {name: runner.keyed_config(st, cfg) for name, st in known.items()}

    # The leaves are changed in the plain resolved config (keyed_config reads any Mapping), not through OmegaConf:
    # the same keyed parts, checked once here, at a fraction of the cost per leaf.
    plain = OmegaConf.to_container(_cfg(), resolve=True)
    base = keyed(plain)
    assert base == keyed(_cfg())
    settings = {"workspace.threads", "workspace.chunk", "bound.processes", "landing.processes"}
    dead = []
    for group in set(plain) - {"stages", "rerun", "seed", "cache"}:
        for path, value in _leaves(plain[group], group):
            if isinstance(value, (dict, list)) or value is None or value == "???":   # ???: a key the kind does not read
                continue
            changed = copy.deepcopy(plain)
            *parents, leaf = path.split(".")
            functools.reduce(lambda node, part: node[part], parents, changed)[leaf] = _other(value)
            if (keyed(changed) == base) != (path in settings):
                dead.append(path)
    assert dead == []


def _leaves(node, prefix):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, f"{prefix}.{k}")
    else:
        yield prefix, node


def _other(value):
    if isinstance(value, bool):
        return not value
    if isinstance(value, (int, float)):
        return value + 1
    return f"{value}_x"


def test_a_stage_sees_only_what_keys_it():
    v = view(_cfg(), resolve(registry(), _cfg())["trajectory"])
    assert set(v) == {"trajectory", "rig", "workspace", "seed"}   # no ship: a periodic trajectory
    assert set(v.plain["workspace"]) == {"conditions", "floor", "chunk"}   # chunk: a setting, keying nothing
    assert v.workspace.floor is True                              # a typed group read field by field
    with pytest.raises(ConfigError, match="^workspace.threads: stage 'trajectory' reads it but does not declare"):
        float(v.workspace.threads)
    with pytest.raises(ConfigError, match="^ship: stage 'trajectory' reads it but does not declare it"):
        v.ship
    bem = view(_cfg("trajectory=perry_ss6_bem"), resolve(registry(), _cfg("trajectory=perry_ss6_bem"))["trajectory"])
    assert "ship" in bem
    with pytest.raises(ConfigError, match="^controller: stage 'trajectory' reads it but does not declare it"):
        _ = v.controller
    assert type(view(_cfg(), registry()["control"]).controller) is EsClfQp   # a typed group: its kind's object


def test_a_typed_group_read_field_by_field_is_its_object_with_the_rest_unread():
    """The design search reads four landing keys: it gets a Landing whose other fields raise on any use, also
    after ``as_dict`` (``dataclasses.asdict`` copies them)."""
    landing = view(_cfg(), registry()["design"]).landing
    assert landing.mass_kg == _cfg().landing.mass_kg and landing.payload == _cfg().landing.payload
    for use in (lambda: len(landing.policies), lambda: landing.as_dict()["hover"]["altitude_m"],
                lambda: bool(landing.announced)):
        with pytest.raises(ConfigError, match="^landing.(policies|hover|announced): stage 'design' reads it but"):
            use()
