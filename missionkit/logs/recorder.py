"""The MCAP log of a simulated run: a :class:`~missionkit.simrun.run.RunRecorder`.

    recorder = McapRecorder("runs/task3_rescue-0/run.mcap")
    run = run_simulation("missions/task3_rescue.yaml", "worlds/task3_demo.yaml",
                         seed=0, recorder=recorder)

The file opens in Foxglove with no layout: Foxglove's well-known schemas (protobuf,
through foxglove-sdk; the per-tick ``/tf`` and ``/gnss`` packed here against the SDK's
schemas, for speed) carry what its map, 3D, image and log panels show; flat protobuf
records carry the exact ``/nav`` and ``/truth``, and JSON channels (schema encoding
``jsonschema``) the rest, for the plot and raw message panels and for
:mod:`missionkit.logs.replay`. :data:`CHANNELS` lists them;
``docs/logs.md`` describes each. Log time is the simulated time in nanoseconds (the run
starts at the epoch), the same as each message's own timestamp.

Frames (as the live view's, :mod:`missionkit.links.liveview`): ``map`` is
east-north-up for Foxglove's z-up panels, ``local`` the mission's north-east-down frame
(a fixed rotation below ``map``), ``base_link`` the body frame from the INS solution
(x forward, y starboard, z down) and ``truth`` the true body pose of the simulator.

The JSON channels hold the exact floats (Python's shortest round-trip ``repr``), so a
replay reads back bit for bit what the engine and the autopilot got. The mission,
vessel and world files go in as attachments, so a log replays without them.
"""

from __future__ import annotations

import dataclasses
import json
import math
import struct
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.mixing import CtrlCommand
from missionkit.guidance.requests import FollowLegs
from missionkit.guidance.state import NavState
from missionkit.links.liveview import MAP_TO_LOCAL_QUATERNION, colour_rgba, pose_quaternion
from missionkit.plain import plain
from missionkit.simrun.run import CONTROL_DT_S, RunRecorder, TickRecord

if TYPE_CHECKING:
    from missionkit.engine.trace import StateChange
    from missionkit.mission.model import Mission
    from missionkit.perception.types import TrackedObject
    from missionkit.simrun.run import SimRun

__all__ = [
    "ATTACHMENT_MISSION",
    "ATTACHMENT_VESSEL",
    "ATTACHMENT_WORLD",
    "CHANNELS",
    "FORMAT_VERSION",
    "JSON_SCHEMAS",
    "NAV_PROTO",
    "SCENE_PERIOD_S",
    "TRUTH_PROTO",
    "McapLogError",
    "McapRecorder",
    "encode_nav",
    "encode_output",
    "encode_request",
    "encode_tracks",
    "time_ns",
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

#: Least time between two ``/scene`` updates while tracks only move.
SCENE_PERIOD_S = 0.5

ATTACHMENT_MISSION = "mission.yaml"
ATTACHMENT_VESSEL = "vessel.yaml"
ATTACHMENT_WORLD = "world.yaml"

_NAV_FIELDS = tuple(f.name for f in dataclasses.fields(NavState))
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


class McapLogError(RuntimeError):
    """The MCAP log cannot be written (foxglove-sdk missing, file not writable)."""


def time_ns(t_s: float) -> int:
    """Log time of a run-clock time: nanoseconds, never negative."""
    return max(0, round(t_s * 1e9))


def _num(v: float | None) -> str:
    """A number as exact JSON text (shortest round-trip repr); ``null`` for None/NaN/inf."""
    if v is None:
        return "null"
    if v.__class__ is not float:
        v = float(v)
    return repr(v) if v - v == 0.0 else "null"


_MEMO: dict[float, str] = {}
_MODES: dict[str, str] = {}


def _rep(v: float) -> str:
    """``_num`` memoised: for values that repeat (saturated turns, set speeds)."""
    if not v:
        return _num(v)  # 0.0 and -0.0 are equal keys but not the same float
    text = _MEMO.get(v)
    if text is None:
        text = _num(v)
        if len(_MEMO) < 4096:
            _MEMO[v] = text
    return text


class _ProtoRecord:
    """A flat protobuf message of a ``fixed64 tick`` and doubles, encoded by hand.

    Every field is written (proto3 readers accept explicit zeros), so one
    :class:`struct.Struct` packs a message: far cheaper than text for the exact floats
    of the per-tick channels, and decoded by any protobuf reader from the schema.
    """

    def __init__(self, name: str, fields: Sequence[str]) -> None:
        self.name = name
        self.fields = tuple(fields)
        self.struct = struct.Struct("<BQ" + "Bd" * len(self.fields))
        self.tags = tuple(((i + 2) << 3) | 1 for i in range(len(self.fields)))
        if len(self.fields) > 14:
            raise ValueError(f"{name}: at most 14 doubles (one-byte tags)")

    def descriptor_set(self) -> bytes:
        """The ``FileDescriptorSet`` of the message (the MCAP schema data).

        Written by hand (five descriptor fields), so the writer needs no protobuf runtime.
        """
        package, _, short = self.name.rpartition(".")
        # FieldDescriptorProto: name 1, number 3, label 4 (1 optional), type 5
        # (6 fixed64, 1 double)
        fields = [_pb_bytes(2, _pb_bytes(1, b"tick") + _pb_varint(3, 1) + _pb_varint(4, 1)
                            + _pb_varint(5, 6))]
        for i, field in enumerate(self.fields):
            fields.append(_pb_bytes(2, _pb_bytes(1, field.encode()) + _pb_varint(3, i + 2)
                                    + _pb_varint(4, 1) + _pb_varint(5, 1)))
        message = _pb_bytes(1, short.encode()) + b"".join(fields)  # DescriptorProto
        file = (_pb_bytes(1, f"{package}/{short}.proto".encode()) + _pb_bytes(2, package.encode())
                + _pb_bytes(4, message) + _pb_bytes(12, b"proto3"))  # FileDescriptorProto
        return _pb_bytes(1, file)  # FileDescriptorSet


def _varint(value: int) -> bytes:
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def _pb_varint(number: int, value: int) -> bytes:
    return _varint(number << 3) + _varint(value)


def _pb_bytes(number: int, data: bytes) -> bytes:
    return _varint((number << 3) | 2) + _varint(len(data)) + data


# Foxglove's FrameTransforms and LocationFix, the two per-tick Foxglove messages, are
# encoded by hand as well (field numbers of Foxglove's schemas; the SDK's own schemas
# go in the file): building them as SDK objects cost more than the rest of a tick's log.
_V3 = struct.Struct("<BdBdBd")
_QUAT = struct.Struct("<BdBdBdBd")
_FIX = struct.Struct("<BdBdBdBd")


def _pb_timestamp(ns: int) -> bytes:
    """A ``google.protobuf.Timestamp`` body of a time in nanoseconds."""
    sec, nsec = divmod(ns, 1_000_000_000)
    return (b"\x08" + _varint(sec) if sec else b"") + (b"\x10" + _varint(nsec) if nsec else b"")


def _frames(parent: str, child: str) -> bytes:
    return _pb_bytes(2, parent.encode()) + _pb_bytes(3, child.encode())


def _pb_transform(stamp: bytes, frames: bytes, x: float, y: float,
                 q: tuple[float, float, float, float]) -> bytes:
    """One ``foxglove.FrameTransform`` inside a ``FrameTransforms`` (field 1, framed)."""
    body = (b"\x0a" + _varint(len(stamp)) + stamp + frames
            + b"\x22\x1b" + _V3.pack(0x09, x, 0x11, y, 0x19, 0.0)
            + b"\x2a\x24" + _QUAT.pack(0x09, q[0], 0x11, q[1], 0x19, q[2], 0x21, q[3]))
    return b"\x0a" + _varint(len(body)) + body


def _pb_location_fix(stamp: bytes, frame_id: bytes, lat: float, lon: float, alt: float,
                    heading_rad: float) -> bytes:
    """A ``foxglove.LocationFix`` (no covariance: type unknown)."""
    return (b"\x32" + _varint(len(stamp)) + stamp + frame_id
            + _FIX.pack(0x09, lat, 0x11, lon, 0x19, alt, 0x51, heading_rad))


_MAP_LOCAL = _frames("map", "local")
_LOCAL_BASE = _frames("local", "base_link")
_LOCAL_TRUTH = _frames("local", "truth")
_BASE_LINK = _pb_bytes(7, b"base_link")


#: The ``/nav`` message: ``tick`` and every :class:`NavState` field, exact.
NAV_PROTO = _ProtoRecord("missionkit.NavState", _NAV_FIELDS)
#: The ``/truth`` message: ``tick`` and the true pose.
TRUTH_PROTO = _ProtoRecord("missionkit.Truth", ("x_m", "y_m", "heading_rad"))
_PROTO = {p.name: p for p in (NAV_PROTO, TRUTH_PROTO)}
_NAV_PACK = NAV_PROTO.struct.pack
_TRUTH_PACK = TRUTH_PROTO.struct.pack


def encode_nav(tick: int, nav: NavState) -> bytes:
    """The ``/nav`` message (protobuf ``missionkit.NavState``): every field, exact."""
    n = nav
    return _NAV_PACK(0x09, tick, 0x11, n.t_s, 0x19, n.x_m, 0x21, n.y_m, 0x29, n.heading_rad,
                     0x31, n.course_rad, 0x39, n.sog_mps, 0x41, n.yaw_rate_rps, 0x49, n.roll_rad,
                     0x51, n.pitch_rad, 0x59, n.u_mps, 0x61, n.v_mps)


def _track(o: TrackedObject) -> str:
    colour = "null" if o.colour is None else json.dumps(o.colour)
    return (f'{{"id":{int(o.id)},"colour":{colour},"x_m":{_num(o.x_m)},"y_m":{_num(o.y_m)},'
            f'"sigma_m":{_num(o.sigma_m)},"confirmed":{"true" if o.confirmed else "false"},'
            f'"size_m":{_num(o.size_m)},"last_detection_t_s":{_num(o.last_detection_t_s)}}}')


def encode_tracks(tick: int, tracks: Sequence[TrackedObject]) -> str:
    """The ``/tracks`` message: the tracks the engine got, exact."""
    return f'{{"tick":{tick},"tracks":[{",".join(map(_track, tracks))}]}}'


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
    events = ",".join(f'[{json.dumps(str(e.kind))},{_num(e.t_s)},'
                      f'{"null" if e.waypoint_index is None else int(e.waypoint_index)}]'
                      for e in output.events) if output.events else ""
    leg = "null" if output.leg_index is None else str(int(output.leg_index))
    mode = _MODES.get(output.mode)
    if mode is None:
        mode = _MODES.setdefault(output.mode, json.dumps(output.mode))
    return (head + f'"mode":{mode},"command":{command},'
            f'"desired_rad":{_num(output.desired_rad)},'
            f'"desired_speed_mps":{_rep(output.desired_speed_mps)},'
            f'"cross_track_m":{_num(output.cross_track_m)},"to_go_m":{_num(output.to_go_m)},'
            f'"leg":{leg},"events":[{events}],"request":{request_json}}}')


def _file_text(path: str | None) -> bytes | None:
    if not path:
        return None
    try:
        return Path(path).read_bytes()
    except OSError:
        return None


class McapRecorder(RunRecorder):
    """Writes a simulated run to an MCAP file (see the module docstring).

    Args:
        path: The ``.mcap`` file to write (replaced if it exists; folders are made), or
            a function of the run giving it (called in :meth:`begin`, when the run's
            mission name is known).
        autopilot_overrides: The ``autopilot_overrides`` given to ``run_simulation``,
            recorded so a replay builds the same autopilot.
        batch_ticks: Ticks buffered before they are written (the ``/gnss`` fixes'
            geodetic conversion runs once per batch; sensor frames go out at once).
        jpeg_quality: JPEG quality of the ``/camera`` images (1-100).
        camera_period_s: Least simulated time between two ``/camera`` images (0: every
            new frame). A 1280 x 720 JPEG is about 45 kB.
        lidar_period_s: Least simulated time between two ``/lidar`` clouds (0: every
            new scan). A scan of 25,000 points is about 300 kB.
        compression: ``"zstd"`` (default), ``"lz4"`` or ``"none"``.

    Raises:
        McapLogError: A bad argument.
    """

    def __init__(self, path: str | Path | Callable[[SimRun], Path], *,
                 autopilot_overrides: Mapping[str, Any] | None = None, batch_ticks: int = 100,
                 jpeg_quality: int = 85, compression: str = "zstd",
                 camera_period_s: float = 1.0, lidar_period_s: float = 2.0) -> None:
        if not (isinstance(batch_ticks, int) and batch_ticks >= 1):
            raise McapLogError(
                f"McapRecorder: batch_ticks must be an int >= 1, got {batch_ticks!r}")
        if not (isinstance(jpeg_quality, int) and 1 <= jpeg_quality <= 100):
            raise McapLogError(f"McapRecorder: jpeg_quality must be 1-100, got {jpeg_quality!r}")
        if compression not in ("zstd", "lz4", "none"):
            raise McapLogError(
                f"McapRecorder: compression must be zstd, lz4 or none, got {compression!r}")
        self._path_of = path if callable(path) else None
        self.path = Path(path) if not callable(path) else Path()
        self.autopilot_overrides = dict(autopilot_overrides or {})
        self.batch_ticks = batch_ticks
        self.jpeg_quality = jpeg_quality
        for name, period in (("camera_period_s", camera_period_s),
                             ("lidar_period_s", lidar_period_s)):
            if not (isinstance(period, int | float) and math.isfinite(period) and period >= 0):
                raise McapLogError(f"McapRecorder: {name} must be finite and >= 0, "
                                   f"got {period!r}")
        self._period_ns = {"camera": round(camera_period_s * 1e9),
                           "lidar": round(lidar_period_s * 1e9)}
        self._frame_ns: dict[str, int] = {}
        self.compression = compression
        self.ticks = 0
        self._writer: Any = None
        self._context: Any = None
        self._ch: dict[str, Any] = {}
        self._frame: LocalFrame | None = None
        self._alt_m = 0.0
        self._fixes: list[tuple[int, bytes, float, float, float]] = []
        self._batch: list[TickRecord] = []
        self._last_request: object = object()
        self._last_request_json = "null"
        self._scene_key: object = None
        # the frames last written (kept alive, so `is` tells a new frame from the same one)
        self._last_frames: dict[str, Any] = {}
        self._objects: tuple[Any, ...] = ()
        self._static_tf: Any = None
        self._fm: Any = None
        self._state_heads: dict[str, str] = {}
        self._track_text: dict[tuple[Any, ...], str] = {}
        self._scene_t_s = -math.inf
        self._scene_moved: tuple[Any, ...] = ()

    @property
    def is_open(self) -> bool:
        """The file is being written (between :meth:`begin` and :meth:`close`)."""
        return self._writer is not None

    # -- the recorder interface -----------------------------------------------------

    def begin(self, run: SimRun, mission: Mission) -> None:
        """Open the file, write the run's description and attachments."""
        try:
            import foxglove
            from foxglove import channels as fc
            from foxglove import messages as fm
            from foxglove.mcap import MCAPCompression, MCAPWriteOptions
        except ImportError as exc:
            raise McapLogError("the MCAP log needs foxglove-sdk: pip install "
                               "'missionkit[logs]'") from exc
        if self._path_of is not None:
            self.path = Path(self._path_of(run))
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise McapLogError(f"{self.path}: cannot write the MCAP log: {exc}") from None
        compression = {"zstd": MCAPCompression.Zstd, "lz4": MCAPCompression.Lz4,
                       "none": None}[self.compression]
        options = MCAPWriteOptions(compression=compression, profile="",
                                   compression_threads=0, compression_level=1)
        context = foxglove.Context()
        try:
            writer = foxglove.open_mcap(self.path, allow_overwrite=True, context=context,
                                        writer_options=options)
        except Exception as exc:
            raise McapLogError(f"{self.path}: cannot write the MCAP log: {exc}") from exc
        self._context, self._writer, self._fm = context, writer, fm
        kinds = {"foxglove.SceneUpdate": fc.SceneUpdateChannel,
                 "foxglove.PointCloud": fc.PointCloudChannel,
                 "foxglove.CompressedImage": fc.CompressedImageChannel,
                 "foxglove.Log": fc.LogChannel}
        for topic, name in CHANNELS.items():
            if name in kinds:
                self._ch[topic] = kinds[name](topic, context=context)
            elif name in ("foxglove.LocationFix", "foxglove.FrameTransforms"):
                sdk = fm.LocationFix if name == "foxglove.LocationFix" else fm.FrameTransforms
                self._ch[topic] = foxglove.Channel(topic, schema=sdk.get_schema(),
                                                   message_encoding="protobuf",
                                                   context=context).base
            elif name in _PROTO:
                schema = foxglove.Schema(name=name, encoding="protobuf",
                                         data=_PROTO[name].descriptor_set())
                self._ch[topic] = foxglove.Channel(topic, schema=schema,
                                                   message_encoding="protobuf",
                                                   context=context).base
            else:
                schema = foxglove.Schema(name=name, encoding="jsonschema",
                                         data=json.dumps(JSON_SCHEMAS[name]).encode())
                self._ch[topic] = foxglove.Channel(topic, schema=schema, message_encoding="json",
                                                   context=context).base
        origin = mission.origin
        self._frame = LocalFrame(origin.lat, origin.lon, origin.alt)
        self._alt_m = float(origin.alt)
        self._objects = tuple(run.objects)
        description = {
            "format": FORMAT_VERSION, "mission": run.mission, "world": run.world,
            "vessel": run.vessel, "seed": run.seed, "files": dict(run.files),
            "perception": run.perception,
            "origin": {"lat": origin.lat, "lon": origin.lon, "alt": origin.alt},
            "hull": {"length_m": run.hull_length_m, "beam_m": run.hull_beam_m},
            "objects": [o.model_dump() for o in run.objects],
            "control_dt_s": CONTROL_DT_S,
            "autopilot_overrides": plain(self.autopilot_overrides),
        }
        self._ch["/run"].log(json.dumps(description).encode(), 0, None)
        writer.write_metadata("missionkit.run", {
            k: v if isinstance(v, str) else json.dumps(v) for k, v in description.items()
        })
        for key, name in (("mission", ATTACHMENT_MISSION), ("vessel", ATTACHMENT_VESSEL),
                          ("world", ATTACHMENT_WORLD)):
            data = _file_text(run.files.get(key))
            if data is not None:
                writer.attach(log_time=0, create_time=0, name=name,
                              media_type="application/yaml", data=data)
        self._static_tf = _pb_transform(b"", _MAP_LOCAL, 0.0, 0.0, MAP_TO_LOCAL_QUATERNION)

    def tick(self, record: TickRecord) -> None:
        """Take one control tick (written with its batch: see ``batch_ticks``)."""
        if self._writer is None:
            return
        if record.frames:
            # the perception model reuses its frames dict: the sensor frames go out now
            self._sensor_frames(record.frames, time_ns(record.t_s))
        if not isinstance(record.tracks, tuple):
            record = dataclasses.replace(record, tracks=tuple(record.tracks))
        self._batch.append(record)
        if len(self._batch) >= self.batch_ticks:
            self._write_batch()

    def _write_batch(self) -> None:
        # One batch at a time: the same code on many ticks in a row runs much faster
        # than interleaved with the simulator's (measured: about half the cost).
        batch, self._batch = self._batch, []
        for record in batch:
            self._write_tick(record)
        self._flush_fixes()

    def _write_tick(self, record: TickRecord) -> None:
        k = self.ticks
        self.ticks += 1
        t = record.t_s
        t_text = repr(t)
        ns = time_ns(t)
        ch = self._ch
        nav = record.nav
        st = record.truth
        stamp = _pb_timestamp(ns)
        truth_tf = _pb_transform(stamp, _LOCAL_TRUTH, st.x_m, st.y_m,
                                pose_quaternion(st.psi_rad))
        if nav is not None:
            ch["/nav"].log(encode_nav(k, nav), ns, None)
            self._fixes.append((ns, stamp, nav.x_m, nav.y_m, nav.heading_rad))
            nav_tf = _pb_transform(stamp, _LOCAL_BASE, nav.x_m, nav.y_m,
                                  pose_quaternion(nav.heading_rad, nav.pitch_rad, nav.roll_rad))
            ch["/tf"].log(self._static_tf + nav_tf + truth_tf, ns, None)
        else:
            ch["/tf"].log(self._static_tf + truth_tf, ns, None)
        ch["/tracks"].log(self._tracks_json(k, t, t_text, record.tracks), ns, None)
        request = record.request
        if request is not self._last_request:
            self._last_request = request
            self._last_request_json = encode_request(request)
        ch["/command"].log(encode_output(k, record.output, self._last_request_json).encode(),
                           ns, None)
        ch["/state"].log(self._state_json(record.state, k, t_text), ns, None)
        ch["/truth"].log(_TRUTH_PACK(0x09, k, 0x11, st.x_m, 0x19, st.y_m, 0x21,
                                     math.remainder(st.psi_rad, math.tau)), ns, None)
        for tr in record.transitions:
            self._log_transition(tr)
        self._scene(record, t, ns)

    def _state_json(self, state: str, tick: int, t_text: str) -> bytes:
        head = self._state_heads.get(state)
        if head is None:
            head = self._state_heads[state] = f'{{"state":{json.dumps(state)},"tick":'
        return f'{head}{tick},"t_s":{t_text}}}'.encode()

    def _tracks_json(self, tick: int, t_s: float, t_text: str,
                     tracks: Sequence[TrackedObject]) -> bytes:
        # A perfect or slowly changing track differs from the last tick's only in its
        # detection time, mostly this tick's: the rest of its text is kept.
        cache = self._track_text
        parts = []
        for o in tracks:
            key = (o.id, o.colour, o.x_m, o.y_m, o.sigma_m, o.confirmed, o.size_m)
            head = cache.get(key)
            if head is None:
                if len(cache) > 4096:
                    cache.clear()
                colour = "null" if o.colour is None else json.dumps(o.colour)
                head = cache[key] = (
                    f'{{"id":{int(o.id)},"colour":{colour},"x_m":{_num(o.x_m)},'
                    f'"y_m":{_num(o.y_m)},"sigma_m":{_num(o.sigma_m)},'
                    f'"confirmed":{"true" if o.confirmed else "false"},'
                    f'"size_m":{_num(o.size_m)},"last_detection_t_s":')
            seen = o.last_detection_t_s
            parts.append(head + (t_text if seen == t_s and seen.__class__ is float
                                 else _num(seen)) + "}")
        return f'{{"tick":{tick},"tracks":[{",".join(parts)}]}}'.encode()

    def end(self, run: SimRun) -> None:
        """Write the summary and close the file."""
        if self._writer is None:
            return
        self._write_batch()
        summary = run.summary()
        self._writer.write_metadata("missionkit.summary", {
            k: v if isinstance(v, str) else json.dumps(v) for k, v in summary.items()
        })
        self.close()

    def close(self) -> None:
        """Write what is buffered and close the file (also after a failed run; idempotent)."""
        writer = self._writer
        if writer is None:
            return
        self._write_batch()
        self._writer = None
        for channel in self._ch.values():
            channel.close()
        self._ch = {}
        writer.close()
        self._context = None

    # -- message builders ---------------------------------------------------------------

    def _flush_fixes(self) -> None:
        fixes, self._fixes = self._fixes, []
        if not fixes or self._frame is None or not self._ch:
            return
        import numpy as np
        import pymap3d

        f = self._frame
        arr = np.array([(x, y) for _ns, _st, x, y, _h in fixes], dtype=float)
        lat, lon, _alt = pymap3d.ned2geodetic(arr[:, 0], arr[:, 1], 0.0, f.lat0_deg,
                                              f.lon0_deg, f.alt0_m)
        log = self._ch["/gnss"].log
        alt = self._alt_m
        tau = math.tau
        for (ns, stamp, _x, _y, heading), la, lo in zip(fixes, lat.tolist(), lon.tolist(),
                                                       strict=True):
            log(_pb_location_fix(stamp, _BASE_LINK, la, lo, alt, heading % tau), ns, None)

    def _log_transition(self, tr: StateChange) -> None:
        from foxglove.messages import Log, LogLevel, Timestamp

        ns = time_ns(tr.t_s)
        self._ch["/log"].log(Log(
            timestamp=Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000),
            level=LogLevel.Info, message=f"{tr.source} -> {tr.dest} ({tr.trigger})",
            name="missionkit.engine"), log_time=ns)

    def _scene(self, record: TickRecord, t_s: float, ns: int) -> None:
        # A full scene each time something shows differently: at once when the path or
        # the set of tracks changes, at most every SCENE_PERIOD_S when tracks only move.
        request = record.request
        path = request.waypoints if isinstance(request, FollowLegs) else None
        tracks = record.tracks
        ids = (path, tuple((o.id, o.colour, o.confirmed) for o in tracks))
        if ids == self._scene_key:
            if t_s - self._scene_t_s < SCENE_PERIOD_S:
                return
            moved = tuple((o.x_m, o.y_m, o.size_m) for o in tracks)
            if moved == self._scene_moved:
                return
        self._scene_key = ids
        self._scene_t_s = t_s
        self._scene_moved = tuple((o.x_m, o.y_m, o.size_m) for o in tracks)
        from foxglove.messages import (
            Color,
            LinePrimitive,
            Point3,
            Pose,
            SceneEntity,
            SceneEntityDeletion,
            SceneEntityDeletionType,
            SceneUpdate,
            SpherePrimitive,
            TextPrimitive,
            Timestamp,
            Vector3,
        )

        stamp = Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)

        def color(rgba: tuple[float, float, float, float]) -> Any:
            return Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])

        def sphere(x: float, y: float, size: float, rgba: Any) -> Any:
            return SpherePrimitive(pose=Pose(position=Vector3(x=x, y=y, z=0.0)),
                                   size=Vector3(x=size, y=size, z=size), color=color(rgba))

        entities = []
        for i, o in enumerate(self._objects):
            oid = o.id if o.id is not None else i + 1
            entities.append(SceneEntity(timestamp=stamp, frame_id="local", id=f"world/{oid}",
                                        spheres=[sphere(o.x_m, o.y_m, o.size_m,
                                                        colour_rgba(o.colour))]))
        white = color((1.0, 1.0, 1.0, 1.0))
        for o in record.tracks:
            size = o.size_m if math.isfinite(o.size_m) and o.size_m > 0 else 0.5
            r, g, b, _a = colour_rgba(o.colour)
            label = TextPrimitive(pose=Pose(position=Vector3(x=o.x_m, y=o.y_m, z=-size - 0.3)),
                                  billboard=True, font_size=14.0, scale_invariant=True,
                                  color=white, text=f"#{o.id} {o.colour or '?'}")
            entities.append(SceneEntity(
                timestamp=stamp, frame_id="local", id=f"track/{o.id}",
                spheres=[sphere(o.x_m, o.y_m, size * 1.6, (r, g, b, 0.35))], texts=[label]))
        if path is not None:
            points = [Point3(x=x, y=y, z=0.0) for x, y in path]
            entities.append(SceneEntity(
                timestamp=stamp, frame_id="local", id="path",
                lines=[LinePrimitive(thickness=0.15, points=points,
                                     color=color((0.9, 0.9, 0.9, 0.8)))],
                spheres=[sphere(x, y, 0.4, (0.95, 0.85, 0.1, 0.9)) for x, y in path]))
        everything = SceneEntityDeletion(timestamp=stamp, type=SceneEntityDeletionType.All)
        self._ch["/scene"].log(SceneUpdate(deletions=[everything], entities=entities),
                               log_time=ns)

    def _sensor_frames(self, frames: Mapping[str, Any], ns: int) -> None:
        from foxglove.messages import Timestamp

        stamp = Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)
        if self._due("camera", frames, ns):
            image = frames["camera"]
            self._ch["/camera"].log(camera_message(image, stamp, self.jpeg_quality), log_time=ns)
        if self._due("lidar", frames, ns):
            self._ch["/lidar"].log(point_cloud_message(frames["lidar"], stamp), log_time=ns)

    def _due(self, name: str, frames: Mapping[str, Any], ns: int) -> bool:
        frame = frames.get(name)
        if frame is None or self._last_frames.get(name) is frame:
            return False
        last = self._frame_ns.get(name)
        if last is not None and ns - last < self._period_ns[name]:
            return False
        self._last_frames[name] = frame
        self._frame_ns[name] = ns
        return True


def camera_message(image: Any, stamp: Any, quality: int = 85, frame_id: str = "camera") -> Any:
    """A ``foxglove.CompressedImage`` (JPEG) of a BGR image.

    Raises:
        McapLogError: The image cannot be encoded.
    """
    import cv2
    from foxglove.messages import CompressedImage

    ok, buf = cv2.imencode(".jpg", image, [int(cv2.IMWRITE_JPEG_QUALITY), quality])
    if not ok:
        raise McapLogError(f"camera frame of shape {getattr(image, 'shape', '?')}: "
                           "JPEG encoding failed")
    return CompressedImage(timestamp=stamp, frame_id=frame_id, data=buf.tobytes(), format="jpeg")


def point_cloud_message(points: Any, stamp: Any, frame_id: str = "base_link") -> Any:
    """A ``foxglove.PointCloud`` of N x 3 points (x, y, z float32, 12-byte stride).

    Raises:
        McapLogError: ``points`` is not N x 3 (or N x more: the first three columns).
    """
    import numpy as np
    from foxglove.messages import (
        PackedElementField,
        PackedElementFieldNumericType,
        PointCloud,
        Pose,
        Quaternion,
        Vector3,
    )

    arr = np.asarray(points, dtype=np.float32)
    if arr.ndim != 2 or arr.shape[1] < 3:
        raise McapLogError(f"lidar frame: expected N x 3 points, got shape {arr.shape}")
    data = np.ascontiguousarray(arr[:, :3]).tobytes()
    f32 = PackedElementFieldNumericType.Float32
    fields = [PackedElementField(name=n, offset=4 * i, type=f32) for i, n in enumerate("xyz")]
    pose = Pose(position=Vector3(x=0.0, y=0.0, z=0.0),
                orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))
    return PointCloud(timestamp=stamp, frame_id=frame_id, pose=pose, point_stride=12,
                      fields=fields, data=data)
