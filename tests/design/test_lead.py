"""The lead objective (search.LEAD, issue 30's target): min over the cases of (a candidate's feasible % minus the
seven Table 3.2 designs' best there), the seven scored once per run under the search's conditions; the finalists
with it are the front's largest leads."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pipeline.design import compare, search, space, study
from pipeline.design.config import DesignConfig
from pipeline.errors import ConfigError
from tests.design.test_search import _frozen
from tests.design.tiny import d0, setup, table_4_1


def test_min_lead_by_hand():
    # leads per case 5, 20, -1: the least is case 3's -1
    assert search.min_lead([50.0, 40.0, 30.0], [45.0, 20.0, 31.0]) == -1.0
    assert search.min_lead([12.5], [4.25]) == 8.25
    with pytest.raises(ValueError, match="2 case shares against 1"):
        search.min_lead([1.0, 2.0], [1.0])


def _counted() -> search.Setup:
    """D0 (fixed mass, no drone) on 4 positions: the home pose three times (feasible at zero rotation: D0's home is
    in its Table 3.2 workspace) and one 0.1 m below the floor (a platform corner below z = 0: infeasible), one
    case (no rotation) -- a feasible share of 3/4 = 75 % by counting."""
    rig = d0()
    p = np.array([rig.home, rig.home, rig.home, [0.0, 0.0, -0.1]])
    return search.Setup(space.Base.of(rig), p, [[0.0, 0.0, 0.0]], 0.02, table_4_1(1.5), 4.0, 28.0, 2000)


def test_lead_objective_on_a_counted_hand_case():
    s, cand = _counted(), space.of_cube(d0())
    assert search.evaluate(cand, s)["feasible_pct"] == [75.0]
    assert search.LEAD not in search.evaluate(cand, s)                      # no seven scored: no lead
    assert search.evaluate(cand, replace(s, seven_best=(70.0,)))[search.LEAD] == 5.0     # 75 - 70
    assert search.evaluate(cand, replace(s, seven_best=(100.0,)))[search.LEAD] == -25.0  # 75 - 100
    w1 = study.paper_designs(d0())["w1"]                     # 5 cm platform, feasible at home too
    best = search.seven_best(s, {"d0": cand, "w1": w1})
    assert best == (75.0,)                                    # both 3 of 4
    assert search.evaluate(cand, replace(s, seven_best=best))[search.LEAD] == 0.0   # a member of the seven: 0


def test_seven_best_is_the_per_case_max_of_the_seven_and_no_rig_counts_zero():
    s = setup()                                               # D0 base, 9 cm grid, cases [0,0,0] and [30,5,2]
    seven = study.paper_designs(d0())
    a, b = seven["h2"], seven["w2"]
    sa, sb = (search.evaluate(d, s)["feasible_pct"] for d in (a, b))
    best = search.seven_best(s, {"h2": a, "w2": b})
    assert best == tuple(max(x, y) for x, y in zip(sa, sb, strict=True))
    flat = space.from_choices(0.1, 0.025, 0.0, ("mid",) * 8)  # every attachment at a vertical edge's midpoint
    assert "error" in search.evaluate(flat, s)                # ... rank-deficient: no rig
    assert search.seven_best(s, {"flat": flat}) == (0.0, 0.0)
    lead = search.evaluate(a, replace(s, seven_best=best))[search.LEAD]
    assert lead == pytest.approx(min(min(0.0, x - y) for x, y in zip(sa, sb, strict=True)), abs=1e-9)
    assert search.INVALID[search.LEAD] == -100.0


def test_a_paper_design_that_is_no_rig_counts_zero_in_the_final_comparisons():
    """study.finals compares the seven as evaluated, errors included: one that is no rig adds nothing to the best of
    seven (0 % in every case), in the same comparison and in the one ignoring the drone's volume, instead of a
    KeyError on its missing shares."""
    s = setup()
    h2 = study.paper_designs(d0())["h2"]
    flat = space.from_choices(0.1, 0.025, 0.0, ("mid",) * 8)  # rank-deficient: no rig
    scored = {"h2": search.evaluate(h2, s), "flat": search.evaluate(flat, s)}
    assert "error" in scored["flat"] and scored["flat"]["feasible_pct"] == [0.0, 0.0]
    for seven in (scored, {n: study._ignoring_drone(r) for n, r in scored.items()}):
        verdict = compare.targets(seven, {"opt": seven["h2"]}, 5.0)
        assert verdict["best_of_seven_per_case_pct"] == [round(v, 3) for v in seven["h2"]["feasible_pct"]]
        assert verdict["lead_pp"] == {"opt": 0.0}
        assert compare.held_out(seven, {"opt": seven["h2"]}, verdict["lead_pp"], 5.0)["lead_pp"] == {"opt": 0.0}

def test_seven_best_scores_the_seven_as_the_final_comparison_does(monkeypatch):
    """Not refused for the builder's reasons (their decks are smaller than the drone's feet) and with their parts'
    mass even where the electronics overhang: study.finals' "final_seven" setup (builder off, outline off)."""
    seen = []

    def record(design, s, name="candidate"):
        seen.append((name, s.builder, s.outline, s.seven_best))
        return {"feasible_pct": [1.0, 2.0]}

    monkeypatch.setattr(search, "evaluate", record)
    seven = study.paper_designs(d0())
    assert search.seven_best(replace(setup(), seven_best=(9.0, 9.0)), seven) == (1.0, 2.0)
    assert seen == [(n, False, False, None) for n in seven]


def test_with_lead_only_when_it_is_an_objective(monkeypatch):
    monkeypatch.setattr(search, "seven_best", lambda s, d: (1.0, 2.0))
    s = setup()
    assert study.with_lead(s, {}, ["worst_case_pct", "reference_infeasible_pct"]) is s
    assert study.with_lead(s, {}, ["worst_case_pct", "reference_infeasible_pct", search.LEAD]).seven_best == (1.0, 2.0)


def test_finalists_are_the_largest_leads():
    names = ["worst_case_pct", "reference_infeasible_pct", search.LEAD]
    leads = [3.0, 7.5, -1.0, 7.5, 6.0, 2.0]
    front = [_frozen(i, [40.0 - i, 0.0, lead]) for i, lead in enumerate(leads)]
    assert [t.number for t in search.finalists(front, 3, names)] == [1, 3, 4]   # 7.5 (lower number first), 6.0
    assert [t.number for t in search.finalists(front, 9, names)] == [1, 3, 4, 0, 5, 2]
    assert [t.number for t in search.finalists(front, 2, names[:2])] == [5, 0]  # without it: spread along obj. 0


def test_the_lead_objective_is_a_known_name():
    base = {"seed": 0, "n_trials": 1, "startup_trials": 0, "workers": 1, "storage": "j", "grid_step_m": 0.03,
            "final_grid_step_m": 0.01, "finalists_max": 1, "pulley_travel_m": 0.0, "patterns": ["cross"],
            "held_out_orientations": 1, "deck_thickness_m": 0.006, "mass_model": "parts",
            "ranges": {"width_m": [0.14, 0.24], "height_m": [0.044, 0.08], "attach_offset_frac": [0.0, 1.0]},
            "reference": {"rotation_scale": 1.5, "tension_min": 4.0, "tension_max": 28.0, "stride": 50,
                          "final_stride": 1},
            "constraints": {"worst_case_pct_min": 0.0, "reference_infeasible_pct_max": 100.0}}
    DesignConfig(**{**base, "objectives": ["worst_case_pct", "reference_infeasible_pct", search.LEAD]})
    with pytest.raises(ConfigError, match="design.objectives"):
        DesignConfig(**{**base, "objectives": [search.LEAD, "worst_case_pct", "reference_infeasible_pct"]})
