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
from pathlib import Path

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


def results(tmp: Path, mode: str) -> list[dict]:
    jobs = sorted((tmp / mode / "sweep").glob("*/workspace/metrics.json"), key=lambda p: int(p.parent.parent.name))
    return [json.loads(p.read_text()) for p in jobs]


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
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        times = {mode: sweep(Path(tmp), mode, overrides) for mode in MODES}
        same = results(Path(tmp), "joblib") == results(Path(tmp), "sequential")
    ratio = times["joblib"] / times["sequential"]
    print(f"7-design workspace sweep ({' '.join(overrides)})")
    print(f"{'mode':<12} {'wall (s)':>9} {'ratio':>7}")
    print(f"{'sequential':<12} {times['sequential']:9.1f} {1.0:7.2f}")
    print(f"{'joblib x2':<12} {times['joblib']:9.1f} {ratio:7.2f}   target <= {TARGET}: "
          f"{'met' if ratio <= TARGET else 'MISSED'}; results identical: {same}")
    return ratio <= TARGET and same


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
