"""What a simulated run's MCAP log holds: channels, their schemas, the format version.

:data:`CHANNELS` maps each topic to its schema name; ``docs/logs.md`` describes each
channel. Foxglove's well-known schemas come from foxglove-sdk; the ``missionkit.*``
channels written each tick are protobuf messages packed by hand in
:mod:`missionkit.logs.encode` (the flat records :data:`NAV_PROTO` and
:data:`TRUTH_PROTO`; :data:`TRACKS_MESSAGE`, :data:`COMMAND_MESSAGE`,
:data:`STATE_MESSAGE`), so every double is exact and no float is turned into text; the
run's description ``/run`` is JSON with a JSON Schema (:data:`JSON_SCHEMAS`).

Format versions (:data:`FORMAT_VERSION`, on ``/run`` and in the ``missionkit.run``
metadata): 1 wrote ``/tracks``, ``/command`` and ``/state`` as JSON with a JSON Schema
(shortest round-trip float text, ``null`` for None and non-finite numbers); 2 writes
them as protobuf (schema names unchanged; ``/state`` only when the state changes,
``/command`` with the tick's ``t_s``), and each ``/scene`` update packed by hand.
:mod:`missionkit.logs.read` reads both into the same dicts.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

from missionkit.guidance.state import NavState
from missionkit.logs.wire import (
    TYPE_BOOL,
    TYPE_DOUBLE,
    TYPE_FIXED64,
    TYPE_INT64,
    TYPE_MESSAGE,
    TYPE_STRING,
    Field,
    FlatRecord,
    Message,
)

__all__ = [
    "ATTACHMENT_MISSION",
    "ATTACHMENT_VESSEL",
    "ATTACHMENT_WORLD",
    "CHANNELS",
    "COMMAND_MESSAGE",
    "FORMAT_VERSION",
    "JSON_SCHEMAS",
    "NAV_PROTO",
    "PROTO_MESSAGES",
    "PROTO_RECORDS",
    "STATE_MESSAGE",
    "TRACKS_MESSAGE",
    "TRUTH_PROTO",
    "McapLogError",
]

#: Version of this log layout, in the ``missionkit.run`` metadata and on ``/run``.
FORMAT_VERSION = 2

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

_TRACK = Message("missionkit.Tracks.Track", (
    Field(1, "id", TYPE_INT64), Field(2, "colour", TYPE_STRING), Field(3, "x_m", TYPE_DOUBLE),
    Field(4, "y_m", TYPE_DOUBLE), Field(5, "sigma_m", TYPE_DOUBLE),
    Field(6, "last_detection_t_s", TYPE_DOUBLE), Field(7, "confirmed", TYPE_BOOL),
    Field(8, "size_m", TYPE_DOUBLE)))
#: The ``/tracks`` message: ``tick`` and the tracks the engine got, every field exact
#: (``colour`` empty: none).
TRACKS_MESSAGE = Message("missionkit.Tracks", (
    Field(1, "tick", TYPE_FIXED64), Field(2, "tracks", TYPE_MESSAGE, True, _TRACK)), (_TRACK,))

_THRUST = Message("missionkit.Command.Thrust", (
    Field(1, "type", TYPE_STRING), Field(2, "speed", TYPE_DOUBLE), Field(3, "turn", TYPE_DOUBLE),
    Field(4, "left", TYPE_DOUBLE), Field(5, "right", TYPE_DOUBLE),
    Field(6, "priority", TYPE_INT64)))
_EVENT = Message("missionkit.Command.Event", (
    Field(1, "kind", TYPE_STRING), Field(2, "t_s", TYPE_DOUBLE),
    Field(3, "waypoint_index", TYPE_INT64)))
#: The ``/command`` message: the autopilot's output of a tick, the guidance request and
#: the tick's time ``t_s``.
#: NaN stands for a value the output does not have (``desired_rad``, ``cross_track_m``,
#: ``to_go_m``, an event's ``t_s``), -1 for no leg or waypoint; ``command`` is absent
#: without output; ``request`` is the request's JSON text (``null``: none).
COMMAND_MESSAGE = Message("missionkit.Command", (
    Field(1, "tick", TYPE_FIXED64), Field(2, "mode", TYPE_STRING),
    Field(3, "command", TYPE_MESSAGE, message=_THRUST), Field(4, "desired_rad", TYPE_DOUBLE),
    Field(5, "desired_speed_mps", TYPE_DOUBLE), Field(6, "cross_track_m", TYPE_DOUBLE),
    Field(7, "to_go_m", TYPE_DOUBLE), Field(8, "leg", TYPE_INT64),
    Field(9, "events", TYPE_MESSAGE, True, _EVENT), Field(10, "request", TYPE_STRING),
    Field(11, "t_s", TYPE_DOUBLE)),
    (_THRUST, _EVENT))
#: The ``/state`` message: ``tick``, ``t_s`` and the active state after the tick, written
#: at the first tick and at each tick whose state differs from the last one's.
STATE_MESSAGE = Message("missionkit.State", (
    Field(1, "tick", TYPE_FIXED64), Field(2, "t_s", TYPE_DOUBLE), Field(3, "state", TYPE_STRING)))
#: The protobuf messages with nested fields by schema name.
PROTO_MESSAGES: dict[str, Message] = {
    m.name: m for m in (TRACKS_MESSAGE, COMMAND_MESSAGE, STATE_MESSAGE)}

_NUM = {"type": "number"}
_NUM_OR_NULL = {"type": ["number", "null"]}
_TICK = {"tick": {"type": "integer", "description": "control tick index"},
         "t_s": {**_NUM, "description": "run clock, s"}}


def _schema(title: str, properties: dict[str, Any], required: Sequence[str]) -> dict[str, Any]:
    return {"title": title, "type": "object", "properties": properties,
            "required": list(required)}


#: JSON Schema of each JSON ``missionkit.*`` channel (the per-tick ones are protobuf).
JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    "missionkit.Run": _schema(
        "missionkit.Run",
        {"format": {"type": "integer"}, "mission": {"type": "string"},
         "world": {"type": "string"}, "vessel": {"type": "string"},
         "seed": {"type": "integer"}, "files": {"type": "object"},
         "objects": {"type": "array"}, "control_dt_s": _NUM},
        ("format", "mission", "seed"),
    ),
}
