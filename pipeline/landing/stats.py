"""Statistics of the landing verdicts."""
from __future__ import annotations

import math
from typing import Any

import numpy as np

CAUSES = ("estimation", "forecast", "tracking", "other")
"""What a failed landing is attributed to (pipeline.landing.experiment.attribute: the first whose replacement by
truth makes it a success, else other)."""

Z95 = 1.959963984540054
"""Standard normal quantile of 0.975."""


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (Wilson 1927):
    (p̂ + z²/2n ± z √(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n); (0, 1) for n = 0. The lower bound is exactly 0 at k = 0
    and the upper exactly 1 at k = n (the formula's, up to rounding: 6.4e-18 at k = 0, n = 50)."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = p + z * z / (2 * n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    d = 1 + z * z / n
    lo = 0.0 if successes == 0 else max(0.0, (centre - half) / d)
    hi = 1.0 if successes == n else min(1.0, (centre + half) / d)
    return lo, hi


def p95(values: np.ndarray) -> float | None:
    """95th percentile (linear interpolation) of the finite values, None if there are none."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return float(np.percentile(v, 95)) if v.size else None


def mean(values: np.ndarray) -> float | None:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return float(v.mean()) if v.size else None


def summary(rows: list[dict[str, Any]], policies: list[str]) -> dict[str, Any]:
    """Per policy: the metrics of issue 29 (success with its 95 % Wilson interval, waits, touchdown attitude and
    vertical velocity p95, peak tension, causes of failure, estimation error at decision)."""
    out = {}
    for p in policies:
        r = [x for x in rows if x["policy"] == p]
        n, k = len(r), sum(x["success"] for x in r)
        lo, hi = wilson(k, n)
        col = lambda key, rr=r: np.array([x[key] for x in rr], float)  # noqa: E731
        att = np.degrees(np.maximum(np.abs(col("roll")), np.abs(col("pitch"))))
        failed = [x for x in r if not x["success"]]
        checks: dict[str, int] = {}
        for x in failed:
            for c in x["failed"].split(","):
                checks[c] = checks.get(c, 0) + 1
        out[p] = {"landings": n, "successes": int(k), "success_pct": 100.0 * k / n if n else None,
                  "success_ci95_pct": [100.0 * lo, 100.0 * hi],
                  "wait_mean_s": mean(col("wait_s")), "wait_p95_s": p95(col("wait_s")),
                  "touchdown_attitude_p95_deg": p95(att), "touchdown_vz_p95_m_s": p95(np.abs(col("vz_rel"))),
                  "peak_tension_n": float(np.nanmax(col("peak_tension"))) if np.isfinite(col("peak_tension")).any()
                  else None,
                  "platform_error_after_p95_deg": p95(col("platform_err_deg")),
                  "estimation_error_at_decision_rms_deg": _rms(np.c_[col("est_err_roll_deg"),
                                                                      col("est_err_pitch_deg")]),
                  "predicted_success_pct": _pct(mean(col("p_decide"))),
                  "failures_by_cause": {c: sum(x["cause"] == c for x in failed) for c in CAUSES},
                  "failed_checks": dict(sorted(checks.items()))}
    return out


def _pct(p: float | None) -> float | None:
    return None if p is None else 100.0 * p


def _rms(e: np.ndarray) -> float | None:
    ok = np.all(np.isfinite(e), axis=1)
    return float(np.sqrt(np.mean(e[ok] ** 2))) if ok.any() else None
