"""The landings of a multirun pooled: every job's ``landings.parquet`` (one row per sea and policy) concatenated and
summarised as one Monte Carlo (pipeline.landing.stats.summary), so that ``-m landing.seed=0,25
landing.landings=25`` gives the metrics of one run over seas 0–49. A sea in more than one job is counted once
(the first job's rows; a sea's seed reproduces its landing) and listed."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from pipeline.landing.stats import summary

TABLE = "landings.parquet"
"""The landing stage's per-landing table (stages/landing.py)."""


def pooled(stage_dirs: list[Path]) -> dict[str, Any]:
    """Per policy the summary over the jobs' landings, the seas covered and the seas found in several jobs."""
    frames = [pd.read_parquet(d / TABLE) for d in stage_dirs if (d / TABLE).exists()]
    if not frames:
        return {"jobs": 0, "seas": 0, "duplicate_seas": [], "policies": {}}
    df = pd.concat(frames, ignore_index=True)
    first = df.drop_duplicates(["seed", "policy"])
    per_job = pd.concat([f[["seed"]].drop_duplicates() for f in frames])
    dup = sorted(int(s) for s in per_job.seed[per_job.seed.duplicated()].unique())
    policies = list(dict.fromkeys(first.policy))
    return {"jobs": len(frames), "seas": int(first.seed.nunique()), "duplicate_seas": dup,
            "policies": summary([{str(k): v for k, v in r.items()} for r in first.to_dict("records")], policies)}
