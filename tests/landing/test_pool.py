"""A multirun's landings pooled (pipeline.landing.pool) and shown in the sweep report, on hand-made jobs whose
counts are known: successes summed, the Wilson interval of the pooled count (scipy), waits over all jobs, a sea in
two jobs counted once, the timeouts counted and the censored wait written out by hand; jobs that differ in more than
the seas (landing.forecast.level) pooled per configuration, not as one Monte Carlo."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy.stats import binomtest

from pipeline.landing.pool import pooled, pools
from pipeline.report.sweep import build_sweep_report
from tests.report.fakes import make_run

NAN = float("nan")
MAX_WAIT, T, FLARE, V = 20.0, 1.0, 0.01, 0.01
TIMEOUT_S = MAX_WAIT + T + FLARE / V          # what a timeout counts as in the censored wait: 22 s


def _rows(seeds: list[int], success: list[bool], wait: list[float]) -> pd.DataFrame:
    n = len(seeds)
    failed = ["" if s else "timeout" if np.isnan(w) else "roll" for s, w in zip(success, wait, strict=True)]
    return pd.DataFrame({"seed": seeds, "policy": ["predictive"] * n, "success": success, "wait_s": wait,
                         "t_decide": [NAN if np.isnan(w) else 6.0 + w - 2.0 for w in wait],
                         "failed": failed, "cause": ["" if s else "other" for s in success],
                         "roll": [0.01] * n, "pitch": [0.0] * n, "vz_rel": [-0.01] * n, "peak_tension": [20.0] * n,
                         "platform_err_deg": [0.1] * n, "est_err_roll_deg": [0.0] * n,
                         "est_err_pitch_deg": [0.0] * n, "p_decide": [0.9] * n})


def _job(root, num: int, seeds: list[int], ok: list[bool], wait: list[float], level: float = 0.95,
         processes: int = 2):
    run = make_run(root / str(num), {"landing": {"seconds": 1.0}}, job_num=num,
                   overrides=[f"landing.seed={seeds[0]}", "landing.landings=3", f"landing.forecast.level={level}",
                              f"landing.processes={processes}", "experiment=drone_landing"])
    cfg = yaml.safe_load((run / ".hydra" / "config.yaml").read_text())
    cfg["landing"] = {"seed": seeds[0], "landings": 3, "processes": processes, "forecast": {"level": level},
                      "hover": {"start_s": 6.0, "max_wait_s": MAX_WAIT},
                      "descent": {"time_s": T, "flare_m": FLARE, "touchdown_speed_m_s": V}}
    (run / ".hydra" / "config.yaml").write_text(yaml.safe_dump(cfg))
    _rows(seeds, ok, wait).to_parquet(run / "landing" / "landings.parquet")


@pytest.fixture()
def sweep(tmp_path):
    root = tmp_path / "2026-01-01_12-00-00"
    _job(root, 0, [0, 1, 2], [True, False, True], [2.0, NAN, 4.0])
    _job(root, 1, [2, 3, 4], [True, True, False], [4.0, 6.0, 1.0], processes=1)   # processes: still one pool
    return root


def test_pooled_counts_each_sea_once(sweep):
    pool = pooled([sweep / "0" / "landing", sweep / "1" / "landing"])
    m = pool["policies"]["predictive"]
    assert pool["seas"] == 5 and pool["duplicate_seas"] == [2] and pool["jobs"] == 2
    assert m["landings"] == 5 and m["successes"] == 3                  # seas 0, 2, 3 (sea 2 from the first job)
    ci = binomtest(3, 5).proportion_ci(confidence_level=0.95, method="wilson")
    assert m["success_ci95_pct"] == pytest.approx([100 * ci.low, 100 * ci.high], abs=1e-9)
    # the touchdown wait over the 4 landings that touched down; the censored mean counts sea 1's timeout at 22 s
    assert m["wait_mean_s"] == pytest.approx(np.mean([2.0, 4.0, 6.0, 1.0]))
    assert m["wait_p95_s"] == pytest.approx(np.percentile([2.0, 4.0, 6.0, 1.0], 95))
    assert m["timeouts"] == 1
    assert m["wait_mean_censored_s"] == pytest.approx((2.0 + 22.0 + 4.0 + 6.0 + 1.0) / 5)
    assert pools([sweep / "0" / "landing", sweep / "1" / "landing"]) == [{**pool, "differs": {}}]


def test_sweep_report_shows_the_pooled_table(sweep, tmp_path):
    summary = build_sweep_report(sweep, [tmp_path / "out"], paper_dir=tmp_path / "paper")
    assert [p["policies"]["predictive"]["successes"] for p in summary["landing"]] == [3]
    md = (tmp_path / "out" / "report.md").read_text()
    assert "Landings pooled over the jobs" in md and "5 seas from 2 job(s)" in md and "seas 2" in md
    assert "| predictive | 5 | 3 | 60" in md and "differ in more than the seas" not in md


def test_jobs_of_other_configurations_are_pooled_apart(tmp_path):
    """-m landing.forecast.level=0.8,0.95 on the same seas: two Monte Carlos of 3 seas each, not one of 3 seas
    with the first job's rows."""
    root = tmp_path / "2026-01-01_12-00-00"
    _job(root, 0, [0, 1, 2], [True, False, True], [2.0, NAN, 4.0], level=0.8)
    _job(root, 1, [0, 1, 2], [True, True, False], [4.0, 6.0, 1.0], level=0.95)
    got = pools([root / "0" / "landing", root / "1" / "landing"])
    assert [p["differs"] for p in got] == [{"landing.forecast.level": 0.8}, {"landing.forecast.level": 0.95}]
    assert [(p["jobs"], p["seas"], p["duplicate_seas"]) for p in got] == [(1, 3, []), (1, 3, [])]
    assert [p["policies"]["predictive"]["successes"] for p in got] == [2, 2]
    assert [p["policies"]["predictive"]["wait_mean_censored_s"] for p in got] == pytest.approx(
        [(2.0 + TIMEOUT_S + 4.0) / 3, (4.0 + 6.0 + 1.0) / 3])
    with pytest.raises(ValueError, match="differ"):
        pooled([root / "0" / "landing", root / "1" / "landing"])
    build_sweep_report(root, [tmp_path / "out"], paper_dir=tmp_path / "paper")
    md = (tmp_path / "out" / "report.md").read_text()
    assert "differ in more than the seas (landing.forecast.level)" in md
    assert md.count("3 seas from 1 job(s)") == 2 and "landing.forecast.level=0.8" in md
