"""Two processes computing the same cache key at once: both succeed, one intact entry, one computation."""
import json
from concurrent.futures import ThreadPoolExecutor

from pipeline.runner import entry_problem
from tests.helpers import run_pipeline


def test_two_jobs_same_key_one_entry(tmp_path):
    cache = tmp_path / "cache"
    with ThreadPoolExecutor(2) as pool:
        procs = list(pool.map(lambda i: run_pipeline("stages=[calibration]", cache_dir=cache,
                                                     run_dir=tmp_path / f"run{i}"), (1, 2)))
    for proc in procs:
        assert proc.returncode == 0, proc.stderr[-2000:]
    entries = [p for p in (cache / "calibration").iterdir() if p.is_dir()]
    assert len(entries) == 1 and not entries[0].name.startswith(".tmp-")
    assert entry_problem(entries[0]) is None
    records = [json.loads((tmp_path / f"run{i}" / "run.json").read_text())["stages"] for i in (1, 2)]
    cached = sorted(s["cached"] for r in records for s in r if s["stage"] == "calibration")
    assert cached == [False, True]  # the lock made the second wait and reuse the first's entry
    m1, m2 = ((tmp_path / f"run{i}" / "calibration" / "metrics.json").read_text() for i in (1, 2))
    assert m1 == m2
