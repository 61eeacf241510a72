"""Stage `hydro` and trajectory=perry_ss6_bem end to end (issue 28): a coarse mesh in the fast tests, the default
mesh in the slow one."""
from __future__ import annotations

import pandas as pd
import pytest

from pipeline.engine.config import compose_group
from pipeline.engine.runner import plan, registry, resolve
from tests.helpers import cli_error, metrics, run_in_process

COARSE = ("ship.mesh.panels_length=16", "ship.mesh.panels_girth=5", "ship.mesh.panels_lid=2",
          "ship.hull.roll_damping_ratio=0.2", "ship.bem.omega_rad_s=[0.3,1.5,13]", "ship.bem.heading_deg=[0,180,5]",
          "ship.validation.hemisphere_resolution=[8,16]", "ship.validation.ka_max=0.5", "ship.deck.rms_record_s=1800")
SHORT = ("trajectory.duration_s=20", "trajectory.ramp_s=2", "trajectory.dt_s=0.01")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    base = tmp_path_factory.mktemp("hydro")
    run_in_process("stages=[trajectory]", "trajectory=perry_ss6_bem", *COARSE, *SHORT, cache_dir=base / "cache",
                   run_dir=base / "run", check=True)
    return base / "run"


def test_hydro_writes_the_rao_table_and_the_model(run):
    rao = pd.read_parquet(run / "hydro" / "rao.parquet")
    assert list(rao.columns) == ["omega_rad_s", "heading_deg", "dof", "amplitude", "phase_rad"]
    assert sorted(rao["heading_deg"].unique()) == [45.0 * k for k in range(5)]
    assert rao["omega_rad_s"].min() == pytest.approx(0.3) and rao["omega_rad_s"].max() == pytest.approx(1.5)
    assert len(rao) == 13 * 5 * 6
    for name in ("radiation", "excitation", "matrices"):
        assert (run / "hydro" / f"{name}.parquet").is_file()
    for fig in ("rao", "natural_periods", "hemisphere"):
        assert (run / "hydro" / f"{fig}.png").is_file()


def test_hydro_metrics_are_physical(run):
    m = metrics(run, "hydro")
    hs = m["hydrostatics"]
    assert abs(hs["displacement_t"] / 4166.0 - 1.0) < 0.02            # 4100 long tons
    assert 4.0 < hs["natural_period_s"]["heave"] < 7.0                 # √(2 (m+A33)/(ρgA_WP)) ≈ 5 s for this hull
    assert hs["natural_period_s"]["roll"] > hs["natural_period_s"]["heave"]
    assert set(m["long_wave"]) == {"heave_rel_err", "pitch_rel_err", "roll_rel_err"}
    assert set(m["validation"]["hemisphere"]) >= {"added_mass_rel_err_max", "damping_rel_err_max"}


def test_the_deck_trajectory_and_its_statistics(run):
    m = metrics(run, "trajectory")
    assert m["kind"] == "ship_bem"
    assert 0.0 <= m["deck"]["operability_pct"] <= 100.0
    assert m["deck"]["significant_amplitude"]["roll_deg"] > 0
    assert m["deck"]["vertical_velocity_significant_m_s"] > 0
    # long-crested default sea, 30 min record of 256 components: the spectral σ within 3 % (test_deck: 2 h)
    assert m["spectral_vs_time_rms_rel_err_max"] < 0.05
    assert (run / "trajectory" / "operability.png").is_file()


def test_only_ship_bem_pulls_in_the_hydro_stage():
    """trajectory=perry_ss6 (and every preset but ship_bem) plans no hydro stage: the default run is unchanged."""
    from omegaconf import OmegaConf

    known = registry()
    for preset, expect in (("perry_ss6", False), ("perry_ss6_paper", False), ("perry_ss6_bem", True)):
        cfg = OmegaConf.create({"trajectory": compose_group("trajectory", preset)})
        names = [s.name for s in plan(["trajectory"], resolve(known, cfg))]
        assert ("hydro" in names) is expect, preset
    assert "hydro" not in [s.name for s in plan([], known)]


@pytest.mark.parametrize("override, expected", [
    ("trajectory.ship.sea.heading_deg=360", "trajectory.ship.sea.heading_deg: must be in [0.0, 360.0)"),
    ("ship.deck.point_m=[-70,0,4]", "ship.deck.point_m: [-70.0, 0.0, 4.0] lies outside the hull's bounding box"),
    ("ship.hull.displacement_t=20000", "ship.hull.displacement_t: 20000.0 t cannot float"),
    ("ship.bem.omega_rad_s=[0.3,1.5,6]", "ship.bem.omega_rad_s: spacing"),
    ("ship.bem.heading_deg=[0,200,5]", "ship.bem.heading_deg: must be [min, max, count]"),
    ("ship.bem.omega_rad_s=[0.0,1.5,13]", "ship.bem.omega_rad_s: must be [min, max, count] with 0.0 < min"),
    ("ship.bem.long_wave_heading_deg=180", "ship.bem.long_wave_heading_deg: must not be a multiple of 90"),
    ("ship.deck.rms_dt_s=10000", "ship.deck.rms_dt_s: 10000.0 s leaves 0.18 samples"),   # 1800 s record
    # found at the hydro stage's start (it needs the table), before the BEM
    ("ship.validation.ka_max=0.01", "ship.validation.ka_max: 0.01 is below the first tabulated ka 0.05"),
])
def test_bad_input_is_one_line(tmp_path, override, expected):
    line = cli_error("stages=[trajectory]", "trajectory=perry_ss6_bem", *COARSE, override, cache_dir=tmp_path / "c")
    assert line.startswith(expected), line


@pytest.mark.slow
def test_rao_peaks_change_at_most_3_percent_with_a_2x_finer_mesh():
    """Heave, roll and pitch RAO peaks (zero speed, headings 0–180° by 45°) of the default FFG-7 mesh against a mesh
    with twice the panels along the length, the girth and the lid (4× the panels): ≤ 3 % (issue 28). A 10-point
    ω grid for both (the model interpolates A, B, F between them and solves the equation of motion on 721 ω, so the
    peaks are resolved; the grid's interpolation error is common to both meshes). Measured: 1.5 % (roll)."""
    from pipeline.ship import hydro

    ship = compose_group("ship", "ffg7", "bem.omega_rad_s=[0.2,2.0,10]", "bem.heading_deg=[0,180,5]")
    out = hydro.mesh_convergence(ship, hydro.analyse(ship).model)
    assert out["rao_peak_rel_change_max"] <= 0.03, out


@pytest.mark.slow
def test_default_mesh_meets_the_issue_targets(tmp_path):
    """The default FFG-7 mesh: displacement within 2 %, Hulme within 5 %, long-wave limits within 2 %, the
    spectral vs time RMS of the trajectory's 2 h record within 3 %."""
    run_in_process("stages=[trajectory]", "trajectory=perry_ss6_bem", cache_dir=tmp_path / "cache",
                   run_dir=tmp_path / "run", check=True)
    h, t = metrics(tmp_path / "run", "hydro"), metrics(tmp_path / "run", "trajectory")
    assert abs(h["hydrostatics"]["displacement_t"] / 4166.0 - 1.0) < 0.02
    assert h["validation"]["hemisphere"]["added_mass_rel_err_max"] < 0.05
    assert h["validation"]["hemisphere"]["damping_rel_err_max"] < 0.05
    assert max(h["long_wave"].values()) < 0.02
    assert t["spectral_vs_time_rms_rel_err_max"] < 0.03
