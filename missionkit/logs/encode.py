"""Message encoders of the run logs, shared by the simulated and the onboard writers.

Each returns the bytes (or JSON text) of one message; none touches a file. The
protobuf messages are packed by hand (:mod:`missionkit.logs.wire`, a few microseconds a
tick): ``/nav``, ``/truth`` and ``/tracks`` against their layouts in
:mod:`missionkit.logs.schemas`, and Foxglove's ``FrameTransforms`` and ``LocationFix``
against the field numbers of Foxglove's schemas (building them as SDK objects cost more
than the rest of a tick's log). Doubles go in as they are and the JSON messages
(``/command``, ``/state``) hold the exact floats (Python's shortest round-trip
``repr``), so a replay reads back bit for bit what the engine and the autopilot got.
"""

from __future__ import annotations

import dataclasses
import json
import math
import struct
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from missionkit.guidance.mixing import CtrlCommand
from missionkit.guidance.state import NavState
from missionkit.links.liveview import MAP_TO_LOCAL_QUATERNION, pose_quaternion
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
    "encode_command",
    "encode_location_fix",
    "encode_nav",
    "encode_output",
    "encode_request",
    "encode_state",
    "encode_tf",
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


_FIX = struct.Struct("<BdBdBdBd")


def _frames(parent: str, child: str) -> bytes:
    return pb_bytes(2, parent.encode()) + pb_bytes(3, child.encode())


#: ``parent_frame_id`` and ``child_frame_id`` fields of the log's transforms.
MAP_LOCAL = _frames("map", "local")
LOCAL_BASE = _frames("local", "base_link")
LOCAL_TRUTH = _frames("local", "truth")
#: The ``frame_id`` field of a ``/gnss`` fix.
BASE_LINK_FRAME = pb_bytes(7, b"base_link")


# translation (field 4, Vector3) and rotation (field 5, Quaternion) of a FrameTransform
_POSE = struct.Struct("<2sBdBdBd2sBdBdBdBd")
_T_HEAD = b"\x22\x1b"
_R_HEAD = b"\x2a\x24"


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
    head = b"\x0a" + varint(len(stamp)) + stamp + frames
    return (b"\x0a" + varint(len(head) + _POSE.size) + head
            + _POSE.pack(_T_HEAD, 0x09, x, 0x11, y, 0x19, 0.0,
                         _R_HEAD, 0x09, q[0], 0x11, q[1], 0x19, q[2], 0x21, q[3]))


def static_transform() -> bytes:
    """The fixed ``map`` -> ``local`` transform (time 0), first in each ``/tf`` message."""
    return encode_transform(b"", MAP_LOCAL, 0.0, 0.0, MAP_TO_LOCAL_QUATERNION)


_STATIC_TF = static_transform()


def encode_tf(stamp: bytes, nav: NavState | None, x_m: float, y_m: float,
              psi_rad: float) -> bytes:
    """The ``/tf`` message of a tick: ``map`` -> ``local``, ``local`` -> ``base_link``
    (the INS pose with roll and pitch; left out without a solution), ``local`` ->
    ``truth`` (the true pose ``x_m``, ``y_m``, heading ``psi_rad``).

    Args:
        stamp: :func:`~missionkit.logs.wire.pb_timestamp` of the log time.
        nav: The INS solution, or None.
        x_m: True north position.
        y_m: True east position.
        psi_rad: True heading.
    """
    stamp_field = b"\x0a" + varint(len(stamp)) + stamp
    half = 0.5 * psi_rad
    truth = _POSE.pack(_T_HEAD, 0x09, x_m, 0x11, y_m, 0x19, 0.0,
                       _R_HEAD, 0x09, 0.0, 0x11, 0.0, 0x19, math.sin(half), 0x21, math.cos(half))
    size = varint(len(stamp_field) + len(LOCAL_TRUTH) + _POSE.size)
    if nav is None:
        return _STATIC_TF + b"\x0a" + size + stamp_field + LOCAL_TRUTH + truth
    q = pose_quaternion(nav.heading_rad, nav.pitch_rad, nav.roll_rad)
    base = _POSE.pack(_T_HEAD, 0x09, nav.x_m, 0x11, nav.y_m, 0x19, 0.0,
                      _R_HEAD, 0x09, q[0], 0x11, q[1], 0x19, q[2], 0x21, q[3])
    return b"".join((_STATIC_TF, b"\x0a", varint(len(stamp_field) + len(LOCAL_BASE) + _POSE.size),
                     stamp_field, LOCAL_BASE, base, b"\x0a", size, stamp_field, LOCAL_TRUTH,
                     truth))


def encode_location_fix(stamp: bytes, frame_id: bytes, lat: float, lon: float, alt: float,
                        heading_rad: float) -> bytes:
    """A ``foxglove.LocationFix`` (no covariance: type unknown)."""
    return (b"\x32" + varint(len(stamp)) + stamp + frame_id
            + _FIX.pack(0x09, lat, 0x11, lon, 0x19, alt, 0x51, heading_rad))


# -- /tracks (protobuf missionkit.Tracks) --------------------------------------------

_TICK = struct.Struct("<BQ")
# x_m 3, y_m 4, sigma_m 5, last_detection_t_s 6 (doubles), confirmed 7 (bool), size_m 8
_TRACK_TAIL = struct.Struct("<BdBdBdBdBBBd")
_TRACK_PREFIXES: dict[tuple[int, str | None], bytes] = {}


def _track_prefix(track_id: int, colour: str | None) -> bytes:
    """A ``Track``'s framing (field 2 of ``Tracks``), ``id`` and ``colour`` (absent: None)."""
    key = (track_id, colour)
    prefix = _TRACK_PREFIXES.get(key)
    if prefix is None:
        head = b"\x08" + varint(int(track_id)) + (pb_bytes(2, colour.encode()) if colour else b"")
        prefix = b"\x12" + varint(len(head) + _TRACK_TAIL.size) + head
        if len(_TRACK_PREFIXES) < 4096:
            _TRACK_PREFIXES[key] = prefix
    return prefix


def encode_tracks(tick: int, tracks: Sequence[TrackedObject]) -> bytes:
    """The ``/tracks`` message (protobuf ``missionkit.Tracks``): the engine's tracks, exact.

    Every field of a track is written but a colour of None (and an empty one), which
    reads back as None; NaN and infinities are kept.
    """
    pack = _TRACK_TAIL.pack
    parts = [_TICK.pack(0x09, tick)]
    for o in tracks:
        parts.append(_track_prefix(o.id, o.colour))
        parts.append(pack(0x19, o.x_m, 0x21, o.y_m, 0x29, o.sigma_m, 0x31,
                          o.last_detection_t_s, 0x38, 1 if o.confirmed else 0, 0x41, o.size_m))
    return b"".join(parts)


# -- /command and /state (protobuf missionkit.Command, missionkit.State) --------------

_NAN = math.nan
_STRINGS: dict[tuple[int, str], bytes] = {}


def _string_field(number: int, text: str) -> bytes:
    """A string field, kept for the texts that repeat (modes, states, requests)."""
    key = (number, text)
    field = _STRINGS.get(key)
    if field is None:
        field = pb_bytes(number, text.encode())
        if len(_STRINGS) < 4096:
            _STRINGS[key] = field
    return field


_STATE_HEAD = struct.Struct("<BQBd")


def encode_state(tick: int, t_s: float, state: str) -> bytes:
    """The ``/state`` message (protobuf ``missionkit.State``): the active state after a tick."""
    return _STATE_HEAD.pack(0x09, tick, 0x11, t_s) + _string_field(3, state)


_CTRL_HEAD = _string_field(1, "CtrlCommand")
_DIFF_HEAD = _string_field(1, "DiffCommand")
_THRUST = struct.Struct("<BdBd")
# desired_rad 4, desired_speed_mps 5, cross_track_m 6, to_go_m 7
_GUIDANCE = struct.Struct("<BdBdBdBd")
_NO_LEG = b"\x40" + varint(-1)
_NO_OUTPUT = _GUIDANCE.pack(0x21, _NAN, 0x29, 0.0, 0x31, _NAN, 0x39, _NAN) + _NO_LEG
_EVENT_TAIL = struct.Struct("<Bd")


_INTS: dict[tuple[int, int], bytes] = {}


def _int_field(number: int, value: int) -> bytes:
    """A varint field, kept for the small numbers that repeat (legs, priorities)."""
    key = (number, value)
    field = _INTS.get(key)
    if field is None:
        field = varint(number << 3) + varint(value)
        if len(_INTS) < 4096:
            _INTS[key] = field
    return field


def _event(e: Any) -> bytes:
    body = (_string_field(1, str(e.kind)) + _EVENT_TAIL.pack(0x11, e.t_s)
            + _int_field(3, -1 if e.waypoint_index is None else int(e.waypoint_index)))
    return b"\x4a" + varint(len(body)) + body


_last_request = ("null", pb_bytes(10, b"null"))
_TICK_TIME = struct.Struct("<BQBd")


def encode_command(tick: int, t_s: float, output: Any, request_json: str) -> bytes:
    """The ``/command`` message (protobuf ``missionkit.Command``) of one tick.

    The same content as :func:`encode_output`'s JSON, which
    :func:`~missionkit.logs.read.read_run` gives back for either (see
    :data:`~missionkit.logs.schemas.COMMAND_MESSAGE` for None and the absent values).

    Args:
        tick: Control tick index.
        t_s: Run clock of the tick.
        output: The :class:`~missionkit.guidance.autopilot.AutopilotOutput`, or None (no
            solution, zero thrust).
        request_json: :func:`encode_request` of the tick's request.
    """
    global _last_request
    head = _TICK_TIME.pack(0x09, tick, 0x59, t_s)  # tick 1, t_s 11
    if request_json is not _last_request[0]:  # the recorder hands the same text on
        _last_request = (request_json, pb_bytes(10, request_json.encode()))
    request = _last_request[1]
    if output is None:
        return head + _string_field(2, "none") + _NO_OUTPUT + request
    cmd = output.command
    if cmd.__class__ is CtrlCommand:
        thrust = _CTRL_HEAD + _THRUST.pack(0x11, cmd.speed, 0x19, cmd.turn)
    else:
        thrust = _DIFF_HEAD + _THRUST.pack(0x21, cmd.left, 0x29, cmd.right)
    thrust += _int_field(6, cmd.priority)
    desired, cross, to_go = output.desired_rad, output.cross_track_m, output.to_go_m
    leg = output.leg_index
    return b"".join((
        head, _string_field(2, output.mode), b"\x1a", varint(len(thrust)), thrust,
        _GUIDANCE.pack(0x21, _NAN if desired is None else desired,
                       0x29, output.desired_speed_mps, 0x31, _NAN if cross is None else cross,
                       0x39, _NAN if to_go is None else to_go),
        _NO_LEG if leg is None else _int_field(8, leg),
        b"".join(map(_event, output.events)) if output.events else b"",
        request))


# -- JSON: the guidance request, and the /command of format 1 ---------------------------


def encode_request(request: object) -> str:
    """A guidance request as JSON: ``type`` and every field (``null`` for none).

    The text of ``json.dumps(plain(request), separators=(",", ":"))``
    (:func:`missionkit.plain.plain`), written directly: a plan's waypoints made it a
    tenth of a track-level trial's log.
    """
    return _json(request)


_HEADS: dict[type, tuple[str, tuple[tuple[str, str], ...]]] = {}


def _json(value: Any) -> str:
    cls: type = value.__class__
    if cls is float:
        return repr(value) if value - value == 0.0 else "null"
    if cls is tuple or cls is list:
        return "[" + ",".join([_json(v) for v in value]) + "]"
    if value is None:
        return "null"
    if cls is bool:
        return "true" if value else "false"
    if cls is int or cls is str:
        return json.dumps(value)
    head = _HEADS.get(cls)
    if head is None and hasattr(cls, "__dataclass_fields__"):
        head = _HEADS[cls] = (f'{{"type":{json.dumps(cls.__name__)}',
                              tuple((f.name, f',{json.dumps(f.name)}:')
                                    for f in dataclasses.fields(cls)))
    if head is not None:
        return head[0] + "".join([key + _json(getattr(value, name))
                                  for name, key in head[1]]) + "}"
    return json.dumps(plain(value), separators=(",", ":"))  # mappings, subclasses, others


def encode_output(tick: int, output: Any, request_json: str) -> str:
    """The ``/command`` message of one tick as format 1's JSON (``output`` None: none).

    :func:`~missionkit.logs.read.read_run` gives a format-2 log's ``/command``
    (:func:`encode_command`) back as this JSON decoded, so a replay compares its own
    decisions, encoded here, with the recording.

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
