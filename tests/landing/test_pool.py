"""A multirun's landings pooled (pipeline.landing.pool) and shown in the sweep report, on hand-made jobs whose
counts are known: successes summed, the Wilson interval of the pooled count (scipy), waits over all jobs, a sea in
two jobs counted once."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.stats import binomtest

from pipeline.landing.pool import pooled
from pipeline.report.sweep import build_sweep_report
from tests.report.fakes import make_run

NAN = float("nan")


def _rows(seeds: list[int], success: list[bool], wait: list[float]) -> pd.DataFrame:
    n = len(seeds)
    return pd.DataFrame({"seed": seeds, "policy": ["predictive"] * n, "success": success, "wait_s": wait,
                         "failed": ["" if s else "timeout" for s in success], "cause": ["" if s else "other"
                                                                                          for s in success],
                         "roll": [0.01] * n, "pitch": [0.0] * n, "vz_rel": [-0.01] * n, "peak_tension": [20.0] * n,
                         "platform_err_deg": [0.1] * n, "est_err_roll_deg": [0.0] * n,
                         "est_err_pitch_deg": [0.0] * n, "p_decide": [0.9] * n})


@pytest.fixture()
def sweep(tmp_path):
    root = tmp_path / "2026-01-01_12-00-00"
    jobs = [([0, 1, 2], [True, False, True], [2.0, NAN, 4.0]), ([2, 3, 4], [True, True, False], [4.0, 6.0, 1.0])]
    for num, (seeds, ok, wait) in enumerate(jobs):
        run = make_run(root / str(num), {"landing": {"seconds": 1.0}}, job_num=num,
                       overrides=[f"landing.seed={seeds[0]}", "landing.landings=3", "experiment=drone_landing"])
        _rows(seeds, ok, wait).to_parquet(run / "landing" / "landings.parquet")
    return root


def test_pooled_counts_each_sea_once(sweep):
    pool = pooled([sweep / "0" / "landing", sweep / "1" / "landing"])
    m = pool["policies"]["predictive"]
    assert pool["seas"] == 5 and pool["duplicate_seas"] == [2] and pool["jobs"] == 2
    assert m["landings"] == 5 and m["successes"] == 3                  # seas 0, 2, 3 (sea 2 from the first job)
    ci = binomtest(3, 5).proportion_ci(confidence_level=0.95, method="wilson")
    assert m["success_ci95_pct"] == pytest.approx([100 * ci.low, 100 * ci.high], abs=1e-9)
    assert m["wait_mean_s"] == pytest.approx(np.mean([2.0, 4.0, 6.0, 1.0]))
    assert m["wait_p95_s"] == pytest.approx(np.percentile([2.0, 4.0, 6.0, 1.0], 95))


def test_sweep_report_shows_the_pooled_table(sweep, tmp_path):
    summary = build_sweep_report(sweep, [tmp_path / "out"], paper_dir=tmp_path / "paper")
    assert summary["landing"]["policies"]["predictive"]["successes"] == 3
    md = (tmp_path / "out" / "report.md").read_text()
    assert "Landings pooled over the jobs" in md and "5 seas from 2 job(s)" in md and "seas 2" in md
    assert "| predictive | 5 | 3 | 60" in md
