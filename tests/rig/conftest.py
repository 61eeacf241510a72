"""Shared rig fixtures: the seven designs of Table 3.2."""
from __future__ import annotations

import pytest

from pipeline.rig import make_rig

DESIGNS = {
    "d0": {}, "h1": {"height": 0.0125}, "h2": {"height": 0.0375}, "w1": {"width": 0.05},
    "w2": {"width": 0.15}, "c1": {"attach_offset": 0.0125}, "c2": {"attach_offset": 0.0375},
}
D0 = dict(frame_size=0.45, width=0.10, height=0.025, attach_offset=0.025, mass=0.858, cable_diameter=0.001,
          tension_min=2.0, tension_max=30.0)


def design(name: str):
    return make_rig(**{**D0, **DESIGNS[name]})


@pytest.fixture
def d0():
    return design("d0")


@pytest.fixture(params=sorted(DESIGNS))
def any_rig(request):
    return design(request.param)
