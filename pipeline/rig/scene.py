"""The rig as a Foxglove scene: frame members, cables and platform as plain ``foxglove.SceneUpdate`` dicts.

JSON-shaped dicts only (no MCAP or engine import): a stage wraps them as
``log.write(topic, "foxglove.SceneUpdate", {"deletions": [], "entities": [...]}, t)``.
Cable end points follow eq. (1.1): attachment p + R b_i, pulley a_i.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from pipeline.rig.geometry import Rig
from pipeline.rig.kinematics import quaternion_xyzw

LINE_LIST = 2   # Foxglove LineType: each pair of points is one segment
FRAME_COLOR = {"r": 0.5, "g": 0.8, "b": 0.5, "a": 1.0}
CABLE_COLOR = {"r": 0.1, "g": 0.1, "b": 0.1, "a": 1.0}
PLATFORM_COLOR = {"r": 0.2, "g": 0.4, "b": 0.9, "a": 0.9}


def _vec3(v: np.ndarray) -> dict[str, float]:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def _pose(p: np.ndarray, R: np.ndarray) -> dict[str, Any]:
    return {"position": _vec3(p), "orientation": dict(zip("xyzw", map(float, quaternion_xyzw(R)), strict=True))}


def frame_segments(bounds: np.ndarray) -> np.ndarray:
    """(24, 3) end points of the 12 edges of the frame box ``bounds`` (3,2) (bottom, top, uprights), in pairs."""
    (x0, x1), (y0, y1), (z0, z1) = np.asarray(bounds, dtype=float)
    corners = np.array([[x, y, z] for z in (z0, z1) for x, y in ((x1, y1), (x0, y1), (x0, y0), (x1, y0))])
    edges = [(i, (i + 1) % 4) for i in range(4)] + [(4 + i, 4 + (i + 1) % 4) for i in range(4)] + \
            [(i, i + 4) for i in range(4)]
    return corners[np.array(edges).ravel()]


def cable_segments(rig: Rig, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """(2m, 3) cable end points in pairs, eq. (1.1): attachment p + R b_i, then pulley a_i, for each cable."""
    attach = p + rig.attachments @ np.asarray(R).T
    return np.stack([attach, rig.pulleys], axis=1).reshape(-1, 3)


def line_list(points: np.ndarray, thickness: float, color: dict[str, float]) -> dict[str, Any]:
    """A LINE_LIST primitive in the entity's frame: segments between consecutive pairs of ``points``."""
    return {"type": LINE_LIST, "pose": _pose(np.zeros(3), np.eye(3)), "thickness": thickness,
            "scale_invariant": False, "points": [_vec3(q) for q in points], "color": color, "colors": [],
            "indices": []}


def cube(p: np.ndarray, R: np.ndarray, size: np.ndarray, color: dict[str, float]) -> dict[str, Any]:
    """A cube primitive centred at ``p`` with rotation ``R`` and edge lengths ``size`` (x, y, z)."""
    return {"pose": _pose(p, R), "size": _vec3(size), "color": color}


def entity(eid: str, timestamp: dict[str, int], frame_id: str = "world", **primitives: Any) -> dict[str, Any]:
    """A SceneEntity with every primitive list present (empty unless given), lifetime 0 = forever."""
    base: dict[str, Any] = {"timestamp": timestamp, "frame_id": frame_id, "id": eid, "lifetime": {"sec": 0, "nsec": 0},
                            "frame_locked": False, "metadata": [], "arrows": [], "cubes": [], "spheres": [],
                            "cylinders": [], "lines": [], "triangles": [], "texts": [], "models": []}
    base.update(primitives)
    return base


def rig_primitives(rig: Rig, p: np.ndarray, R: np.ndarray, frame_thickness: float,
                   cable_thickness: float) -> dict[str, dict[str, Any]]:
    """The rig at platform pose (p, R), world frame: ``frame`` and ``cables`` line lists, ``platform`` cube (its box,
    or the bounding box of its attachments where the rig has none)."""
    size = (2.0 * rig.platform_box if rig.platform_box is not None
            else np.maximum(np.ptp(rig.attachments, axis=0), 0.01 * np.ptp(rig.bounds, axis=1).max()))
    return {"frame": line_list(frame_segments(rig.bounds), frame_thickness, FRAME_COLOR),
            "cables": line_list(cable_segments(rig, p, R), cable_thickness, CABLE_COLOR),
            "platform": cube(p, R, size, PLATFORM_COLOR)}
