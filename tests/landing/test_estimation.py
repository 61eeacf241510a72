"""The camera estimators' error summary (pipeline.landing.montecarlo.estimation_errors) on hand-made frame errors
whose RMS is written out: the common frames of the estimator and landing.pnp, and the estimator alone when the PnP
alternative is not run (landing.pnp=none: its errors are all NaN); the oracle's reported probability
(experiment.decide)."""
from __future__ import annotations

import numpy as np
import pytest

from pipeline.landing.montecarlo import estimation_errors

NAN = float("nan")
EST = np.radians([[0.01, 0.02], [0.03, -0.04], [NAN, NAN], [0.05, 0.0]])
ALT = np.radians([[0.02, 0.02], [NAN, NAN], [0.01, 0.01], [0.01, 0.03]])


def test_both_estimators_on_their_common_frames():
    out = estimation_errors([{"estimator": EST[:2], "pnp": ALT[:2]}, {"estimator": EST[2:], "pnp": ALT[2:]}],
                            "paper", "sqpnp")
    assert out["frames"] == 4 and out["common_frames"] == 2               # frames 0 and 3
    assert out["paper"]["roll_rms_deg"] == pytest.approx(np.sqrt((0.01**2 + 0.05**2) / 2))
    assert out["paper"]["pitch_rms_deg"] == pytest.approx(np.sqrt((0.02**2 + 0.0) / 2))
    assert out["sqpnp"]["roll_rms_deg"] == pytest.approx(np.sqrt((0.02**2 + 0.01**2) / 2))
    assert out["paper"]["declined_frames"] == 1 and out["sqpnp"]["declined_frames"] == 1


def test_without_pnp_the_estimator_on_its_own_frames():
    """landing.pnp=none: the estimator's RMS over the 3 frames it estimated (it was null: no frame was common)."""
    none = np.full_like(EST, NAN)
    out = estimation_errors([{"estimator": EST, "pnp": none}], "paper", "none")
    assert out["common_frames"] == 3 and "none" not in out
    assert out["paper"]["roll_rms_deg"] == pytest.approx(np.sqrt((0.01**2 + 0.03**2 + 0.05**2) / 3))
    assert out["paper"]["pitch_rms_deg"] == pytest.approx(np.sqrt((0.02**2 + 0.04**2 + 0.0) / 3))
    assert out["paper"]["declined_frames"] == 1


def test_the_oracle_reports_its_rule_s_probability(monkeypatch):
    """The oracle's p_decide is the chance rule's probability on its one true-future sample, not a constant 1: at
    forecast.level 0 it descends at the first frame whatever the sample says (here 0)."""
    from types import SimpleNamespace

    from pipeline.landing import experiment

    monkeypatch.setattr(experiment, "truth", lambda w, d, t: SimpleNamespace(prob=0.0))
    w = SimpleNamespace(s=SimpleNamespace(limits=None, landing=SimpleNamespace(
        forecast=SimpleNamespace(level=0.0))))
    stream = SimpleNamespace(t=np.array([6.0, 6.1]))
    assert experiment.decide(w, None, stream, "oracle") == (0, 0.0, None)
    w.s.landing.forecast.level = 0.5
    assert experiment.decide(w, None, stream, "oracle")[0] is None
