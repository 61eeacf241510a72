"""Run the real CLI in a subprocess, with the cache and run directory inside a test's tmp_path."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


def run_pipeline(*overrides: str, cache_dir: Path, run_dir: Path | None = None, multirun: bool = False,
                 timeout: float = 600, check: bool = False) -> subprocess.CompletedProcess[str]:
    """``python -m pipeline [overrides]`` with ``cache.dir`` = cache_dir and the run dir beside it."""
    run_dir = run_dir or cache_dir.parent / "run"
    args = [sys.executable, "-m", "pipeline", *(["-m"] if multirun else []), f"cache.dir={cache_dir}",
            f"hydra.run.dir={run_dir}", f"hydra.sweep.dir={run_dir}", f"report.dir={cache_dir.parent / 'reports'}",
            *overrides]
    proc = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"pipeline failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc


def metrics(run_dir: Path, stage: str) -> dict[str, Any]:
    return json.loads((run_dir / stage / "metrics.json").read_text())


def read_mcap(path: Path) -> list[tuple[str, str, dict[str, Any]]]:
    """Every message of an MCAP file as (topic, schema name, decoded JSON), via mcap's reader."""
    from mcap.reader import make_reader

    with path.open("rb") as f:
        reader = make_reader(f)
        return [(channel.topic, schema.name if schema else "", json.loads(message.data))
                for schema, channel, message in reader.iter_messages()]
