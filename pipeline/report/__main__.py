"""(Re)build a report from a directory: ``python -m pipeline.report <run-or-sweep-dir> [options]``.

A run directory (it holds ``.hydra/`` or ``run.json``) gets the experiment report, a multirun directory
(it holds ``multirun.yaml`` or job sub-directories) the sweep report. Either is written into
``<dir>/report/`` and into ``<reports>/<name>/``, where ``<reports>`` is the run's ``report.dir``
(default ``reports``, relative to the project root) unless ``--reports`` is given.
"""
from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from pipeline.errors import PipelineError
from pipeline.report.paper import PAPER_DIR
from pipeline.report.run_report import build_run_report
from pipeline.report.rundir import is_run_dir, read_run, read_yaml
from pipeline.report.sweep import build_sweep_report
from pipeline.report.write import reports_root

log = logging.getLogger("pipeline.report")


def is_sweep_dir(path: Path) -> bool:
    """A multirun directory: it holds ``multirun.yaml``, or is no run directory but has run sub-directories."""
    return (path / "multirun.yaml").is_file() or (
        not is_run_dir(path) and any(is_run_dir(p) for p in path.iterdir() if p.is_dir()))


def _report_cfg(run_dir: Path) -> dict:
    return (read_yaml(run_dir / ".hydra" / "config.yaml") or {}).get("report") or {}


def build(path: Path, reports: Path | None = None, paper_dir: Path = PAPER_DIR, embed: bool | None = None) -> list[str]:
    """Build the report of ``path`` (run or sweep); return the written index.html paths."""
    path = path.resolve()
    if not path.is_dir():
        raise PipelineError(f"{path}: not a directory; give a run directory or a multirun (sweep) directory")
    if is_sweep_dir(path):
        first = next((p for p in sorted(path.iterdir()) if p.is_dir() and is_run_dir(p)), path)
        cfg = _report_cfg(first)
        root = reports or reports_root(str(cfg.get("dir", "reports")))
        use_embed = bool(cfg.get("embed_figures", False)) if embed is None else embed
        return build_sweep_report(path, [path / "report", root / path.name], paper_dir, use_embed)["pages"]
    if is_run_dir(path):
        cfg = _report_cfg(path)
        name = read_run(path).name
        root = reports or reports_root(str(cfg.get("dir", "reports")))
        use_embed = bool(cfg.get("embed_figures", False)) if embed is None else embed
        return build_run_report(path, [path / "report", root / name], paper_dir, use_embed)["pages"]
    raise PipelineError(f"{path}: neither a run directory (.hydra/ or run.json) nor a sweep directory "
                        "(multirun.yaml or job sub-directories)")


def main(argv: list[str] | None = None) -> int:
    """CLI entry point: build the report of the given directory; 0 on success, 2 on a PipelineError."""
    parser = argparse.ArgumentParser(prog="python -m pipeline.report", description=__doc__.splitlines()[0])
    parser.add_argument("directory", type=Path, help="a run directory or a multirun (sweep) directory")
    parser.add_argument("--reports", type=Path, default=None,
                        help="where <name>/index.html goes (default: the run's report.dir)")
    parser.add_argument("--paper-dir", type=Path, default=PAPER_DIR, help="paper values, <stage>.csv")
    embed = parser.add_mutually_exclusive_group()
    embed.add_argument("--embed", dest="embed", action="store_true", default=None,
                       help="embed figures in index.html as base64")
    embed.add_argument("--no-embed", dest="embed", action="store_false", help="figures beside index.html")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    try:
        pages = build(args.directory, args.reports, args.paper_dir, args.embed)
    except PipelineError as exc:
        log.error("error: %s", exc)
        return 2
    for page in pages:
        log.info("report: %s", page)
    return 0


if __name__ == "__main__":
    sys.exit(main())
