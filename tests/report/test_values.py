"""Readable numbers, flattened metrics and dotted-path lookup."""
import math

from hypothesis import given
from hypothesis import strategies as st

from pipeline.report.values import flatten, fmt, lookup

METRICS = {"design": "d0", "n": 3, "ok": True, "weights_g": [0, 20, 50],
           "long": list(range(20)), "matrix": [[1, 2], [3, 4]],
           "sensors": [{"a": -146.69, "robust": {"a": -131.08}}, {"a": -84.0}], "empty": {}}


def test_fmt_is_readable():
    assert fmt(1443782.0) == "1443782"
    assert fmt(295540.3) == "295540"
    assert fmt(-146.6912) == "-146.69"
    assert fmt(0.0034) == "0.0034"
    assert fmt(2.235e-13) == "2.2350e-13"
    assert fmt(True) == "true" and fmt(None) == "none" and fmt(7) == "7"


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e12, max_value=1e12))
def test_fmt_keeps_five_significant_digits(x):
    assert math.isclose(float(fmt(x)), x, rel_tol=1e-4, abs_tol=1e-12)


def test_flatten_indexes_lists_of_dicts_and_summarises_long_lists():
    flat = dict(flatten(METRICS))
    assert flat["sensors.0.robust.a"] == "-131.08" and flat["sensors.1.a"] == "-84"
    assert flat["weights_g"] == "[0, 20, 50]"
    assert flat["long"] == "20 values, 0 … 19"
    assert flat["matrix"] == "array 2×2"
    assert flat["ok"] == "true" and flat["empty"] == "{}"


def test_lookup_follows_dicts_and_list_indices():
    assert lookup(METRICS, "sensors.0.robust.a") == -131.08
    assert lookup(METRICS, "sensors.1.a") == -84.0
    assert lookup(METRICS, "sensors.2.a") is None
    assert lookup(METRICS, "sensors.x") is None
    assert lookup(METRICS, "design.more") is None
    assert lookup(METRICS, "weights_g.2") == 50
