"""The sweep report of a hand-made 7-design workspace sweep: Table 3.2 regenerated, failed job, plots."""
import json
import re

import pytest

from pipeline.report.sweep import build_sweep_report
from pipeline.report.sweep import read_sweep
from tests.report.fakes import DESIGNS, TABLE_3_2, make_run, workspace_metrics, workspace_paper
from tests.report.linkcheck import broken_refs


@pytest.fixture()
def sweep(tmp_path):
    root = tmp_path / "2026-01-01_12-00-00"
    for num, design in enumerate(DESIGNS):
        make_run(root / str(num), {"workspace": workspace_metrics(design, offset=0.5 if design != "w2" else 9)},
                 overrides=[f"rig={design}", "stages=[workspace]"], job_num=num)
    make_run(root / "7", {}, overrides=["rig=nope", "stages=[workspace]"], job_num=7,
             error="rig.width: must be > 0, got -1; set rig.width to the platform width in m")
    (root / ".submitit").mkdir()  # launcher leftovers are not jobs
    workspace_paper(tmp_path / "paper")
    return root


def test_jobs_and_swept_keys(sweep):
    s = read_sweep(sweep)
    assert [j.num for j in s.jobs] == list(range(8))
    assert [j.status for j in s.jobs] == ["ok"] * 7 + ["failed"]
    assert s.swept() == ["rig"] and s.common() == ["stages=[workspace]"]


def test_table_3_2_regenerated_beside_the_paper(sweep, tmp_path):
    out = tmp_path / "out"
    summary = build_sweep_report(sweep, [out, tmp_path / "reports" / sweep.name], paper_dir=tmp_path / "paper")
    assert summary["status"] == {"ok": 7, "failed": 1}
    assert summary["pivots"] == [{"stage": "workspace", "source": "Table 3.2", "columns": DESIGNS,
                                  "cells": 56, "computed": 56}]
    md = (out / "report.md").read_text()
    header = "| | " + " | ".join(DESIGNS) + " |"
    assert header.replace("| |", "|  |") in md
    # every cell: ours (paper), e.g. case 1 D0: 50.7 + 0.5 = 51.2 (50.7); W2 off by 9 -> outside tolerance
    case1 = next(line for line in md.splitlines() if line.startswith("| case 1 |"))
    cells = [c.strip() for c in case1.strip("|").split("|")][1:]
    assert cells[0] == "51.2 (50.7)" and cells[4] == "**49.3** (40.3)"
    assert "8 differs, 48 matches" in md and "| case 1 | +0.5 | +0.5 | +0.5 | +0.5 | +9 |" in md
    for k, values in TABLE_3_2.items():
        assert f"| case {k} |" in md and f"({values[0]:g})" in md


def test_failed_job_listed_with_its_error(sweep, tmp_path):
    build_sweep_report(sweep, [tmp_path / "out"], paper_dir=tmp_path / "paper")
    md = (tmp_path / "out" / "report.md").read_text()
    assert "## Failed jobs" in md and "### job 7: rig=nope (failed)" in md
    assert "rig.width: must be > 0, got -1; set rig.width" in md
    assert re.search(r"\| 7 \| nope \| \*\*failed\*\* \|", md)


def test_plots_and_links(sweep, tmp_path):
    out = tmp_path / "out"
    summary = build_sweep_report(sweep, [out], paper_dir=tmp_path / "paper")
    pngs = sorted(p.name for p in (out / "figures" / "sweep").iterdir())
    assert pngs == ["workspace_jobs.png", "workspace_table-3-2.png"] and summary["figures"] == 2
    assert broken_refs(out / "index.html") == []


def test_sweep_without_paper_values_lists_numeric_metrics(tmp_path):
    root = tmp_path / "sw"
    for num, z in enumerate([3, 4]):
        make_run(root / str(num), {"calibration": {"outlier_z": z, "outliers_total": 5 - z, "name": "x"}},
                 overrides=[f"calibration.outlier_z={z}"], job_num=num)
    build_sweep_report(root, [tmp_path / "out"], paper_dir=tmp_path / "none")
    md = (tmp_path / "out" / "report.md").read_text()
    assert "| item | metric | paper | outlier_z=3 | outlier_z=4 |" in md
    assert "|  | outliers_total | — | 2 | 1 |" in md and "no paper values" in md


def test_no_pivot_when_two_jobs_share_a_configuration(tmp_path):
    root = tmp_path / "sw"
    for num, seed in enumerate([1, 2]):  # both jobs are design d0: Table 3.2 cannot tell them apart
        make_run(root / str(num), {"workspace": workspace_metrics("d0", offset=seed)},
                 overrides=[f"workspace.seed={seed}"], job_num=num)
    workspace_paper(tmp_path / "paper")
    summary = build_sweep_report(root, [tmp_path / "out"], paper_dir=tmp_path / "paper")
    assert summary["pivots"] == []
    md = (tmp_path / "out" / "report.md").read_text()
    assert "| case 1, D0 | cases.1.feasible_pct | 50.7 | 51.7 | 52.7 |" in md


def test_slurm_columns_and_cancelled_jobs(tmp_path):
    """slurm_jobs.json (the SLURM launcher's record) adds id/state/node/elapsed; a job cancelled mid-run
    (no run.json) or while pending (no directory) is listed with its SLURM state."""
    root = tmp_path / "sweep"
    make_run(root / "0", {"workspace": workspace_metrics("d0")}, overrides=["rig=d0"], job_num=0)
    make_run(root / "1", {"workspace": workspace_metrics("h1")}, overrides=["rig=h1"], job_num=1)
    (root / "1" / "run.json").unlink()  # cancelled before its first stage finished
    rows = [{"num": n, "overrides": [f"rig={d}"], "array_id": f"7_{n}", "job_id": str(8 + n), "state": s,
             "node": node, "elapsed": t}
            for n, d, s, node, t in [(0, "d0", "COMPLETED", "vm", "0:21"), (1, "h1", "CANCELLED", "vm", "0:04"),
                                     (2, "h2", "CANCELLED", "", "0:00")]]
    (root / "slurm_jobs.json").write_text(json.dumps(rows))
    s = read_sweep(root)
    assert [(j.num, j.status) for j in s.jobs] == [(0, "ok"), (1, "cancelled"), (2, "cancelled")]
    build_sweep_report(root, [tmp_path / "out"], paper_dir=tmp_path / "paper")
    md = (tmp_path / "out" / "report.md").read_text()
    assert "| job | rig | status | time (s) | cache hits | SLURM job | SLURM state | node | elapsed | job | error |" in md
    assert re.search(r"\| 0 \| d0 \| ok \| [\d.]+ \| 0/1 \| 8 \| COMPLETED \| vm \| 0:21 \|", md)
    assert "| 2 | h2 | **cancelled** | — | — | 10 | CANCELLED | — | 0:00 | — |" in md
    assert "### job 1: rig=h1 (cancelled)" in md and "SLURM job 9 ended CANCELLED before its stages were done" in md
