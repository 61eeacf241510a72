"""Structured configs, one module per Hydra config group.

Each module defines ``GROUP`` (the group name), ``Schema`` (a dataclass: the types) and
``validate(cfg)`` (the meaning; raises :class:`pipeline.errors.ConfigError` naming the dotted key).
"""
from __future__ import annotations

import importlib
import pkgutil
from types import ModuleType


def modules() -> list[ModuleType]:
    """Every schema module in this package, sorted by group name."""
    found = [importlib.import_module(f"{__name__}.{m.name}") for m in pkgutil.iter_modules(__path__)]
    return sorted(found, key=lambda m: m.GROUP)
