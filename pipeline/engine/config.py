"""Config registration (structured configs in Hydra's ConfigStore) and semantic validation."""
from __future__ import annotations

import dataclasses
from types import ModuleType
from typing import Any, cast

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, ListConfig, OmegaConf

from pipeline import schemas
from pipeline.engine.keys import nonfinite
from pipeline.errors import ConfigError, require


def register() -> None:
    """Store each group's dataclasses as ``<group>/<kind>_schema`` (or ``<group>/<group>_schema``) for the option
    files' defaults lists."""
    store = ConfigStore.instance()
    for module in schemas.modules():
        for name, cls in schemas.schemas(module).items():
            store.store(group=module.GROUP, name=name, node=cls)


def module_of(group: str) -> ModuleType | None:
    return next((m for m in schemas.modules() if m.GROUP == group), None)


def typed(group: str, node: DictConfig) -> Any:
    """The typed object of a typed group's node (its dataclass's checks run: ConfigError naming the key). A node
    composed from an option file already has its dataclass; a plain one is given the dataclass its tag names."""
    module = module_of(group)
    assert module is not None and schemas.typed(module), group
    cls = OmegaConf.get_type(node)
    if dataclasses.is_dataclass(cls):   # Hydra's ``+key=value`` can add a key the dataclass does not have
        extra = sorted(str(k) for k in set(node.keys()) - {f.name for f in dataclasses.fields(cls)})
        require(not extra, f"{group}.{extra[0] if extra else ''}",
                f"is not a key of {cls.__name__} (conf/{group}/); remove it, or choose the option that has it")
        if getattr(module, "TYPES_ITS_CHILDREN", False):   # a dict of other groups' configs: its dataclass types them
            node = cast(DictConfig, OmegaConf.merge(OmegaConf.structured(cls), OmegaConf.to_container(node)))
    else:
        kinds = getattr(module, "KINDS", None)
        if kinds is None:
            cls = module.Schema
        else:
            tag = node.get(module.TAG)
            require(tag in kinds, f"{group}.{module.TAG}", f"must be one of {', '.join(kinds)}; got {tag!r}")
            cls = kinds[tag]
        node = cast(DictConfig, OmegaConf.merge(OmegaConf.structured(cls), node))
    try:
        return OmegaConf.to_object(node)
    except ConfigError as exc:
        raise _rebased(exc, group, getattr(module, "NESTED", {})) from None


def _rebased(exc: ConfigError, group: str, nested: dict[str, str]) -> ConfigError:
    """A nested group's error (``camera.ship`` holds a ``trajectory`` config, which names its keys
    ``trajectory.<key>``) naming the key where it sits (``camera.ship.<key>``)."""
    for field, other in nested.items():
        if str(exc).startswith(f"{other}."):
            return ConfigError(f"{group}.{field}.{str(exc).removeprefix(other + '.')}")
    return exc


def _strings(cfg: DictConfig, key: str) -> list[str]:
    value = cfg.get(key)
    require(isinstance(value, ListConfig) and all(isinstance(v, str) for v in value), key,
            f"must be a list of stage names, e.g. {key}=[calibration,workspace], got {value!r}")
    return list(value)


def validate(cfg: DictConfig) -> None:
    """Check the top-level keys, then every group present in ``cfg`` with its own ``validate``."""
    _strings(cfg, "stages")
    _strings(cfg, "rerun")
    require(isinstance(cfg.get("seed"), int) and not isinstance(cfg.get("seed"), bool), "seed",
            f"must be an integer, got {cfg.get('seed')!r}")
    require(isinstance(cfg.get("cache", {}).get("dir"), str) and cfg.cache.dir != "", "cache.dir",
            "must be a directory path")
    built: dict[str, Any] = {}
    for module in schemas.modules():
        if module.GROUP in cfg:
            if missing := missing_keys(module, cfg[module.GROUP]):
                raise ConfigError(f"{missing[0]}: missing mandatory value; set it in conf/{module.GROUP}/ "
                                  "or on the command line")
            no_nan(OmegaConf.to_container(cfg[module.GROUP], resolve=True), module.GROUP)
            if schemas.typed(module):
                built[module.GROUP] = typed(module.GROUP, cfg[module.GROUP])
            else:
                module.validate(cfg[module.GROUP])
    if "plant" in built and "sensors" in built and "rig" in built and built["plant"].kind == "twin":   # across groups
        from pipeline.rig.config import build

        built["plant"].check_twin(built["sensors"], build(cast(dict[str, Any], OmegaConf.to_container(cfg.rig,
                                                                                                       resolve=True))))
    if {"plant", "bound"} <= set(built) and (not cfg.stages or "bound" in cfg.stages):   # S/S*: one yardstick
        built["plant"].check_bound(built["bound"])
    if "landing" in built and built["landing"].plant == "twin" and {"sensors", "plant", "rig"} <= set(built):
        from pipeline.rig.config import build

        built["landing"].check_twin(built["sensors"], build(cast(dict[str, Any], OmegaConf.to_container(
            cfg.rig, resolve=True))), built["plant"], built.get("controller"))
    if "rig" in cfg and "landing" in cfg:   # across groups: a parts-model deck must hold the rigid drone
        from pipeline.rig.parts import deck_violation

        if why := deck_violation(OmegaConf.to_container(cfg.rig, resolve=True),  # type: ignore[arg-type]
                                 OmegaConf.to_container(cfg.landing, resolve=True)):  # type: ignore[arg-type]
            raise ConfigError(why)


def missing_keys(module: ModuleType, node: DictConfig) -> list[str]:
    """The ``???`` keys of a group (dotted, from the root) that its option reads: a schema module may name keys
    the option does not read (``unused(node)``, e.g. the controller's other kinds), which may stay ``???``."""
    unused: set[str] = getattr(module, "unused", lambda _: set())(node)
    return sorted(k for k in OmegaConf.missing_keys(node) if k.split(".", 1)[-1] not in unused)


def no_nan(value: object, where: str) -> None:
    """Raise ConfigError if a NaN/inf hides anywhere in a plain config container."""
    if (found := nonfinite(value, where)) is not None:
        raise ConfigError(f"{found[0]}: must be finite, got {found[1]!r}")


def compose_group(group: str, option: str, *overrides: str) -> dict:
    """The plain ``group`` subtree of ``<group>=<option>`` as Hydra composes it from conf/ (for benchmarks and
    tests), with ``<group>.<key>=<value>`` overrides, validated. Composed alone (``+<group>=<option>``, no
    primary config): no group interpolates another, and it is 4× faster than composing every group."""
    from hydra import compose, initialize_config_dir

    from pipeline.engine.artifacts import ROOT

    register()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base=None):
        cfg = compose(overrides=[f"+{group}={option}", *(f"{group}.{o}" for o in overrides)])
    module = next(m for m in schemas.modules() if m.GROUP == group)
    if schemas.typed(module):
        typed(group, cfg[group])
    else:
        module.validate(cfg[group])
    return OmegaConf.to_container(cfg[group], resolve=True)  # type: ignore[return-value]


def compose_typed(group: str, option: str, *overrides: str) -> Any:
    """:func:`compose_group` as the group's typed object (a typed group)."""
    return typed(group, OmegaConf.create(compose_group(group, option, *overrides)))
