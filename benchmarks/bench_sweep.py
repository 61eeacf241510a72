"""7-design workspace sweep: joblib (2 workers) against the same sweep run sequentially.

``python -m benchmarks.bench_sweep [--quick] [--threads N] [override ...]``. Both modes run
``python -m pipeline -m rig=d0,h1,h2,w1,w2,c1,c2 stages=[workspace]`` with the same overrides, each on
a fresh cache so every job computes. The baseline is the sequential (basic launcher) sweep measured in
the same run. ``--threads`` sets ``workspace.threads`` in both modes (default 1: the parallelism is
across jobs; pass 2 to compare with the single-job threading of the default config). ``--quick`` uses a
2 cm grid. Target: joblib wall time <= 0.65 x sequential.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
DESIGNS = "d0,h1,h2,w1,w2,c1,c2"
TARGET = 0.65
MODES = {"sequential": [], "joblib": ["hydra/launcher=joblib", "hydra.launcher.n_jobs=2"]}


def sweep(tmp: Path, mode: str, overrides: list[str]) -> float:
    """Wall time (s) of one sweep in ``tmp/<mode>``; raises if the sweep or a job failed."""
    out = tmp / mode
    args = [sys.executable, "-m", "pipeline", "-m", f"rig={DESIGNS}", "stages=[workspace]",
            f"cache.dir={out / 'cache'}", f"hydra.sweep.dir={out / 'sweep'}", f"report.dir={out / 'reports'}",
            *MODES[mode], *overrides]
    start = time.perf_counter()
    proc = subprocess.run(args, cwd=ROOT, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    failed = sorted(p.parent.name for p in (out / "sweep").glob("*/error.txt"))
    if proc.returncode != 0 or failed:
        raise SystemExit(f"{mode} sweep failed (exit {proc.returncode}, failed jobs {failed}):\n"
                         f"{proc.stderr[-3000:]}")
    return seconds


def _untimed(obj: Any) -> Any:
    """Metrics without their wall-clock entries (``seconds``), which differ between any two runs."""
    if isinstance(obj, dict):
        return {k: _untimed(v) for k, v in obj.items() if k != "seconds"}
    if isinstance(obj, list):
        return [_untimed(v) for v in obj]
    return obj


def results(tmp: Path, mode: str) -> list[Any]:
    jobs = sorted((tmp / mode / "sweep").glob("*/workspace/metrics.json"), key=lambda p: int(p.parent.parent.name))
    return [_untimed(json.loads(p.read_text())) for p in jobs]


def _spin(_: int) -> float:
    start = time.perf_counter()
    total = 0
    for i in range(5_000_000):
        total += i
    return time.perf_counter() - start


def free_cores() -> float:
    """About how many cores this process can use now: one spin's time over two parallel spins' time, × 2."""
    with ProcessPoolExecutor(2) as pool:
        list(pool.map(_spin, [0, 0]))  # start the workers
        one = min(pool.submit(_spin, 0).result() for _ in range(2))
        start = time.perf_counter()
        list(pool.map(_spin, [0, 0]))
        two = time.perf_counter() - start
    return round(2 * one / two, 2)


def first_difference(a: Any, b: Any, path: str = "") -> str | None:
    """The first dotted path where two metrics trees differ, with both values."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if key not in a or key not in b:
                return f"{path}{key}: only in one"
            if (found := first_difference(a[key], b[key], f"{path}{key}.")) is not None:
                return found
        return None
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return next((d for i, (x, y) in enumerate(zip(a, b)) if (d := first_difference(x, y, f"{path}{i}."))),
                    None)
    return None if a == b else f"{path.rstrip('.')}: {a!r} vs {b!r}"


def main(argv: list[str] | None = None) -> bool:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.bench_sweep", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 cm grid instead of the default")
    parser.add_argument("--threads", type=int, default=1, help="workspace.threads in both modes (default 1)")
    parser.add_argument("overrides", nargs="*", help="extra overrides for both modes")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if not (ROOT / "stages" / "workspace.py").exists():
        print("bench_sweep: no workspace stage (stages/workspace.py) yet; nothing to measure")
        return True
    overrides = [f"workspace.threads={args.threads}", *(["workspace.grid_step_m=0.02"] if args.quick else []),
                 *args.overrides]
    cores = free_cores()
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        times = {mode: sweep(Path(tmp), mode, overrides) for mode in MODES}
        diff = first_difference(results(Path(tmp), "joblib"), results(Path(tmp), "sequential"))
    ratio = times["joblib"] / times["sequential"]
    print(f"7-design workspace sweep ({' '.join(overrides)}); free cores before the sweeps ≈ {cores} of 2"
          + (" — the machine is busy: parallel speed-up is capped" if cores < 1.7 else ""))
    print(f"{'mode':<12} {'wall (s)':>9} {'ratio':>7}")
    print(f"{'sequential':<12} {times['sequential']:9.1f} {1.0:7.2f}")
    print(f"{'joblib x2':<12} {times['joblib']:9.1f} {ratio:7.2f}   target <= {TARGET}: "
          f"{'met' if ratio <= TARGET else 'MISSED'}")
    print("results identical (metrics without timings): " + ("yes" if diff is None else f"NO, job.{diff}"))
    return ratio <= TARGET and diff is None


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
