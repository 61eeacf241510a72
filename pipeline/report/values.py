"""Readable numbers and flattened metrics: the two ways the report shows a metrics.json."""
from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

from pipeline.engine.keys import walk

INLINE_LIST = 8  # lists of scalars up to this length are shown inline, longer ones as a summary


def is_number(value: Any) -> bool:
    """A real, finite number (bools excluded)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def fmt(value: Any) -> str:
    """A number with 5 significant digits, integers in full, large ones without an exponent."""
    if isinstance(value, bool) or value is None:
        return str(value).lower()
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        if value.is_integer() and abs(value) < 1e15:
            return str(int(value))
        if 1e5 <= abs(value) < 1e15:
            return f"{value:.0f}"
        if abs(value) >= 1e-4:
            return f"{value:.5g}"
        return f"{value:.4e}"
    return str(value)


def fmt_signed(value: float) -> str:
    text = fmt(value)
    return text if text.startswith("-") else f"+{text}"


def _summary(values: list[Any]) -> str:
    if all(is_number(v) for v in values):
        return f"{len(values)} values, {fmt(min(values))} … {fmt(max(values))}"
    if all(isinstance(v, list) for v in values):
        inner = {len(v) for v in values}
        shape = f"{len(values)}×{inner.pop()}" if len(inner) == 1 else f"{len(values)} rows"
        return f"array {shape}"
    return f"{len(values)} items"


def flatten(metrics: Any, prefix: str = "") -> Iterator[tuple[str, str]]:
    """(dotted path, readable value) for every leaf; lists of dicts are indexed (``sensors.3.a``)."""
    if isinstance(metrics, dict):
        if not metrics:
            yield prefix, "{}"
        for key, value in metrics.items():
            yield from flatten(value, f"{prefix}.{key}" if prefix else str(key))
    elif isinstance(metrics, list):
        if metrics and all(isinstance(v, dict) for v in metrics):
            for i, value in enumerate(metrics):
                yield from flatten(value, f"{prefix}.{i}" if prefix else str(i))
        elif len(metrics) <= INLINE_LIST and not any(isinstance(v, (list, dict)) for v in metrics):
            yield prefix, "[" + ", ".join(fmt(v) for v in metrics) + "]"
        else:
            yield prefix, _summary(metrics)
    else:
        yield prefix, fmt(metrics)


def lookup(metrics: Any, path: str) -> Any:
    """The value at a dotted path (``cases.1.feasible_pct``, ``sensors.3.robust.a``), or None if absent.

    A part indexes a dict by key or a list by position.
    """
    try:
        return walk(metrics, path)
    except KeyError:
        return None
