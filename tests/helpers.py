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


def run_once(tmp_path_factory: Any, stage: str, *overrides: str) -> Path:
    """Run the CLI once in a fresh temporary directory (cache and run dir inside); the run's ``stage`` output."""
    base = tmp_path_factory.mktemp(stage)
    run_pipeline(*overrides, cache_dir=base / "cache", run_dir=base / "run", check=True)
    return base / "run" / stage


def one_error_line(proc: subprocess.CompletedProcess[str]) -> str:
    """The single stderr line ``error: ...`` of a failed run (exit status 2, no traceback), without its prefix."""
    assert proc.returncode == 2, f"exit status {proc.returncode}:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}"
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    return lines[0].removeprefix("error: ")


def metrics(run_dir: Path, stage: str) -> dict[str, Any]:
    return json.loads((run_dir / stage / "metrics.json").read_text())


def read_mcap(path: Path) -> list[tuple[str, str, dict[str, Any]]]:
    """Every message of an MCAP file as (topic, schema name, decoded JSON), via mcap's reader."""
    from mcap.reader import make_reader

    with path.open("rb") as f:
        reader = make_reader(f)
        return [(channel.topic, schema.name if schema else "", json.loads(message.data))
                for schema, channel, message in reader.iter_messages()]
