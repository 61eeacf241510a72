"""The landings of a multirun pooled: every job's ``landings.parquet`` (one row per sea and policy) concatenated and
summarised as one Monte Carlo (pipeline.landing.stats.summary), so that ``-m landing.seed=0,25
landing.landings=25`` gives the metrics of one run over seas 0–49. Only jobs whose configurations (each job's
composed ``.hydra/config.yaml``) differ at most in POOLABLE are one Monte Carlo: ``pools`` groups the jobs by the rest
of their configuration and pools each group on its own (``-m landing.forecast.level=0.8,0.95`` is two Monte Carlos
of the same seas, not one). Within a pool a sea in more than one job is counted once (the first job's rows; a sea's
seed reproduces its landing) and listed."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from pipeline.landing.stats import Censor, summary

TABLE = "landings.parquet"
"""The landing stage's per-landing table (stages/landing.py)."""
POOLABLE = ("landing.seed", "landing.landings", "landing.processes")
"""The keys jobs of one Monte Carlo may differ in: which seas, how many, the worker processes (no result)."""
_ABSENT = object()


def configuration(stage_dir: Path) -> dict[str, Any]:
    """The job's composed config (``<run dir>/.hydra/config.yaml``; {} without one) as dotted keys, less POOLABLE."""
    path = stage_dir.parent / ".hydra" / "config.yaml"
    cfg = yaml.load(path.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader)) if path.exists() else {}
    out: dict[str, Any] = {}

    def walk(node: Any, prefix: str) -> None:
        if isinstance(node, dict) and node:
            for k, v in node.items():
                walk(v, f"{prefix}{k}.")
        elif prefix[:-1] not in POOLABLE:
            out[prefix[:-1]] = node

    walk(cfg or {}, "")
    return out


def pools(stage_dirs: list[Path]) -> list[dict[str, Any]]:
    """The jobs' landings pooled per configuration (jobs differing only in POOLABLE together, in job order), each
    pooled's summary plus ``differs``: its values of the keys in which the configurations differ ({} for one)."""
    dirs = [d for d in stage_dirs if (d / TABLE).exists()]
    configs = [configuration(d) for d in dirs]
    groups: list[tuple[dict[str, Any], list[Path]]] = []
    for d, c in zip(dirs, configs, strict=True):
        match = next((g for g in groups if g[0] == c), None)
        if match is None:
            groups.append((c, [d]))
        else:
            match[1].append(d)
    keys = sorted({k for c in configs for k in c if any(c2.get(k, _ABSENT) != c.get(k, _ABSENT) for c2 in configs)})
    return [{**pooled(ds), "differs": {k: c.get(k) for k in keys}} for c, ds in groups]


def pooled(stage_dirs: list[Path]) -> dict[str, Any]:
    """Per policy the summary over the jobs' landings (one configuration: ``pools`` groups them), the seas covered
    and the seas found in several jobs; the censored wait (stats.Censor) from the first job's landing config."""
    dirs = [d for d in stage_dirs if (d / TABLE).exists()]
    frames = [pd.read_parquet(d / TABLE) for d in dirs]
    if not frames:
        return {"jobs": 0, "seas": 0, "duplicate_seas": [], "policies": {}}
    configs = [configuration(d) for d in dirs]
    if any(c != configs[0] for c in configs):
        raise ValueError("pooled: the jobs' configurations differ in more than "
                         f"{', '.join(POOLABLE)}; pool them per configuration (pools)")
    df = pd.concat(frames, ignore_index=True)
    first = df.drop_duplicates(["seed", "policy"])
    per_job = pd.concat([f[["seed"]].drop_duplicates() for f in frames])
    dup = sorted(int(s) for s in per_job.seed[per_job.seed.duplicated()].unique())
    policies = list(dict.fromkeys(first.policy))
    landing = _landing(configs[0])
    censor = Censor.of(landing) if landing else None
    return {"jobs": len(frames), "seas": int(first.seed.nunique()), "duplicate_seas": dup,
            "policies": summary([{str(k): v for k, v in r.items()} for r in first.to_dict("records")], policies,
                                censor)}


def _landing(config: dict[str, Any]) -> dict[str, Any] | None:
    """The landing group's hover and descent keys Censor.of reads, nested, or None when the config lacks them."""
    keys = {"hover": ("start_s", "max_wait_s"), "descent": ("time_s", "flare_m", "touchdown_speed_m_s")}
    try:
        return {g: {k: config[f"landing.{g}.{k}"] for k in ks} for g, ks in keys.items()}
    except KeyError:
        return None
