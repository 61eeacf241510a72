"""Reports generated from a run's artifacts (never recomputed): Markdown + self-contained HTML.

- :func:`pipeline.report.run_report.build_run_report` — one run: config, code version, cache and timing per
  stage, Foxglove instructions, and per stage its figures, the paper comparison table (``data/paper/<stage>.csv``,
  rules in :mod:`pipeline.report.paper`) and its metrics.
- :func:`pipeline.report.sweep.build_sweep_report` — a multirun directory: one table across the jobs, the
  paper's tables regenerated across the swept configurations (e.g. Table 3.2 over the seven designs), comparison
  plots, and the failed jobs with their error.txt.

``python -m pipeline.report <run-or-sweep-dir>`` (re)builds either from a directory.
"""
