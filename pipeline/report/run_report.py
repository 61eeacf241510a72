"""The experiment report of one run: header (config, code, cache, Foxglove), then one section per stage."""
from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import yaml

from pipeline.report.doc import Cell, Code, Details, Document, Figure, Heading, Inline, Link, Para, Table, Tag, anchor
from pipeline.report.paper import PAPER_DIR, Comparison, comparisons, load_paper, out_of_reach, paper_file
from pipeline.report.rundir import RunInfo, StageRun, read_run
from pipeline.report.values import flatten, fmt, fmt_signed
from pipeline.report.write import write_document

STATUS_CLASS = {"matches": "good", "beats target": "good", "differs": "warn", "misses target": "bad",
                "not computed": "bad", "by construction": "info", "chosen to match": "info", "out of reach": "info",
                "outside the characterised range": "warn", "fitted": "info"}
SHOWN_HYDRA_GROUPS = ("hydra/launcher", "hydra/sweeper")


def stage_anchor(name: str) -> str:
    return f"stage-{anchor(name)}"


def choices_table(run: RunInfo) -> Table:
    """Selected option of every config group, marking those chosen on the command line."""
    overridden = {o.split("=", 1)[0].lstrip("+~") for o in run.overrides}
    rows: list[list[Any]] = []
    for group, option in sorted(run.choices.items(), key=lambda kv: (kv[0].startswith("hydra/"), kv[0])):
        if group.startswith("hydra/") and group not in SHOWN_HYDRA_GROUPS:
            continue
        mark = "yes" if group in overridden or any(k.startswith(f"{group}.") for k in overridden) else ""
        rows.append([group, option, mark])
    return Table(["config group", "option", "changed on the command line"], rows,
                 caption="The composed config: the option selected in each group")


def _settings(run: RunInfo) -> list[Inline]:
    cfg = run.config
    stages = cfg.get("stages")
    parts: list[Inline] = [f"stages: {', '.join(stages) if stages else 'all'}",
                           f" · seed: {cfg.get('seed', '?')}",
                           f" · rerun: {', '.join(cfg.get('rerun') or []) or 'none'}",
                           f" · cache: {(cfg.get('cache') or {}).get('dir', '?')}"]
    return parts


def status_counts(counts: dict[str, int]) -> str:
    """``{"matches": 3, "differs": 1}`` as "1 differs, 3 matches" (— if empty)."""
    return ", ".join(f"{n} {s}" for s, n in sorted(counts.items())) if counts else "—"


def comparison_table(comps: list[Comparison]) -> Table:
    rows: list[list[Cell]] = []
    for c in comps:
        r = c.row
        ours = fmt(c.ours) if c.ours is not None else "—"
        if c.difference is None:
            diff = "—"
        elif r.paper != 0:
            diff = f"{fmt_signed(c.difference)} ({100 * c.difference / abs(r.paper):+.1f} %)"
        else:
            diff = fmt_signed(c.difference)
        status: list[Inline] = [Tag(c.status, STATUS_CLASS[c.status]), f" — {c.detail}" if c.detail else ""]
        rows.append([r.item, r.source, fmt(r.paper), ours, r.unit, diff, status])
    return Table(["item", "source", "paper", "ours", "unit", "difference", "status"], rows)


def headline_table(heads: list[tuple[str, Comparison]]) -> Table:
    """One line per stage headline (rows marked ``headline`` in data/paper/): ours beside the paper's, with its
    status."""
    rows: list[list[Cell]] = []
    for stage, c in heads:
        ours = fmt(c.ours) if c.ours is not None else "—"
        unit = f" {c.row.unit}" if c.row.unit not in ("", "1") else ""
        rows.append([Link(stage, f"#{stage_anchor(stage)}-paper"), c.row.item, f"{fmt(c.row.paper)}{unit}",
                     f"{ours}{unit}", Tag(c.status, STATUS_CLASS[c.status])])
    return Table(["stage", "headline", "paper", "ours", "status"], rows,
                 caption="Each stage's headline row of its paper comparison (the `headline` column of data/paper/)")


def metrics_table(metrics: dict[str, Any], max_rows: int) -> tuple[Table, int]:
    rows: list[list[Cell]] = [[path, value] for path, value in flatten(metrics)]
    return Table(["metric", "value"], rows[:max_rows]), max(0, len(rows) - max_rows)


def _stage_section(st: StageRun, paper_dir: Path, max_rows: int,
                   bound: dict[str, Any] | None = None) -> tuple[list[Any], dict[str, Any]]:
    """The blocks of one stage's section and its summary (figures, paper rows, status counts)."""
    blocks: list[Any] = [Heading(2, st.name, stage_anchor(st.name))]
    rec = st.record
    cache = "cache hit" if rec.get("cached") else "computed" if "cached" in rec else "unknown"
    timing = f" in {fmt(rec['seconds'])} s" if "seconds" in rec else ""
    blocks.append(Para([f"{cache}{timing}", f" · key {rec['key']}" if rec.get("key") else "",
                        " · artifacts: ", Link(str(st.dir), st.dir)]))
    summary: dict[str, Any] = {"figures": len(st.figures), "paper_rows": 0, "status": {}}
    if st.problem:
        blocks.append(Para([Tag(st.problem, "bad")]))
        return blocks, {**summary, "problem": st.problem}
    for fig in st.figures:
        path = st.dir / fig["file"]
        if path.is_file():
            blocks.append(Figure(path, fig.get("caption", ""), f"figures/{st.name}/{fig['file']}"))
        else:
            blocks.append(Para([Tag(f"figure {fig['file']} is listed in manifest.json but missing", "bad")]))
    if not st.figures:
        blocks.append(Para([Tag("this stage wrote no figures", "warn")]))
    blocks.append(Heading(3, f"{st.name}: paper comparison", f"{stage_anchor(st.name)}-paper"))
    csv_path = paper_file(st.name, paper_dir)
    if csv_path.exists():
        comps, skipped = comparisons(load_paper(csv_path), st.metrics or {})
        comps = out_of_reach(comps, bound)
        blocks.append(Para([f"Paper values from {csv_path.name} ", Link("(file)", csv_path),
                            f"; {status_counts(Counter(c.status for c in comps))}",
                            f"; {skipped} row(s) apply to other configurations (match column)" if skipped else ""]))
        if comps:
            blocks.append(comparison_table(comps))
        summary.update(paper_rows=len(comps), status=dict(Counter(c.status for c in comps)),
                       headlines=[c for c in comps if c.row.headline])
    else:
        blocks.append(Para([Tag(f"no paper values: {csv_path} does not exist", "warn")]))
    table, cut = metrics_table(st.metrics or {}, max_rows)
    label = f"{st.name}: metrics.json ({len(table.rows)} values{f', {cut} more not shown' if cut else ''})"
    blocks.append(Details(label, [table]))
    files = sorted(p for p in st.dir.iterdir() if p.is_file())
    blocks.append(Para(["Files: ", *(x for p in files for x in (Link(p.name, p), " "))]))
    return blocks, summary


def control_table(run: RunInfo) -> Table | None:
    """Every case of the control stage's comparison (controller × plant × interface rate, metrics ``cases``) beside
    the bound: S (Σ (RMSE_j / s_j)² of the case), S* (the bound's local optimum on the ideal plant), S/S*, the true
    tensions outside the limits and the largest excess, the commanded tensions' total variation and largest step,
    failed solves and solve times. A run without cases: its controller's row, S from the bound stage."""
    by = {st.name: st.metrics or {} for st in run.stages}
    c = by.get("control")
    if not c:
        return None
    b = by.get("bound", {})
    Ss = b.get("sum_sq")
    cell = lambda v: fmt(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else "—"  # noqa: E731
    ratio = lambda S: (S / Ss if isinstance(S, (int, float)) and isinstance(Ss, (int, float)) and Ss > 0  # noqa: E731
                       else None)
    cases = c.get("cases") or [{"case": c.get("controller", "?"), "S": b.get("controller_sum_sq"),
                                "true_tension_violations": c.get("tension_violations"),
                                "tension_tv_n": c.get("tension_tv_n"),
                                "tension_step_max_n": c.get("tension_step_max_n"),
                                "failures": c.get("qp_failures"), "solve_us": c.get("solve_us", {})}]
    rows: list[list[Cell]] = []
    for k in cases:
        solve = k.get("solve_us", {})
        rows.append([str(k.get("case", "?")), cell(k.get("S")), cell(Ss), cell(ratio(k.get("S"))),
                     cell(k.get("true_tension_violations")), cell(k.get("true_tension_excess_max_n")),
                     cell(k.get("tension_tv_n")), cell(k.get("tension_step_max_n")), cell(k.get("failures")),
                     cell(solve.get("median")), cell(solve.get("p99")), str(k.get("error", ""))])
    return Table(["case", "S", "S* (local optimum)", "S/S*", "tensions outside limits", "largest excess (N)",
                  "tension TV (N)", "largest step (N)", "failed solves", "solve median (µs)", "solve p99 (µs)",
                  "error"], rows,
                 caption="S of each case from the control stage (RMSE over every plant sample, Table 4.2's "
                         f"{(c.get('yardstick') or {}).get('trajectory', '')} yardstick), "
                         "S* from the bound stage (— without it): the ideal plant's bound, not the twin's; on the "
                         "twin the tensions are its true ones; solve time: es_clf_qp's is the QP alone, mpc's the "
                         "whole step")


def hydro_table(run: RunInfo) -> Table | None:
    """The BEM RAOs and CoG motion beside the closed-form box-hull model's, per DOF, with why they differ."""
    from pipeline.ship.compare import WHY

    comp = next((st.metrics or {} for st in run.stages if st.name == "hydro"), {}).get("closed_form")
    if not comp:
        return None
    cell = lambda v: fmt(v) if isinstance(v, (int, float)) else "—"  # noqa: E731
    rows = [[dof, cell(c.get("bem_peak")), cell(c.get("closed_form_peak")), cell(c.get("bem_peak_omega")),
             cell(c.get("closed_form_peak_omega")), cell(c.get("bem_std")), cell(c.get("closed_form_std")),
             WHY.get(dof, "")] for dof, c in comp.items()]
    return Table(["DOF", "BEM peak |H|", "closed-form peak |H|", "BEM peak ω (rad/s)", "closed-form peak ω (rad/s)",
                  "BEM σ", "closed-form σ", "why they differ"], rows,
                 caption="At the closed-form preset's heading (ship.closed_form: perry_ss6, 60°) and ship.speed_mps "
                         "(10 kn), CoG; "
                         "|H| in m/m or °/m, σ in m or ° in its long-crested sea (∫|H|²S dω)")


def foxglove_blocks(run: RunInfo) -> list[Any]:
    mcaps = [p for st in run.stages for p in st.mcaps]
    blocks: list[Any] = [Heading(2, "Open the MCAP logs in Foxglove", "foxglove")]
    if not mcaps:
        return blocks + [Para(["This run wrote no MCAP files."])]
    blocks.append(Para(["In Foxglove (the desktop app, or app.foxglove.dev in a browser): File → Open local "
                        "file… and choose one of the files below (or drag it onto the window). Several files "
                        "can be opened together; their topics share one timeline."]))
    blocks.append(Table(["stage", "MCAP file"], [[p.parent.name, Link(str(p), p)] for p in mcaps]))
    return blocks


def build_run_document(run: RunInfo, paper_dir: Path, max_rows: int = 400) -> tuple[Document, dict[str, Any]]:
    """The report of a run, and a summary of it (per stage: figures, paper rows, statuses)."""
    doc = Document(f"Experiment report — {run.name}")
    code = run.record.get("code", {})
    dirty = code.get("dirty")
    doc.add(Para(["Generated from the artifacts of ", Link(str(run.dir), run.dir),
                  f" · started {run.record.get('started', '?')} · Python {run.record.get('python', '?')}"]))
    if run.error:
        doc.add(Para([Tag(f"this run failed: {run.error}", "bad")]))
    sections, summaries, rows, heads = [], {}, [], []
    bound = next((st.metrics for st in run.stages if st.name == "bound" and not st.problem), None)
    for st in run.stages:
        blocks, summary = _stage_section(st, paper_dir, max_rows, bound if st.name in ("control", "bound") else None)
        table = (control_table(run) if st.name == "control" else hydro_table(run) if st.name == "hydro"
                 else None) if not st.problem else None
        sections += blocks[:1] + ([table] if table else []) + blocks[1:]
        heads += [(st.name, c) for c in summary.pop("headlines", [])]
        summaries[st.name] = summary
        rec = st.record
        rows.append([Link(st.name, f"#{stage_anchor(st.name)}"),
                     Tag("cache hit", "good") if rec.get("cached") else "computed" if "cached" in rec else "?",
                     fmt(rec["seconds"]) if "seconds" in rec else "—", rec.get("key", "—"),
                     str(summary["figures"]), status_counts(summary["status"])])
    if heads:
        doc.add(Heading(2, "What this run found", "headlines"), headline_table(heads))
    doc.add(Heading(2, "Summary", "summary"),
            Para([f"Code version: {code.get('commit', 'unknown')}",
                  " · work tree: ", Tag("dirty (uncommitted changes)", "warn") if dirty else
                  Tag("clean", "good") if dirty is False else "unknown"]),
            Para(["Overrides: ", ", ".join(run.overrides) if run.overrides else "none (defaults)"]),
            Para(_settings(run)),
            choices_table(run))
    total = sum(st.record.get("seconds", 0) for st in run.stages)
    doc.add(Table(["stage", "cache", "time (s)", "cache key", "figures", "paper comparison"], rows,
                  caption=f"Stages in run order; {fmt(round(total, 3))} s in total before the report"))
    doc.add(*foxglove_blocks(run))
    doc.add(*sections)
    doc.add(Heading(2, "Environment", "environment"),
            Details("package versions", [Table(["package", "version"],
                                               [[k, str(v)] for k, v in run.record.get("packages", {}).items()])]),
            Details("composed config (.hydra/config.yaml)",
                    [Code(yaml.safe_dump(run.config, sort_keys=False) if run.config else "(missing)", "yaml")]))
    return doc, summaries


def build_run_report(run_dir: Path, out_dirs: list[Path], paper_dir: Path = PAPER_DIR, embed: bool = False,
                     max_rows: int = 400) -> dict[str, Any]:
    """Write the report of ``run_dir`` into each of ``out_dirs``; return its summary."""
    run = read_run(run_dir)
    doc, stages = build_run_document(run, paper_dir, max_rows)
    pages = [write_document(doc, out, embed) for out in out_dirs]
    return {"name": run.name, "stages": stages, "pages": [str(p) for p in pages]}
