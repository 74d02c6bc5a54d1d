"""The MCAP side of the onboard run log (``run.mcap`` beside ``log.jsonl``).

:class:`~missionkit.onboard.runtime.RunLog` hands every record it writes to
:class:`OnboardMcapSink` too, plus the INS solutions and the raw link traffic the
links tap (:data:`ONBOARD_CHANNELS`): the fix as ``foxglove.LocationFix`` and the pose
as ``foxglove.FrameTransforms`` (``map`` -> ``local`` -> ``base_link``, as in the
simulated log), the exact solution on ``/ins``, the raw INS bytes, MQTT payloads and
MAVLink messages in and out (JSON, bytes in base64), commands with the link's answer
(``/sent``), state changes and texts on ``/log``, and the other records on ``/events``.

Each control step goes in as a simulated run's tick does, through the same encoders
(:mod:`missionkit.logs.encode`): ``/nav`` (the solution the step used), ``/tracks``,
``/command`` (the guidance request and the autopilot's output), ``/state`` (when it
changed), plus ``/control`` (what the runtime did to the step before it:
:mod:`missionkit.logs.inputs`) and ``/mode`` (the onboard mode, when it changed); the
mission and vessel files are attached. So :func:`~missionkit.logs.read.read_run`'s
``ticks()`` and ``missionkit replay`` read an onboard log as a simulated one.

Log time is the wall clock when the log opened plus the run clock, in nanoseconds, so
Foxglove shows the real date. Writing never raises into the runtime's threads: a
failure is counted, logged once, and the JSONL log goes on regardless.
"""

from __future__ import annotations

import base64
import json
import logging
import math
import os
import threading
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.state import NavState
from missionkit.links.liveview import MAP_TO_LOCAL_QUATERNION, pose_quaternion
from missionkit.logs.encode import (
    encode_command,
    encode_nav,
    encode_request,
    encode_state,
    encode_tracks,
)
from missionkit.logs.schemas import (
    ATTACHMENT_MISSION,
    ATTACHMENT_VESSEL,
    FORMAT_VERSION,
    NAV_PROTO,
    PROTO_MESSAGES,
    McapLogError,
)

__all__ = ["ONBOARD_CHANNELS", "ONBOARD_JSON_SCHEMAS", "ONBOARD_SOURCE", "OnboardMcapSink"]

_LOG = logging.getLogger("missionkit.run")

#: ``/run``'s ``source`` in an onboard log (a replay steps on its recorded times).
ONBOARD_SOURCE = "onboard"

#: Topic -> schema name of every channel of the onboard log.
ONBOARD_CHANNELS: dict[str, str] = {
    "/gnss": "foxglove.LocationFix",
    "/tf": "foxglove.FrameTransforms",
    "/log": "foxglove.Log",
    "/ins": "missionkit.NavState",
    "/nav": "missionkit.NavState",
    "/tracks": "missionkit.Tracks",
    "/command": "missionkit.Command",
    "/state": "missionkit.State",
    "/control": "missionkit.OnboardControl",
    "/mode": "missionkit.OnboardMode",
    "/sent": "missionkit.SentCommand",
    "/raw/ins": "missionkit.RawTraffic",
    "/raw/mqtt": "missionkit.RawTraffic",
    "/raw/mavlink": "missionkit.RawTraffic",
    "/events": "missionkit.Event",
    "/run": "missionkit.OnboardRun",
}

_OBJ: dict[str, Any] = {"type": "object"}
#: JSON Schema of each JSON channel of the onboard log.
ONBOARD_JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    "missionkit.RawTraffic": {
        "title": "missionkit.RawTraffic", "type": "object",
        "properties": {
            "t_s": {"type": "number", "description": "run clock, s"},
            "direction": {"enum": ["in", "out"]},
            "name": {"type": "string", "description": "MQTT topic or MAVLink message type"},
            "size": {"type": "integer"},
            "bytes_b64": {"type": "string", "description": "the bytes on the wire, base64"},
            "text": {"type": "string", "description": "INS: the bytes as Latin-1 text"},
            "fields": {**_OBJ, "description": "MAVLink: the decoded fields"},
        },
        "required": ["t_s", "direction", "bytes_b64"],
    },
    "missionkit.SentCommand": {
        "title": "missionkit.SentCommand", "type": "object",
        "properties": {"t_s": {"type": "number"}, "type": {"type": "string"},
                       "values": {"type": "array", "items": {"type": "number"}},
                       "result": {"type": "string"}},
        "required": ["t_s", "type", "values"],
    },
    "missionkit.OnboardControl": {
        "title": "missionkit.OnboardControl", "type": "object",
        "properties": {"t_s": {"type": "number"}, "tick": {"type": "integer"},
                       "inputs": {"type": "array", "items": {
                           **_OBJ, "properties": {"kind": {"enum": [
                               "event", "override", "clear_override", "retune", "dt", "swap",
                               "failed"]}},
                           "required": ["kind"]},
                           "description": "what the runtime did to the step before it"}},
        "required": ["t_s", "tick", "inputs"],
    },
    "missionkit.OnboardMode": {
        "title": "missionkit.OnboardMode", "type": "object",
        "properties": {"t_s": {"type": "number"}, "tick": {"type": "integer"},
                       "mode": {"enum": ["MANUAL", "HOLD", "AUTO", "RTL"]},
                       "override": {"type": "string",
                                    "description": "why an override is in force"}},
        "required": ["t_s", "tick", "mode"],
    },
    "missionkit.Event": {
        "title": "missionkit.Event", "type": "object",
        "properties": {"t_s": {"type": "number"}, "kind": {"type": "string"}},
        "required": ["t_s", "kind"],
    },
    "missionkit.OnboardRun": {
        "title": "missionkit.OnboardRun", "type": "object",
        "properties": {"format": {"type": "integer"}, "epoch_s": {"type": "number"},
                       "origin": _OBJ},
        "required": ["format", "epoch_s"],
    },
}

_LEVELS = {"debug": "Debug", "info": "Info", "notice": "Info", "warning": "Warning",
           "error": "Error", "critical": "Fatal", "alert": "Fatal", "emergency": "Fatal"}


class OnboardMcapSink:
    """Writes the onboard log's MCAP file; see the module docstring.

    Args:
        path: The ``.mcap`` file (replaced if it exists).
        wall_clock: Epoch seconds, read once: the wall time of run clock 0.

    Raises:
        McapLogError: foxglove-sdk is missing or the file cannot be written.
    """

    def __init__(self, path: str | Path, wall_clock: Callable[[], float] = time.time) -> None:
        try:
            import foxglove
            from foxglove import channels as fc
            from foxglove import messages as fm
        except ImportError as exc:
            raise McapLogError("the MCAP log needs foxglove-sdk: pip install "
                               "'missionkit[logs]'") from exc
        self.path = Path(path)
        self.epoch_s = float(wall_clock())
        self._epoch_ns = round(self.epoch_s * 1e9)
        self.errors = 0
        self.last_error = ""
        self._fm = fm
        self._lock = threading.Lock()
        self._frame: LocalFrame | None = None
        self._nav_seq = 0
        self._last_state: str | None = None
        self._last_mode: tuple[str, str] | None = None
        self._last_request: object = object()
        self._last_request_json = "null"
        self._context = foxglove.Context()
        try:
            self._writer: Any = foxglove.open_mcap(self.path, allow_overwrite=True,
                                              context=self._context)
        except Exception as exc:
            raise McapLogError(f"{self.path}: cannot write the MCAP log: {exc}") from exc
        typed = {"foxglove.LocationFix": fc.LocationFixChannel,
                 "foxglove.FrameTransforms": fc.FrameTransformsChannel,
                 "foxglove.Log": fc.LogChannel}
        self._ch: dict[str, Any] = {}
        for topic, name in ONBOARD_CHANNELS.items():
            if name in typed:
                self._ch[topic] = typed[name](topic, context=self._context)
            elif name == NAV_PROTO.name or name in PROTO_MESSAGES:
                layout = NAV_PROTO if name == NAV_PROTO.name else PROTO_MESSAGES[name]
                schema = foxglove.Schema(name=name, encoding="protobuf",
                                         data=layout.descriptor_set())
                self._ch[topic] = foxglove.Channel(topic, schema=schema,
                                                   message_encoding="protobuf",
                                                   context=self._context).base
            else:
                schema = foxglove.Schema(name=name, encoding="jsonschema",
                                         data=json.dumps(ONBOARD_JSON_SCHEMAS[name]).encode())
                self._ch[topic] = foxglove.Channel(topic, schema=schema, message_encoding="json",
                                                   context=self._context).base

    def _ns(self, t_s: float) -> int:
        return max(0, self._epoch_ns + round(t_s * 1e9))

    def _stamp(self, ns: int) -> Any:
        return self._fm.Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)

    def _guard(self, what: str, fn: Callable[[], None]) -> None:
        try:
            with self._lock:
                if self._writer is not None:
                    fn()
        except Exception as exc:  # logging must never stop the boat
            self.errors += 1
            self.last_error = f"{what}: {type(exc).__name__}: {exc}"
            if self.errors == 1 or self.errors % 100 == 0:
                _LOG.warning("MCAP log: %s (%d failures)", self.last_error, self.errors)

    def _json(self, topic: str, t_s: float, message: Mapping[str, Any]) -> None:
        text = json.dumps({"t_s": t_s, **message}, default=str)
        self._ch[topic].log(text.encode(), self._ns(t_s), None)

    # -- what RunLog hands over ------------------------------------------------------

    def start(self, frame: LocalFrame | None, description: Mapping[str, Any]) -> None:
        """Set the mission's frame (for the fixes), write the ``/run`` description (and
        the ``missionkit.run`` metadata), and attach the files of its ``files``
        (``mission``, ``vessel``: a replay builds the control step from them)."""
        self._frame = frame
        origin = None if frame is None else {"lat": frame.lat0_deg, "lon": frame.lon0_deg,
                                             "alt": frame.alt0_m}
        run = {"format": FORMAT_VERSION, "source": ONBOARD_SOURCE, "epoch_s": self.epoch_s,
               "origin": origin, **description}

        def write() -> None:
            self._json("/run", 0.0, run)
            self._writer.write_metadata("missionkit.run", {
                k: v if isinstance(v, str) else json.dumps(v, default=str)
                for k, v in run.items()})
            files = run.get("files") or {}
            for key, name in (("mission", ATTACHMENT_MISSION), ("vessel", ATTACHMENT_VESSEL)):
                if files.get(key):
                    self._writer.attach(log_time=self._ns(0.0), create_time=self._ns(0.0),
                                        name=name, media_type="application/yaml",
                                        data=Path(files[key]).read_bytes())

        self._guard("run", write)

    def record(self, t_s: float, kind: str, data: Mapping[str, Any]) -> None:
        """One JSONL record: routed to its channel (``/events`` for the rest)."""
        self._guard(kind, lambda: self._record(t_s, kind, data))

    def _record(self, t_s: float, kind: str, data: Mapping[str, Any]) -> None:
        if kind == "nmea_raw":
            raw = str(data.get("data", "")).encode("latin-1", "replace")
            self._json("/raw/ins", t_s, {"direction": "in", "name": "nmea", "size": len(raw),
                                         "bytes_b64": base64.b64encode(raw).decode(),
                                         "text": raw.decode("latin-1")})
        elif kind == "command":
            self._json("/sent", t_s, data)
        elif kind == "tracks":
            return  # each step's tracks are on /tracks, exact (step)
        else:
            if kind in ("text", "transition"):
                self._log_line(t_s, kind, data)
            self._json("/events", t_s, {"kind": kind, **data})

    def _log_line(self, t_s: float, kind: str, data: Mapping[str, Any]) -> None:
        fm = self._fm
        if kind == "text":
            level = _LEVELS.get(str(data.get("severity", "info")), "Info")
            text = str(data.get("text"))
        else:
            level, text = "Info", f"state {data.get('state')} ({data.get('trigger')})"
        ns = self._ns(t_s)
        self._ch["/log"].log(fm.Log(timestamp=self._stamp(ns), level=getattr(fm.LogLevel, level),
                                    message=text, name="missionkit.run"), log_time=ns)

    def step(self, tick: int, t_s: float, nav: NavState, tracks: tuple[Any, ...], result: Any,
             inputs: list[dict[str, Any]]) -> None:
        """One control step (``result``: its
        :class:`~missionkit.control.StepResult`): ``/nav``, ``/tracks``, ``/control``
        (if ``inputs``), ``/state`` (if it changed) and, last, ``/command``, so a tick
        whose ``/command`` a kill left in the file has the rest too."""
        self._guard("step", lambda: self._step(tick, t_s, nav, tracks, result, inputs))

    def _step(self, tick: int, t_s: float, nav: NavState, tracks: tuple[Any, ...],
              result: Any, inputs: list[dict[str, Any]]) -> None:
        ns = self._ns(t_s)
        ch = self._ch
        ch["/nav"].log(encode_nav(tick, nav), ns, None)
        ch["/tracks"].log(encode_tracks(tick, tracks), ns, None)
        if inputs:
            self._json("/control", t_s, {"tick": tick, "inputs": inputs})
        if result.state != self._last_state:
            self._last_state = result.state
            ch["/state"].log(encode_state(tick, t_s, result.state), ns, None)
        request = result.request
        if request is not self._last_request:  # the engine hands the same request on
            self._last_request, self._last_request_json = request, encode_request(request)
        ch["/command"].log(encode_command(tick, t_s, result.sent_output(),
                                          self._last_request_json), ns, None)

    def mode(self, tick: int, t_s: float, mode: str, override: str) -> None:
        """The onboard mode after step ``tick`` and why an override is in force:
        ``/mode``, when either changed."""
        if (mode, override) == self._last_mode:
            return
        self._last_mode = (mode, override)
        self._guard("mode", lambda: self._json("/mode", t_s, {
            "tick": tick, "mode": mode, "override": override}))

    def nav(self, t_s: float, nav: NavState) -> None:
        """An INS solution: ``/ins`` (exact), ``/gnss`` and ``/tf``."""
        self._guard("nav", lambda: self._nav(t_s, nav))

    def _nav(self, t_s: float, nav: NavState) -> None:
        fm = self._fm
        ns = self._ns(t_s)
        stamp = self._stamp(ns)
        self._ch["/ins"].log(encode_nav(self._nav_seq, nav), ns, None)
        self._nav_seq += 1
        if self._frame is not None:
            lat, lon = self._frame.to_geodetic(nav.x_m, nav.y_m)
            self._ch["/gnss"].log(fm.LocationFix(
                timestamp=stamp, frame_id="base_link", latitude=lat, longitude=lon,
                altitude=self._frame.alt0_m, heading=nav.heading_rad % math.tau), log_time=ns)

        def tf(parent: str, child: str, x: float, y: float,
               q: tuple[float, float, float, float]) -> Any:
            return fm.FrameTransform(
                timestamp=stamp, parent_frame_id=parent, child_frame_id=child,
                translation=fm.Vector3(x=x, y=y, z=0.0),
                rotation=fm.Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]))

        self._ch["/tf"].log(fm.FrameTransforms(transforms=[
            tf("map", "local", 0.0, 0.0, MAP_TO_LOCAL_QUATERNION),
            tf("local", "base_link", nav.x_m, nav.y_m,
               pose_quaternion(nav.heading_rad, nav.pitch_rad, nav.roll_rad))]), log_time=ns)

    def traffic(self, t_s: float, link: str, direction: str, name: str, payload: bytes,
                fields: Mapping[str, Any] | None = None) -> None:
        """Raw bytes a link sent or received (``link``: ``mqtt`` or ``mavlink``)."""
        topic = f"/raw/{link}"

        def write() -> None:
            message: dict[str, Any] = {"direction": direction, "name": name,
                                       "size": len(payload),
                                       "bytes_b64": base64.b64encode(payload).decode()}
            if fields is not None:
                message["fields"] = dict(fields)
            self._json(topic, t_s, message)

        if topic not in self._ch:
            raise ValueError(f"traffic: unknown link {link!r} (mqtt or mavlink)")
        self._guard(topic, write)

    def sync(self) -> None:
        """Finish the open chunk, write it out and fsync the file, so a kill or a power
        cut loses nothing written before (the file then lacks only its footer). The
        fsync runs outside the writer's lock: a slow disk holds up no record meanwhile."""
        self._guard("sync", lambda: self._writer.flush())

        def fsync() -> None:
            fd = os.open(self.path, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)

        try:
            fsync()
        except OSError as exc:
            self.errors += 1
            self.last_error = f"sync: {type(exc).__name__}: {exc}"

    def close(self) -> None:
        """Finish the file (idempotent)."""
        with self._lock:
            writer, self._writer = self._writer, None
            if writer is None:
                return
            for channel in self._ch.values():
                channel.close()
            writer.close()
