"""The design stage through the CLI's main(), in-process (tests/helpers.py), with a tiny budget: finalists, rig
configs that run, the comparison table, resuming from the journal, and one-line errors for bad input."""
from __future__ import annotations

import pandas as pd
import pytest

from tests.helpers import cli_error, metrics, run_in_process

TINY = ("experiment=design_search", "design.n_trials=4", "design.startup_trials=2", "design.grid_step_m=0.09",
        "design.final_grid_step_m=0.09", "design.finalists_max=2", "design.reference.stride=200",
        "design.reference.final_stride=50", "workspace.cases=[[0,0,0],[30,5,2]]", "design.held_out_orientations=2")
LEGACY = ("design.mass_model=fixed", "landing.payload=point_mass", "design.ranges.width_m=[0.03,0.16]",
          "design.ranges.height_m=[0.01,0.06]")   # issue 17's search: base mass, point drone, its ranges
BUILT = ("design.ranges.width_m=[0.15,0.2]", "design.ranges.height_m=[0.045,0.06]", "design.n_trials=3",
         "design.startup_trials=3")   # parts + rigid drone (experiment=design_search), a range every trial can build
PAPER = ["d0", "h1", "h2", "w1", "w2", "c1", "c2"]


@pytest.fixture(scope="module")
def first(tmp_path_factory):
    base = tmp_path_factory.mktemp("design")
    proc = run_in_process(*TINY, *LEGACY, f"design.storage={base / 'j.journal'}", cache_dir=base / "cache",
                          run_dir=base / "run", check=True)
    return base, proc


def test_metrics_and_artifacts(first):
    base, proc = first
    run = base / "run"
    m = metrics(run, "design")
    assert m["trials"] == 4 and m["trials_evaluated_this_run"] == 4 and m["trials_stored_before"] == 0
    assert m["study"].startswith("design-") and m["constraints_met"]
    assert 1 <= len(m["finalists"]) <= 2 and set(m["paper_designs"]) == set(PAPER)
    assert "[design] trials 4/4" in proc.stderr + proc.stdout
    table = pd.read_csv(run / "design" / "finalists_vs_table_3_2.csv")
    assert table["design"].tolist() == PAPER + PAPER + list(m["finalists"])   # same conditions, paper reading
    assert {"case1_pct", "case2_pct", "worst_case_pct", "reference_infeasible_pct"} <= set(table.columns)
    best = table[table["kind"] == "Table 3.2, same conditions"][["case1_pct", "case2_pct"]].max()
    assert m["targets"]["best_of_seven_per_case_pct"] == pytest.approx(best.tolist())
    for name, f in m["finalists"].items():
        assert "lead_over_seven_pp" in f["search"]          # the lead objective (conf/design/default.yaml)
        lead = min(f["feasible_pct"][k] - best.iloc[k] for k in range(2))
        assert m["targets"]["lead_pp"][name] == pytest.approx(lead, abs=1e-3)
        assert (run / "design" / f"rig_{name}.png").is_file()
        assert (run / "design" / "conf" / "rig" / f"{name}.yaml").is_file()
    assert (run / "design" / "pareto_front.png").is_file()
    trials = pd.read_csv(run / "design" / "trials.csv")
    assert trials["trial"].tolist() == [0, 1, 2, 3] and (trials["state"] == "COMPLETE").all()


def test_a_finalist_rig_config_composes_validates_and_runs(first):
    base, _ = first
    name = next(iter(metrics(base / "run", "design")["finalists"]))
    out = base / "ws"
    run_in_process(f"rig={name}", "stages=[workspace]", "workspace.grid_step_m=0.09", "workspace.fcl_sample=0",
                   "workspace.trends_grid_step_m=0", cache_dir=out / "cache", run_dir=out / "run", check=True,
                   flags=("--config-dir", str(base / "run" / "design" / "conf")))
    assert metrics(out / "run", "workspace")["design"] == name


def test_rerun_resumes_from_the_journal_with_the_same_finalists(first):
    base, _ = first
    again = base / "again"
    run_in_process(*TINY, *LEGACY, f"design.storage={base / 'j.journal'}", cache_dir=again / "cache", run_dir=again / "run",
                   check=True)
    m0, m1 = metrics(base / "run", "design"), metrics(again / "run", "design")
    assert m1["trials_evaluated_this_run"] == 0 and m1["trials_stored_before"] == 4
    assert m1["study"] == m0["study"] and m1["finalists"] == m0["finalists"]


def test_a_constraint_no_design_meets_ends_with_the_front_so_far(first):
    base, _ = first
    out = base / "strict"
    proc = run_in_process(*TINY, *LEGACY, f"design.storage={out / 'j.journal'}", "design.constraints.worst_case_pct_min=99",
                          cache_dir=out / "cache", run_dir=out / "run")
    assert proc.returncode == 0, proc.stderr[-2000:]
    m = metrics(out / "run", "design")
    assert not m["constraints_met"] and m["finalists"]
    assert "design.constraints: no design among the 4 trials" in proc.stderr + proc.stdout


@pytest.mark.parametrize("override, key", [
    ("design.ranges.width_m=[0.1,0.05]", "design.ranges.width_m"),
    ("design.ranges.height_m=[0.02,0.02]", "design.ranges.height_m"),
    ("design.n_trials=0", "design.n_trials"),
    ("design.ranges.width_m=[0.03,0.12]", "landing.drone.feet_m"),   # the rigid drone fits no deck in the range
    ("design.mass_model=lead", "design.mass_model"),
    ("design.patterns=[]", "design.patterns"),
    ("design.ranges.width_m=[0.05,0.4]", "design.ranges.width_m"),
])
def test_bad_input_is_one_line_naming_the_key(tmp_path, override, key):
    line = cli_error(*TINY, f"design.storage={tmp_path / 'j.journal'}", override, cache_dir=tmp_path / "cache")
    assert line.startswith(f"{key}:")


def test_unwritable_storage_is_one_line_naming_the_path(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    line = cli_error(*TINY, f"design.storage={blocker / 'j.journal'}", cache_dir=tmp_path / "cache")
    assert line.startswith("design.storage:") and str(blocker) in line


def test_parts_and_rigid_drone_finalists_are_buildable(tmp_path):
    """experiment=design_search's models (parts mass, rigid drone): every finalist's written config builds the
    platform whose mass and inertia Pinocchio's sum of the same parts reproduces, its deck holds the drone, and
    the held-out orientations are scored beside the 8 (here 2) cases."""
    import numpy as np
    import pinocchio as pin
    from omegaconf import OmegaConf

    from pipeline.engine.config import compose_group
    from pipeline.rig import rig_from_dict

    run_in_process(*TINY, *BUILT, f"design.storage={tmp_path / 'j.journal'}", cache_dir=tmp_path / "cache",
                   run_dir=tmp_path / "run", check=True)
    m = metrics(tmp_path / "run", "design")
    assert m["finalists"] and all(f["buildable"] and f["mass_model"] == "parts" for f in m["finalists"].values())
    assert m["cases_drone_on_deck"] is True   # experiment=design_search: workspace.drone_on_deck, cases' statics
    assert set(m["targets"]["held_out"]["lead_pp"]) == set(m["finalists"])
    assert len(m["targets"]["held_out"]["cases_rpy_deg"]) == 2
    # the seven under the finalists' conditions (their own parts) and in the paper's reading (fixed 0.858 kg)
    assert {r["mass_model"] for r in m["paper_designs"].values()} == {"parts"}
    assert {r["mass_kg"] for r in m["paper_designs_paper_reading"].values()} == {0.858}
    assert {"seven_not_charged_drone_volume", "paper_reading"} <= set(m["targets"])
    land = compose_group("landing", "drone_1kg")
    feet = np.ptp(np.array(land["drone"]["feet_m"]), axis=0).max() + 2 * land["drone"]["deck_margin_m"]
    for name in m["finalists"]:
        cfg = OmegaConf.to_container(OmegaConf.load(tmp_path / "run" / "design" / "conf" / "rig" / f"{name}.yaml"))
        p = cfg["platform"]
        rig = rig_from_dict(cfg)
        if cfg["family"] != "cube":
            continue   # explicit: mass and inertia are written out (the parts' values); checked via the cube ones
        w, h, t = p["width"], p["height"], p["deck"]["thickness_m"]
        assert w >= feet
        total = pin.Inertia.FromBox(p["deck"]["density_kg_m3"] * w * w * t, w, w, t).se3Action(
            pin.SE3(np.eye(3), np.array([0, 0, h / 2 - t / 2])))
        for b in rig.attachments:
            total += pin.Inertia.FromBox(p["hardware"]["mass_kg"], *p["hardware"]["size_m"]).se3Action(
                pin.SE3(np.eye(3), b))
        for part in p["parts"]:
            total += pin.Inertia.FromBox(part["mass_kg"], *part["size_m"]).se3Action(
                pin.SE3(np.eye(3), np.array(part["position_m"]) + [0, 0, h / 2 - t]))
        assert abs(rig.mass / total.mass - 1) < 0.01
        np.testing.assert_allclose(rig.inertia, total.inertia, rtol=0.01, atol=1e-9)
