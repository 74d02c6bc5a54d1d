"""What a simulated run's MCAP log holds: channels, their schemas, the format version.

:data:`CHANNELS` maps each topic to its schema name; ``docs/logs.md`` describes each
channel. Foxglove's well-known schemas come from foxglove-sdk; the ``missionkit.*``
channels are either flat protobuf records (:data:`NAV_PROTO`, :data:`TRUTH_PROTO`,
packed by hand in :mod:`missionkit.logs.encode`) or JSON with a JSON Schema
(:data:`JSON_SCHEMAS`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

from missionkit.guidance.state import NavState
from missionkit.logs.wire import FlatRecord

__all__ = [
    "ATTACHMENT_MISSION",
    "ATTACHMENT_VESSEL",
    "ATTACHMENT_WORLD",
    "CHANNELS",
    "FORMAT_VERSION",
    "JSON_SCHEMAS",
    "NAV_PROTO",
    "PROTO_RECORDS",
    "TRUTH_PROTO",
    "McapLogError",
]

#: Version of this log layout, in the ``missionkit.run`` metadata and on ``/run``.
FORMAT_VERSION = 1

#: Topic -> schema name of every channel a simulated run's log can hold.
CHANNELS: dict[str, str] = {
    "/gnss": "foxglove.LocationFix",
    "/tf": "foxglove.FrameTransforms",
    "/scene": "foxglove.SceneUpdate",
    "/lidar": "foxglove.PointCloud",
    "/camera": "foxglove.CompressedImage",
    "/log": "foxglove.Log",
    "/nav": "missionkit.NavState",
    "/tracks": "missionkit.Tracks",
    "/command": "missionkit.Command",
    "/state": "missionkit.State",
    "/truth": "missionkit.Truth",
    "/run": "missionkit.Run",
}

ATTACHMENT_MISSION = "mission.yaml"
ATTACHMENT_VESSEL = "vessel.yaml"
ATTACHMENT_WORLD = "world.yaml"


class McapLogError(RuntimeError):
    """The MCAP log cannot be written (foxglove-sdk missing, file not writable)."""


#: The ``/nav`` message: ``tick`` and every :class:`NavState` field, exact.
NAV_PROTO = FlatRecord("missionkit.NavState", tuple(f.name for f in dataclasses.fields(NavState)))
#: The ``/truth`` message: ``tick`` and the true pose.
TRUTH_PROTO = FlatRecord("missionkit.Truth", ("x_m", "y_m", "heading_rad"))
#: The flat protobuf records by schema name.
PROTO_RECORDS: dict[str, FlatRecord] = {p.name: p for p in (NAV_PROTO, TRUTH_PROTO)}

_NUM = {"type": "number"}
_NUM_OR_NULL = {"type": ["number", "null"]}
_TICK = {"tick": {"type": "integer", "description": "control tick index"},
         "t_s": {**_NUM, "description": "run clock, s"}}


def _schema(title: str, properties: dict[str, Any], required: Sequence[str]) -> dict[str, Any]:
    return {"title": title, "type": "object", "properties": properties,
            "required": list(required)}


#: JSON Schema of each JSON ``missionkit.*`` channel (``/nav`` and ``/truth`` are protobuf).
JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    "missionkit.Tracks": _schema(
        "missionkit.Tracks",
        {"tick": _TICK["tick"], "tracks": {"type": "array", "items": {
            "type": "object", "properties": {
                "id": {"type": "integer"}, "colour": {"type": ["string", "null"]},
                "x_m": _NUM_OR_NULL, "y_m": _NUM_OR_NULL, "sigma_m": _NUM_OR_NULL,
                "last_detection_t_s": _NUM_OR_NULL, "confirmed": {"type": "boolean"},
                "size_m": _NUM_OR_NULL},
            "required": ["id", "colour", "x_m", "y_m"]}}},
        ("tick", "tracks"),
    ),
    "missionkit.Command": _schema(
        "missionkit.Command",
        {"tick": _TICK["tick"],
         "mode": {"type": "string", "description": "autopilot mode, `none` without output"},
         "command": {"type": ["object", "null"],
                     "description": "CtrlCommand {speed, turn} or DiffCommand {left, right}"},
         "desired_rad": _NUM_OR_NULL, "desired_speed_mps": _NUM_OR_NULL,
         "cross_track_m": _NUM_OR_NULL, "to_go_m": _NUM_OR_NULL,
         "leg": {"type": ["integer", "null"]},
         "events": {"type": "array", "items": {"type": "array"}},
         "request": {"type": ["object", "null"], "description": "guidance request; `type`"}},
        ("tick", "mode", "command", "request"),
    ),
    "missionkit.State": _schema(
        "missionkit.State", {**_TICK, "state": {"type": "string"}}, ("tick", "t_s", "state")
    ),
    "missionkit.Run": _schema(
        "missionkit.Run",
        {"format": {"type": "integer"}, "mission": {"type": "string"},
         "world": {"type": "string"}, "vessel": {"type": "string"},
         "seed": {"type": "integer"}, "files": {"type": "object"},
         "objects": {"type": "array"}, "control_dt_s": _NUM},
        ("format", "mission", "seed"),
    ),
}
