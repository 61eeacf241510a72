"""The design trends the seed states for Table 3.2 (§3.4-3.5), checked on a table of feasible-workspace %.

Designs (§3.2.2): D0 and +-50 % of one parameter each -- H1/H2 height, W1/W2 width, C1/C2 attachment c.
Statements checked, each per rotation case of Table 3.1 as a strict order X1 -> D0 -> X2:
* width: "smaller platforms consistently offer a larger feasible workspace in all cases" (W1 > D0 > W2);
* attach: "a larger cable attachment point generally yields a larger workspace", in particular with
  rotation (C2 > D0 > C1 in the cases with any rotation);
* height: "increasing platform height ... a larger workspace without rolls" (H2 > D0 > H1, cases without
  roll) "... a smaller workspace during platform rolls" (H2 < D0 < H1, cases with roll).
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pipeline.rig import cube
from pipeline.rig.geometry import Rig

VARIANTS = {"h1": ("height", 0.5), "h2": ("height", 1.5), "w1": ("width", 0.5), "w2": ("width", 1.5),
            "c1": ("attach_offset", 0.5), "c2": ("attach_offset", 1.5)}
"""The seed's design variants: parameter of the cube family (pipeline.rig.cube.PARAMS) and its factor on D0."""


def variant(rig: Rig, name: str) -> Rig:
    """The seed's design ``name`` (h1 ... c2) derived from ``rig`` (its D0, a cube-family rig): one parameter
    scaled."""
    param, factor = VARIANTS[name]
    return cube.variant(rig, **{param: factor})


def _order(values: list[float]) -> bool:
    return all(a > b for a, b in zip(values, values[1:], strict=False))


def check_trends(table: Mapping[str, list[float]], cases_rpy_deg: list[list[float]],
                 paper: Mapping[str, list[float]] | None = None) -> list[dict]:
    """Evaluate each stated trend on ``table`` (design -> % per case, designs d0 and those of VARIANTS).

    Returns one record per (trend, case) it applies to: the designs in the stated order (largest first),
    their values, whether the strict order holds, and the same for ``paper`` (the seed's Table 3.2, from
    data/paper/workspace.csv) when given — the caller passes it only when the cases are those of Table 3.1.
    """
    out = []
    for k, (roll, pitch, yaw) in enumerate(cases_rpy_deg):
        rules = [("width: smaller -> larger, every case", ("w1", "d0", "w2"))]
        if roll or pitch or yaw:
            rules.append(("attach: larger c -> larger, with rotation", ("c2", "d0", "c1")))
        if roll:
            rules.append(("height: taller -> smaller, with roll", ("h1", "d0", "h2")))
        else:
            rules.append(("height: taller -> larger, without roll", ("h2", "d0", "h1")))
        for name, order in rules:
            values = [float(table[d][k]) for d in order]
            record: dict[str, Any]
            record = {"trend": name, "case": k + 1, "order": list(order), "values": values, "holds": _order(values)}
            if paper:
                record["paper_values"] = [paper[d][k] for d in order]
                record["paper_holds"] = _order(record["paper_values"])
            out.append(record)
    return out
