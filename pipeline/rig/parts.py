"""Platform mass properties from its parts, the landed drone as a rigid body, and a builder's constraints.

Every part is a solid box of mass m_i, edges s_i = (a, b, c) and centre p_i (body frame, axes along the
platform's edges): I_i = m_i/12 diag(b² + c², a² + c², a² + b²) about its own centre. Summed (parallel-axis
theorem) about the combined CoM c = Σ m_i p_i / M:

    I_c = Σ_i [ I_i + m_i (|d_i|² 1 − d_i d_iᵀ) ],  d_i = p_i − c.

The platform's parts (``rig.platform.mass_model: parts``): the deck plate (the platform box's x-y extent, of
``deck.thickness_m``, its top face the platform's top face, density ``deck.density_kg_m3``), one attachment
fitting (``hardware``) centred on every cable's platform point b_i, and the lumped parts (``parts``: the seed's
electronics, boxes; their centres [x, y, z] with z measured from the deck's bottom face, < 0 below it, so
they follow the deck when a design changes the platform's height). The drone (``landing.drone``): mass,
inertia about its CoM, its CoM
``com_height_m`` above the deck's top face over the deck centre; ``point_mass`` puts its mass at the
platform's CoM with no inertia of its own (the paper's reading, the default run). :func:`loaded` is the one
payload model: the rig with the drone on deck, combined about the combined CoM.

Light on purpose (numpy only): the config types here are plain dataclasses.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

MASS_MODELS = ("fixed", "parts")
PAYLOADS = ("point_mass", "rigid")


class PartsError(ValueError):
    """Impossible mass properties; the message starts with the offending key."""


@dataclass(frozen=True)
class Body:
    """Mass properties: mass (kg), CoM (3,) and inertia (3,3) about the CoM, both in the body frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class Part:
    """A solid box: ``name``, ``mass_kg``, edges ``size_m`` (3,), centre ``position_m`` (3,), body frame."""

    name: str
    mass_kg: float
    size_m: tuple[float, float, float]
    position_m: tuple[float, float, float]

    def body(self) -> Body:
        return Body(float(self.mass_kg), np.asarray(self.position_m, float), box_inertia(self.mass_kg, self.size_m))


@dataclass(frozen=True)
class Drone:
    """The landing drone as a rigid body: mass, inertia about its CoM (body axes), CoM height above its feet
    (= above the deck's top face once landed), feet positions [x, y] about its CoM's vertical (m)."""

    mass_kg: float
    inertia_kgm2: np.ndarray
    com_height_m: float
    feet_m: np.ndarray

    @property
    def footprint_m(self) -> np.ndarray:
        """Extent [dx, dy] of the feet (m)."""
        return np.ptp(np.asarray(self.feet_m, float), axis=0)


def box_inertia(mass: float, size: Sequence[float]) -> np.ndarray:
    """Solid box about its centre: m/12 diag(b² + c², a² + c², a² + b²)."""
    a, b, c = (float(s) for s in size)
    return float(mass) / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def combine(bodies: Sequence[Body]) -> Body:
    """Sum of rigid bodies about the combined CoM (parallel-axis theorem, module docstring)."""
    M = sum(b.mass for b in bodies)
    c = sum(b.mass * np.asarray(b.com, float) for b in bodies) / M
    inertia = np.zeros((3, 3))
    for b in bodies:
        d = np.asarray(b.com, float) - c
        inertia += np.asarray(b.inertia, float) + b.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return Body(float(M), np.asarray(c), 0.5 * (inertia + inertia.T))


def check_inertia(tensor: Any, key: str) -> np.ndarray:
    """A physical inertia tensor: symmetric, positive definite, principal moments obeying the triangle
    inequality (I₁ + I₂ ≥ I₃ for every ordering); else PartsError naming ``key``."""
    tensor = np.asarray(tensor, dtype=float)
    if tensor.shape != (3, 3) or not np.allclose(tensor, tensor.T, atol=1e-12 * (1 + abs(tensor).max())):
        raise PartsError(f"{key}: must be a symmetric 3x3 tensor (kg m^2), got {tensor.tolist()}")
    ev = np.linalg.eigvalsh(tensor)
    if ev[0] <= 0:
        raise PartsError(f"{key}: must be positive definite; its principal moments are {ev.tolist()}")
    if ev[0] + ev[1] < ev[2] * (1 - 1e-9):
        raise PartsError(f"{key}: principal moments {ev.tolist()} violate the triangle inequality "
                         f"I1 + I2 >= I3 (no real mass distribution has them)")
    return tensor


def _positive(value: Any, key: str) -> float:
    if not (isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0):
        raise PartsError(f"{key}: must be a number > 0, got {value!r}")
    return float(value)


def _vec(value: Any, n: int, key: str, positive: bool = False) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float) if value is not None else np.zeros(0)
    except (TypeError, ValueError):
        v = np.zeros(0)
    if v.shape != (n,) or not np.all(np.isfinite(v)) or (positive and np.any(v <= 0)):
        raise PartsError(f"{key}: must be a list of {n} {'positive ' if positive else ''}numbers, got {value!r}")
    return v


def platform_parts(platform: Mapping[str, Any], half: np.ndarray, attachments: np.ndarray,
                   key: str = "rig.platform") -> list[Part]:
    """The parts of ``rig.platform`` (``deck``, ``hardware``, ``parts``) for a platform box of half extents
    ``half`` centred at the body origin and the cables' platform points ``attachments`` (m,3)."""
    deck, hw = platform.get("deck") or {}, platform.get("hardware") or {}
    t = _positive(deck.get("thickness_m"), f"{key}.deck.thickness_m")
    rho = _positive(deck.get("density_kg_m3"), f"{key}.deck.density_kg_m3")
    if t > 2 * half[2] * (1 + 1e-9):
        raise PartsError(f"{key}.deck.thickness_m: {t} m is thicker than the platform ({2 * half[2]} m)")
    w, d = 2 * half[0], 2 * half[1]
    out = [Part(f"deck ({deck.get('material', 'plate')})", rho * w * d * t, (w, d, t), (0.0, 0.0, half[2] - t / 2))]
    hw_mass = _positive(hw.get("mass_kg"), f"{key}.hardware.mass_kg")
    hw_size = tuple(_vec(hw.get("size_m"), 3, f"{key}.hardware.size_m", positive=True))
    out += [Part(f"{hw.get('name', 'fitting')} {i}", hw_mass, hw_size, tuple(b)) for i, b in enumerate(attachments)]
    for i, p in enumerate(platform.get("parts") or []):
        k = f"{key}.parts[{i}]"
        pos = _vec(p.get("position_m"), 3, f"{k}.position_m")
        if np.any(np.abs(pos[:2]) > half[:2] * (1 + 1e-9)):
            raise PartsError(f"{k}.position_m: part {p.get('name')!r} at {pos.tolist()} lies outside the platform's "
                             f"outline (|x| <= {half[0]}, |y| <= {half[1]}); move it onto the platform")
        centre = (pos[0], pos[1], half[2] - t + pos[2])
        out.append(Part(str(p.get("name", f"part {i}")), _positive(p.get("mass_kg"), f"{k}.mass_kg"),
                        tuple(_vec(p.get("size_m"), 3, f"{k}.size_m", positive=True)), centre))
    return out


def parts_body(parts: Sequence[Part]) -> Body:
    """Mass, CoM and inertia of the parts (:func:`combine`)."""
    return combine([p.body() for p in parts])


def builder_violation(parts: Sequence[Part], half: np.ndarray, attachments: np.ndarray,
                      height_key: str = "rig.platform.height", spacing_key: str = "rig.platform.attach_offset",
                      key: str = "rig.platform") -> str | None:
    """What a builder would refuse, or None: the electronics (parts other than the deck and the fittings)
    must fit in the platform box below the deck (platform height >= deck + electronics), and the attachment
    points must be at least a fitting's size apart (its largest edge)."""
    deck, fittings, lumped = parts[0], parts[1:1 + len(attachments)], parts[1 + len(attachments):]
    depth = max([(half[2] - deck.size_m[2]) - (p.position_m[2] - p.size_m[2] / 2) for p in lumped] + [0.0])
    room = 2 * half[2] - deck.size_m[2]
    if depth > room + 1e-9:
        return (f"{height_key}: {2 * half[2]:.4g} m leaves {room:.4g} m under the {deck.size_m[2]:.4g} m deck, but the "
                f"electronics reach {depth:.4g} m below it; make the platform at least "
                f"{deck.size_m[2] + depth:.4g} m high or move the parts")
    eyelet = max(fittings[0].size_m) if fittings else 0.0
    b = np.asarray(attachments, float)
    dist = np.linalg.norm(b[:, None] - b[None], axis=-1)
    np.fill_diagonal(dist, np.inf)
    if dist.min() < eyelet - 1e-12:
        i, j = np.unravel_index(int(np.argmin(dist)), dist.shape)
        return (f"{spacing_key}: attachment points {i} and {j} are {dist[i, j] * 1e3:.3g} mm apart, less "
                f"than a fitting ({key}.hardware.size_m, {eyelet * 1e3:.3g} mm); move them apart")
    return None


def deck_violation(rig_cfg: Mapping[str, Any], landing: Mapping[str, Any]) -> str | None:
    """A parts-model rig carrying the rigid drone: its deck (the platform's x-y extent) must be at least the
    drone's feet extent plus ``landing.drone.deck_margin_m`` on each side; the message names the rig key."""
    p = rig_cfg.get("platform") or {}
    if p.get("mass_model") != "parts" or landing.get("payload") != "rigid" or not landing.get("mass_kg"):
        return None
    cube = rig_cfg.get("family", "cube") == "cube"
    deck = np.array([p["width"]] * 2 if cube else (p.get("box") or [np.inf, np.inf])[:2], dtype=float)
    drone = drone_from_dict(landing)
    need = drone.footprint_m + 2.0 * float((landing.get("drone") or {}).get("deck_margin_m") or 0.0)
    if np.all(deck >= need - 1e-12):
        return None
    return (f"rig.platform.{'width' if cube else 'box'}: the {deck.tolist()} m deck is smaller than the drone's feet "
            f"plus margin {need.tolist()} m (landing.drone.feet_m, deck_margin_m); enlarge the deck")


def drone_from_dict(landing: Mapping[str, Any], key: str = "landing") -> Drone:
    """The ``landing.drone`` block (mass from ``landing.mass_kg``), checked."""
    d = landing.get("drone") or {}
    mass = landing.get("mass_kg")
    if not (isinstance(mass, (int, float)) and mass >= 0):
        raise PartsError(f"{key}.mass_kg: must be >= 0, got {mass!r}")
    inertia = check_inertia(d.get("inertia_kgm2"), f"{key}.drone.inertia_kgm2")
    h = _positive(d.get("com_height_m"), f"{key}.drone.com_height_m")
    feet = np.asarray(d.get("feet_m"), dtype=float)
    if feet.ndim != 2 or feet.shape[1] != 2 or len(feet) < 3:
        raise PartsError(f"{key}.drone.feet_m: must list at least 3 feet as [x, y] (m), got {d.get('feet_m')!r}")
    return Drone(float(mass), inertia, h, feet)


def loaded(rig: Any, drone: Drone | None, payload: str) -> Any:
    """The rig carrying the landed drone (the one payload model): ``point_mass`` adds its mass at the rig's CoM;
    ``rigid`` adds the drone body, CoM ``com_height_m`` above the deck top face (z = platform_box[2]) over the
    body origin, combined with the platform about the combined CoM (:func:`combine`)."""
    if drone is None or drone.mass_kg == 0:
        return rig
    if payload == "point_mass":
        return replace(rig, mass=rig.mass + drone.mass_kg)
    if rig.platform_box is None:
        raise PartsError("landing.payload: 'rigid' needs the rig's platform box (rig.platform.box) for the deck's "
                         "top face; give the rig a box or use landing.payload=point_mass")
    body = combine([Body(rig.mass, np.asarray(rig.com), np.asarray(rig.inertia)),
                    Body(drone.mass_kg, np.array([0.0, 0.0, rig.platform_box[2] + drone.com_height_m]),
                         drone.inertia_kgm2)])
    frozen = [np.array(a) for a in (body.com, body.inertia)]
    for a in frozen:
        a.setflags(write=False)
    return replace(rig, mass=body.mass, com=frozen[0], inertia=frozen[1])
