"""Statistics of the landing verdicts."""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

CAUSES = ("estimation", "forecast", "tracking", "other")
"""What a failed landing is attributed to (pipeline.landing.experiment.attribute: the first whose replacement by
truth makes it a success, else other)."""

Z95 = 1.959963984540054
"""Standard normal quantile of 0.975."""
CONTACT_MARGIN_S = 3.0
"""Searched for the contact beyond the cubic part of the descent (the flare and the deck's tilt under the feet)."""


@dataclass(frozen=True)
class Censor:
    """What a landing that never touched down counts as in the censored wait (``wait_mean_censored_s``): the least
    wait it could have had, so that the censored mean is a lower bound on the mean wait of a drone that always lands.
    A timeout (no descent started within ``max_wait_s``) counts at max_wait_s + descent.time_s + flare_m /
    touchdown_speed_m_s: had it descended at the end of the wait, its feet would reach the deck centre's height that
    long after (``timeout_s``; the deck's tilt moves the contact by a few 0.1 s either way); a descent whose contact
    was not found in the searched record (``record``) counts at its decision + descent.time_s + CONTACT_MARGIN_S,
    the end of the search. All from the hover's start (``wait_s`` = contact − hover.start_s)."""

    start_s: float
    timeout_s: float
    search_s: float

    @classmethod
    def of(cls, landing: Mapping[str, Any]) -> Censor:
        """From the landing group's plain config (``landing.*``)."""
        h, d = landing["hover"], landing["descent"]
        return cls(float(h["start_s"]),
                   float(h["max_wait_s"]) + float(d["time_s"]) + float(d["flare_m"]) / float(d["touchdown_speed_m_s"]),
                   float(d["time_s"]) + CONTACT_MARGIN_S)

    def wait(self, row: Mapping[str, Any]) -> float:
        """The row's touchdown wait, or what it counts as when it never touched down."""
        w = float(row["wait_s"])
        if math.isfinite(w):
            return w
        if row["failed"] == "timeout":
            return self.timeout_s
        return float(row["t_decide"]) - self.start_s + self.search_s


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


def summary(rows: list[dict[str, Any]], policies: list[str], censor: Censor | None) -> dict[str, Any]:
    """Per policy: the metrics of issue 29 (success with its 95 % Wilson interval, waits, touchdown attitude and
    vertical velocity p95, peak tension, causes of failure, estimation error at decision). ``wait_mean_s`` and
    ``wait_p95_s`` are over the landings that touched down (contact − hover.start_s: the wait and the descent), a
    timeout having none; ``timeouts`` counts those, and ``wait_mean_censored_s`` is the mean over every landing with
    each that never touched down counted as ``censor`` says (None without a censor)."""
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
                  "timeouts": sum(x["failed"] == "timeout" for x in r),
                  "wait_mean_censored_s": float(np.mean([censor.wait(x) for x in r])) if censor and r else None,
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
