"""The yardstick of the bound and of the MPC's cost: Table 4.2's RMSEs per DOF, from a paper table (data/paper/)."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from pipeline.errors import DataError
from pipeline.motion.names import RANGE_KEYS as DOFS

PROJECT = Path(__file__).resolve().parents[2]


def yardstick(path: Path, trajectory: str) -> dict[str, float]:
    """RMSE per DOF (m, deg) of Table 4.2 for ``trajectory``: the ``paper`` column of the rows whose metric is
    ``rmse.<dof>`` and whose match has ``trajectory=<trajectory>`` (they must agree). ValueError if not found."""
    found: dict[str, set[float]] = {d: set() for d in DOFS}
    with Path(path).open(newline="") as f:
        for row in csv.DictReader(f):
            metric = row.get("metric") or ""
            match = dict(kv.split("=", 1) for kv in (row.get("match") or "").split(";") if "=" in kv)
            if metric.startswith("rmse.") and metric[5:] in found and match.get("trajectory") == trajectory \
                    and (row.get("source") or "").startswith("Table 4.2"):
                found[metric[5:]].add(float(row["paper"]))
    missing = [d for d, v in found.items() if len(v) != 1]
    if missing:
        raise ValueError(f"no single Table 4.2 RMSE for {', '.join(missing)} on '{trajectory}'")
    return {d: found[d].pop() for d in DOFS}


def yardstick_si(path: Path, trajectory: str) -> np.ndarray:
    """:func:`yardstick` as s (6,) in m and rad."""
    return to_si(yardstick(path, trajectory))


def to_si(stick: dict[str, float]) -> np.ndarray:
    """A yardstick {surge_m, …, yaw_deg} as s (6,) in m and rad."""
    s = np.array([stick[d] for d in DOFS], dtype=float)
    s[3:] = np.deg2rad(s[3:])
    return s


def resolve(file: str) -> Path:
    """A config's yardstick file: relative to the project root unless absolute."""
    return Path(file) if Path(file).is_absolute() else PROJECT / file


def load(file: str, trajectory: str, key: str) -> tuple[Path, dict[str, float]]:
    """The config's yardstick: ``file`` (:func:`resolve`) and its :func:`yardstick`; DataError naming the config
    ``key`` (e.g. ``bound.yardstick_file``) if unusable."""
    path = resolve(file)
    try:
        return path, yardstick(path, trajectory)
    except (OSError, ValueError, KeyError) as exc:
        raise DataError(f"{key}: {path}: {exc}; point it at a paper table with Table 4.2's rmse.<dof> rows "
                        "(data/paper/control.csv)") from None
