"""The ``rig`` group's typed configs, one dataclass per family (the tag ``family``; pipeline/rig/geometry.py):

* :class:`CubeRig` (``cube``): the paper's parametric designs (seed Ch. 1, §3.2; pipeline/rig/cube.py);
* :class:`ExplicitRig` (``explicit``): the robot written out, e.g. a lab's measured anchors;
* :class:`CasprRig` (``caspr``): a CASPR model (pipeline/rig/caspr.py).

An option file ``conf/rig/<option>.yaml`` picks its family's dataclass in its defaults list (``- cube_schema``,
or a parent option built on it); its values are all in the YAML, the dataclass holds the type, the one-line
meaning and the check (``__post_init__``, run when the engine turns the composed node into the object), which ends
by building the rig, so an impossible geometry stops the run before any stage, with one line naming the key. A key
of another family is not a field of this one: refused by name. The stages reading ``rig`` receive the built
:class:`pipeline.rig.geometry.Rig` (:func:`build`), not this config. A light module: the builders import nothing
of it but the numbers, and it imports them only to build.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from omegaconf import MISSING

from pipeline.errors import ConfigError, finite, non_negative, positive, require

GROUP = "rig"
TAG = "family"

MIN_CLEARANCE = 0.1
"""Cube family: the platform's largest extent (its diagonal) must leave at least this fraction of the frame edge
free."""


def build(plain: dict[str, Any]) -> Any:
    """The Rig of a valid rig config: what the stages reading ``rig`` receive (built once per run, shared)."""
    from pipeline.rig import RigError, rig_from_dict

    try:
        return rig_from_dict(plain)
    except RigError as exc:
        raise ConfigError(str(exc)) from None


# --- parts every family, or two of them, share -------------------------------------------------------------
@dataclass
class Cable:
    diameter: float = MISSING          # m; the cable-interference test's (3.4) cable width
    youngs_modulus_pa: float = MISSING  # E of the cable material (the control simulation treats cables as inextensible)


@dataclass
class Tension:
    """The cube's tension limits, the same for every cable (N)."""

    min: float = MISSING               # lowest tension a cable may carry, >= 0
    max: float = MISSING               # highest, > min


@dataclass
class TensionOverride:
    """Rig-wide tension limits (N) that replace every cable's own limit where not null."""

    min: float | None = MISSING        # null: each cable's own lower limit (cables.tension_min, the XML's force_min)
    max: float | None = MISSING        # null: each cable's own upper limit (cables.tension_max, the XML's force_max)


@dataclass
class Frame:
    """The frame of a rig described by its points (explicit, caspr)."""

    bounds: list[list[float]] | None = MISSING  # [[x0, x1], [y0, y1], [z0, z1]] (m); null: the anchors' bounding box
    floor_z: float | None = MISSING    # height of the ground plane (m); null: no floor


@dataclass
class Home:
    """The home pose of a rig described by its points (explicit, caspr)."""

    position: list[float] | None = MISSING  # [x, y, z] of the body frame (m); null: frame centre | CASPR's q_initial
    rpy_deg: list[float] | None = MISSING   # [roll, pitch, yaw] (R = Rz Ry Rx), degrees; null: level | q_initial


@dataclass
class Hull:
    """A platform known by its box hull only (the CASPR family: its XML has no platform geometry)."""

    box: list[float] | None = MISSING  # [dx, dy, dz] edges of a box centred at the body origin (m); null: none


@dataclass
class MassModel:
    """How the platform's mass properties are given (pipeline/rig/parts.py; the cube and explicit families)."""

    mass_model: str = MISSING          # fixed: mass (and inertia) as given | parts: summed from deck, hardware, parts
    mass: float | None = MISSING       # kg, the fixed model's mass (null only with mass_model parts)
    deck: dict[str, Any] | None = MISSING  # {material, density_kg_m3, thickness_m, overhang_m}: the deck plate
    hardware: dict[str, Any] | None = MISSING  # {name, mass_kg, size_m}: the fitting at every attachment point
    parts: list[Any] | None = MISSING  # [{name, mass_kg, size_m, position_m}]: lumped boxes (electronics, battery)

    def _check(self, plain: dict[str, Any]) -> None:
        require(self.mass_model in ("fixed", "parts"), "rig.platform.mass_model",
                f"must be fixed or parts; got {self.mass_model!r}")
        if self.mass_model == "fixed":
            positive(plain, GROUP, "platform.mass")


@dataclass
class CubeSizes:
    width: float = MISSING             # w (m): square top and bottom faces w × w
    height: float = MISSING            # h (m)
    attach_offset: float = MISSING     # c (m), the paper's "cable attachment point", in [0, w/2]


@dataclass
class CubePlatform(MassModel, CubeSizes):
    """The cube's w × w × h platform, then its mass model (fields in that order: the deck's thickness may
    interpolate the height, so a bad height is reported as itself first)."""


@dataclass
class ExplicitPlatform(MassModel, Hull):
    com: list[float] | None = MISSING  # CoM [x, y, z] in the body frame (m), fixed model; null: the body origin
    inertia: list[list[float]] | None = MISSING  # 3x3 about the CoM, body axes (kg m²), fixed model


@dataclass
class CubeFrame:
    size: float = MISSING              # L (m), the cube's edge; one pulley at each of its 8 corners


@dataclass
class Cables:
    """The explicit family's cables, one row per cable."""

    anchors: list[list[float]] = MISSING      # a_i [x, y, z], world frame (m)
    attachments: list[list[float]] = MISSING  # b_i [x, y, z], body frame (m)
    tension_min: list[float] | None = MISSING  # per-cable lower limits (N); null: rig.tension.min for all
    tension_max: list[float] | None = MISSING  # per-cable upper limits (N); null: rig.tension.max for all
    groups: dict[str, list[int]] = MISSING    # named cable sets (the paper's upper/lower), cable indices


# --- the families -------------------------------------------------------------------------------------------
@dataclass
class RigConfig:
    """What every family has; its ``__post_init__`` runs the family's check, then builds the rig."""

    name: str = MISSING                # the design's name, shown in metrics and the report
    family: str = MISSING              # the tag: cube | explicit | caspr
    gravity: float = MISSING           # m/s², g of the rig's weight and dynamics
    cable: Cable = field(default_factory=Cable)

    def __post_init__(self) -> None:
        own = next(k for k, cls in KINDS.items() if cls is type(self))
        require(self.family in KINDS, "rig.family", f"must be one of {', '.join(KINDS)}; got {self.family!r}")
        require(self.family == own, "rig.family",
                f"must be {own} for an option built on {own}_schema; got {self.family!r} — choose a rig option of "
                f"family {self.family!r} instead (rig=<option>)")
        require(bool(self.name), "rig.name", "must name the design, e.g. d0")
        plain = asdict(self)
        positive(plain, GROUP, "cable.diameter", "cable.youngs_modulus_pa", "gravity")
        self._check(plain)
        build(plain)

    def _check(self, plain: dict[str, Any]) -> None:
        raise NotImplementedError


@dataclass
class CubeRig(RigConfig):
    """One of the paper's parametric designs: cross-connected cables from the 8 corners of a cube frame."""

    frame: CubeFrame = field(default_factory=CubeFrame)
    platform: CubePlatform = field(default_factory=CubePlatform)
    tension: Tension = field(default_factory=Tension)

    def _check(self, plain: dict[str, Any]) -> None:
        p = self.platform
        positive(plain, GROUP, "frame.size", "platform.width", "platform.height")
        p._check(plain)
        non_negative(plain, GROUP, "platform.attach_offset")
        _limits(plain)
        size, width, height = self.frame.size, p.width, p.height
        require(width < size, "rig.platform.width",
                f"must be smaller than rig.frame.size ({size}); got {width} — the platform must fit the frame")
        require(height < size, "rig.platform.height",
                f"must be smaller than rig.frame.size ({size}); got {height} — the platform must fit the frame")
        diagonal = (2.0 * width**2 + height**2) ** 0.5
        require(diagonal <= (1.0 - MIN_CLEARANCE) * size, "rig.platform.width",
                f"platform diagonal {diagonal:.4g} m leaves less than {MIN_CLEARANCE:.0%} of rig.frame.size ({size}) "
                "free; use a smaller platform or a larger frame")
        require(p.attach_offset <= width / 2.0, "rig.platform.attach_offset",
                f"must be in [0, rig.platform.width/2 = {width / 2.0}]; got {p.attach_offset} — the "
                "attachment must lie on the platform edge")
        require(self.cable.diameter < width, "rig.cable.diameter",
                f"must be smaller than rig.platform.width ({width}); got {self.cable.diameter}")


@dataclass
class Placed(RigConfig):
    """A rig described by its points (explicit, caspr): frame box, floor, home pose, rig-wide limits."""

    tension: TensionOverride = field(default_factory=TensionOverride)
    frame: Frame = field(default_factory=Frame)
    home: Home = field(default_factory=Home)

    def _check(self, plain: dict[str, Any]) -> None:
        _limits(plain)
        if self.frame.bounds is not None:
            _rows(self.frame.bounds, 2, "rig.frame.bounds", "[[x0, x1], [y0, y1], [z0, z1]] (m)")
            require(len(self.frame.bounds) == 3, "rig.frame.bounds", "must give three [low, high] pairs (x, y, z)")
        if self.frame.floor_z is not None:
            finite(plain, GROUP, "frame.floor_z")
        _vector(plain["platform"]["box"], 3, "rig.platform.box", "the platform box's [x, y, z] edge lengths (> 0, m)",
                True)
        _vector(self.home.position, 3, "rig.home.position", "the home position [x, y, z] (m)")
        _vector(self.home.rpy_deg, 3, "rig.home.rpy_deg", "the home orientation [roll, pitch, yaw] (degrees)")


@dataclass
class ExplicitRig(Placed):
    """A robot written out: every cable's anchor and platform point, the platform's mass properties."""

    cables: Cables = field(default_factory=Cables)
    platform: ExplicitPlatform = field(default_factory=ExplicitPlatform)

    def _check(self, plain: dict[str, Any]) -> None:
        super()._check(plain)
        _rows(self.cables.anchors, 3, "rig.cables.anchors", "a list of [x, y, z] anchor points (world, m)")
        _rows(self.cables.attachments, 3, "rig.cables.attachments", "a list of [x, y, z] platform points (body, m)")
        p = self.platform
        p._check(plain)
        if p.mass_model == "fixed":
            _rows(p.inertia, 3, "rig.platform.inertia", "a 3x3 inertia tensor about the CoM, body axes (kg m^2)")
            require(len(p.inertia or ()) == 3, "rig.platform.inertia", "must be 3x3")
            _vector(p.com, 3, "rig.platform.com", "the CoM [x, y, z] in the body frame (m)")
        for k in ("min", "max"):
            require(plain["tension"][k] is not None or plain["cables"][f"tension_{k}"] is not None,
                    f"rig.cables.tension_{k}", f"give per-cable limits or a rig-wide rig.tension.{k}")


@dataclass
class CasprRig(Placed):
    """A spatial single-link CASPR model (darwinlau/CASPR XML), read by pipeline/rig/caspr.py."""

    file: str = MISSING                # the model's <robot>_cables.xml (its <robot>_bodies.xml beside it)
    cable_set: str | None = MISSING    # a cable_set id of file; null: the file's default_cable_set
    platform: Hull = field(default_factory=Hull)

    def _check(self, plain: dict[str, Any]) -> None:
        super()._check(plain)
        require(self.file != "", "rig.file",
                "must name a CASPR <robot>_cables.xml file, e.g. data/caspr/IPAnema_2/IPAnema_2_cables.xml")
        require(self.cable_set != "", "rig.cable_set",
                "must name a cable_set id of rig.file, e.g. original (null: the file's default_cable_set)")


KINDS: dict[str, type[RigConfig]] = {"cube": CubeRig, "explicit": ExplicitRig, "caspr": CasprRig}
"""The tagged union: ``family`` -> its dataclass (stored in Hydra's ConfigStore as ``rig/<family>_schema``)."""


# --- checks the families share -------------------------------------------------------------------------------
def _limits(plain: dict[str, Any]) -> None:
    """``tension.{min, max}``, where set: 0 <= min < max."""
    t = plain["tension"]
    if t["max"] is not None:
        positive(plain, GROUP, "tension.max")
    if t["min"] is not None:
        non_negative(plain, GROUP, "tension.min")
    if t["min"] is not None and t["max"] is not None:
        require(t["min"] < t["max"], "rig.tension.min",
                f"must be below rig.tension.max ({t['max']}); got {t['min']} — lower tension.min or raise tension.max")


def _numbers(value: Any, n: int) -> bool:
    return (value is not None and len(value) == n
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value))


def _vector(value: Any, n: int, key: str, what: str, positive_only: bool = False) -> None:
    """``key`` (when not null) must be a list of n numbers (each > 0 with ``positive_only``)."""
    if value is not None:
        require(_numbers(value, n) and (not positive_only or all(v > 0 for v in value)), key,
                f"must be {what}; got {value!r}")


def _rows(value: Any, n: int, key: str, what: str) -> None:
    require(value is not None and len(value) > 0 and all(_numbers(r, n) for r in value), key,
            f"must be {what}; got {value!r}")
