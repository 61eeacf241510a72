"""Hydra callback: after a multirun, build the sweep report in the sweep directory.

Registered in ``conf/config.yaml``::

    hydra:
      callbacks:
        sweep_report:
          _target_: pipeline.report.callback.SweepReport

Writes ``<sweep dir>/report/index.html`` + ``report.md`` and a copy in ``<report.dir>/<sweep name>/``.

Every job of a sweep unpickles this callback (Hydra's context travels with the launcher), so the report's
plotting (:mod:`pipeline.report.sweep`, matplotlib: ~0.6 s) is imported in ``on_multirun_end`` only.
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from pipeline.report.write import reports_root

log = logging.getLogger(__name__)


class SweepReport(Callback):
    """``on_multirun_end``: the sweep report of every job in ``hydra.sweep.dir``."""

    def __init__(self) -> None:
        self.sweep_dir: Path | None = None

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        # resolve once at the start: ${now:...} in hydra.sweep.dir must not move by the end
        self.sweep_dir = Path(str(config.hydra.sweep.dir)).resolve()

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        from pipeline.report.sweep import build_sweep_report

        sweep_dir = self.sweep_dir or Path(str(config.hydra.sweep.dir)).resolve()
        if not sweep_dir.is_dir():
            log.warning("sweep report skipped: %s does not exist (no job ran)", sweep_dir)
            return
        report = config.get("report") or {}
        root = reports_root(str(report.get("dir", "reports")))
        summary = build_sweep_report(sweep_dir, [sweep_dir / "report", root / sweep_dir.name],
                                     embed=bool(report.get("embed_figures", False)))
        status = ", ".join(f"{n} {s}" for s, n in sorted(summary["status"].items()))
        log.info("sweep report (%s): %s", status, summary["pages"][0])
