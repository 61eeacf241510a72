"""Reports generated from a run's artifacts (never recomputed): Markdown + self-contained HTML.

- :func:`build_run_report` — one run: config, code version, cache and timing per stage, Foxglove
  instructions, and per stage its figures, the paper comparison table (``data/paper/<stage>.csv``,
  rules in :mod:`pipeline.report.paper`) and its metrics.
- :func:`build_sweep_report` — a multirun directory: one table across the jobs, the paper's tables
  regenerated across the swept configurations (e.g. Table 3.2 over the seven designs), comparison
  plots, and the failed jobs with their error.txt.

``python -m pipeline.report <run-or-sweep-dir>`` (re)builds either from a directory.
"""
from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

from pipeline.report.rundir import read_run
from pipeline.report.run_report import build_run_document
from pipeline.report.sweep import build_sweep_document, read_sweep
from pipeline.report.write import PAPER_DIR, write_document

__all__ = ["build_run_report", "build_sweep_report", "PAPER_DIR"]


def build_run_report(run_dir: Path, out_dirs: list[Path], paper_dir: Path = PAPER_DIR, embed: bool = False,
                     max_rows: int = 400) -> dict[str, Any]:
    """Write the report of ``run_dir`` into each of ``out_dirs``; return its summary."""
    run = read_run(run_dir)
    doc, stages = build_run_document(run, paper_dir, max_rows)
    pages = [write_document(doc, out, embed) for out in out_dirs]
    return {"name": run.name, "stages": stages, "pages": [str(p) for p in pages]}


def build_sweep_report(sweep_dir: Path, out_dirs: list[Path], paper_dir: Path = PAPER_DIR,
                       embed: bool = False) -> dict[str, Any]:
    """Write the sweep report of ``sweep_dir`` into each of ``out_dirs``; return its summary."""
    sweep = read_sweep(sweep_dir)
    with tempfile.TemporaryDirectory(prefix="sweep-plots-") as plots:
        doc, summary = build_sweep_document(sweep, paper_dir, Path(plots))
        pages = [write_document(doc, out, embed) for out in out_dirs]
    return {**summary, "pages": [str(p) for p in pages]}
