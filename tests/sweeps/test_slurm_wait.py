"""The launcher's wait for a job array (no SLURM needed: squeue replaced by a scripted queue)."""
from __future__ import annotations

import threading
import time
from pathlib import Path
from types import SimpleNamespace

from hydra_plugins.pipeline_slurm import launcher


def _job(job_id: str, result: Path) -> SimpleNamespace:
    return SimpleNamespace(job_id=job_id, paths=SimpleNamespace(result_pickle=result))


def test_wait_ends_when_the_last_result_is_written_and_releases_a_job_without_one(tmp_path, monkeypatch):
    """Job 1_1 was cancelled (no result, ever); job 1_0 writes its result at 0.3 s and its row turns COMPLETED
    then. squeue is asked at most every POLL_S (here 10 s), and at once when the pending jobs' results are all
    there: the wait must end well before POLL_S, with each job's last row."""
    start = time.monotonic()
    done = tmp_path / "1_0_result.pkl"
    calls: list[float] = []

    def rows(user: str) -> dict[str, dict[str, str]]:
        calls.append(time.monotonic() - start)
        first = "COMPLETED" if done.exists() else "RUNNING"
        return {"1_0": {"job_id": "2", "state": first, "node": "n1", "elapsed": "0:01"},
                "1_1": {"job_id": "3", "state": "CANCELLED", "node": "n1", "elapsed": "0:00"}}

    def write_later() -> None:
        time.sleep(0.3)
        done.write_bytes(b"")

    threading.Thread(target=write_later).start()
    monkeypatch.setattr(launcher, "queue_rows", rows)
    monkeypatch.setattr(launcher, "POLL_S", 10.0)
    last = launcher.wait([_job("1_0", done), _job("1_1", tmp_path / "1_1_result.pkl")])
    took = time.monotonic() - start
    assert last["1_0"]["state"] == "COMPLETED" and last["1_1"]["state"] == "CANCELLED"
    assert 0.3 <= took < 5.0, took  # not at the next poll, 10 s in
    assert len(calls) == 2, calls  # at the start, then when the result was written


def test_wait_without_squeue_ends_on_the_result_files(tmp_path, monkeypatch):
    result = tmp_path / "5_0_result.pkl"
    result.write_bytes(b"")
    monkeypatch.setattr(launcher, "queue_rows", lambda user: None)
    assert launcher.wait([_job("5_0", result)]) == {}
