"""FCL reference collision model of the rig: cables, platform box, frame members and extra meshes.

python-fcl objects, rebuilt per pose (cable lengths change):
* cable-cable: each cable a capsule of radius d/2 along [A_i, a_i]; pairs sharing a node are skipped
  (pipeline.rig.interference explains why). Capsules touch iff the segment distance is <= d. Broadphase:
  the capsules' axis-aligned bounding boxes, vectorised over poses (the python-fcl broadphase manager
  returns fresh wrapper objects to its callback, so pairs could not be filtered by cable); narrowphase:
  fcl.collide.
* cable-platform: each cable's centreline without its first and last TRIM_M (where it touches the
  platform and the pulley corner by construction), as a sliver triangle of width RIBBON_M, all eight in
  one BVH; contact iff its FCL distance to the platform box (a 12-triangle BVH) is <= GAP_M, or a
  trimmed centreline starts inside the box. This is the geometric meaning of the angle test of §3.1.3:
  a cable leaving the box at clearance angle phi is TRIM_M sin(phi) from it after TRIM_M.
* obstacles: triangle meshes (trimesh) as fcl.BVHModel, fixed in the world (the frame members) or
  carried by the platform (a payload); contact means intersection (fcl.collide: cheap for distant
  meshes, where a distance query would traverse both BVHs). A platform-carried mesh is not tested
  against the platform, and meshes are surfaces (a cable wholly inside one is missed). Broadphase for
  the world meshes: FCL only reports intersecting triangles, so a pose whose platform box (or cable
  ribbons) has an axis-aligned bounding box meeting no triangle's bounding box of a mesh is not sent
  to FCL for that mesh (vectorised over poses; the cables' BVH is then built only where needed).
  Capsules are built only for the cables of a pair whose bounding boxes overlap, and the platform distance
  is queried only where some ribbon's bounding box in the platform frame comes within GAP_M of the box.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import fcl
import numpy as np
import trimesh

from pipeline.rig.geometry import Rig
from pipeline.rig.interference import GAP_M, TRIM_M, cable_pairs, member_boxes


@dataclass(frozen=True)
class Obstacle:
    """A triangle mesh, in world coordinates or (``on_platform``) in the platform body frame."""

    name: str
    vertices: np.ndarray  # (V,3)
    faces: np.ndarray     # (F,3) int
    on_platform: bool = False


def frame_members(bounds: np.ndarray, section: float) -> Obstacle:
    """The 12 edge members of the frame box ``bounds`` (interference.member_boxes) as one triangle mesh."""
    lo, hi = member_boxes(bounds, section)
    mesh = trimesh.util.concatenate([
        trimesh.creation.box(extents=b - a, transform=trimesh.transformations.translation_matrix((a + b) / 2))
        for a, b in zip(lo, hi, strict=True)])
    assert isinstance(mesh, trimesh.Trimesh)
    return Obstacle("frame", np.asarray(mesh.vertices), np.asarray(mesh.faces), on_platform=False)


def load_mesh(path: str | Path, on_platform: bool, offset: np.ndarray | None = None,
              scale: float = 1.0) -> Obstacle:
    """Load a triangle mesh file with trimesh (scaled, then shifted by ``offset``); ValueError if not a mesh."""
    path = Path(path)
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise ValueError(f"{path}: not a readable mesh ({type(exc).__name__}: {exc})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError(f"{path}: contains no triangles")
    vertices = np.asarray(mesh.vertices, dtype=float) * scale + (np.zeros(3) if offset is None else offset)
    return Obstacle(path.stem, vertices, np.asarray(mesh.faces), on_platform=on_platform)


def _bvh(ob: Obstacle) -> fcl.BVHModel:
    return _bvh_of(ob.vertices, ob.faces)


def _bvh_of(vertices: np.ndarray, faces: np.ndarray | list[tuple[int, int, int]]) -> fcl.BVHModel:
    model = fcl.BVHModel()
    model.beginModel(len(vertices), len(faces))
    model.addSubModel(vertices, _faces(faces) if isinstance(faces, np.ndarray) else faces)
    model.endModel()
    return model


def z_to(u: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z) rotating e_z onto the unit vectors u (...,3)."""
    q = np.stack([1.0 + u[..., 2], -u[..., 1], u[..., 0], np.zeros(u.shape[:-1])], axis=-1)
    flip = q[..., 0] < 1e-9
    q[flip] = [0.0, 1.0, 0.0, 0.0]
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


RIBBON_M = 1e-9
"""Width of the sliver triangle that stands for a centreline in FCL (BVH-BVH distances are exact
triangle-triangle distances; FCL's GJK for zero-radius capsules was off by up to 0.2 mm here)."""


def ribbons(p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (N, 3k, 3) and faces (k, 3) of sliver triangles (p0, p1, p0 + RIBBON_M e), e a unit
    normal of the segment, along the k segments [p0, p1] (N,k,3)."""
    d = p1 - p0
    side = np.cross(d, [1.0, 0.0, 0.0])
    weak = np.linalg.norm(side, axis=-1) < 1e-3 * np.linalg.norm(d, axis=-1)
    side[weak] = np.cross(d[weak], [0.0, 1.0, 0.0])
    side *= RIBBON_M / np.linalg.norm(side, axis=-1, keepdims=True)
    v = np.stack([p0, p1, p0 + side], axis=2).reshape(len(p0), -1, 3)
    return v, np.arange(3 * p0.shape[1]).reshape(-1, 3)


def _faces(faces: np.ndarray) -> list[tuple[int, int, int]]:
    """Faces as Python ints (python-fcl reads each index of a numpy row as a numpy scalar: slower)."""
    return [tuple(f) for f in np.asarray(faces).tolist()]


def _corners(half: np.ndarray) -> np.ndarray:
    """(8,3) corners of the box [-half, half]."""
    return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float) * half


BROAD_M = 1e-7
"""Bounding boxes are widened by this before a broadphase test (far above the round-off of FCL's transforms
and exact triangle tests), so a skipped query could only have answered "no contact"."""


def _box_overlap(lo: np.ndarray, hi: np.ndarray, tri_lo: np.ndarray, tri_hi: np.ndarray) -> np.ndarray:
    """(N,) whether some of the boxes [lo, hi] (N,k,3) meets some triangle box [tri_lo, tri_hi] (T,3), widened
    by BROAD_M: FCL reports a mesh contact only for intersecting triangles, whose boxes then overlap."""
    out = np.zeros(len(lo), dtype=bool)
    step = max(1, (1 << 22) // max(1, lo.shape[1] * len(tri_lo)))
    lo, hi = lo - BROAD_M, hi + BROAD_M
    for s in range(0, len(lo), step):
        meet = None
        for axis in range(3):
            a, b = lo[s:s + step, :, axis, None], hi[s:s + step, :, axis, None]     # (n,k,1)
            this = (a <= tri_hi[:, axis]) & (tri_lo[:, axis] <= b)                   # (n,k,T)
            meet = this if meet is None else np.logical_and(meet, this, out=meet)
        assert meet is not None
        out[s:s + step] = meet.reshape(len(meet), -1).any(axis=1)
    return out


class _Lazy:
    """A value built on first call (the cables' BVH, the placed platform: not needed at every pose)."""

    def __init__(self, make) -> None:
        self._make, self._value = make, None

    def __call__(self):
        if self._value is None:
            self._value = self._make()
        return self._value


class CollisionScene:
    """FCL model of one rig plus obstacles; :meth:`check` evaluates poses one by one."""

    def __init__(self, rig: Rig, obstacles: tuple[Obstacle, ...] = ()) -> None:
        self.rig = rig
        self.obstacles = tuple(obstacles)
        self._half = rig.platform_box
        if self._half is not None:
            box = trimesh.creation.box(extents=2.0 * self._half)
            self._box = _bvh(Obstacle("platform", np.asarray(box.vertices), np.asarray(box.faces)))
        self._pairs = cable_pairs(rig)
        self._world = [fcl.CollisionObject(_bvh(o), fcl.Transform()) for o in obstacles if not o.on_platform]
        corners = [o.vertices[o.faces] for o in obstacles if not o.on_platform]          # (F,3,3) each
        self._world_boxes = [(c.min(axis=1), c.max(axis=1)) for c in corners]
        self._carried = [_bvh(o) for o in obstacles if o.on_platform]
        self._request = fcl.CollisionRequest()
        self._result = fcl.CollisionResult()
        self._dist_request = fcl.DistanceRequest()

    def _near(self, a: fcl.CollisionObject, b: fcl.CollisionObject) -> bool:
        """Contact: FCL distance <= GAP_M (FCL reports -1 for intersecting objects)."""
        return fcl.distance(a, b, self._dist_request, fcl.DistanceResult()) <= GAP_M

    def _touch(self, a: fcl.CollisionObject, b: fcl.CollisionObject) -> bool:
        """Contact: FCL collision (the returned contact count is this call's; the result object is reused)."""
        return fcl.collide(a, b, self._request, self._result) > 0

    def check(self, p: np.ndarray, R: np.ndarray, which: tuple[str, ...] = ("cable_cable", "cable_platform",
                                                                           "obstacle")) -> dict[str, np.ndarray]:
        """Per-pose booleans for the requested checks; p (N,3) world body-origin positions, R (N,3,3).

        Without a platform box only the cables are tested ("cable_platform" is then not available)."""
        rig = self.rig
        if self._half is None and "cable_platform" in which:
            raise ValueError(f"CollisionScene: rig {rig.name!r} has no platform box; cable_platform cannot be checked")
        p = np.asarray(p, dtype=float).reshape(-1, 3)
        R = np.broadcast_to(np.asarray(R, dtype=float), (len(p), 3, 3))
        start = p[:, None, :] + np.einsum("nij,kj->nki", R, rig.attachments)
        ell = rig.pulleys[None] - start
        length = np.linalg.norm(ell, axis=-1)
        u = ell / length[..., None]
        q, mid = z_to(u), start + 0.5 * ell
        # trimmed centrelines: a BVH is a surface, so a centreline wholly inside the box (its pulley inside
        # the platform) has no surface contact; containment of its first point is tested directly
        verts, quads = ribbons(start + TRIM_M * u, rig.pulleys[None] - TRIM_M * u)
        faces = _faces(quads)
        first = np.einsum("nji,nkj->nki", R, start + TRIM_M * u - p[:, None, :])
        inside = (np.all(np.abs(first) <= self._half, axis=-1).any(axis=1) if self._half is not None
                  else np.zeros(len(p), dtype=bool))
        if "cable_platform" in which:   # broadphase: every ribbon's body-frame box farther than GAP_M from the platform
            body = np.einsum("nji,nkj->nki", R, verts - p[:, None, :]).reshape(len(p), rig.m, 3, 3)
            assert self._half is not None   # the cable_platform check needs the platform box
            reach = self._half + GAP_M + BROAD_M
            clear = np.all(np.any((body.min(axis=2) > reach) | (body.max(axis=2) < -reach), axis=-1), axis=-1)
        out = {k: np.zeros(len(p), dtype=bool) for k in which}
        radius = rig.cable_diameter / 2.0
        # broadphase: capsule pairs whose axis-aligned bounding boxes overlap (vectorised); narrowphase: FCL
        ends = np.stack([start, np.broadcast_to(rig.pulleys, start.shape)])
        box_lo, box_hi = ends.min(axis=0) - radius, ends.max(axis=0) + radius
        i, j = self._pairs[:, 0], self._pairs[:, 1]
        overlap = np.all((box_lo[:, i] <= box_hi[:, j]) & (box_lo[:, j] <= box_hi[:, i]), axis=-1)
        # capsules only for the cables of an overlapping pair
        needed = np.zeros((len(p), rig.m), dtype=bool)
        for k in range(len(self._pairs)):
            needed[:, i[k]] |= overlap[:, k]
            needed[:, j[k]] |= overlap[:, k]
        if "obstacle" in which:   # broadphase: world triangles whose bounding boxes some part could meet
            ribbon = verts.reshape(len(p), rig.m, 3, 3)
            hull = p[:, None, :] + np.einsum("nij,kj->nki", R, _corners(self._half) if self._half is not None
                                             else np.zeros((1, 3)))
            candidates = [(_box_overlap(hull.min(axis=1)[:, None], hull.max(axis=1)[:, None], *world),
                           _box_overlap(ribbon.min(axis=2), ribbon.max(axis=2), *world))
                          for world in self._world_boxes]         # per world mesh: (platform box, cables)
        for n in range(len(p)):
            if "cable_cable" in which and needed[n].any():
                caps = {k: fcl.CollisionObject(fcl.Capsule(radius, length[n, k]), fcl.Transform(q[n, k], mid[n, k]))
                        for k in np.nonzero(needed[n])[0].tolist()}
                out["cable_cable"][n] = any(self._touch(caps[a], caps[b]) for a, b in self._pairs[overlap[n]].tolist())
            if "cable_platform" not in which and "obstacle" not in which:
                continue
            lines = _Lazy(lambda n=n: fcl.CollisionObject(_bvh_of(verts[n], faces), fcl.Transform()))
            box = _Lazy(lambda n=n: fcl.CollisionObject(self._box, fcl.Transform(R[n], p[n])))
            if "cable_platform" in which:
                out["cable_platform"][n] = inside[n] or (not clear[n] and self._near(box(), lines()))
            if "obstacle" in which:
                carried = [fcl.CollisionObject(m, fcl.Transform(R[n], p[n])) for m in self._carried]
                hit = False
                for w, (near_box, near_lines) in zip(self._world, candidates, strict=True):
                    hit = ((self._half is not None and near_box[n] and self._touch(w, box()))
                           or (near_lines[n] and self._touch(w, lines())) or any(self._touch(w, c) for c in carried))
                    if hit:
                        break
                out["obstacle"][n] = hit or any(self._touch(c, lines()) for c in carried)
        return out
