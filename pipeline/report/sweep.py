"""The sweep report of a multirun directory: jobs side by side, the paper's tables regenerated across them.

Jobs are the sub-directories holding a ``.hydra`` folder. A job is ``failed`` if it wrote ``error.txt``
(the engine does so for a PipelineError in MULTIRUN mode), ``incomplete`` if it has no run.json or a
stage's artifacts are missing, ``ok`` otherwise. After a SLURM sweep, ``slurm_jobs.json`` (written by
``hydra_plugins.pipeline_slurm.launcher``) adds each job's SLURM job id, state, node and elapsed time; an
incomplete job (or one without a directory: cancelled while pending) takes its SLURM state, e.g. ``cancelled``.

Paper rows with a ``match`` column (e.g. ``design=d0``) that share a ``source`` are pivoted: one row per
metric, one column per matched configuration — for ``rig=d0,h1,h2,w1,w2,c1,c2 stages=[workspace]`` this is
Table 3.2 regenerated entirely, each cell "ours (paper)".
"""
from __future__ import annotations

import re
import tempfile
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from pipeline.engine.artifacts import load_json
from pipeline.landing.pool import pools
from pipeline.report.doc import Cell, Code, Details, Document, Figure, Heading, Link, Para, Table, Tag, anchor
from pipeline.report.paper import PAPER_DIR, Comparison, PaperRow, applies, compare, load_paper, paper_file
from pipeline.report.run_report import STATUS_CLASS, status_counts
from pipeline.report.rundir import RunInfo, StageRun, is_run_dir, read_run, read_yaml
from pipeline.report.values import flatten, fmt, fmt_signed, is_number, lookup
from pipeline.report.write import write_document

MAX_PLOTS = 12         # metrics per comparison figure
MAX_PLAIN_METRICS = 40  # rows of the cross-job table of a stage without paper values
SLURM_JOBS = "slurm_jobs.json"  # hydra_plugins.pipeline_slurm.launcher.JOBS_FILE


@dataclass(frozen=True)
class Job:
    num: int
    run: RunInfo
    status: str  # ok | failed | incomplete, or the SLURM state of an incomplete job (cancelled, timeout, ...)
    slurm: dict[str, str] | None = None  # job_id, state, node, elapsed (squeue's last view of the job)


@dataclass(frozen=True)
class Sweep:
    dir: Path
    name: str
    jobs: list[Job]
    command: list[str]  # the sweep's task overrides (multirun.yaml)
    launcher: str

    def swept(self) -> list[str]:
        """Override keys whose value differs between jobs, in command-line order."""
        values: dict[str, set[str]] = {}
        for job in self.jobs:
            for key, value in overrides(job.run).items():
                values.setdefault(key, set()).add(value)
        n = len(self.jobs)
        return [k for k, v in values.items()
                if len(v) > 1 or sum(k in overrides(j.run) for j in self.jobs) < n]

    def common(self) -> list[str]:
        swept = set(self.swept())
        first = overrides(self.jobs[0].run) if self.jobs else {}
        return [f"{k}={v}" for k, v in first.items() if k not in swept]


def overrides(run: RunInfo) -> dict[str, str]:
    out = {}
    for o in run.overrides:
        key, _, value = o.partition("=")
        out[key] = value
    return out


def _status(run: RunInfo) -> str:
    if run.error is not None:
        return "failed"
    if not run.record or any(st.problem for st in run.stages):
        return "incomplete"
    return "ok"


def _slurm_job(run: RunInfo, status: str, slurm: dict[str, str] | None) -> Job:
    state = (slurm or {}).get("state", "COMPLETED")
    return Job(int(run.job_num or 0), run, state.lower() if status == "incomplete" and state != "COMPLETED" else status,
               slurm)


def read_sweep(sweep_dir: Path) -> Sweep:
    """Every job of a multirun directory (artifacts only), with its SLURM record if the launcher wrote one."""
    sweep_dir = sweep_dir.resolve()
    runs = [read_run(p) for p in sorted(sweep_dir.iterdir()) if p.is_dir() and is_run_dir(p)]
    runs = [r if r.job_num is not None else replace(r, job_num=i) for i, r in enumerate(runs)]
    slurm = {int(j["num"]): j for j in load_json(sweep_dir / SLURM_JOBS)} if (sweep_dir / SLURM_JOBS).exists() else {}
    for num in sorted(set(slurm) - {r.job_num for r in runs}):  # no directory: ended before it started
        runs.append(RunInfo(dir=sweep_dir / str(num), name=f"{sweep_dir.name}_{num}", record={}, stages=[],
                            overrides=[str(o) for o in slurm[num].get("overrides", [])], choices={}, config={},
                            job_num=num))
    jobs = sorted((_slurm_job(r, _status(r), None if r.job_num is None else slurm.get(r.job_num)) for r in runs),
                  key=lambda j: j.num)
    hydra = (read_yaml(sweep_dir / "multirun.yaml") or {}).get("hydra", {})
    command = [str(o) for o in (hydra.get("overrides") or {}).get("task", [])]
    launcher = str((hydra.get("launcher") or {}).get("_target_", "unknown")).rsplit(".", 1)[-1]
    return Sweep(sweep_dir, sweep_dir.name, jobs, command, launcher)


def job_label(job: Job, swept: list[str]) -> str:
    """``outlier_z=3`` for a job of ``calibration.outlier_z=3,4`` (the swept keys' last parts)."""
    values = [f"{k.rsplit('.', 1)[-1]}={overrides(job.run).get(k, '—')}" for k in swept]
    return ", ".join(values) if values else f"job {job.num}"


# --- pivots of the paper's tables -------------------------------------------------------------------
@dataclass(frozen=True)
class Pivot:
    """A paper table regenerated across the sweep: one row per metric, one column per matched configuration."""

    stage: str
    source: str
    columns: list[str]                        # the match values, e.g. ["d0", "h1", ...], in CSV order
    rows: list[tuple[str, str]]               # (metric path, label)
    paper: dict[tuple[str, str], PaperRow]    # (metric, column) -> the paper row
    ours: dict[tuple[str, str], Comparison]   # (metric, column) -> comparison, where a job matched


def _columns(group: list[PaperRow]) -> dict[int, str]:
    """Column name of each row: its match values, without the keys every row of the group matches alike."""
    common = {k for k in group[0].match if len({r.match.get(k) for r in group}) == 1}
    return {id(r): ";".join(v for k, v in r.match.items() if k not in common) or "all" for r in group}


def _label(row: PaperRow) -> str:
    """The item without the match values (``"case 3, D0"`` -> ``"case 3"``), else the metric path."""
    text = row.item
    for value in row.match.values():
        text = re.sub(rf"(?i)(?<!\w){re.escape(value)}(?!\w)", "", text)
    text = re.sub(r"\s+", " ", text).strip(" ,;:-–()")
    return text or row.metric


def pivots(stage: str, rows: list[PaperRow], runs: list[tuple[Job, StageRun]]) -> list[Pivot]:
    """One pivot per source whose rows carry a match condition that tells the jobs apart.

    A source is pivoted when at least one job matches its rows and no configuration (column) is matched
    by two jobs — otherwise the sweep varies something the paper's table does not, and the per-job
    table shows the values instead.
    """
    by_source: dict[str, list[PaperRow]] = {}
    for r in rows:
        if r.match:
            by_source.setdefault(r.source, []).append(r)
    out = []
    for source, group in by_source.items():
        metrics = list(dict.fromkeys(r.metric for r in group))
        labels = {m: _label(next(r for r in group if r.metric == m)) for m in metrics}
        paper, ours = {}, {}
        ambiguous = False
        column = _columns(group)
        for r in group:
            cell = (r.metric, column[id(r)])
            paper[cell] = r
            hits = [(j, st) for j, st in runs if applies(r, st.metrics or {})]
            ambiguous |= len(hits) > 1
            if hits:
                ours[cell] = compare(r, hits[0][1].metrics or {})
        if ours and not ambiguous:
            out.append(Pivot(stage, source, list(dict.fromkeys(column[id(r)] for r in group)),
                             [(m, labels[m]) for m in metrics], paper, ours))
    return out


def pivot_tables(p: Pivot) -> list[Table]:
    """Ours (paper) per cell, coloured by status; and ours − paper."""
    both, diff = [], []
    for metric, label in p.rows:
        a: list[Any] = [label]
        b: list[Any] = [label]
        for col in p.columns:
            row = p.paper.get((metric, col))
            c = p.ours.get((metric, col))
            if row is None:
                a.append("")
                b.append("")
            elif c is None or c.ours is None:
                a.append([Tag("—", "muted"), f" ({fmt(row.paper)})"])
                b.append("—")
            else:
                assert c.difference is not None   # compare() sets it with ours
                a.append([Tag(fmt(c.ours), STATUS_CLASS[c.status]), f" ({fmt(row.paper)})"])
                b.append(fmt_signed(round(c.difference, 6)))
        both.append(a)
        diff.append(b)
    head = ["", *p.columns]
    return [Table(head, both, caption=f"{p.source} regenerated — ours (paper); green: within the row's tolerance, "
                                      "orange: outside it, grey: not in this sweep"),
            Table(head, diff, caption=f"{p.source}: ours − paper")]


def _ours(c: Comparison | None) -> float:
    """Our value of a pivot cell, NaN where no job matched or it was not computed."""
    return c.ours if c is not None and c.ours is not None else np.nan


def pivot_figure(p: Pivot, path: Path) -> Path:
    """Grouped bars of ours per row and column with the paper's values as markers; ours vs paper scatter."""
    labels = [label for _, label in p.rows]
    x = np.arange(len(labels))
    width = 0.8 / max(1, len(p.columns))
    fig, (ax, sc) = plt.subplots(1, 2, figsize=(14, 4.8), gridspec_kw={"width_ratios": [2.2, 1]})
    colors = plt.get_cmap("tab10")
    lo, hi = np.inf, -np.inf
    for i, col in enumerate(p.columns):
        pos = x - 0.4 + width * (i + 0.5)
        ours = [_ours(p.ours.get((m, col))) for m, _ in p.rows]
        paper = [p.paper[(m, col)].paper if (m, col) in p.paper else np.nan for m, _ in p.rows]
        ax.bar(pos, ours, width, color=colors(i % 10), label=col)
        ax.plot(pos, paper, "_", color="k", ms=max(4.0, 60 * width), mew=2)
        sc.plot(paper, ours, "o", color=colors(i % 10), label=col)
        finite = [v for v in ours + paper if np.isfinite(v)]
        if finite:
            lo, hi = min(lo, *finite), max(hi, *finite)
    ax.set_xticks(x, labels, rotation=30 if len(labels) > 6 else 0, ha="right" if len(labels) > 6 else "center")
    ax.set_title(f"{p.source}: ours (bars) and the paper (black marks)", fontsize=10)
    ax.legend(fontsize=8, ncol=min(7, len(p.columns)))
    ax.grid(axis="y", alpha=0.3)
    if np.isfinite(lo):
        sc.plot([lo, hi], [lo, hi], "k--", lw=1, label="ours = paper")
    sc.set_xlabel("paper")
    sc.set_ylabel("ours")
    sc.set_title("ours vs paper", fontsize=10)
    sc.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# --- stage tables across jobs -----------------------------------------------------------------------
def _stage_runs(sweep: Sweep, stage: str) -> list[tuple[Job, StageRun]]:
    return [(j, st) for j in sweep.jobs if j.status == "ok" for st in j.run.stages
            if st.name == stage and st.metrics is not None]


def _paper_for(rows: list[PaperRow], metric: str, metrics: dict[str, Any]) -> PaperRow | None:
    return next((r for r in rows if r.metric == metric and applies(r, metrics)), None)


def stage_table(stage: str, rows: list[PaperRow], runs: list[tuple[Job, StageRun]],
                labels: dict[int, str]) -> Table:
    """One row per metric (the paper's metrics, else the numeric ones), one column per job."""
    seen: dict[str, None] = dict.fromkeys(r.metric for r in rows)
    for _, st in runs:  # then the numeric top-level metrics (all numeric ones without paper values)
        for path, _ in flatten(st.metrics):
            if is_number(lookup(st.metrics, path)) and ("." not in path or not rows):
                seen.setdefault(path)
    metrics = list(seen)[:len(rows) + MAX_PLAIN_METRICS]
    body = []
    for metric in metrics:
        papers = {r.paper for _, st in runs if (r := _paper_for(rows, metric, st.metrics or {})) is not None}
        if not papers and any(r.metric == metric for r in rows):
            continue  # the metric's rows are for configurations outside this sweep
        item = next((r.item for r in rows if r.metric == metric), "")
        paper = fmt(papers.pop()) if len(papers) == 1 else "per job" if papers else "—"
        line: list[Any] = [item, metric, paper]
        for _, st in runs:
            value = lookup(st.metrics, metric)
            line.append(fmt(value) if value is not None and not isinstance(value, (dict, list)) else "—")
        body.append(line)
    return Table(["item", "metric", "paper", *(labels[j.num] for j, _ in runs)], body,
                 caption=f"{stage}: metrics across the jobs")


def stage_figure(stage: str, rows: list[PaperRow], runs: list[tuple[Job, StageRun]], labels: dict[int, str],
                 path: Path) -> Path | None:
    """One small panel per paper metric (at most MAX_PLOTS): ours per job as bars, the paper as marks."""
    metrics = [m for m in dict.fromkeys(r.metric for r in rows)
               if any(is_number(lookup(st.metrics, m)) for _, st in runs)][:MAX_PLOTS]
    if not metrics:
        return None
    cols = min(4, len(metrics))
    nrows = (len(metrics) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(3.6 * cols, 2.8 * nrows), squeeze=False)
    names = [labels[j.num] for j, _ in runs]
    x = np.arange(len(runs))
    for ax, metric in zip(axes.flat, metrics, strict=False):
        ours = [float(v) if is_number(v := lookup(st.metrics, metric)) else np.nan for _, st in runs]
        paper = [r.paper if (r := _paper_for(rows, metric, st.metrics or {})) is not None else np.nan
                 for _, st in runs]
        ax.bar(x, ours, 0.6, color="tab:blue")
        ax.plot(x, paper, "_", color="k", ms=20, mew=2)
        ax.set_xticks(x, names, rotation=45 if len(runs) > 3 else 0, ha="right" if len(runs) > 3 else "center",
                      fontsize=7)
        ax.set_title(metric, fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    for ax in list(axes.flat)[len(metrics):]:
        ax.axis("off")
    fig.suptitle(f"{stage}: ours per job (bars) and the paper (black marks)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


# --- the document -----------------------------------------------------------------------------------
def landing_pooled(pooled: list[dict[str, Any]]) -> list[Any]:
    """The landing experiment's Monte Carlos pooled over the jobs (pipeline.landing.pool.pools): per configuration
    (the jobs differing only in the seas and the worker count), one row per policy."""
    out: list[Any] = [Heading(3, "Landings pooled over the jobs", "landing-pooled")]
    if len(pooled) > 1:
        keys = ", ".join(pooled[0]["differs"])
        out.append(Para([Tag(f"the jobs differ in more than the seas ({keys}): each configuration is pooled on its "
                             "own, not one Monte Carlo", "warn")]))
    for i, pool in enumerate(pooled):
        label = ", ".join(f"{k}={v}" for k, v in pool["differs"].items())
        rows = [[p, str(m["landings"]), str(m["successes"]),
                 f"{fmt(m['success_pct'])} ({fmt(m['success_ci95_pct'][0])}–{fmt(m['success_ci95_pct'][1])})",
                 fmt(m["wait_mean_s"]), fmt(m["wait_p95_s"]), str(m["timeouts"]), fmt(m["wait_mean_censored_s"]),
                 fmt(m["predicted_success_pct"]),
                 ", ".join(f"{c} {n}" for c, n in m["failures_by_cause"].items() if n) or "—"]
                for p, m in pool["policies"].items()]
        dup = pool["duplicate_seas"]
        if label:
            out.append(Heading(4, label, f"landing-pooled-{i}"))
        out += [Para([f"{pool['seas']} seas from {pool['jobs']} job(s), each sea once"
                      + (f" (in more than one job, counted once: seas {', '.join(map(str, dup))})" if dup else "")]),
                Table(["policy", "landings", "successes", "success % (95 % Wilson)",
                       "mean wait, landed (s)", "p95 wait, landed (s)", "timeouts", "mean wait, censored (s)",
                       "predicted success %", "failures by cause"], rows,
                      caption="landing: the jobs' landings.parquet as one Monte Carlo"
                      + (f" ({label})" if label else ""))]
    return out


def jobs_table(sweep: Sweep, swept: list[str]) -> Table:
    slurm = any(j.slurm for j in sweep.jobs)
    rows: list[list[Cell]] = []
    for job in sweep.jobs:
        values = overrides(job.run)
        recs = [st.record for st in job.run.stages]
        hits = sum(bool(r.get("cached")) for r in recs)
        seconds = sum(r.get("seconds", 0) for r in recs)
        status = Tag(job.status, {"ok": "good", "failed": "bad"}.get(job.status, "warn"))
        page = job.run.dir / "report" / "index.html"
        rows.append([str(job.num), *(values.get(k, "—") for k in swept), status,
                     fmt(round(seconds, 3)) if recs else "—", f"{hits}/{len(recs)}" if recs else "—",
                     Link("report", page) if page.exists() else Link("directory", job.run.dir)
                     if job.run.dir.is_dir() else "—",
                     (job.run.error or "").splitlines()[0][:120] if job.run.error else ""])
        if slurm:
            info = job.slurm or {}
            rows[-1][-2:-2] = [info.get(k) or "—" for k in ("job_id", "state", "node", "elapsed")]
    head = ["job", *swept, "status", "time (s)", "cache hits"]
    slurm_head = ["SLURM job", "SLURM state", "node", "elapsed"] if slurm else []
    return Table([*head, *slurm_head, "job", "error"], rows)


def build_sweep_document(sweep: Sweep, paper_dir: Path, plots_dir: Path) -> tuple[Document, dict[str, Any]]:
    """The sweep report; comparison plots are written to ``plots_dir``. Returns it and a summary."""
    plots_dir.mkdir(parents=True, exist_ok=True)
    swept = sweep.swept()
    labels = {j.num: job_label(j, swept) for j in sweep.jobs}
    counts = Counter(j.status for j in sweep.jobs)
    doc = Document(f"Sweep report — {sweep.name}")
    doc.add(Para(["Sweep directory ", Link(str(sweep.dir), sweep.dir), f" · launcher {sweep.launcher}",
                  f" · {len(sweep.jobs)} job(s): {status_counts(dict(counts))}"]),
            Para(["Command-line overrides: ", " ".join(sweep.command) or "none"]),
            Para(["Common to every job: ", ", ".join(sweep.common()) or "nothing"]),
            Heading(2, "Jobs", "jobs"), jobs_table(sweep, swept))
    failed = [j for j in sweep.jobs if j.status != "ok"]
    if failed:
        doc.add(Heading(2, "Failed jobs", "failed"))
        for job in failed:
            detail = job.run.error or "no error.txt and no complete run.json: the job crashed or is still running"
            if job.run.error is None and job.slurm and job.status != "incomplete":
                detail = (f"SLURM job {job.slurm['job_id']} ended {job.slurm['state']} before its stages were done; "
                          "rerun the sweep to complete it (its finished stages come from the cache)")
            doc.add(Heading(3, f"job {job.num}: {labels[job.num]} ({job.status})", f"job-{job.num}"),
                    Para(["Overrides: ", ", ".join(job.run.overrides) or "none", " · directory ",
                          Link(str(job.run.dir), job.run.dir)]),
                    Code(detail))
    stages = list(dict.fromkeys(st.name for j in sweep.jobs if j.status == "ok" for st in j.run.stages))
    summary: dict[str, Any] = {"name": sweep.name, "jobs": len(sweep.jobs), "status": dict(counts),
                               "pivots": [], "figures": 0}
    for stage in stages:
        runs = _stage_runs(sweep, stage)
        csv_path = paper_file(stage, paper_dir)
        rows = load_paper(csv_path) if csv_path.exists() else []
        doc.add(Heading(2, f"{stage} across the jobs", f"stage-{anchor(stage)}"))
        if not rows:
            doc.add(Para([Tag(f"no paper values: {csv_path} does not exist", "warn")]))
        for p in pivots(stage, rows, runs):
            doc.add(Heading(3, f"{p.source} regenerated beside the paper", f"{anchor(stage)}-{anchor(p.source)}"))
            comps = list(p.ours.values())
            diffs = [abs(c.difference) for c in comps if c.difference is not None]
            doc.add(Para([f"{len(comps)} of {len(p.paper)} cells computed in this sweep; "
                          f"{status_counts(dict(Counter(c.status for c in comps)))}",
                          f"; |ours − paper| mean {fmt(float(np.mean(diffs)))}, max {fmt(max(diffs))}"
                          if diffs else ""]))
            doc.add(*pivot_tables(p))
            name = f"{anchor(stage)}_{anchor(p.source)}.png"
            doc.add(Figure(pivot_figure(p, plots_dir / name), f"{p.source} ({stage}): ours beside the paper, "
                           "per configuration of the sweep", f"figures/sweep/{name}"))
            summary["pivots"].append({"stage": stage, "source": p.source, "columns": p.columns,
                                      "cells": len(p.paper), "computed": len(comps)})
        if stage == "landing":
            summary["landing"] = pools([st.dir for _, st in runs])
            doc.add(*landing_pooled(summary["landing"]))
        doc.add(stage_table(stage, rows, runs, labels))
        fig = stage_figure(stage, rows, runs, labels, plots_dir / f"{anchor(stage)}_jobs.png")
        if fig is not None:
            doc.add(Figure(fig, f"{stage}: the paper's metrics per job (bars: ours; black marks: the paper)",
                           f"figures/sweep/{fig.name}"))
    summary["figures"] = len(doc.figures())
    doc.add(Heading(2, "Per-job overrides", "overrides"),
            Details("every job's .hydra/overrides.yaml",
                    [Table(["job", "overrides"], [[str(j.num), ", ".join(j.run.overrides)] for j in sweep.jobs])]))
    return doc, summary


def build_sweep_report(sweep_dir: Path, out_dirs: list[Path], paper_dir: Path = PAPER_DIR,
                       embed: bool = False) -> dict[str, Any]:
    """Write the sweep report of ``sweep_dir`` into each of ``out_dirs``; return its summary."""
    sweep = read_sweep(sweep_dir)
    with tempfile.TemporaryDirectory(prefix="sweep-plots-") as plots:
        doc, summary = build_sweep_document(sweep, paper_dir, Path(plots))
        pages = [write_document(doc, out, embed) for out in out_dirs]
    return {**summary, "pages": [str(p) for p in pages]}
