"""The ``ship`` group's typed config: a hull from principal dimensions for the BEM seakeeping model (stage `hydro`,
pipeline/ship/). Values, their sources and meaning in conf/ship/*.yaml. The checks here need no mesh; the
hull-dependent ones (a form that cannot be drawn or floated, a mesh that is not closed, a frequency grid that misses
the roll resonance) run in pipeline/ship/ and name their keys the same way. A light module (no capytaine)."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

from omegaconf import MISSING

from pipeline import errors
from pipeline.engine.keys import walk
from pipeline.errors import require
from pipeline.motion.config import TrajectoryConfig

GROUP = "ship"
RMS_SAMPLES_MIN = 1000
"""deck.rms_record_s / deck.rms_dt_s at least: the spectral-vs-time check's record (1/√(2n) ≈ 2 % at 1000)."""
NESTED = {"closed_form": "trajectory"}
"""closed_form holds a ``trajectory`` group config: its errors name ``ship.closed_form.<key>``."""


@dataclass
class Gyration:
    roll_beam: float = MISSING      # k_xx / B
    pitch_length: float = MISSING   # k_yy / L
    yaw_length: float = MISSING     # k_zz / L


@dataclass
class Hull:
    length_m: float = MISSING        # waterline length L
    beam_m: float = MISSING          # waterline beam B
    draft_m: float = MISSING         # design draft T
    depth_m: float = MISSING         # keel to deck D
    displacement_t: float = MISSING  # design displacement (t)
    cb: float = MISSING              # block coefficient
    cm: float = MISSING              # midship coefficient
    kg_m: float = MISSING            # CoG height above the keel
    gyration: Gyration = field(default_factory=Gyration)
    roll_damping_ratio: float = MISSING  # viscous roll damping ζ_v (share of critical)


@dataclass
class StationKeeping:
    period_s: float = MISSING        # natural period of the soft springs on surge, sway, yaw
    damping_ratio: float = MISSING


@dataclass
class Mesh:
    panels_length: int = MISSING     # along half the length
    panels_girth: int = MISSING      # waterline to keel, per side
    panels_lid: int = MISSING        # across the half beam of the lid
    displacement_tol: float = MISSING  # allowed |ρ∇/Δ − 1|


@dataclass
class Bem:
    omega_rad_s: list[float] = MISSING   # [min, max, count]
    heading_deg: list[float] = MISSING   # [min, max, count], spanning [0, 180]
    long_wave_omega_rad_s: float = MISSING
    long_wave_heading_deg: float = MISSING
    n_jobs: int = MISSING
    mesh_convergence: bool = MISSING


@dataclass
class Validation:
    hemisphere_resolution: list[int] = MISSING
    ka_max: float = MISSING


@dataclass
class Deck:
    name: str = MISSING
    point_m: list[float] = MISSING   # [x, y, z] in the hull frame (origin on the waterline at mid-length)
    rms_record_s: float = MISSING    # record length of the spectral-vs-time RMS check
    rms_dt_s: float = MISSING        # its sample interval


@dataclass
class Limits:
    roll_deg: float | None = MISSING               # significant single amplitude; null = no criterion
    pitch_deg: float | None = MISSING
    vertical_velocity_m_s: float | None = MISSING


@dataclass
class Operability:
    limits: Limits = field(default_factory=Limits)
    heading_deg: list[float] = MISSING   # [min, max, count] of the polar grid (deg, 0–360)
    speed_kn: list[float] = MISSING      # speeds of the polar grid (kn)


@dataclass
class ShipConfig:
    """A hull, its BEM grids, the deck point and the operability criteria; ``closed_form``: the box-hull preset it is
    compared with."""

    name: str = MISSING
    rho_kg_m3: float = MISSING
    g_m_s2: float = MISSING
    hull: Hull = field(default_factory=Hull)
    station_keeping: StationKeeping = field(default_factory=StationKeeping)
    mesh: Mesh = field(default_factory=Mesh)
    bem: Bem = field(default_factory=Bem)
    speed_mps: float = MISSING
    closed_form: TrajectoryConfig = MISSING  # a trajectory preset (/trajectory@closed_form): the closed-form model
    validation: Validation = field(default_factory=Validation)
    deck: Deck = field(default_factory=Deck)
    operability: Operability = field(default_factory=Operability)

    def __post_init__(self) -> None:
        _check(self.as_dict())

    def as_dict(self) -> dict:
        """The config as the plain dict the BEM functions read (pipeline/ship/)."""
        return asdict(self)


Schema = ShipConfig


def _grid(cfg: dict, key: str, lo: float, hi: float, why: str = "") -> None:
    """[min, max, count] with lo <= min < max <= hi; ``why`` (non-empty): lo < min, for that reason."""
    spec = walk(cfg, key)
    low = "<" if why else "<="
    require(isinstance(spec, list) and len(spec) == 3
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in spec)
            and float(spec[2]).is_integer() and spec[2] >= 2 and (lo < spec[0] if why else lo <= spec[0])
            and spec[0] < spec[1] <= hi,
            f"{GROUP}.{key}", f"must be [min, max, count] with {lo} {low} min < max <= {hi} and an integer count >= 2"
            f"{why}, got {spec!r}")


def _check(c: dict) -> None:
    """Positive dimensions and coefficients in (0, 1), grids of the right form, headings in [0, 360) (the long-wave
    check's off the axes), a BEM grid from ω > 0, an RMS record of enough samples, the deck
    point inside the hull's bounding box (``closed_form`` checked itself, as a trajectory config)."""
    require(c["closed_form"]["kind"] == "ship", f"{GROUP}.closed_form.kind",
            f"must be 'ship' (the closed-form model compared with), got {c['closed_form']['kind']!r}")
    errors.positive(c, GROUP, "rho_kg_m3", "g_m_s2", "hull.length_m", "hull.beam_m", "hull.draft_m", "hull.depth_m",
                    "hull.displacement_t", "hull.kg_m", "hull.gyration.roll_beam", "hull.gyration.pitch_length",
                    "hull.gyration.yaw_length", "station_keeping.period_s", "station_keeping.damping_ratio",
                    "mesh.displacement_tol", "deck.rms_record_s", "deck.rms_dt_s", "bem.long_wave_omega_rad_s",
                    "validation.ka_max")
    errors.non_negative(c, GROUP, "speed_mps", "hull.roll_damping_ratio")
    d = c["deck"]
    require(d["rms_record_s"] / d["rms_dt_s"] >= RMS_SAMPLES_MIN, f"{GROUP}.deck.rms_dt_s",
            f"{d['rms_dt_s']!r} s leaves {d['rms_record_s'] / d['rms_dt_s']:.6g} samples in deck.rms_record_s "
            f"{d['rms_record_s']!r} s, fewer than {RMS_SAMPLES_MIN}: the record's RMS is compared with the spectral σ "
            "to a few per cent, which fewer samples cannot resolve (their own sampling error is ≳ 1/√(2n))")
    for key in ("cb", "cm"):
        errors.in_range(c, GROUP, f"hull.{key}", 0.0, 1.0)
    for key in ("panels_length", "panels_girth", "panels_lid"):
        v = c["mesh"][key]
        require(isinstance(v, int) and not isinstance(v, bool) and v >= 2, f"{GROUP}.mesh.{key}",
                f"must be an integer >= 2, got {v!r}")
    jobs = c["bem"]["n_jobs"]
    require(isinstance(jobs, int) and not isinstance(jobs, bool) and jobs >= 1,
            f"{GROUP}.bem.n_jobs", f"must be an integer >= 1, got {jobs!r}")
    require(isinstance(c["bem"]["mesh_convergence"], bool), f"{GROUP}.bem.mesh_convergence",
            f"must be true or false, got {c['bem']['mesh_convergence']!r}")
    res = c["validation"]["hemisphere_resolution"]
    require(isinstance(res, list) and len(res) == 2 and all(isinstance(v, int) and not isinstance(v, bool) and v >= 4
                                                            for v in res),
            f"{GROUP}.validation.hemisphere_resolution", f"must be [meridian, parallel] integers >= 4, got {res!r}")
    require(isinstance(c["name"], str) and isinstance(c["deck"]["name"], str), f"{GROUP}.name",
            "ship and deck names must be strings")
    _grid(c, "bem.omega_rad_s", 0.0, float("inf"), " (capytaine's diffraction at ω = 0 is NaN)")
    _grid(c, "bem.heading_deg", 0.0, 180.0)
    errors.in_range(c, GROUP, "bem.long_wave_heading_deg", 0.0, 360.0, hi_open=True)
    lw = c["bem"]["long_wave_heading_deg"]
    require(lw % 90.0 != 0.0, f"{GROUP}.bem.long_wave_heading_deg",
            f"must not be a multiple of 90 deg (the long-wave pitch limit i k cos μ or roll limit −i k sin μ is 0 "
            f"there, so its relative error is undefined), got {lw!r}")
    _grid(c, "operability.heading_deg", 0.0, 360.0)
    require(c["operability"]["heading_deg"][1] < 360.0, f"{GROUP}.operability.heading_deg",
            f"headings must lie in [0, 360), got max {c['operability']['heading_deg'][1]}")
    speeds = c["operability"]["speed_kn"]
    require(isinstance(speeds, list) and len(speeds) >= 1
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) and v >= 0 for v in speeds),
            f"{GROUP}.operability.speed_kn", f"must be a list of speeds >= 0, got {speeds!r}")
    for key, v in c["operability"]["limits"].items():
        require(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0),
                f"{GROUP}.operability.limits.{key}",
                f"must be > 0 or null, got {v!r}")
    h, p = c["hull"], c["deck"]["point_m"]
    require(isinstance(p, list) and len(p) == 3 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                        for v in p),
            f"{GROUP}.deck.point_m", f"must be [x, y, z] (m), got {p!r}")
    inside = (abs(p[0]) <= h["length_m"] / 2 and abs(p[1]) <= h["beam_m"] / 2
              and -h["draft_m"] <= p[2] <= h["depth_m"] - h["draft_m"])
    require(inside, f"{GROUP}.deck.point_m", f"{p} lies outside the hull's bounding box x ∈ ±{h['length_m'] / 2}, "
            f"y ∈ ±{h['beam_m'] / 2}, z ∈ [{-h['draft_m']}, {h['depth_m'] - h['draft_m']}] m (origin on the "
            "waterline at mid-length)")

