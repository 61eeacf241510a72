"""What a stage writes: the StageContext handed to each stage, and the run record ``run.json``."""
from __future__ import annotations

import json
import logging
import math
import subprocess
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np
from omegaconf import OmegaConf

from pipeline.engine.keys import nonfinite
from pipeline.errors import DataError, StageError, require_finite
from pipeline.mcap_log import McapLog

if TYPE_CHECKING:  # pandas (0.3 s to import) only where a table is read: a cached stage never is
    import pandas as pd

log = logging.getLogger(__name__)
T = TypeVar("T")
ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("hydra-core", "omegaconf", "casadi", "pin", "filterpy", "opencv-python-headless", "trimesh",
            "python-fcl", "mcap", "pandas", "pyarrow", "numpy", "scipy", "matplotlib")


def dump_json(obj: Any, path: Path, label: str | None = None) -> None:
    """Write strict JSON (NaN/inf refused: a StageError naming the file, or ``label``, and the key path)."""
    try:
        text = json.dumps(obj, indent=2, allow_nan=False, default=_plain)
    except ValueError as exc:
        where, value = nonfinite(obj) or ("a value", str(exc))
        raise StageError(f"{label or path.name}: {where} is {value}; NaN/inf cannot be stored in strict JSON — "
                         "find where this result stopped being finite") from None
    path.write_text(text + "\n")


def _plain(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def load_json(path: Path) -> Any:
    try:
        return json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise DataError(f"{path}: missing") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: not valid JSON ({exc})") from None


@dataclass
class StageContext:
    """Everything a stage may touch: its config, its upstream artifacts, and its output directory."""

    name: str
    cfg: Any          # pipeline.engine.runner.StageConfig: the stage's declared reads, typed groups as objects
    out: Path
    inputs: dict[str, Path]
    figures: list[dict[str, str]] = field(default_factory=list)

    # --- upstream artifacts
    def input(self, stage: str) -> Path:
        if stage not in self.inputs:
            raise StageError(f"stage {self.name!r} reads {stage!r} but does not declare it in needs=")
        return self.inputs[stage]

    def metrics(self, stage: str) -> dict[str, Any]:
        return load_json(self.input(stage) / "metrics.json")

    def read_mcap(self, stage: str, name: str | None = None) -> list[tuple[str, float, dict[str, Any]]]:
        """Every message of an upstream ``<name or stage>.mcap`` as (topic, log time s, decoded JSON)."""
        return read_mcap(self.input(stage) / f"{name or stage}.mcap")

    def read_table(self, stage: str, table: str) -> pd.DataFrame:
        import pandas as pd

        path = self.input(stage) / f"{table}.parquet"
        try:
            return pd.read_parquet(path)
        except FileNotFoundError:
            raise DataError(f"{path}: missing") from None
        except Exception as exc:  # pyarrow raises several types for a corrupt file
            raise DataError(f"{path}: not a readable Parquet file ({type(exc).__name__}: {exc})") from None

    # --- own artifacts
    def table(self, name: str, df: pd.DataFrame, missing: Iterable[str] = ()) -> Path:
        """Write ``<name>.parquet``. A time series (a ``t`` column) must be finite, see :meth:`check_state`."""
        self.check_state(f"{name}.parquet", df, missing)
        path = self.out / f"{name}.parquet"
        df.to_parquet(path, index=False)
        return path

    def csv(self, name: str, df: pd.DataFrame, missing: Iterable[str] = ()) -> Path:
        """Write ``<name>.csv``, checked like :meth:`table`."""
        self.check_state(f"{name}.csv", df, missing)
        path = self.out / f"{name}.csv"
        df.to_csv(path, index=False)
        return path

    def check_state(self, file: str, df: pd.DataFrame, missing: Iterable[str] = ()) -> None:
        """StageError naming the column and time if a time series (a ``t`` column) holds NaN or ±inf.

        Columns in ``missing`` may hold NaN for "no value" (e.g. a frame without a detection); ±inf never.
        """
        if "t" not in df.columns:
            return
        t = df["t"].to_numpy(dtype=float, na_value=np.nan)
        require_finite(f"{self.name}/{file}: column 't'", t)
        missing = set(missing)
        for col in df.select_dtypes("number").columns:
            values = df[col].to_numpy(dtype=float, na_value=np.nan)
            if col in missing:
                values = np.where(np.isnan(values), 0.0, values)
            require_finite(f"{self.name}/{file}: column {col!r}", values, t)

    def json(self, name: str, obj: Any) -> Path:
        path = self.out / f"{name}.json"
        dump_json(obj, path)
        return path

    def figure(self, name: str, fig: Any, caption: str) -> Path:
        """Save a matplotlib figure as PNG with its caption (shown by the report) and close it."""
        import matplotlib.pyplot as plt

        path = self.out / f"{name}.png"
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)
        self.figures.append({"file": path.name, "caption": caption})
        return path

    def mcap(self) -> McapLog:
        """The stage's MCAP file ``<stage>.mcap``, with the resolved config as metadata."""
        plain = getattr(self.cfg, "plain", None)   # a stage's view (pipeline.engine.runner.StageConfig) or DictConfig
        config = OmegaConf.to_yaml(plain if plain is not None else self.cfg, resolve=True)
        return _FiniteLog(self.out / f"{self.name}.mcap", metadata={"config": {"yaml": config}})

    # --- helpers
    def rng(self, seed: int, *stream: int) -> np.random.Generator:
        """A generator seeded from a config seed (and optional sub-stream numbers)."""
        return np.random.default_rng([int(seed), *map(int, stream)])

    def progress(self, items: Iterable[T], desc: str, total: int | None = None) -> Iterator[T]:
        """Yield ``items``, logging ``desc`` progress about every 10 %."""
        if total is None:
            total = len(items) if hasattr(items, "__len__") else None  # type: ignore[arg-type]
        step = max(1, (total or 10) // 10)
        for i, item in enumerate(items, 1):
            yield item
            if total and (i % step == 0 or i == total):
                log.info("[%s] %s: %d/%d (%d %%)", self.name, desc, i, total, round(100 * i / total))


class _FiniteLog(McapLog):
    """An McapLog whose refusal of NaN/inf is a StageError naming the file, topic, time and field."""

    def write(self, topic: str, schema_name: str, message: dict[str, Any], t_s: float) -> None:
        try:
            if not math.isfinite(t_s):
                raise ValueError("log time")
            super().write(topic, schema_name, message, t_s)
        except ValueError:  # json.dumps(allow_nan=False) found NaN/inf: say where (only then walk the message)
            where, value = nonfinite(message) or ("log time", t_s)
            raise StageError(f"{self.path.name}: {topic} at t = {t_s} s: {where} is {value}; NaN/inf cannot be "
                             "logged — the state is no longer finite") from None


def read_mcap(path: Path) -> list[tuple[str, float, dict[str, Any]]]:
    """Every message of an MCAP file as (topic, log time s, decoded JSON); DataError naming it if unreadable."""
    from mcap.reader import make_reader

    try:
        with Path(path).open("rb") as f:
            return [(channel.topic, message.log_time / 1e9, json.loads(message.data))
                    for _, channel, message in make_reader(f).iter_messages()]
    except FileNotFoundError:
        raise DataError(f"{path}: missing") from None
    except Exception as exc:  # mcap raises several types (and struct/JSON errors) for a truncated file
        raise DataError(f"{path}: not a readable MCAP file ({type(exc).__name__}: {exc})") from None


def code_version() -> dict[str, Any]:
    """Git commit of the project and whether the work tree had uncommitted changes."""
    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()

    try:
        return {"commit": git("rev-parse", "HEAD"), "dirty": bool(git("status", "--porcelain", "--untracked-files=no"))}
    except (OSError, subprocess.CalledProcessError):
        return {"commit": "unknown", "dirty": None}


def package_versions() -> dict[str, str]:
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions
