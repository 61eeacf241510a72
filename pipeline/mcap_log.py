"""MCAP writing with JSON-schema channels: Foxglove's well-known schemas where one fits, plain JSON otherwise.

Log time and publish time come from the simulation clock; the resolved config is stored as metadata.
"""
from __future__ import annotations

import json
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from mcap.writer import Writer

from pipeline.rig.kinematics import quaternion_xyzw

# --- JSON schemas of the Foxglove message types we use (https://docs.foxglove.dev/docs/visualization/message-schemas)
_NUM = {"type": "number"}
_TIME = {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}}
_VEC3 = {"type": "object", "properties": {k: _NUM for k in "xyz"}}
_QUAT = {"type": "object", "properties": {k: _NUM for k in "xyzw"}}
_POSE = {"type": "object", "properties": {"position": _VEC3, "orientation": _QUAT}}
_COLOR = {"type": "object", "properties": {k: _NUM for k in "rgba"}}
_STR = {"type": "string"}


def _obj(**props: Any) -> dict[str, Any]:
    return {"type": "object", "properties": props}


def _arr(item: dict[str, Any]) -> dict[str, Any]:
    return {"type": "array", "items": item}


_TRANSFORM = _obj(timestamp=_TIME, parent_frame_id=_STR, child_frame_id=_STR, translation=_VEC3, rotation=_QUAT)
_ENTITY = _obj(
    timestamp=_TIME, frame_id=_STR, id=_STR, lifetime=_TIME, frame_locked={"type": "boolean"},
    metadata=_arr(_obj(key=_STR, value=_STR)),
    arrows=_arr(_obj(pose=_POSE, shaft_length=_NUM, shaft_diameter=_NUM, head_length=_NUM,
                     head_diameter=_NUM, color=_COLOR)),
    cubes=_arr(_obj(pose=_POSE, size=_VEC3, color=_COLOR)),
    spheres=_arr(_obj(pose=_POSE, size=_VEC3, color=_COLOR)),
    cylinders=_arr(_obj(pose=_POSE, size=_VEC3, bottom_scale=_NUM, top_scale=_NUM, color=_COLOR)),
    lines=_arr(_obj(type={"type": "integer"}, pose=_POSE, thickness=_NUM, scale_invariant={"type": "boolean"},
                    points=_arr(_VEC3), color=_COLOR, colors=_arr(_COLOR), indices=_arr({"type": "integer"}))),
    triangles=_arr(_obj(pose=_POSE, points=_arr(_VEC3), color=_COLOR, colors=_arr(_COLOR),
                        indices=_arr({"type": "integer"}))),
    texts=_arr(_obj(pose=_POSE, billboard={"type": "boolean"}, font_size=_NUM,
                    scale_invariant={"type": "boolean"}, color=_COLOR, text=_STR)),
    models=_arr({"type": "object"}),
)
SCHEMAS: dict[str, dict[str, Any]] = {
    "foxglove.PoseInFrame": _obj(timestamp=_TIME, frame_id=_STR, pose=_POSE),
    "foxglove.FrameTransform": _TRANSFORM,
    "foxglove.FrameTransforms": _obj(transforms=_arr(_TRANSFORM)),
    "foxglove.SceneUpdate": _obj(deletions=_arr(_obj(timestamp=_TIME, type={"type": "integer"}, id=_STR)),
                                 entities=_arr(_ENTITY)),
    "foxglove.CompressedImage": _obj(timestamp=_TIME, frame_id=_STR,
                                     data={"type": "string", "contentEncoding": "base64"}, format=_STR),
    "foxglove.CameraCalibration": _obj(timestamp=_TIME, frame_id=_STR, width={"type": "integer"},
                                       height={"type": "integer"}, distortion_model=_STR, D=_arr(_NUM),
                                       K=_arr(_NUM), R=_arr(_NUM), P=_arr(_NUM)),
}


def stamp(t_s: float) -> dict[str, int]:
    """Foxglove time ``{sec, nsec}`` from seconds on the simulation clock."""
    ns = int(round(t_s * 1e9))
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def vec3(x: float, y: float, z: float) -> dict[str, float]:
    return {"x": float(x), "y": float(y), "z": float(z)}


def quat_xyzw(R: np.ndarray) -> dict[str, float]:
    """Foxglove ``Quaternion`` of a rotation matrix (w >= 0)."""
    return dict(zip("xyzw", map(float, quaternion_xyzw(R)), strict=True))


def pose(p: np.ndarray, R: np.ndarray) -> dict[str, Any]:
    """Foxglove ``Pose`` from a position and a rotation matrix."""
    return {"position": vec3(*p), "orientation": quat_xyzw(R)}


class McapLog:
    """Write JSON messages to one MCAP file; use as a context manager."""

    def __init__(self, path: Path, metadata: dict[str, dict[str, str]] | None = None) -> None:
        self.path = Path(path)
        self._stream = self.path.open("wb")
        self._writer = Writer(self._stream)
        self._writer.start(profile="", library="cdpr-pipeline")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence = 0
        for name, data in (metadata or {}).items():
            self._writer.add_metadata(name=name, data=data)

    def _channel(self, topic: str, schema_name: str) -> int:
        if topic not in self._channels:
            if schema_name not in self._schemas:
                schema = SCHEMAS.get(schema_name, {"type": "object", "title": schema_name})
                self._schemas[schema_name] = self._writer.register_schema(
                    name=schema_name, encoding="jsonschema", data=json.dumps(schema).encode())
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding="json", schema_id=self._schemas[schema_name])
        return self._channels[topic]

    def write(self, topic: str, schema_name: str, message: dict[str, Any], t_s: float) -> None:
        """Log ``message`` on ``topic`` at simulation time ``t_s`` (NaN/inf are refused)."""
        channel = self._channel(topic, schema_name)
        ns = int(round(t_s * 1e9))
        data = json.dumps(message, allow_nan=False, separators=(",", ":")).encode()
        self._writer.add_message(channel_id=channel, log_time=ns, publish_time=ns, data=data,
                                 sequence=self._sequence)
        self._sequence += 1

    def close(self) -> None:
        self._writer.finish()
        self._stream.close()

    def __enter__(self) -> McapLog:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if exc_type is None:
            self.close()
        else:
            self._stream.close()
