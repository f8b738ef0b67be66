"""Foxglove messages for a world: the robots and polygon as a ``foxglove.SceneUpdate``, poses as
``foxglove.FrameTransform`` (official protobuf classes from ``foxglove-schemas-protobuf``).

Frames: ``world`` (the scenario's plane, z up) and ``object`` (the polygon's body
frame: origin at the centroid, axes rotated by θ). The polygon is drawn once, in
``object``, at ``V − centroid``; every logged step publishes the transform
``world → object`` = translation ``(x, y, 0)`` and a rotation by θ about z. Lengths
are the scenario's unit (Foxglove reads them as metres).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CylinderPrimitive_pb2 import CylinderPrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.duration_pb2 import Duration
from google.protobuf.timestamp_pb2 import Timestamp

__all__ = [
    "WORLD_FRAME", "OBJECT_FRAME", "scene_update", "region_update", "frame_transform", "FrameTransformEncoder", "timestamp",
]

WORLD_FRAME = "world"
OBJECT_FRAME = "object"

_POLYGON_COLOR = Color(r=0.20, g=0.45, b=0.85, a=0.55)
_OUTLINE_COLOR = Color(r=0.10, g=0.20, b=0.50, a=1.0)
_ROBOT_COLOR = Color(r=0.85, g=0.30, b=0.20, a=0.9)
_REGION_COLOR = Color(r=0.30, g=0.70, b=0.35, a=1.0)
_IDENTITY = Pose(position=Vector3(x=0.0, y=0.0, z=0.0), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))


def timestamp(ns: int) -> Timestamp:
    """A protobuf Timestamp from integer nanoseconds."""
    return Timestamp(seconds=ns // 1_000_000_000, nanos=ns % 1_000_000_000)


def scene_update(
    local_vertices: np.ndarray,
    triangles: Sequence[tuple[int, int, int]],
    robots: np.ndarray,
    radius: float,
    ns: int,
    labels: Sequence[str] | None = None,
) -> SceneUpdate:
    """Entities ``polygon`` (frame ``object``) and ``robots`` (frame ``world``).

    Parameters
    ----------
    local_vertices : (n, 2) float
        Polygon vertices in the body frame (``V − centroid``).
    triangles : list of (i, j, k)
        A triangulation of ``local_vertices`` (the fill).
    robots : (k, 2) float
        Robot centres (world frame).
    radius : float
        Robot radius.
    ns : int
        Timestamp (nanoseconds on the log's timeline).
    labels : list of str, optional
        One label per robot (``a``, ``b``, ``c``, ...).
    """
    ts = timestamp(ns)
    pts = [Point3(x=float(x), y=float(y), z=0.0) for x, y in local_vertices]
    fill = [pts[i] for tri in triangles for i in tri]
    polygon = SceneEntity(
        timestamp=ts,
        frame_id=OBJECT_FRAME,
        id="polygon",
        lifetime=Duration(),
        frame_locked=True,
        lines=[
            LinePrimitive(
                type=LinePrimitive.LINE_LOOP,
                pose=_IDENTITY,
                thickness=2.0,
                scale_invariant=True,
                points=pts,
                color=_OUTLINE_COLOR,
            )
        ],
        triangles=[TriangleListPrimitive(pose=_IDENTITY, points=fill, color=_POLYGON_COLOR)] if fill else [],
    )
    h = max(radius * 0.2, 1e-9)
    cylinders = [
        CylinderPrimitive(
            pose=Pose(position=Vector3(x=float(x), y=float(y), z=0.0), orientation=_IDENTITY.orientation),
            size=Vector3(x=2 * radius, y=2 * radius, z=h),
            bottom_scale=1.0,
            top_scale=1.0,
            color=_ROBOT_COLOR,
        )
        for x, y in robots
    ]
    texts = [
        TextPrimitive(
            pose=Pose(position=Vector3(x=float(x), y=float(y), z=h), orientation=_IDENTITY.orientation),
            billboard=True,
            font_size=14.0,
            scale_invariant=True,
            color=Color(r=1.0, g=1.0, b=1.0, a=1.0),
            text=label,
        )
        for (x, y), label in zip(robots, labels or [])
    ]
    robots_entity = SceneEntity(
        timestamp=ts, frame_id=WORLD_FRAME, id="robots", lifetime=Duration(), frame_locked=True, cylinders=cylinders,
        texts=texts,
    )
    return SceneUpdate(entities=[polygon, robots_entity])


def region_update(rings: Sequence[np.ndarray], ns: int) -> SceneUpdate:
    """Entity ``capture_region`` (frame ``world``): one closed outline per ring of the region."""
    lines = [
        LinePrimitive(
            type=LinePrimitive.LINE_LOOP,
            pose=_IDENTITY,
            thickness=2.0,
            scale_invariant=True,
            points=[Point3(x=float(x), y=float(y), z=0.0) for x, y in ring],
            color=_REGION_COLOR,
        )
        for ring in rings
        if len(ring) >= 3
    ]
    entity = SceneEntity(
        timestamp=timestamp(ns), frame_id=WORLD_FRAME, id="capture_region", lifetime=Duration(), frame_locked=True,
        lines=lines,
    )
    return SceneUpdate(entities=[entity])


def frame_transform(ns: int, x: float, y: float, theta: float) -> FrameTransform:
    """The transform ``world → object`` for the pose ``(x, y, θ)``."""
    half = 0.5 * theta
    return FrameTransform(
        timestamp=timestamp(ns),
        parent_frame_id=WORLD_FRAME,
        child_frame_id=OBJECT_FRAME,
        translation=Vector3(x=x, y=y, z=0.0),
        rotation=Quaternion(x=0.0, y=0.0, z=math.sin(half), w=math.cos(half)),
    )


class FrameTransformEncoder:
    """Serialise many ``world → object`` transforms fast: one message object, fields overwritten.

    ``encode(ns, x, y, θ)`` returns the same bytes as
    ``frame_transform(ns, x, y, θ).SerializeToString()`` (tested) at a fraction of the
    cost of building four nested protobuf objects per step.
    """

    def __init__(self) -> None:
        self._msg = frame_transform(0, 0.0, 0.0, 0.0)
        self._ts = self._msg.timestamp
        self._tr = self._msg.translation
        self._rot = self._msg.rotation

    def encode(self, ns: int, x: float, y: float, theta: float) -> bytes:
        ts, tr, rot = self._ts, self._tr, self._rot
        ts.seconds, ts.nanos = divmod(ns, 1_000_000_000)
        tr.x = x
        tr.y = y
        half = 0.5 * theta
        rot.z = math.sin(half)
        rot.w = math.cos(half)
        return self._msg.SerializeToString()
