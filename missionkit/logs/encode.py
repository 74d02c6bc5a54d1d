"""Message encoders of the run logs, shared by the simulated and the onboard writers.

Each returns the bytes (or JSON text) of one message; none touches a file. The
protobuf messages are packed by hand (:mod:`missionkit.logs.wire`): ``/nav`` and
``/truth`` against their flat records, and Foxglove's ``FrameTransforms`` and
``LocationFix`` against the field numbers of Foxglove's schemas (building them as SDK
objects cost more than the rest of a tick's log). The JSON messages hold the exact
floats (Python's shortest round-trip ``repr``), so a replay reads back bit for bit what
the engine and the autopilot got.
"""

from __future__ import annotations

import json
import math
import struct
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from missionkit.guidance.mixing import CtrlCommand
from missionkit.guidance.state import NavState
from missionkit.links.liveview import MAP_TO_LOCAL_QUATERNION
from missionkit.logs.schemas import NAV_PROTO, TRUTH_PROTO
from missionkit.logs.wire import pb_bytes, varint
from missionkit.plain import plain

if TYPE_CHECKING:
    from missionkit.perception.types import TrackedObject

__all__ = [
    "BASE_LINK_FRAME",
    "LOCAL_BASE",
    "LOCAL_TRUTH",
    "MAP_LOCAL",
    "StateEncoder",
    "TracksEncoder",
    "encode_location_fix",
    "encode_nav",
    "encode_output",
    "encode_request",
    "encode_tracks",
    "encode_transform",
    "encode_truth",
    "num",
    "static_transform",
    "time_ns",
]


def time_ns(t_s: float) -> int:
    """Log time of a run-clock time: nanoseconds, never negative."""
    return max(0, round(t_s * 1e9))


def num(v: float | None) -> str:
    """A number as exact JSON text (shortest round-trip repr); ``null`` for None/NaN/inf."""
    if v is None:
        return "null"
    if v.__class__ is not float:
        v = float(v)
    return repr(v) if v - v == 0.0 else "null"


_MEMO: dict[float, str] = {}
_MODES: dict[str, str] = {}


def _rep(v: float) -> str:
    """``num`` memoised: for values that repeat (saturated turns, set speeds)."""
    if not v:
        return num(v)  # 0.0 and -0.0 are equal keys but not the same float
    text = _MEMO.get(v)
    if text is None:
        text = num(v)
        if len(_MEMO) < 4096:
            _MEMO[v] = text
    return text


# -- protobuf: /nav, /truth and Foxglove's per-tick messages ----------------------------

_NAV_PACK = NAV_PROTO.struct.pack
_TRUTH_PACK = TRUTH_PROTO.struct.pack


def encode_nav(tick: int, nav: NavState) -> bytes:
    """The ``/nav`` message (protobuf ``missionkit.NavState``): every field, exact."""
    n = nav
    return _NAV_PACK(0x09, tick, 0x11, n.t_s, 0x19, n.x_m, 0x21, n.y_m, 0x29, n.heading_rad,
                     0x31, n.course_rad, 0x39, n.sog_mps, 0x41, n.yaw_rate_rps, 0x49, n.roll_rad,
                     0x51, n.pitch_rad, 0x59, n.u_mps, 0x61, n.v_mps)


def encode_truth(tick: int, x_m: float, y_m: float, heading_rad: float) -> bytes:
    """The ``/truth`` message (protobuf ``missionkit.Truth``); the heading is wrapped."""
    return _TRUTH_PACK(0x09, tick, 0x11, x_m, 0x19, y_m, 0x21,
                       math.remainder(heading_rad, math.tau))


_V3 = struct.Struct("<BdBdBd")
_QUAT = struct.Struct("<BdBdBdBd")
_FIX = struct.Struct("<BdBdBdBd")


def _frames(parent: str, child: str) -> bytes:
    return pb_bytes(2, parent.encode()) + pb_bytes(3, child.encode())


#: ``parent_frame_id`` and ``child_frame_id`` fields of the log's transforms.
MAP_LOCAL = _frames("map", "local")
LOCAL_BASE = _frames("local", "base_link")
LOCAL_TRUTH = _frames("local", "truth")
#: The ``frame_id`` field of a ``/gnss`` fix.
BASE_LINK_FRAME = pb_bytes(7, b"base_link")


def encode_transform(stamp: bytes, frames: bytes, x: float, y: float,
                     q: tuple[float, float, float, float]) -> bytes:
    """One ``foxglove.FrameTransform`` inside a ``FrameTransforms`` (field 1, framed).

    Args:
        stamp: :func:`~missionkit.logs.wire.pb_timestamp` of the log time.
        frames: The frame-id fields (:data:`LOCAL_BASE`...).
        x: Translation x (z is 0).
        y: Translation y.
        q: Rotation ``(x, y, z, w)``.
    """
    body = (b"\x0a" + varint(len(stamp)) + stamp + frames
            + b"\x22\x1b" + _V3.pack(0x09, x, 0x11, y, 0x19, 0.0)
            + b"\x2a\x24" + _QUAT.pack(0x09, q[0], 0x11, q[1], 0x19, q[2], 0x21, q[3]))
    return b"\x0a" + varint(len(body)) + body


def static_transform() -> bytes:
    """The fixed ``map`` -> ``local`` transform (time 0), first in each ``/tf`` message."""
    return encode_transform(b"", MAP_LOCAL, 0.0, 0.0, MAP_TO_LOCAL_QUATERNION)


def encode_location_fix(stamp: bytes, frame_id: bytes, lat: float, lon: float, alt: float,
                        heading_rad: float) -> bytes:
    """A ``foxglove.LocationFix`` (no covariance: type unknown)."""
    return (b"\x32" + varint(len(stamp)) + stamp + frame_id
            + _FIX.pack(0x09, lat, 0x11, lon, 0x19, alt, 0x51, heading_rad))


# -- JSON: /tracks, /command, /state --------------------------------------------------


def _track(o: TrackedObject) -> str:
    colour = "null" if o.colour is None else json.dumps(o.colour)
    return (f'{{"id":{int(o.id)},"colour":{colour},"x_m":{num(o.x_m)},"y_m":{num(o.y_m)},'
            f'"sigma_m":{num(o.sigma_m)},"confirmed":{"true" if o.confirmed else "false"},'
            f'"size_m":{num(o.size_m)},"last_detection_t_s":{num(o.last_detection_t_s)}}}')


def encode_tracks(tick: int, tracks: Sequence[TrackedObject]) -> str:
    """The ``/tracks`` message: the tracks the engine got, exact."""
    return f'{{"tick":{tick},"tracks":[{",".join(map(_track, tracks))}]}}'


class TracksEncoder:
    """:func:`encode_tracks` for a run's stream of ticks, as bytes, with a text cache.

    A perfect or slowly changing track differs from the last tick's only in its
    detection time, mostly this tick's: the rest of its text is kept.
    """

    def __init__(self) -> None:
        self._heads: dict[tuple[Any, ...], str] = {}

    def encode(self, tick: int, t_s: float, t_text: str,
               tracks: Sequence[TrackedObject]) -> bytes:
        """The ``/tracks`` message of a tick at ``t_s`` (``t_text``: its ``repr``)."""
        cache = self._heads
        parts = []
        for o in tracks:
            key = (o.id, o.colour, o.x_m, o.y_m, o.sigma_m, o.confirmed, o.size_m)
            head = cache.get(key)
            if head is None:
                if len(cache) > 4096:
                    cache.clear()
                colour = "null" if o.colour is None else json.dumps(o.colour)
                head = cache[key] = (
                    f'{{"id":{int(o.id)},"colour":{colour},"x_m":{num(o.x_m)},'
                    f'"y_m":{num(o.y_m)},"sigma_m":{num(o.sigma_m)},'
                    f'"confirmed":{"true" if o.confirmed else "false"},'
                    f'"size_m":{num(o.size_m)},"last_detection_t_s":')
            seen = o.last_detection_t_s
            parts.append(head + (t_text if seen == t_s and seen.__class__ is float
                                 else num(seen)) + "}")
        return f'{{"tick":{tick},"tracks":[{",".join(parts)}]}}'.encode()


class StateEncoder:
    """The ``/state`` message of a tick, with the text before the tick index kept."""

    def __init__(self) -> None:
        self._heads: dict[str, str] = {}

    def encode(self, state: str, tick: int, t_text: str) -> bytes:
        """The message of ``state`` at ``tick`` (``t_text``: the ``repr`` of its time)."""
        head = self._heads.get(state)
        if head is None:
            head = self._heads[state] = f'{{"state":{json.dumps(state)},"tick":'
        return f'{head}{tick},"t_s":{t_text}}}'.encode()


def encode_request(request: object) -> str:
    """A guidance request as JSON: ``type`` and every field (``null`` for none)."""
    return json.dumps(plain(request), separators=(",", ":"))


def encode_output(tick: int, output: Any, request_json: str) -> str:
    """The ``/command`` message of one tick (``output`` None: no solution, zero thrust).

    Args:
        tick: Control tick index.
        output: The :class:`~missionkit.guidance.autopilot.AutopilotOutput`, or None.
        request_json: :func:`encode_request` of the tick's request.
    """
    head = f'{{"tick":{tick},'
    if output is None:
        return (head + '"mode":"none","command":null,'
                '"desired_rad":null,"desired_speed_mps":0.0,"cross_track_m":null,'
                f'"to_go_m":null,"leg":null,"events":[],"request":{request_json}}}')
    cmd = output.command
    if cmd.__class__ is CtrlCommand:
        command = (f'{{"type":"CtrlCommand","speed":{_rep(cmd.speed)},'
                   f'"turn":{_rep(cmd.turn)},"priority":{cmd.priority}}}')
    else:
        command = (f'{{"type":"DiffCommand","left":{_rep(cmd.left)},"right":{_rep(cmd.right)},'
                   f'"priority":{cmd.priority}}}')
    events = ",".join(f'[{json.dumps(str(e.kind))},{num(e.t_s)},'
                      f'{"null" if e.waypoint_index is None else int(e.waypoint_index)}]'
                      for e in output.events) if output.events else ""
    leg = "null" if output.leg_index is None else str(int(output.leg_index))
    mode = _MODES.get(output.mode)
    if mode is None:
        mode = _MODES.setdefault(output.mode, json.dumps(output.mode))
    return (head + f'"mode":{mode},"command":{command},'
            f'"desired_rad":{num(output.desired_rad)},'
            f'"desired_speed_mps":{_rep(output.desired_speed_mps)},'
            f'"cross_track_m":{num(output.cross_track_m)},"to_go_m":{num(output.to_go_m)},'
            f'"leg":{leg},"events":[{events}],"request":{request_json}}}')
