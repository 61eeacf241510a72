"""The bound stage through the CLI's main(), in-process (tests/helpers.py): a short reference made unreachable by a
raised tension floor (4 N: 1.50–1.65 s, the landing). The runs with that floor share one cache (the fixture's), so
the trajectory and control stages upstream are computed once."""
import math

import pandas as pd
import pytest

from tests.helpers import cli_error, metrics, run_in_process, run_once

SHORT = ("stages=[bound]", "trajectory.duration_s=2", "trajectory.ramp_s=0.5", "trajectory.rest_s=0.5",
         "landing.time_s=1.5", "bound.pad_s=0.05", "bound.jit=false")   # a short window: the VM beats compiling


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return run_once(tmp_path_factory, "bound", *SHORT, "rig.tension.min=4", "bound.minimax_iterations=1")


def _cache(run):
    """The fixture run's cache (run_once: <base>/run/bound → <base>/cache)."""
    return run.parents[1] / "cache"


@pytest.mark.slow
def test_bound_is_below_the_controller_and_consistent(run):
    m = metrics(run.parent, "bound")
    assert m["converged"] and m["intervals"] > 10 and m["infeasible_s"]
    assert 0.0 < m["sum_sq"] <= m["controller_window_sum_sq"]          # the controller's own run is feasible
    assert m["controller_window_sum_sq"] <= m["controller_sum_sq"] + 1e-12
    assert m["factor"] == pytest.approx(math.sqrt(6.0 / m["sum_sq"]))
    assert m["sum_sq"] == pytest.approx(sum(v**2 for v in m["bound_normalised_rmse"].values()))
    assert m["tenfold_possible"] == (m["sum_sq"] <= 0.06)
    assert m["bound_beaten"] is False and m["optimum"].startswith("local") and "2 starts" in m["optimum"]
    assert set(m["starts"]) == {"control_run", "reference"} and all(s["converged"] for s in m["starts"].values())
    assert m["sum_sq"] == min(s["sum_sq"] for s in m["starts"].values()) == m["starts"][m["best_start"]]["sum_sq"]
    assert abs(m["replay_rel_diff"]) < 0.01                               # the 1 ms plant achieves S* to 1 %
    assert m["replay_sum_sq"] == pytest.approx(sum(v**2 for v in m["replay_normalised_rmse"].values()))
    assert m["samples"] == m["intervals"] * 10 + 1                        # every 1 ms sample of the window
    assert m["yardstick_rmse"]["yaw_deg"] == 0.3387 and "Table 4.2, periodic" in m["yardstick_source"]
    mm = m["minimax"]
    assert mm["converged"] and math.sqrt(m["sum_sq"] / 6) - 1e-9 <= mm["lower"] <= mm["upper"] + 1e-9
    assert mm["upper"] <= max(m["bound_normalised_rmse"].values()) + 1e-9


def test_artifacts(run):
    table = pd.read_parquet(run / "bound.parquet")
    assert {"t", "e_yaw", "tau_1", "tau_8"} <= set(table.columns)
    assert len(table) == metrics(run.parent, "bound")["samples"]
    assert table[[f"tau_{i}" for i in range(1, 9)]].min().min() >= 4.0 - 1e-6
    assert (run / "bound.png").stat().st_size > 0


def test_reachable_reference_skips_the_optimisation(tmp_path_factory):
    m = metrics(run_once(tmp_path_factory, "bound_feasible", *SHORT, "landing.mass_kg=0").parent, "bound")
    assert m["skipped"] == "reference feasible" and m["sum_sq"] == 0.0 and m["window_s"] is None


def test_negative_padding_is_one_error_line(tmp_path):
    line = cli_error(*SHORT, "bound.pad_s=-1", cache_dir=tmp_path / "cache")
    assert line.startswith("bound.pad_s") and ">= 0" in line


def test_unreadable_yardstick_is_one_error_line(run, tmp_path):
    bad = tmp_path / "paper.csv"
    bad.write_text("item,source,paper,unit,metric,tolerance,note,match\n")
    # the plant's yardstick set alike (a bound on another yardstick than the control cases' is refused before, by
    # plant_config.check_bound): the file is refused as unreadable, under whichever of the two keys reads it first
    line = cli_error(*SHORT, "rig.tension.min=4", f"bound.yardstick_file={bad}", f"plant.yardstick_file={bad}",
                     cache_dir=_cache(run))
    assert line.split(":")[0] in ("bound.yardstick_file", "plant.yardstick_file") and "rmse" in line
    assert f"{bad}: no single Table 4.2" in line


def test_unconverged_or_oversized_is_said_not_hidden(run, tmp_path):
    cache = _cache(run)
    proc = run_in_process(*SHORT, "rig.tension.min=4", "bound.max_iter=1", cache_dir=cache, run_dir=tmp_path / "a",
                          check=True)
    m = metrics(tmp_path / "a", "bound")
    assert m["converged"] is False and m["tenfold_possible"] is None and "did not converge" in proc.stdout + proc.stderr
    run_in_process(*SHORT, "rig.tension.min=4", "bound.max_intervals=5", cache_dir=cache, run_dir=tmp_path / "b",
                   check=True)
    m = metrics(tmp_path / "b", "bound")
    assert "max_intervals" in m["skipped"] and m["sum_sq"] is None


def test_substeps_not_dividing_the_period_is_one_error_line(run):
    line = cli_error(*SHORT, "rig.tension.min=4", "bound.substeps=3", cache_dir=_cache(run))
    assert line.startswith("bound.substeps") and "multiple of the plant step" in line


def test_every_compared_controller_beside_the_bound(run):
    """issue 31 §5: the bound's rows hold es_clf_qp and the MPC (the control stage's ideal cases); S recomputed here
    from the control stage's ideal_errors table with Table 4.2's RMSEs read from data/paper/control.csv, S/S* from
    the bound's S*."""
    import numpy as np

    from pipeline.control.yardstick import yardstick_si
    from tests.helpers import ROOT

    m = metrics(run.parent, "bound")
    rows = {r["controller"]: r for r in m["controllers"]}
    assert set(rows) == {"es_clf_qp", "mpc"}
    errors = pd.read_parquet(run.parent / "control" / "ideal_errors.parquet")
    s = yardstick_si(ROOT / "data/paper/control.csv", "periodic")
    for name, r in rows.items():
        e = errors[errors["controller"] == name][[f"e_{c}" for c in ("x", "y", "z", "roll", "pitch", "yaw")]]
        assert r["S"] == pytest.approx(float(np.sum(np.mean(e.to_numpy() ** 2, axis=0) / s ** 2)), rel=1e-9)
        assert r["S_over_S_star"] == pytest.approx(r["S"] / m["sum_sq"], rel=1e-12)


@pytest.mark.slow
def test_rigid_drone_bound_is_computed_and_replays(tmp_path):
    """landing.payload=rigid: the NLP carries the loaded rig after the landing (as the plant does), so its optimum
    replays on the plant within 1 % (it was refused before: one inertia)."""
    run_in_process(*SHORT, "rig.tension.min=4", "landing.payload=rigid", cache_dir=tmp_path / "cache",
                   run_dir=tmp_path / "run")
    m = metrics(tmp_path / "run", "bound")
    assert m["converged"] and m["sum_sq"] > 0 and abs(m["replay_rel_diff"]) < 0.01
    assert metrics(tmp_path / "run", "control")["landing_payload"] == "rigid"
