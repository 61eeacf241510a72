"""The rig model: any spatial cable robot with m >= 6 cables, as data (the way CASPR describes robots).

A rig is, per cable i = 0..m-1, its frame anchor a_i (world, the cable's exit point), its platform
attachment b_i (body frame) and its tension limits [tau_min_i, tau_max_i]; the platform's mass, centre of
mass c (body frame) and inertia tensor about the CoM (body axes, products of inertia included); the frame's
bounding box (its 12 edges are the frame members for collision, its bottom face the default floor), an
optional floor plane z = floor_z, an optional box hull of the platform and optional named cable groups.

The pose (p, R) is that of the body frame: p its origin in the world, R its orientation. For the paper's
designs the body origin is the CoM (c = 0); CASPR models refer it to their joint frame.
Builders: :mod:`pipeline.rig.cube` (the paper's parametric family), :mod:`pipeline.rig.caspr` (CASPR XML)
and :func:`explicit_rig` (lists of points); :func:`pipeline.rig.families.rig_from_dict` picks one from the
``rig`` config.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

"""Gravitational acceleration g (m/s^2) used throughout (the seed's G = [0 0 g 0 0 0], eq. (1.4))."""

MIN_CABLES = 6


class RigError(ValueError):
    """A rig description that cannot be a cable robot; the message starts with the offending key."""


def _frozen(a: Any, shape: tuple[int, ...] | None = None) -> np.ndarray:
    a = np.array(a, dtype=float)
    if shape is not None:
        a = a.reshape(shape)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Rig:
    """One cable robot. Arrays are read-only; equality and hashing are by identity."""

    name: str
    pulleys: np.ndarray        # (m,3) a_i, world frame
    attachments: np.ndarray    # (m,3) b_i, body frame
    tension_min: np.ndarray    # (m,) N
    tension_max: np.ndarray    # (m,) N
    mass: float                # kg
    com: np.ndarray            # (3,) centre of mass, body frame
    inertia: np.ndarray        # (3,3) inertia about the CoM, body axes
    home: np.ndarray           # (3,) home position of the body origin
    home_rpy: np.ndarray       # (3,) home orientation [roll, pitch, yaw] (rad)
    bounds: np.ndarray         # (3,2) frame box [[x0, x1], [y0, y1], [z0, z1]]
    cable_diameter: float
    youngs_modulus: float
    gravity: float             # m/s², g of the weight and the dynamics (rig.gravity)
    floor_z: float | None = None               # floor plane z = floor_z (None: no floor)
    platform_box: np.ndarray | None = None     # (3,) half extents of a box hull centred at the body origin
    groups: Mapping[str, np.ndarray] = field(default_factory=dict)  # name -> (m,) bool
    params: Mapping[str, float | str] = field(default_factory=dict)  # the family's design values (caspr: "body")

    @property
    def m(self) -> int:
        """Number of cables."""
        return self.pulleys.shape[0]

    @property
    def weight(self) -> float:
        """m g (N)."""
        return self.mass * self.gravity

    def cable_groups(self) -> dict[str, np.ndarray]:
        """The named groups, or one group "all" where the rig has none: name -> (m,) bool."""
        return dict(self.groups) if self.groups else {"all": np.ones(self.m, dtype=bool)}


def make(name: str, pulleys: Any, attachments: Any, tension_min: Any, tension_max: Any, mass: float,
         inertia: Any, cable_diameter: float, youngs_modulus: float, gravity: float, com: Any = (0.0, 0.0, 0.0),
         home: Any = None, home_rpy: Any = (0.0, 0.0, 0.0), bounds: Any = None, floor_z: float | None = None,
         platform_box: Any = None, groups: Mapping[str, Sequence[int]] | None = None,
         params: Mapping[str, float | str] | None = None, key: str = "rig",
         limit_keys: tuple[str, ...] = ("cables.tension_min", "cables.tension_max"),
         geometry_key: str = "cables") -> Rig:
    """Build and check a :class:`Rig`. Scalar tension limits apply to every cable. ``bounds`` default: the
    anchors' bounding box; ``home`` default: its centre. Raises :class:`RigError` naming the config key under
    ``key`` (the explicit family's layout, pipeline/rig/config.py; ``limit_keys``: where the limits came from,
    ``geometry_key``: what sets the cables' geometry, named when J is rank-deficient at home)."""
    a = np.asarray(pulleys, dtype=float)
    b = np.asarray(attachments, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3 or b.ndim != 2 or b.shape[1] != 3:
        raise RigError(f"{key}: anchors and attachments must be lists of [x, y, z] points, got shapes "
                       f"{a.shape} and {b.shape}")
    m = a.shape[0]
    if b.shape[0] != m:
        raise RigError(f"{key}: {m} anchors but {b.shape[0]} attachments; give one of each per cable")
    if m < MIN_CABLES:
        raise RigError(f"{key}: {m} cables; a spatial 6-DOF rig needs at least {MIN_CABLES}")
    key_lo, key_hi = (f"{key}.{k}" for k in limit_keys)
    lo = _per_cable(tension_min, m, key_lo)
    hi = _per_cable(tension_max, m, key_hi)
    if np.any(lo < 0):
        raise RigError(f"{key_lo}: cable {int(np.argmax(lo < 0))} has a negative limit {lo.min()}; "
                       "cables can only pull (use >= 0)")
    if np.any(lo >= hi):
        i = int(np.argmax(lo >= hi))
        raise RigError(f"{key_lo}: cable {i} has min {lo[i]} >= max {hi[i]}; the minimum must be below the "
                       f"maximum (check {key_lo} and {key_hi})")
    pairs = np.concatenate([a, b], axis=1)
    same = np.all(np.abs(pairs[:, None] - pairs[None]) <= 1e-12 * (1 + np.abs(pairs).max()), axis=-1)
    np.fill_diagonal(same, False)
    if same.any():
        i, j = (int(k) for k in np.argwhere(same)[0])
        raise RigError(f"{key}: cables {i} and {j} are duplicates (same anchor and attachment); remove one")
    box = np.array(bounds if bounds is not None else np.column_stack([a.min(0), a.max(0)]), dtype=float)
    if box.shape != (3, 2) or np.any(box[:, 0] >= box[:, 1]):
        raise RigError(f"{key}.frame.bounds: must be [[x0, x1], [y0, y1], [z0, z1]] with x0 < x1 etc., got "
                       f"{box.tolist()}")
    tensor = np.asarray(inertia, dtype=float)
    if (tensor.shape != (3, 3) or not np.allclose(tensor, tensor.T)
            or np.any(np.linalg.eigvalsh(0.5 * (tensor + tensor.T)) <= 0)):
        raise RigError(f"{key}.platform.inertia: must be a symmetric positive-definite 3x3 tensor, "
                       f"got {tensor.tolist()}")
    ev = np.linalg.eigvalsh(tensor)
    if ev[0] + ev[1] < ev[2] * (1 - 1e-9):
        raise RigError(f"{key}.platform.inertia: principal moments {ev.tolist()} violate the triangle inequality "
                       "I1 + I2 >= I3; no real mass distribution has them")
    if not mass > 0:
        raise RigError(f"{key}.platform.mass: must be > 0, got {mass}")
    half = None if platform_box is None else _frozen(platform_box, (3,))
    if half is not None and np.any(np.abs(b) > half + 1e-9 * (1 + half.max())):
        i = int(np.argmax(np.any(np.abs(b) > half + 1e-9 * (1 + half.max()), axis=1)))
        raise RigError(f"{key}.cables.attachments: platform point {i} {b[i].tolist()} lies outside the platform hull "
                       f"(half extents {half.tolist()}); move it onto the hull or enlarge the hull")
    masks = {}
    for g, cables in (groups or {}).items():
        idx = np.asarray(list(cables), dtype=int)
        if idx.size == 0 or np.any((idx < 0) | (idx >= m)):
            raise RigError(f"{key}.cables.groups.{g}: cable indices must be in [0, {m - 1}], got {idx.tolist()}")
        mask = np.zeros(m, dtype=bool)
        mask[idx] = True
        mask.setflags(write=False)
        masks[g] = mask
    centre = box.mean(axis=1)
    rig = Rig(name=str(name), pulleys=_frozen(a), attachments=_frozen(b), tension_min=_frozen(lo),
              tension_max=_frozen(hi), mass=float(mass), com=_frozen(com, (3,)), inertia=_frozen(tensor),
              home=_frozen(centre if home is None else home, (3,)), home_rpy=_frozen(home_rpy, (3,)),
              bounds=_frozen(box), cable_diameter=float(cable_diameter), youngs_modulus=float(youngs_modulus),
              gravity=float(gravity),
              floor_z=None if floor_z is None else float(floor_z), platform_box=half, groups=masks,
              params=dict(params or {}))
    _check_rank_at_home(rig, f"{key}.{geometry_key}")
    return rig


def _per_cable(value: Any, m: int, key: str) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.ndim == 0:
        return np.full(m, float(v))
    if v.shape != (m,):
        raise RigError(f"{key}: {v.size} values for {m} cables; give one per cable or one for all")
    return v.copy()


def _check_rank_at_home(rig: Rig, key: str) -> None:
    from pipeline.rig.kinematics import structure_matrix
    from pipeline.rig.rotation import rotation_rpy

    J = structure_matrix(rig, rig.home, rotation_rpy(rig.home_rpy))[0]
    if not np.all(np.isfinite(J)):
        raise RigError(f"{key}: a cable has zero length at the home pose; move the home pose or the anchors")
    s = np.linalg.svd(J, compute_uv=False)
    if s[-1] <= 1e-9 * s[0]:
        raise RigError(f"{key}: the structure matrix J is rank-deficient at the home pose (rank "
                       f"{int(np.sum(s > 1e-9 * s[0]))} < 6): the cables cannot control all six DOF; move "
                       "anchors or attachments")


def explicit_rig(cfg: Mapping[str, Any], key: str = "rig") -> Rig:
    """A rig written out in the config: ``cables.{anchors, attachments, tension_min, tension_max, groups}``,
    ``platform.{mass, com, inertia, box}``, ``frame.{bounds, floor_z}``, ``home.{position, rpy}``."""
    cables, platform, frame, home = cfg["cables"], cfg["platform"], cfg["frame"], cfg.get("home") or {}
    box = platform.get("box")
    mass, inertia, com = platform["mass"], platform["inertia"], platform.get("com") or (0.0, 0.0, 0.0)
    if platform.get("mass_model") == "parts":
        mass, com, inertia = _parts_body(platform, cables["attachments"], key)
    return make(cfg["name"], cables["anchors"], cables["attachments"], **tension_limits(cfg, cables),
                limit_keys=limit_keys(cfg),
                mass=mass, inertia=inertia, com=com,
                cable_diameter=cfg["cable"]["diameter"], youngs_modulus=cfg["cable"]["youngs_modulus_pa"],
                gravity=cfg["gravity"], home=home.get("position"),
                home_rpy=np.deg2rad(home.get("rpy_deg") or (0.0, 0.0, 0.0)),
                bounds=frame.get("bounds"), floor_z=frame.get("floor_z"),
                platform_box=None if box is None else np.asarray(box, dtype=float) / 2.0,
                groups=cables.get("groups"), key=key)


def _parts_body(platform: Mapping[str, Any], attachments: Any, key: str) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, CoM, inertia of an explicit platform from its parts (pipeline.rig.parts), builder constraints met."""
    from pipeline.rig.parts import PartsError, builder_violation, parts_body, platform_parts

    if platform.get("box") is None:
        raise RigError(f"{key}.platform.box: mass_model 'parts' needs the platform box (the deck's size)")
    half, b = np.asarray(platform["box"], dtype=float) / 2.0, np.asarray(attachments, dtype=float)
    try:
        parts = platform_parts(platform, half, b, key=f"{key}.platform")
    except PartsError as exc:
        raise RigError(str(exc)) from None
    if why := builder_violation(parts, half, b, height_key=f"{key}.platform.box",
                                spacing_key=f"{key}.cables.attachments", key=f"{key}.platform"):
        raise RigError(why)
    body = parts_body(parts)
    return body.mass, body.com, body.inertia


def limit_keys(cfg: Mapping[str, Any]) -> tuple[str, str]:
    """The config keys the tension limits come from: the rig-wide ``tension.*`` where set, else ``cables.*``."""
    tension = cfg.get("tension") or {}
    return tuple(f"tension.{k}" if tension.get(k) is not None else f"cables.tension_{k}"  # type: ignore[return-value]
                 for k in ("min", "max"))


def tension_limits(cfg: Mapping[str, Any], cables: Mapping[str, Any]) -> dict[str, Any]:
    """Per-cable limits; the rig-wide ``tension.min``/``tension.max``, when set, override them."""
    tension = cfg.get("tension") or {}
    return {f"tension_{k}": tension.get(k) if tension.get(k) is not None else cables.get(f"tension_{k}")
            for k in ("min", "max")}
