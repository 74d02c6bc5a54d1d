"""Reading a run's MCAP log back: messages per channel, metadata, attachments, ticks.

    log = read_run("runs/task3_rescue-0/run.mcap")
    log.counts()["/nav"]              # messages on a channel
    log.messages["/state"][0].data    # a JSON message, decoded
    for tick in log.ticks():          # what the engine got and decided, tick by tick
        tick.nav, tick.tracks, tick.state, tick.command

JSON channels come back decoded (dicts), protobuf channels as raw bytes unless
``decode_protobuf=True`` (then as protobuf message objects, through
``mcap-protobuf-support``), except the ``missionkit.*`` ones, which this module decodes
itself into dicts: ``/nav`` and ``/truth`` field by field, and ``/tracks``,
``/command`` and ``/state`` into the dicts a format-1 log's JSON gave (format 2 writes
them as protobuf: :mod:`missionkit.logs.schemas`), so code reading them sees no
difference. A missing, empty, truncated or non-MCAP file raises
:class:`McapReadError` with the file and what is wrong, never a traceback.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from struct import error as struct_error
from typing import Any

from missionkit.guidance.state import NavState
from missionkit.logs.schemas import (
    COMMAND_MESSAGE,
    PROTO_RECORDS,
    STATE_MESSAGE,
    TRACKS_MESSAGE,
)
from missionkit.logs.wire import Message, WireError
from missionkit.perception.types import TrackedObject

__all__ = ["LoggedMessage", "McapReadError", "RecordedTick", "RunLogFile", "read_run"]

_MAGIC = b"\x89MCAP0\r\n"


class McapReadError(Exception):
    """The file is not a readable MCAP run log (named, with the reason)."""


@dataclass(frozen=True, slots=True)
class LoggedMessage:
    """One message of the log.

    Attributes:
        log_time_ns: Log time (simulated or run time), nanoseconds.
        schema: Schema name (``foxglove.LocationFix``, ``missionkit.Command``...).
        encoding: Message encoding (``json`` or ``protobuf``).
        data: Decoded JSON (dict), a decoded flat record (dict), a protobuf message,
            or the raw bytes.
    """

    log_time_ns: int
    schema: str
    encoding: str
    data: Any


@dataclass(frozen=True, slots=True)
class RecordedTick:
    """One control tick as recorded.

    Attributes:
        index: Tick index (0 at the start).
        t_s: Run clock of the tick.
        nav: The INS solution the engine got (None: no solution yet).
        tracks: The tracks the engine got.
        state: Active state after the tick.
        command: The ``/command`` message (mode, command, request, ...).
        mode: An onboard run's mode after the tick (``/mode``: AUTO, HOLD, RTL,
            MANUAL); None in a simulated run.
        override: Why an override was in force after the tick (``/mode``; empty: none).
        inputs: What the onboard runtime did to the control step before the tick
            (``/control``: :mod:`missionkit.logs.inputs`); empty in a simulated run.
    """

    index: int
    t_s: float
    nav: NavState | None
    tracks: tuple[TrackedObject, ...]
    state: str
    command: dict[str, Any]
    mode: str | None = None
    override: str = ""
    inputs: tuple[dict[str, Any], ...] = ()


@dataclass
class RunLogFile:
    """What :func:`read_run` read.

    Attributes:
        path: The file.
        messages: Messages per topic, in log-time order.
        schemas: Schema name per topic (also for channels without messages).
        metadata: MCAP metadata records by name.
        attachments: Attachment data by name (``mission.yaml``...).
        truncated: See below.
    """

    path: Path
    messages: dict[str, list[LoggedMessage]] = field(default_factory=dict)
    schemas: dict[str, str] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: dict[str, bytes] = field(default_factory=dict)
    #: The file had no footer (the writer was killed): what was read is every whole
    #: record before the cut; ``mcap recover`` rewrites such a file whole.
    truncated: bool = False

    def counts(self) -> dict[str, int]:
        """Number of messages per topic (0 for a channel without messages)."""
        return {topic: len(self.messages.get(topic, ())) for topic in self.schemas}

    def run_info(self) -> dict[str, Any]:
        """The ``/run`` description (mission, world, seed, files, objects...)."""
        msgs = self.messages.get("/run")
        if not msgs or not isinstance(msgs[0].data, dict):
            raise McapReadError(f"{self.path}: no /run message: not a missionkit run log")
        return dict(msgs[0].data)

    def ticks(self) -> Iterator[RecordedTick]:
        """The tick stream of a run (joined on the tick index).

        Each ``/command`` message is a tick; its state is that of the last ``/state``
        message at or before it, its time the ``t_s`` of its ``/command`` (format 2) or
        ``/state`` message (format 1, one each tick). In an onboard log, its mode is that
        of the last ``/mode`` message at or before it, its inputs its ``/control``'s.

        Raises:
            McapReadError: The log has no ``/state``, ``/command`` or ``/tracks``
                channel, or a tick has no ``/tracks`` message or no state.
        """
        for topic in ("/state", "/command", "/tracks"):
            if topic not in self.schemas:
                raise McapReadError(
                    f"{self.path}: no {topic} channel: not a log replay reads (a simulated "
                    "run's, or an onboard run's of format 2 or later)")
        navs = {int(m.data["tick"]): m.data for m in self.messages.get("/nav", ())}
        tracks = {int(m.data["tick"]): m.data for m in self.messages["/tracks"]}
        # format 1 has a /state message each tick, format 2 one where the state changed
        states = {int(m.data["tick"]): m.data for m in self.messages["/state"]}
        modes = {int(m.data["tick"]): m.data for m in self.messages.get("/mode", ())}
        inputs = {int(m.data["tick"]): tuple(m.data["inputs"])
                  for m in self.messages.get("/control", ())}
        state: dict[str, Any] | None = None
        mode: dict[str, Any] | None = None
        for m in self.messages["/command"]:
            k = int(m.data["tick"])
            state = states.get(k, state)
            mode = modes.get(k, mode)
            command = dict(m.data)
            t_s = command.pop("t_s", None)  # format 2: the tick's time is on /command
            if state is None or k not in tracks or (t_s is None and state["tick"] != k):
                raise McapReadError(f"{self.path}: tick {k} has no /state or /tracks message "
                                    "(the log is incomplete)")
            nav = navs.get(k)
            yield RecordedTick(
                k, float(state["t_s"] if t_s is None else t_s),
                None if nav is None else NavState(**{n: v for n, v in nav.items()
                                                      if n != "tick"}),
                tuple(_track(d) for d in tracks[k]["tracks"]),
                str(state["state"]), command,
                None if mode is None else str(mode["mode"]),
                "" if mode is None else str(mode.get("override", "")),
                inputs.get(k, ()))


def _track(d: dict[str, Any]) -> TrackedObject:
    def num(v: Any) -> float:
        return float("nan") if v is None else float(v)

    return TrackedObject(int(d["id"]), d["colour"], num(d["x_m"]), num(d["y_m"]),
                         num(d["sigma_m"]), num(d["last_detection_t_s"]), bool(d["confirmed"]),
                         num(d["size_m"]))


_FLAT = PROTO_RECORDS


def _flat(name: str, data: bytes, where: str) -> dict[str, Any]:
    try:
        return dict(_FLAT[name].unpack(data))
    except Exception:
        raise McapReadError(f"{where}: a {name} message of {len(data)} bytes is not the "
                            f"layout this missionkit writes") from None


def _finite(v: float) -> float | None:
    return v if v - v == 0.0 else None


def _tracks_dict(m: dict[str, Any]) -> dict[str, Any]:
    for t in m["tracks"]:
        t["colour"] = t["colour"] or None
    return m


def _command_dict(m: dict[str, Any]) -> dict[str, Any]:
    """A format-2 ``/command`` as format 1's JSON (``encode.encode_output``)."""
    c = m["command"]
    if c is not None:
        keys = ("speed", "turn") if c["type"] == "CtrlCommand" else ("left", "right")
        c = {"type": c["type"], **{k: _finite(c[k]) for k in keys}, "priority": c["priority"]}
    return {
        "tick": m["tick"], "mode": m["mode"], "command": c,
        "desired_rad": _finite(m["desired_rad"]),
        "desired_speed_mps": _finite(m["desired_speed_mps"]),
        "cross_track_m": _finite(m["cross_track_m"]), "to_go_m": _finite(m["to_go_m"]),
        "leg": None if m["leg"] < 0 else m["leg"],
        "events": [[e["kind"], _finite(e["t_s"]),
                    None if e["waypoint_index"] < 0 else e["waypoint_index"]]
                   for e in m["events"]],
        "request": json.loads(m["request"]), "t_s": m["t_s"],
    }


#: Format 2's protobuf ``missionkit.*`` messages: layout, and the dict format 1's JSON gave.
_MESSAGES: dict[str, tuple[Message, Callable[[dict[str, Any]], dict[str, Any]]]] = {
    TRACKS_MESSAGE.name: (TRACKS_MESSAGE, _tracks_dict),
    COMMAND_MESSAGE.name: (COMMAND_MESSAGE, _command_dict),
    STATE_MESSAGE.name: (STATE_MESSAGE, dict),
}


def _message(name: str, data: bytes, where: str) -> dict[str, Any]:
    layout, as_dict = _MESSAGES[name]
    try:
        return as_dict(layout.decode(data))
    except (WireError, ValueError, KeyError, TypeError) as exc:
        raise McapReadError(f"{where}: a {name} message of {len(data)} bytes does not "
                            f"decode: {exc}") from None


def read_run(path: str | Path, *, decode_protobuf: bool = False,
             topics: Iterable[str] | None = None, truncated_ok: bool = False) -> RunLogFile:
    """Read a run log.

    Args:
        path: The ``.mcap`` file.
        decode_protobuf: Decode Foxglove's protobuf messages (else raw bytes).
        topics: Read only these topics' messages (all if None; ``schemas``, metadata
            and attachments are always read whole).
        truncated_ok: Read a file without a footer (a run killed or cut off by power
            loss) to its last whole record, with :attr:`RunLogFile.truncated` set,
            instead of refusing it.

    Raises:
        McapReadError: Missing, empty, truncated (unless ``truncated_ok``) or not an
            MCAP file, or a message that does not decode.
    """
    p = Path(path)
    if not p.exists():
        raise McapReadError(f"{p}: no such file")
    if p.is_dir():
        raise McapReadError(f"{p}: is a folder, not an MCAP file")
    try:
        size = p.stat().st_size
        with p.open("rb") as fh:
            head = fh.read(8)
            fh.seek(max(0, size - 8))
            tail = fh.read(8)
    except OSError as exc:
        raise McapReadError(f"{p}: cannot read: {exc.strerror or exc}") from None
    if size == 0:
        raise McapReadError(f"{p}: empty file")
    if head != _MAGIC:
        raise McapReadError(f"{p}: not an MCAP file (it does not start with the MCAP magic)")
    wanted = None if topics is None else list(topics)
    if tail != _MAGIC:
        if not truncated_ok:
            raise McapReadError(
                f"{p}: truncated MCAP file ({size} bytes, no footer: the writer did not "
                f"finish); `mcap recover {p} -o recovered.mcap` rewrites it whole")
        try:
            return _read_truncated(p, decode_protobuf, wanted)
        except McapReadError:
            raise
        except Exception as exc:
            raise McapReadError(f"{p}: unreadable MCAP file: {type(exc).__name__}: "
                                f"{exc}") from None
    try:
        return _read(p, decode_protobuf, wanted)
    except McapReadError:
        raise
    except Exception as exc:
        raise McapReadError(f"{p}: unreadable MCAP file: {type(exc).__name__}: {exc}") from None


def _read(p: Path, decode_protobuf: bool, topics: list[str] | None) -> RunLogFile:
    from mcap.reader import make_reader

    out = RunLogFile(p)
    decoder = _protobuf_decoder(decode_protobuf)
    decoders: dict[int, Any] = {}
    with p.open("rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        if summary is not None:
            for ch in summary.channels.values():
                schema = summary.schemas.get(ch.schema_id)
                out.schemas[ch.topic] = schema.name if schema is not None else ""
        for rec in reader.iter_metadata():
            out.metadata[rec.name] = dict(rec.metadata)
        for att in reader.iter_attachments():
            out.attachments[att.name] = bytes(att.data)
        # in file order (log-time ordering across chunks is slow in the pure-Python
        # reader); each topic is sorted by log time below
        for schema, channel, message in reader.iter_messages(topics=topics,
                                                             log_time_order=False):
            _add(out, schema, channel, message, decoder, decoders)
    for msgs in out.messages.values():
        msgs.sort(key=_log_time)
    return out


def _protobuf_decoder(wanted: bool) -> Any:
    """mcap-protobuf's decoder factory, if protobuf messages are to be decoded."""
    if not wanted:
        return None
    from mcap_protobuf.decoder import DecoderFactory

    return DecoderFactory()


def _add(out: RunLogFile, schema: Any, channel: Any, message: Any, decoder: Any,
         decoders: dict[int, Any]) -> None:
    """Decode one message into ``out``."""
    name = schema.name if schema is not None else ""
    out.schemas.setdefault(channel.topic, name)
    enc = channel.message_encoding
    where = f"{out.path}: {channel.topic} at {message.log_time} ns"
    data: Any
    if enc == "json":
        try:
            data = json.loads(message.data)
        except ValueError as exc:
            raise McapReadError(f"{where}: bad JSON: {exc}") from None
    elif name in _FLAT:
        data = _flat(name, message.data, where)
    elif name in _MESSAGES and enc == "protobuf":
        data = _message(name, message.data, where)
    elif decoder is not None and enc == "protobuf" and schema is not None:
        fn = decoders.get(schema.id)
        if fn is None:
            fn = decoders[schema.id] = decoder.decoder_for(enc, schema)
        data = fn(message.data)
    else:
        data = bytes(message.data)
    out.messages.setdefault(channel.topic, []).append(
        LoggedMessage(message.log_time, name, enc, data))


def _read_truncated(p: Path, decode_protobuf: bool, topics: list[str] | None) -> RunLogFile:
    """Every whole record of a file without a footer, in file order (the data section
    holds the schemas and channels before their messages)."""
    from mcap.exceptions import McapError
    from mcap.records import Attachment, Channel, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader

    out = RunLogFile(p, truncated=True)
    decoder = _protobuf_decoder(decode_protobuf)
    decoders: dict[int, Any] = {}
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    with p.open("rb") as fh:
        records = StreamReader(fh).records
        while True:
            try:
                rec = next(records)
            except StopIteration:
                break
            except (McapError, EOFError, ValueError, struct_error):
                break  # the cut: a record (or chunk) the writer did not finish
            if isinstance(rec, Schema):
                schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                channels[rec.id] = rec
                schema = schemas.get(rec.schema_id)
                out.schemas.setdefault(rec.topic, schema.name if schema is not None else "")
            elif isinstance(rec, Message):
                channel = channels.get(rec.channel_id)
                if channel is None or (topics is not None and channel.topic not in topics):
                    continue
                _add(out, schemas.get(channel.schema_id), channel, rec, decoder, decoders)
            elif isinstance(rec, Metadata):
                out.metadata[rec.name] = dict(rec.metadata)
            elif isinstance(rec, Attachment):
                out.attachments[rec.name] = bytes(rec.data)
    for msgs in out.messages.values():
        msgs.sort(key=_log_time)
    return out


def _log_time(m: LoggedMessage) -> int:
    return m.log_time_ns
