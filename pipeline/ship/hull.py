"""A parametric ship hull from principal dimensions, as panels for the BEM and as a closed trimesh for checks.

Axes: x forward, y to port, z up; origin on the waterline at mid-length (the rig's and pipeline.motion's axes).
Half-breadth of the separable form (waterline length L, beam B, draft T, depth to the deck D):

    y(x, z) = (B/2) · f(ξ) · g(ζ),  ξ = 2x/L ∈ [−1, 1],  ζ = −z/T ∈ [0, 1] below the waterline,
    f(ξ) = 1 − |ξ|^q   (waterplane),   g(ζ) = 1 − ζ^p   (sections),   wall-sided above the waterline (g = 1).

Its coefficients follow in closed form: midship coefficient C_M = ∫₀¹ g dζ = p/(p+1), waterplane coefficient
C_WP = ∫₀¹ f dξ = q/(q+1), and, the form being separable, block coefficient C_B = C_M · C_WP (= the prismatic
coefficient C_P times C_M, with C_P = C_WP). So C_B and C_M fix p = C_M/(1 − C_M) and q = C_P/(1 − C_P),
C_P = C_B/C_M; the displaced volume is C_B L B T. The form is fore-aft symmetric (no transom, no bulb): a
stated simplification of a real frigate, whose LCB lies a little aft of mid-length.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from pipeline.errors import ConfigError


@dataclass(frozen=True)
class HullForm:
    """Principal dimensions (m) and the form exponents p (sections) and q (waterplane)."""

    length: float
    beam: float
    draft: float
    depth: float
    p: float
    q: float

    @property
    def cb(self) -> float:
        """Block coefficient C_B = C_M C_WP = p q / ((p+1)(q+1))."""
        return self.p * self.q / ((self.p + 1.0) * (self.q + 1.0))

    @property
    def volume(self) -> float:
        """Displaced volume C_B L B T (m³) of the exact form."""
        return self.cb * self.length * self.beam * self.draft

    @property
    def waterplane_area(self) -> float:
        """A_WP = C_WP L B (m²); above the waterline the form is wall-sided."""
        return self.q / (self.q + 1.0) * self.length * self.beam

    def half_breadth(self, x: np.ndarray, z: np.ndarray | float) -> np.ndarray:
        """y(x, z) ≥ 0 of the hull surface; z above 0 is wall-sided."""
        xi = np.clip(np.abs(2.0 * np.asarray(x, dtype=float) / self.length), 0.0, 1.0)
        zeta = np.clip(-np.asarray(z, dtype=float) / self.draft, 0.0, 1.0)
        return 0.5 * self.beam * (1.0 - xi**self.q) * (1.0 - zeta**self.p)


def form(length: float, beam: float, draft: float, depth: float, cb: float, cm: float,
         key: str = "ship.hull") -> HullForm:
    """The form of block coefficient ``cb`` and midship coefficient ``cm``; ConfigError if none exists
    (C_P = C_B/C_M must lie in (0, 1): a fuller C_B than C_M cannot be drawn with these sections)."""
    if not 0.0 < cm < 1.0:
        raise ConfigError(f"{key}.cm: the midship coefficient must lie in (0, 1), got {cm}")
    if not 0.0 < cb < cm:
        raise ConfigError(f"{key}.cb: the block coefficient must lie in (0, cm = {cm}) for this form "
                          f"(prismatic C_P = cb/cm < 1), got {cb}")
    if not depth > draft:
        raise ConfigError(f"{key}.depth_m: the deck must be above the waterline (depth {depth} m > draft {draft} m)")
    cp = cb / cm
    return HullForm(length, beam, draft, depth, cm / (1.0 - cm), cp / (1.0 - cp))


def _stations(n: int) -> np.ndarray:
    """n + 1 values of ξ ∈ [0, 1], cosine-clustered toward the end (ξ = 1), where the waterline turns."""
    return np.sin(0.5 * np.pi * np.linspace(0.0, 1.0, n + 1))


def _grid(hull: HullForm, nx: int, nz: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x (nx+1,), ζ (nz+1,) of the quarter hull x ≥ 0, y ≥ 0: ζ from the waterline (0) to the keel (1), clustered
    toward the keel, where the sections g = 1 − ζ^p turn (ζ^0.8: GM 2.1 % below the form's closed form at the
    default mesh, against 5 % for uniform spacing in ζ^1.3 — the bilge's chords lose volume)."""
    x = 0.5 * hull.length * _stations(nx)
    zeta = np.linspace(0.0, 1.0, nz + 1) ** 0.8
    return x, zeta, -hull.draft * zeta


def quarter_panels(hull: HullForm, nx: int, nz: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and quads (F, 4) of the wetted hull's quarter x ≥ 0, y ≥ 0, normals pointing out of the hull
    (into the water). Degenerate quads at the stem and keel are left to the BEM mesh cleaner."""
    x, _, z = _grid(hull, nx, nz)
    X, Z = np.meshgrid(x, z, indexing="ij")
    verts = np.stack([X, hull.half_breadth(X, Z), Z], axis=-1).reshape(-1, 3)
    idx = np.arange(verts.shape[0]).reshape(x.size, z.size)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    return verts, np.stack([a, b, c, d], axis=-1).reshape(-1, 4)


def quarter_lid(hull: HullForm, nx: int, ny: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and quads of the quarter waterplane z = 0 inside the hull (the BEM's lid for irregular frequencies)."""
    x = 0.5 * hull.length * _stations(nx)
    s = np.linspace(0.0, 1.0, ny + 1)
    X, S = np.meshgrid(x, s, indexing="ij")
    verts = np.stack([X, S * hull.half_breadth(X, 0.0), np.zeros_like(X)], axis=-1).reshape(-1, 3)
    idx = np.arange(verts.shape[0]).reshape(x.size, s.size)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    return verts, np.stack([a, b, c, d], axis=-1).reshape(-1, 4)


def closed_mesh(hull: HullForm, nx: int, nz: int) -> trimesh.Trimesh:
    """The whole hull from the keel to the deck (z = D − T) as one closed triangle mesh (for the watertightness,
    waterline and volume checks): the wetted surface, the wall-sided topsides and a flat deck."""
    x = 0.5 * hull.length * np.concatenate([-_stations(nx)[::-1], _stations(nx)[1:]])
    _, _, z = _grid(hull, nx, nz)
    z = np.concatenate([[hull.depth - hull.draft], z])                 # deck edge, waterline, …, keel
    X, Z = np.meshgrid(x, z, indexing="ij")
    Y = hull.half_breadth(X, Z)
    # girth from the port deck edge down to the keel and up to the starboard deck edge
    ring_y = np.concatenate([Y, -Y[:, -2::-1]], axis=1)
    ring_z = np.concatenate([Z, Z[:, -2::-1]], axis=1)
    ring_x = np.repeat(x[:, None], ring_y.shape[1], axis=1)
    verts = np.stack([ring_x, ring_y, ring_z], axis=-1).reshape(-1, 3)
    n_s, n_g = ring_y.shape
    idx = np.arange(verts.shape[0]).reshape(n_s, n_g)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    tris = [np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)]
    p, s = idx[:, 0], idx[:, -1]                                      # deck: port edge to starboard edge
    tris += [np.stack([p[:-1], s[:-1], s[1:]], -1), np.stack([p[:-1], s[1:], p[1:]], -1)]
    mesh = trimesh.Trimesh(verts, np.concatenate(tris), process=True)
    mesh.update_faces(mesh.nondegenerate_faces())
    mesh.remove_unreferenced_vertices()
    mesh.fix_normals()
    return mesh


def check_closed(mesh: trimesh.Trimesh, key: str) -> None:
    """ConfigError naming ``key`` unless the mesh is watertight and its cut by the waterplane z = 0 is a set of
    closed loops enclosing a waterplane (a hull that pierces the free surface)."""
    if not mesh.is_watertight:
        raise ConfigError(f"{key}: the hull mesh is not watertight ({len(mesh.faces)} faces, "
                          f"{int(len(trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1)))} open edges); "
                          "close it before the BEM")
    lo, hi = mesh.bounds[:, 2]
    if not lo < 0.0 < hi:
        raise ConfigError(f"{key}: the hull does not pierce the waterline z = 0 (z from {lo:.3f} to {hi:.3f} m)")
    seg = trimesh.intersections.mesh_plane(mesh, [0.0, 0.0, 1.0], [0.0, 0.0, -1e-9 * (hi - lo)])
    ends = np.round(np.asarray(seg).reshape(-1, 3) / (1e-6 * (hi - lo))).astype(np.int64)
    _, counts = np.unique(ends, axis=0, return_counts=True)
    if len(seg) < 3 or np.any(counts % 2):
        raise ConfigError(f"{key}: the hull's waterline z = 0 is not a closed curve ({int(np.sum(counts % 2))} "
                          "loose ends)")
