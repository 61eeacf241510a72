"""The pipeline's user-facing errors: each becomes one line on stderr and a non-zero exit."""
from __future__ import annotations

import math
from typing import Any


class PipelineError(Exception):
    """An error the user can fix; its message is the whole report."""


class ConfigError(PipelineError):
    """A config value is missing, malformed or physically impossible. Message starts with the dotted key."""


class DataError(PipelineError):
    """An input or cached file is missing, truncated or malformed. Message starts with the path."""


class StageError(PipelineError):
    """A stage failed numerically (NaN/inf state, unusable result). Message names the signal and time."""


def require(cond: bool, key: str, msg: str) -> None:
    """Raise ``ConfigError("<key>: <msg>")`` unless ``cond``."""
    if not cond:
        raise ConfigError(f"{key}: {msg}")


def _get(cfg: Any, dotted: str) -> Any:
    node = cfg
    for part in dotted.split("."):
        node = node[part]
    return node


def finite(cfg: Any, group: str, *keys: str) -> None:
    """Each ``group.key`` must be a finite number."""
    for key in keys:
        value = _get(cfg, key)
        require(isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value),
                f"{group}.{key}", f"must be a finite number, got {value!r}")


def positive(cfg: Any, group: str, *keys: str) -> None:
    """Each ``group.key`` must be a finite number > 0."""
    finite(cfg, group, *keys)
    for key in keys:
        value = _get(cfg, key)
        require(value > 0, f"{group}.{key}", f"must be > 0, got {value!r}")


def non_negative(cfg: Any, group: str, *keys: str) -> None:
    """Each ``group.key`` must be a finite number >= 0."""
    finite(cfg, group, *keys)
    for key in keys:
        value = _get(cfg, key)
        require(value >= 0, f"{group}.{key}", f"must be >= 0, got {value!r}")


def in_range(cfg: Any, group: str, key: str, lo: float, hi: float, *, hi_open: bool = False) -> None:
    """``group.key`` must lie in [lo, hi] (or [lo, hi) with ``hi_open``)."""
    finite(cfg, group, key)
    value = _get(cfg, key)
    ok = lo <= value < hi if hi_open else lo <= value <= hi
    bracket = ")" if hi_open else "]"
    require(ok, f"{group}.{key}", f"must be in [{lo}, {hi}{bracket}, got {value!r}")
