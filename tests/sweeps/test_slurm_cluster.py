"""Sweeps through sbatch on a real (single-node) SLURM cluster, started by tests/cluster/slurm_local.sh.

Skipped, with the script's reason, when the cluster cannot be started (not root, no apt, no packages).
The Table 3.2 sweep (seven designs, 2 cm grid; the trend check and the FCL cross-check off: they map six more rigs
and re-check 2000 poses per case with python-fcl in every job, about half a job's work, and are not what the sweep
tests; tests/stages/test_workspace.py checks both) runs through SLURM and, at the same time, through Hydra's sequential launcher on its
own cache; the SLURM jobs' metrics must equal the sequential ones bit for bit. Then a second SLURM sweep
(all cache hits), a sweep with one bad value and one job cancelled with ``scancel`` while its stage runs,
its rerun, and the bad-input checks that stop a sweep before anything is submitted.
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.helpers import ROOT, one_error_line, run_in_process, run_pipeline

pytestmark = [pytest.mark.slow, pytest.mark.cluster]
SCRIPT = ROOT / "tests" / "cluster" / "slurm_local.sh"
DESIGNS = ["d0", "h1", "h2", "w1", "w2", "c1", "c2"]
COMMON = ("stages=[workspace]", "workspace.grid_step_m=0.02", "workspace.trends_grid_step_m=0", "workspace.fcl_sample=0",
          "workspace.threads=1")
SWEEP = (f"rig={','.join(DESIGNS)}", *COMMON)
# one CPU per job: two jobs at a time on the 2-CPU node
SLURM = ("hydra/launcher=slurm", "hydra.launcher.cpus_per_task=1", "hydra.launcher.mem_gb=2",
         "hydra.launcher.timeout_min=10")


@pytest.fixture(scope="module")
def cluster():
    was_up = subprocess.run([SCRIPT, "status"], capture_output=True).returncode == 0
    if not was_up:
        up = subprocess.run([SCRIPT, "up"], capture_output=True, text=True, timeout=300)
        if up.returncode != 0:
            pytest.skip(f"local SLURM cluster could not be started: {(up.stderr or up.stdout).strip()[-300:]}")
    yield
    if not was_up:
        subprocess.run([SCRIPT, "down"], capture_output=True, timeout=120)


def _sweep(tmp: Path, name: str, *overrides: str, cache: str = "cache") -> subprocess.CompletedProcess[str]:
    return run_pipeline(*overrides, cache_dir=tmp / cache, run_dir=tmp / name, multirun=True, timeout=600)


def _args(tmp: Path, name: str, *overrides: str, cache: str = "cache") -> list[str]:
    run_dir = tmp / name
    return [sys.executable, "-m", "pipeline", "-m", f"cache.dir={tmp / cache}", f"hydra.sweep.dir={run_dir}",
            f"report.dir={tmp / 'reports'}", *overrides]


def _run(job: Path) -> dict:
    return json.loads((job / "run.json").read_text())


def _jobs_rows(md: str) -> list[list[str]]:
    table = md.split("## Jobs", 1)[1].split("\n\n", 2)[1]
    return [[c.strip() for c in line.strip("|").split("|")] for line in table.splitlines()[2:]]


@pytest.fixture(scope="module")
def table_3_2(cluster, tmp_path_factory):
    """The sweep through SLURM and, concurrently, through the sequential launcher on a separate cache."""
    tmp = tmp_path_factory.mktemp("slurm")
    start = time.perf_counter()
    sequential = subprocess.Popen(_args(tmp, "sequential", *SWEEP, cache="cache_seq"), cwd=ROOT, text=True,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    slurm = _sweep(tmp, "slurm", *SLURM, *SWEEP)
    out, err = sequential.communicate(timeout=600)
    assert slurm.returncode == 0, slurm.stderr[-3000:]
    assert sequential.returncode == 0, err[-3000:]
    again = _sweep(tmp, "slurm_again", *SLURM, *SWEEP)
    assert again.returncode == 0, again.stderr[-3000:]
    print(f"Table 3.2 sweeps (SLURM + sequential, then SLURM cached): {time.perf_counter() - start:.0f} s")
    return tmp


def test_every_job_ran_as_a_slurm_job(table_3_2):
    records = json.loads((table_3_2 / "slurm" / "slurm_jobs.json").read_text())
    assert [r["num"] for r in records] == list(range(len(DESIGNS)))
    assert {r["state"] for r in records} == {"COMPLETED"}
    ids = set()
    for r in records:
        run = _run(table_3_2 / "slurm" / str(r["num"]))
        assert f"rig={DESIGNS[r['num']]}" in run["overrides"]
        assert run["slurm_job_id"] == r["job_id"] and run["slurm_node"] == r["node"] == os.uname().nodename
        ids.add(run["slurm_job_id"])
    assert len(ids) == len(DESIGNS)
    # the same ids in the sequential sweep's run.json: none (it did not run under SLURM)
    assert "slurm_job_id" not in _run(table_3_2 / "sequential" / "0")


def test_results_equal_the_sequential_sweep_bit_for_bit(table_3_2):
    """Every artifact byte for byte (by the manifests' SHA-256), except the stage's wall-clock time in
    metrics.json and the MCAP log (which carries write times); every other metric exactly equal."""
    for num, design in enumerate(DESIGNS):
        ours, ref = (table_3_2 / sweep / str(num) / "workspace" for sweep in ("slurm", "sequential"))
        files, ref_files = (json.loads((d / "manifest.json").read_text())["files"] for d in (ours, ref))
        assert sorted(files) == sorted(ref_files) and len(files) > 3, design
        timed = {"metrics.json", "workspace.mcap"}
        assert {k: v for k, v in files.items() if k not in timed} == \
               {k: v for k, v in ref_files.items() if k not in timed}, design
        metrics, ref_metrics = (json.loads((d / "metrics.json").read_text()) for d in (ours, ref))
        metrics.pop("seconds"), ref_metrics.pop("seconds")
        assert metrics == ref_metrics and metrics["cases"], design
        assert [s["cached"] for s in _run(table_3_2 / "slurm" / str(num))["stages"]] == [False, False]


def test_second_sweep_is_all_cache_hits(table_3_2):
    for num in range(len(DESIGNS)):
        stages = {s["stage"]: s for s in _run(table_3_2 / "slurm_again" / str(num))["stages"]}
        first = {s["stage"]: s for s in _run(table_3_2 / "slurm" / str(num))["stages"]}
        assert stages["workspace"]["cached"] and stages["workspace"]["key"] == first["workspace"]["key"]


def test_sweep_report_lists_slurm_jobs(table_3_2):
    md = (table_3_2 / "slurm" / "report" / "report.md").read_text()
    assert "launcher SlurmLauncher" in md and "7 job(s): 7 ok" in md and "Table 3.2 regenerated" in md
    records = json.loads((table_3_2 / "slurm" / "slurm_jobs.json").read_text())
    rows = _jobs_rows(md)
    assert [row[0] for row in rows] == [str(n) for n in range(len(DESIGNS))]
    for row, r in zip(rows, records):
        assert row[1:8] == [DESIGNS[r["num"]], "ok", row[3], "0/1", r["job_id"], "COMPLETED", r["node"]]
        assert re.fullmatch(r"(\d+-)?(\d+:)?\d+:\d\d", row[8]), row[8]  # SLURM's elapsed time
    again = _jobs_rows((table_3_2 / "slurm_again" / "report" / "report.md").read_text())
    assert [row[4] for row in again] == ["1/1"] * len(DESIGNS)  # workspace (the report stage is not counted)


# --- one bad value, one cancelled job, the rerun ---------------------------------------------------
# job 2 (1 cm, ~9 s of stage on this machine) is cancelled mid-stage. Its processes die ~3-7 s after scancel
# (srun waits 3 s for the step, then SLURM kills it; submitit ignores SIGTERM): a 1.5 cm stage (~5 s) once
# completed before that and was cached
BAD_AND_CANCELLED = ("rig=d0", "workspace.grid_step_m=0.02,-1,0.01", *COMMON[2:], "stages=[workspace]")


def _scancel_when_computing(proc: subprocess.Popen, job_dir: Path, timeout: float = 300) -> str:
    """Cancel the SLURM job of ``job_dir`` once its workspace stage has started; its array id."""
    deadline = time.monotonic() + timeout
    log = job_dir / "pipeline.log"
    while "workspace: key" not in (log.read_text() if log.exists() else ""):
        assert proc.poll() is None and time.monotonic() < deadline, "the job never started its stage"
        time.sleep(0.3)
    # this sweep's own array task (submitit's folder <sweep>/.submitit/<array>_<task>), not any user job ending in _2
    (array_id,) = [d.name for d in (job_dir.parent / ".submitit").glob(f"*_{job_dir.name}") if d.is_dir()]
    subprocess.run(["scancel", array_id], check=True)
    return array_id


@pytest.fixture(scope="module")
def cancelled(table_3_2):
    tmp = table_3_2  # same cache: job 0 (d0 at 2 cm) is a hit from the Table 3.2 sweep
    proc = subprocess.Popen(_args(tmp, "cancel", *SLURM, *BAD_AND_CANCELLED), cwd=ROOT, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    array_id = _scancel_when_computing(proc, tmp / "cancel" / "2")
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err[-3000:]
    scratch = sorted(p.name for p in (tmp / "cache" / "workspace").glob(".tmp-*"))
    rerun = _sweep(tmp, "rerun", *SLURM, *BAD_AND_CANCELLED)
    assert rerun.returncode == 0, rerun.stderr[-3000:]
    return tmp, array_id, out + err, scratch


def test_bad_value_reported_cancelled_job_listed(cancelled):
    tmp, array_id, log, scratch = cancelled
    records = {r["num"]: r for r in json.loads((tmp / "cancel" / "slurm_jobs.json").read_text())}
    assert records[2]["array_id"] == array_id and records[2]["state"] == "CANCELLED"
    assert f"job 2 (SLURM {records[2]['job_id']}) ended CANCELLED without a result" in log
    assert (tmp / "cancel" / "1" / "error.txt").read_text().startswith("workspace.grid_step_m: must be > 0")
    assert scratch, "the cancelled job left no partial cache entry: it was not cancelled mid-stage"
    md = (tmp / "cancel" / "report" / "report.md").read_text()
    assert "3 job(s): 1 cancelled, 1 failed, 1 ok" in md
    assert "### job 1: grid_step_m=-1 (failed)" in md and "workspace.grid_step_m: must be > 0, got -1" in md
    assert "### job 2: grid_step_m=0.01 (cancelled)" in md
    assert f"SLURM job {records[2]['job_id']} ended CANCELLED before its stages were done" in md
    rows = _jobs_rows(md)
    assert rows[0][2] == "ok" and rows[0][4] == "1/1"  # d0 at 2 cm: from the Table 3.2 sweep's cache
    assert rows[2][2] == "**cancelled**" and rows[2][6] == "CANCELLED"


def test_rerun_completes_the_cancelled_job(cancelled):
    tmp, *_ = cancelled
    md = (tmp / "rerun" / "report" / "report.md").read_text()
    assert "3 job(s): 1 failed, 2 ok" in md
    stages = {s["stage"]: s for s in _run(tmp / "rerun" / "2")["stages"]}
    assert not stages["workspace"]["cached"] and (tmp / "rerun" / "2" / "workspace" / "metrics.json").is_file()
    assert _run(tmp / "rerun" / "0")["stages"][0]["cached"]
    # the killed job's scratch entry was removed under its key's lock (flock died with the process)
    assert not list((tmp / "cache" / "workspace").glob(".tmp-*"))


# --- bad input: one error line, nothing submitted (the sweep's CLI main() in-process, tests/helpers.py) -------
def _nothing_submitted(proc, run_dir: Path) -> str:
    line = one_error_line(proc)
    assert not run_dir.exists()
    return line


def test_unknown_partition(cluster, tmp_path):
    proc = run_in_process(*SLURM, "hydra.launcher.partition=gpu_nope", "rig=d0", "stages=[calibration]",
                          cache_dir=tmp_path / "cache", run_dir=tmp_path / "sweep", multirun=True)
    line = _nothing_submitted(proc, tmp_path / "sweep")
    assert line.startswith("hydra.launcher.partition: no partition 'gpu_nope' on this cluster; partitions: local")


def test_slurmctld_not_answering(cluster, tmp_path, monkeypatch):
    """A slurm.conf whose controller port nobody listens on: what a login node sees while slurmctld is down."""
    conf = tmp_path / "slurm.conf"
    text = Path("/etc/slurm/slurm.conf").read_text()
    conf.write_text(text + "SlurmctldPort=9\nMessageTimeout=2\n")
    monkeypatch.setenv("SLURM_CONF", str(conf))
    proc = run_in_process(*SLURM, "rig=d0", "stages=[calibration]", cache_dir=tmp_path / "cache",
                          run_dir=tmp_path / "sweep", multirun=True)
    line = _nothing_submitted(proc, tmp_path / "sweep")
    assert line.startswith("hydra/launcher=slurm: sinfo --noheader --format=%P failed (")
    assert "is slurmctld running" in line
