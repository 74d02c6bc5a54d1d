"""MAVLink link to the ground station (paper section 2.2.2, Thread 4), over pymavlink.

:class:`MavlinkGcsLink` owns one pymavlink connection (``udpin``, ``udpout``, ``tcp``,
``tcpin``) and one receive thread. It sends the telemetry that puts the boat on the map of
QGroundControl or MAVProxy (HEARTBEAT as a MAV_TYPE_SURFACE_BOAT with a generic autopilot,
SYS_STATUS, GLOBAL_POSITION_INT, ATTITUDE, VFR_HUD, GPS_RAW_INT, MISSION_CURRENT,
NAV_CONTROLLER_OUTPUT), STATUSTEXT on state changes and faults, MISSION_ITEM_REACHED; it
answers the PARAM, MISSION and COMMAND protocols and turns the operator's commands into
named events. It speaks MAVLink 2 (common dialect) and answers a MAVLink 1 ground station
in MAVLink 1. The rest of missionkit sees only callbacks and the dataclasses of
:mod:`missionkit.links.mavlink_types`.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
from collections import Counter
from collections.abc import Callable, Sequence
from typing import Any

from pymavlink.dialects.v20 import common as mav

from missionkit.links.mavlink_commands import CommandRouter, home_position
from missionkit.links.mavlink_mission import MissionServer
from missionkit.links.mavlink_params import ParamServer, ParamSetResult, ParamTable
from missionkit.links.mavlink_telemetry import TELEMETRY, heartbeat, statustext_chunks
from missionkit.links.mavlink_transport import open_connection, read_messages, wait_readable
from missionkit.links.mavlink_types import (
    GcsCommand,
    MavlinkError,
    MavlinkGcsConfig,
    MavlinkGcsStats,
    MissionItem,
    Severity,
    VehicleStatus,
)

__all__ = ["MavlinkGcsLink"]

_LOG = logging.getLogger(__name__)
_MAX_MESSAGES_PER_POLL = 500
_V1_MAGIC = 0xFE


class MavlinkGcsLink:
    """The boat's end of the ground-station link.

    Callbacks run on the link's receive thread; an exception in one is logged and counted
    (``stats().handler_errors``), never raised into the thread.

    Args:
        config: Endpoint, ids, rates, parameters, timeouts, signing.
        clock: Run clock in seconds (wall or simulated): stamps messages, paces telemetry,
            times the GCS heartbeat and mission transfers.
        on_command: Gets each operator command as a :class:`GcsCommand`; return False to
            answer MAV_RESULT_DENIED, anything else answers ACCEPTED.
        on_param_change: Gets (name, new value) after each accepted PARAM_SET.
        on_mission: Gets the uploaded waypoints as a list of (lat_deg, lon_deg).
        on_gcs_link: Gets True when a ground station's HEARTBEAT is (again) heard, False
            when none came for ``config.gcs_timeout_s``.
        logger: Where refusals and errors are reported.
        on_traffic: Gets ("in" or "out", message type, the message's bytes) for every
            message received or sent (the run log's raw traffic).
    """

    def __init__(
        self,
        config: MavlinkGcsConfig,
        clock: Callable[[], float] = time.monotonic,
        on_command: Callable[[GcsCommand], bool | None] | None = None,
        on_param_change: Callable[[str, float], None] | None = None,
        on_mission: Callable[[list[tuple[float, float]]], None] | None = None,
        on_gcs_link: Callable[[bool], None] | None = None,
        logger: logging.Logger | None = None,
        on_traffic: Callable[[str, str, bytes], None] | None = None,
    ) -> None:
        self.config = config
        self._on_traffic = on_traffic
        self.params = ParamTable(config.params)
        self._clock = clock
        self._on_param_change = on_param_change
        self._on_mission = on_mission
        self._on_gcs_link = on_gcs_link
        self._log = logger or _LOG
        self._send_lock = threading.Lock()
        self._status_lock = threading.Lock()
        self._status = VehicleStatus()
        self._counts: Counter[str] = Counter()
        self._peer_v1 = False
        self._conn: Any = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._t0 = clock()
        self._next_due: dict[str, float] = {}
        self._chunk_id = 0
        self._last_gcs_t: float | None = None
        self._gcs_connected = False
        self.mission = MissionServer(
            self._send,
            lambda points: self._call(self._on_mission, points),
            config.mission_timeout_s,
            config.mission_retries,
        )
        self.param_server = ParamServer(
            self.params, self._send, self.send_text, self._param_changed
        )
        self.commands = CommandRouter(
            config, self._send, lambda cmd: self._call_command(on_command, cmd),
            status=lambda: self.status,
        )

    # -- lifecycle ----------------------------------------------------------------------

    def start(self) -> None:
        """Open the connection and start the receive thread.

        Raises:
            MavlinkError: The endpoint cannot be opened (port taken, nothing listening).
        """
        if self._thread is not None:
            raise MavlinkError("MavlinkGcsLink.start: already started")
        allow = self._allow_unsigned if self.config.signing_key is not None else None
        conn = open_connection(self.config, allow)
        self._conn = conn
        now = self._clock()
        self._t0 = now
        self._next_due = {name: now for name, rate in self.config.rates_hz.items() if rate > 0}
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="mavlink-gcs", daemon=True)
        self._thread.start()

    def stop(self, timeout_s: float = 2.0) -> None:
        """Stop the receive thread and close the connection (idempotent)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
            self._thread = None
        if self._conn is not None:
            with contextlib.suppress(OSError):
                self._conn.close()
            self._conn = None

    # -- what the runtime tells the link ------------------------------------------------

    def set_status(self, status: VehicleStatus) -> None:
        """Replace the status sent as telemetry; a new state or fault goes out as text."""
        with self._status_lock:
            old, self._status = self._status, status
        if status.state_name != old.state_name and status.state_name:
            previous = old.state_name or "-"
            self.send_text(f"state {previous} -> {status.state_name}", "info")
        if status.fault and status.fault != old.fault:
            self.send_text(f"FAULT: {status.fault}", "critical")
        elif old.fault and not status.fault:
            self.send_text(f"fault cleared: {old.fault}", "info")
        if status.armed != old.armed and self._conn is not None:
            self._send(heartbeat(status, self.config.state_names))
        home = (status.home_lat_deg, status.home_lon_deg)
        if home != (old.home_lat_deg, old.home_lon_deg) and self._conn is not None:
            message = home_position(status)  # a new home, as ArduPilot sends it
            if message is not None:
                self._send(message)

    @property
    def status(self) -> VehicleStatus:
        """The status last set."""
        with self._status_lock:
            return self._status

    def send_text(self, text: str, severity: Severity = "info") -> None:
        """Send a STATUSTEXT (chunked per MAVLink 2 when longer than 50 characters).

        Raises:
            ValueError: Unknown severity.
        """
        with self._send_lock:
            self._chunk_id = self._chunk_id % 0xFFFF + 1
            chunk_id = self._chunk_id
        for msg in statustext_chunks(text, severity, chunk_id):
            self._send(msg)

    def report_waypoint_reached(self, seq: int) -> None:
        """MISSION_ITEM_REACHED for waypoint ``seq`` (0-based, item 0 is the first one)."""
        if not 0 <= seq <= 0xFFFF:
            raise MavlinkError(f"report_waypoint_reached: seq {seq} not in [0, 65535]")
        self._send(mav.MAVLink_mission_item_reached_message(seq))

    def report_mission_done(self, text: str = "mission complete") -> None:
        """Tell the operator the mission is accomplished (paper Fig. 6, last step)."""
        self.send_text(text, "info")

    def set_mission(self, waypoints: Sequence[tuple[float, float]], alt_m: float = 0.0) -> None:
        """Store a mission (e.g. the YAML mission's path) for ground stations to download.

        Raises:
            MavlinkError: A latitude or longitude is out of range.
        """
        items = []
        for index, (lat, lon) in enumerate(waypoints):
            if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
                raise MavlinkError(f"set_mission: waypoint {index} ({lat}, {lon}) out of range")
            items.append(MissionItem(lat_deg=lat, lon_deg=lon, alt_m=alt_m))
        self.mission.set_items(tuple(items))

    # -- what the runtime asks ----------------------------------------------------------

    def gcs_age_s(self) -> float | None:
        """Seconds since the last ground-station HEARTBEAT, None if none was heard."""
        last = self._last_gcs_t
        return None if last is None else self._clock() - last

    @property
    def gcs_connected(self) -> bool:
        """A ground station's HEARTBEAT came within ``gcs_timeout_s``."""
        return self._gcs_connected

    def stats(self) -> MavlinkGcsStats:
        """Snapshot of the counters."""
        conn = self._conn
        with self._send_lock:
            counts = dict(self._counts)
        if conn is not None:
            counts["signing_rejected"] = conn.mav.signing.reject_count
            counts["bad_signature"] = conn.mav.signing.badsig_count
        counters = self.mission.counters
        return MavlinkGcsStats(
            missions_uploaded=counters.uploaded,
            missions_downloaded=counters.downloaded,
            mission_timeouts=counters.timeouts,
            commands=self.commands.count,
            peer_mavlink1=self._peer_v1,
            **counts,
        )

    # -- receive thread -----------------------------------------------------------------

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                self._poll()
            except Exception:  # never let the link thread die
                self._log.exception("mavlink gcs: error in the receive loop")
                self._bump("handler_errors")
                self._stop.wait(self.config.poll_s)

    def _poll(self) -> None:
        conn = self._conn
        if conn is None:
            return
        if not wait_readable(conn, self.config.poll_s):
            self._tick(self._clock())
            return
        counts = read_messages(conn, self._dispatch, _MAX_MESSAGES_PER_POLL, self._log)
        if counts:
            with self._send_lock:
                self._counts["bad_data"] += counts
        self._tick(self._clock())

    def _dispatch(self, msg: Any) -> None:
        kind = msg.get_type()
        if self._on_traffic is not None:
            self._call(self._on_traffic, "in", kind, bytes(msg.get_msgbuf() or b""))
        if kind == "BAD_DATA":
            self._bump("bad_data")
            return
        self._bump("received")
        if msg.get_msgId() < 0 or kind.startswith("UNKNOWN"):
            self._bump("unknown")
            return
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        if src == (self.config.system_id, self.config.component_id):
            return
        now = self._clock()
        if kind == "HEARTBEAT":
            if msg.type == mav.MAV_TYPE_GCS:
                self._on_gcs_heartbeat(msg, now)
            return
        target = (getattr(msg, "target_system", 0), getattr(msg, "target_component", 0))
        if target[0] not in (0, self.config.system_id):
            return
        if target[1] not in (0, self.config.component_id):
            return
        try:
            if kind.startswith("PARAM_"):
                self.param_server.handle(msg)
            elif kind in ("COMMAND_LONG", "COMMAND_INT"):
                self.commands.handle(msg, src, now)
            elif kind == "SET_MODE":
                self.commands.handle_set_mode(msg, src, now)
            else:
                self.mission.handle(msg, src, now)
        except Exception:
            self._log.exception("mavlink gcs: handler of %s failed", kind)
            self._bump("handler_errors")

    def _on_gcs_heartbeat(self, msg: Any, now: float) -> None:
        self._bump("gcs_heartbeats")
        self._peer_v1 = bool(msg.get_msgbuf()[0] == _V1_MAGIC)
        self._last_gcs_t = now
        if not self._gcs_connected:
            self._gcs_connected = True
            self._log.info("mavlink gcs: ground station %d heard", msg.get_srcSystem())
            self._call(self._on_gcs_link, True)

    def _tick(self, now: float) -> None:
        self.mission.tick(now)
        last = self._last_gcs_t
        if self._gcs_connected and last is not None and now - last > self.config.gcs_timeout_s:
            self._gcs_connected = False
            self._log.warning("mavlink gcs: ground station lost (%.1f s silent)", now - last)
            self._call(self._on_gcs_link, False)
        status = self.status
        time_boot_ms = int((now - self._t0) * 1000.0) & 0xFFFFFFFF
        for name, due in self._next_due.items():
            if now < due:
                continue
            period = 1.0 / self.config.rates_hz[name]
            self._next_due[name] = due + period if now - due < period else now + period
            if name == "HEARTBEAT":
                self._send(heartbeat(status, self.config.state_names))
            elif name != "GLOBAL_POSITION_INT" or status.lat_deg is not None:
                self._send(TELEMETRY[name](status, time_boot_ms))

    # -- helpers --------------------------------------------------------------------------

    def _send(self, msg: Any) -> None:
        conn = self._conn
        if conn is None or getattr(conn, "port", True) is None:
            return  # no TCP peer now: the receive thread re-dials, at most once a second
        with self._send_lock:
            try:
                conn.mav.send(msg, force_mavlink1=self._peer_v1)
            except Exception as exc:  # a closed socket or an unencodable field
                self._log.debug("mavlink gcs: send of %s failed: %s", msg.get_type(), exc)
                return
            self._counts["sent"] += 1
        if self._on_traffic is not None:
            self._call(self._on_traffic, "out", msg.get_type(), bytes(msg.get_msgbuf()))

    def _param_changed(self, result: ParamSetResult) -> None:
        if result.accepted:
            self._call(self._on_param_change, result.name, result.value)
        else:
            self._bump("param_sets_refused")
            self._log.warning("mavlink gcs: PARAM_SET refused: %s", result.reason)

    def _allow_unsigned(self, codec: Any, msg_id: int) -> bool:
        return msg_id in self.config.unsigned_ok_ids

    def _bump(self, counter: str) -> None:
        with self._send_lock:
            self._counts[counter] += 1

    def _call(self, callback: Callable[..., Any] | None, *args: Any) -> Any:
        if callback is None:
            return None
        try:
            return callback(*args)
        except Exception:
            self._log.exception("mavlink gcs: callback %r failed", callback)
            self._bump("handler_errors")
            return None

    def _call_command(
        self, callback: Callable[[GcsCommand], bool | None] | None, cmd: GcsCommand
    ) -> bool | None:
        if callback is None:
            return False
        try:
            return callback(cmd)
        except Exception:
            self._log.exception("mavlink gcs: command callback failed on %s", cmd.name)
            self._bump("handler_errors")
            raise
