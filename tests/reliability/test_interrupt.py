"""Interrupted runs: SIGKILL in the middle of a stage, rerun, and nothing is lost or half-kept.

The victim is a real stage with an upstream one (control needs trajectory), killed as soon as its
scratch directory ``<cache>/<stage>/.tmp-*`` has existed for a moment. The rerun must complete, reuse the
upstream entry, recompute the victim, clear the scratch left behind, and produce the artifacts of an
uninterrupted run in the same place (same cache path, so the config stored in MCAP metadata is equal).
"""
from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import pandas as pd
import pytest

from pipeline.engine.runner import entry_problem, registry
from tests.helpers import run_in_process
from tests.reliability import harness

VICTIMS = [  # (stage, overrides keeping it a few seconds long), first registered one wins
    ("control", ("trajectory.duration_s=4.0", "trajectory.ramp_s=0.5")),
    ("trajectory", ("trajectory=perry_ss6",)),
    ("calibration", ()),
]
VOLATILE = {"solve_us", "late_solves"}
"""Wall-clock measurements (metric keys / table columns) that differ between any two runs."""


def victim() -> tuple[str, tuple[str, ...]]:
    known = registry()
    return next((name, ov) for name, ov in VICTIMS if name in known)


def _drop(obj):
    if isinstance(obj, dict):
        return {k: _drop(v) for k, v in obj.items() if k not in VOLATILE}
    if isinstance(obj, list):
        return [_drop(v) for v in obj]
    return obj


def same_artifacts(a: Path, b: Path) -> list[str]:
    """Files of two stage directories that differ (beyond VOLATILE keys and columns)."""
    fa, fb = harness.manifest(a)["files"], harness.manifest(b)["files"]
    if set(fa) != set(fb):
        return [f"file sets differ: {sorted(set(fa) ^ set(fb))}"]
    differ = []
    for rel in sorted(fa):
        if fa[rel] == fb[rel]:
            continue
        if rel.endswith(".json"):
            if _drop(json.loads((a / rel).read_text())) == _drop(json.loads((b / rel).read_text())):
                continue
        elif rel.endswith((".parquet", ".csv")):
            read = pd.read_parquet if rel.endswith(".parquet") else pd.read_csv
            ta, tb = read(a / rel), read(b / rel)
            cols = [c for c in ta.columns if c.split(".")[0] not in VOLATILE]   # cases.csv: solve_us.median, …
            if list(ta.columns) == list(tb.columns) and ta[cols].equals(tb[cols]):
                continue
        differ.append(rel)
    return differ


def kill_mid_stage(proc, scratch_glob: str, home: Path, linger: float) -> bool:
    """SIGKILL ``proc`` once a scratch directory of the stage has existed for ``linger`` s; False if it ended."""
    seen = None
    while proc.poll() is None:
        if seen is None and any(home.glob(scratch_glob)):
            seen = time.monotonic()
        if seen is not None and time.monotonic() - seen >= linger:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            return True
        time.sleep(0.005)
    return False


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory):
    stage, overrides = victim()
    base = tmp_path_factory.mktemp("interrupt")
    cache = base / "cache"
    args = (f"stages=[{stage}]", *overrides)
    clean = harness.ok(harness.run_here(*args, cache_dir=cache, run_dir=base / "clean"))  # the kill: a process
    cache.rename(base / "cache-clean")
    proc = harness.start(*args, cache_dir=cache, run_dir=base / "killed")
    try:
        killed = kill_mid_stage(proc, ".tmp-*", cache / stage, linger=0.0 if stage == "calibration" else 0.4)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
    assert killed, f"{stage} finished before it could be killed:\n{out[-2000:]}\n{err[-2000:]}"
    state = {"entries": harness.entries(cache), "scratch": harness.scratch(cache),
             "killed_complete": harness.marked_complete(base / "killed"), "killed_stdout": out}
    rerun = harness.ok(harness.run_here(*args, cache_dir=cache, run_dir=base / "rerun"))
    return stage, base, clean, rerun, state


@pytest.mark.slow
def test_kill_leaves_no_partial_entry(interrupted):
    stage, base, _, _, state = interrupted
    assert [e for e in state["entries"] if e.parent.name == stage] == []
    assert [s.parent.name for s in state["scratch"]] == [stage]  # the scratch of the killed build, nothing else
    assert all(entry_problem(e) is None for e in state["entries"])  # upstream entries are complete
    assert stage not in {p.name for p in state["killed_complete"]}


@pytest.mark.slow
def test_rerun_reuses_upstream_and_recomputes_the_victim(interrupted):
    stage, base, _, rerun, state = interrupted
    finished_before = {e.parent.name for e in state["entries"]}
    assert set(registry()[stage].needs) <= finished_before
    for up in finished_before:
        assert any(": cached" in line for line in harness.stage_lines(rerun.stdout, up)), rerun.stdout
    assert any(": computed" in line for line in harness.stage_lines(rerun.stdout, stage)), rerun.stdout
    assert "left by an interrupted run" in rerun.stdout
    assert harness.scratch(base / "cache") == []
    assert all(entry_problem(e) is None for e in harness.entries(base / "cache"))


@pytest.mark.slow
def test_rerun_equals_uninterrupted_run(interrupted):
    stage, base, _, _, _ = interrupted
    for name in [*registry()[stage].needs, stage]:
        assert same_artifacts(base / "clean" / name, base / "rerun" / name) == [], name


@pytest.fixture(scope="module")
def clean_run(tmp_path_factory):
    """One uninterrupted run of the victim into ``<base>/cache`` (run directory ``<base>/clean``): no kill needed
    for the corrupt-table check, so the fast suite does not pay the slow tests' kill and rerun."""
    stage, overrides = victim()
    base = tmp_path_factory.mktemp("clean")
    harness.ok(harness.run_here(f"stages=[{stage}]", *overrides, cache_dir=base / "cache", run_dir=base / "clean"))
    return stage, base


def test_corrupt_upstream_table_in_cache_is_recomputed(clean_run):
    """A damaged upstream Parquet table in the cache: caught by the digest check before the stage that
    reads it runs; only the upstream entry is rebuilt, the downstream entry stays valid and is reused."""
    stage, base = clean_run
    ups = registry()[stage].needs
    if not ups:
        pytest.skip(f"{stage} has no upstream stage")
    up = ups[0]
    (entry,) = harness.entries(base / "cache", up)
    table = next(iter(sorted(entry.glob("*.parquet"))), None)
    if table is None:
        pytest.skip(f"{up} writes no Parquet table")
    data = table.read_bytes()
    table.write_bytes(data[: len(data) // 3])
    proc = harness.ok(harness.run_here(f"stages=[{stage}]", *victim()[1], cache_dir=base / "cache",
                                       run_dir=base / "again"))
    warnings = [line for line in proc.stdout.splitlines() if "WARNING" in line and "discarded" in line]
    assert len(warnings) == 1 and table.name in warnings[0] and str(entry) in warnings[0], proc.stdout
    assert any(": computed" in line for line in harness.stage_lines(proc.stdout, up))
    assert any(": cached" in line for line in harness.stage_lines(proc.stdout, stage))
    assert same_artifacts(base / "clean" / up, base / "again" / up) == []


def test_keyboard_interrupt_is_one_line(tmp_path):
    """SIGINT (Ctrl-C) mid-stage: exit 130, one line, no partial entry; the next run completes."""
    stage, overrides = victim()
    cache = tmp_path / "cache"
    proc = harness.start(f"stages=[{stage}]", *overrides, cache_dir=cache, run_dir=tmp_path / "run")
    seen = None
    while proc.poll() is None:
        if any((cache / stage).glob(".tmp-*")):
            seen = seen or time.monotonic()
            if time.monotonic() - seen > 0.3:
                os.killpg(proc.pid, signal.SIGINT)
                break
        time.sleep(0.005)
    out, err = proc.communicate(timeout=120)
    if proc.returncode == 0:
        pytest.skip(f"{stage} finished before SIGINT arrived")
    lines = [line for line in err.splitlines() if line.strip()]
    assert proc.returncode == 130, err
    assert lines == ["error: interrupted; completed stages stay cached, rerun to continue"], err
    assert harness.entries(cache, stage) == [] and harness.scratch(cache) == []


def test_interrupt_wrapped_by_a_c_extension_is_recognised():
    """CasADi's SWIG layer turns a Ctrl-C into SystemError("... returned a result with an exception set")."""
    from pipeline.__main__ import _interrupted

    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as inner:
            raise SystemError("<function DM.__array__> returned a result with an exception set") from inner
    except SystemError as wrapped:
        assert _interrupted(wrapped)
    assert not _interrupted(ValueError("a bug"))


def test_interrupt_swallowed_by_a_c_extension_is_recognised(monkeypatch):
    """Interrupted while converting numpy arguments, CasADi raises NotImplementedError("Wrong number or type of
    arguments") with no cause (the CI run of 2026-12-17 exited 1 with a traceback); the SIGINT handler's flag
    still identifies it, and only after a Ctrl-C."""
    import signal

    from pipeline import __main__ as entry
    from pipeline.engine import interrupt

    monkeypatch.setattr(interrupt, "SIGNALS", [])
    swallowed = NotImplementedError("Wrong number or type of arguments for function 'Function_call'.")
    assert not entry._interrupted(swallowed)
    with pytest.raises(KeyboardInterrupt):
        interrupt.on_sigint(signal.SIGINT, None)
    assert entry._interrupted(swallowed)


def test_interrupt_swallowed_mid_stage_keeps_the_stage_out_of_the_cache(tmp_path, monkeypatch):
    """A Ctrl-C whose KeyboardInterrupt a C extension swallowed, so that the stage ran to its end (under load,
    1 in 12 runs of test_keyboard_interrupt_is_one_line completed with exit 0): the run still exits 130 with
    the one line, and the stage it hit is not cached."""
    import stages.calibration
    from pipeline.engine import interrupt

    computed = stages.calibration.run

    def swallowing(ctx):
        try:
            interrupt.on_sigint(signal.SIGINT, None)
        except KeyboardInterrupt:
            pass  # as CasADi's SWIG layer does when it goes on with the next overload
        return computed(ctx)

    monkeypatch.setattr(stages.calibration, "run", swallowing)
    cache = tmp_path / "cache"
    proc = run_in_process("stages=[calibration]", cache_dir=cache, run_dir=tmp_path / "run")
    assert proc.returncode == 130, proc.stderr[-2000:]
    assert [line for line in proc.stderr.splitlines() if line.strip()] == [
        "error: interrupted; completed stages stay cached, rerun to continue"], proc.stderr
    assert harness.entries(cache, "calibration") == [] and harness.scratch(cache) == []
    monkeypatch.undo()
    assert run_in_process("stages=[calibration]", cache_dir=cache, run_dir=tmp_path / "again").returncode == 0
    assert len(harness.entries(cache, "calibration")) == 1


def test_an_interrupt_python_cannot_raise_prints_no_traceback():
    """A Ctrl-C that lands in a ``__del__`` or weakref callback (run by the garbage collector) is printed by default
    as 'Exception ignored in ...' plus a traceback beside the one-line error; the run's hook keeps that one silent
    (interrupt.SIGNALS stops the run) and prints any other unraisable exception as before."""
    import subprocess
    import sys

    from tests.helpers import ROOT

    code = ("import sys\nfrom pipeline.engine import interrupt\nsys.unraisablehook = interrupt.unraisable\n"
            "class A:\n    def __init__(self, e): self.e = e\n    def __del__(self): raise self.e\n"
            "A(KeyboardInterrupt())\nA(ValueError('other'))\n")
    err = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60).stderr
    assert "KeyboardInterrupt" not in err and "ValueError: other" in err, err
