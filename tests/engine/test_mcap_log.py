import math

import numpy as np
import pytest

from pipeline.mcap_log import McapLog, quat_xyzw, stamp
from tests.helpers import read_mcap


def rot(axis, angle):
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i] = R[j, j] = c
    R[i, j], R[j, i] = -s, s
    return R


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("angle", [0.3, 2.0, 3.1, -2.9])
def test_quaternion_rotates_like_matrix(axis, angle):
    q = quat_xyzw(rot(axis, angle))
    assert q["w"] >= 0
    assert q["w"] == pytest.approx(math.cos(angle / 2) * np.sign(math.cos(angle / 2)), abs=1e-12)
    assert abs([q["x"], q["y"], q["z"]][axis]) == pytest.approx(abs(math.sin(angle / 2)), abs=1e-12)


def test_stamp_splits_seconds():
    assert stamp(1.25) == {"sec": 1, "nsec": 250_000_000}


def test_roundtrip_with_metadata(tmp_path):
    path = tmp_path / "x.mcap"
    with McapLog(path, metadata={"config": {"yaml": "a: 1"}}) as log:
        log.write("/pose", "foxglove.PoseInFrame", {"timestamp": stamp(0.5), "frame_id": "world"}, 0.5)
        log.write("/v", "cdpr.Value", {"v": 1.0}, 0.6)
        with pytest.raises(ValueError):
            log.write("/v", "cdpr.Value", {"v": float("nan")}, 0.7)
    msgs = read_mcap(path)
    assert [(t, s) for t, s, _ in msgs] == [("/pose", "foxglove.PoseInFrame"), ("/v", "cdpr.Value")]
    from mcap.reader import make_reader

    with path.open("rb") as f:
        meta = list(make_reader(f).iter_metadata())
    assert meta[0].name == "config" and meta[0].metadata == {"yaml": "a: 1"}
