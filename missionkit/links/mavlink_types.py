"""Typed data of the MAVLink ground-station link: configuration, status, parameters, events.

Everything the runtime hands to :class:`~missionkit.links.mavlink_gcs.MavlinkGcsLink` or gets
back from it is one of these frozen dataclasses; nothing here imports pymavlink, so the
runtime and the tests can build them without a socket.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

__all__ = [
    "EVENT_NAMES",
    "GcsCommand",
    "MavlinkError",
    "MavlinkGcsConfig",
    "MavlinkGcsStats",
    "MissionItem",
    "ParamSpec",
    "Severity",
    "VehicleStatus",
]

Severity = Literal["info", "warning", "critical"]
"""Severity of a STATUSTEXT, mapped to MAV_SEVERITY_INFO / WARNING / CRITICAL."""

EVENT_NAMES = ("arm", "disarm", "start", "pause", "resume", "abort", "rtl", "hold", "auto",
               "manual", "set_home")
"""Names of the events a ground station can raise through COMMAND_LONG / COMMAND_INT
(``hold``, ``auto``, ``manual`` and ``rtl`` also through a mode change)."""

ROVER_MODES = {"MANUAL": 0, "HOLD": 4, "AUTO": 10, "RTL": 11}
"""The modes the boat reports and takes, as ArduPilot Rover numbers them (HEARTBEAT
custom_mode): MAVProxy's ``mode`` command and QGroundControl name a surface boat's modes
so. MANUAL: missionkit does not command (disarmed, the RF remote or the ground station
has the boat); HOLD: station keeping (paused, waiting for the start, a hold failsafe,
the mission done); AUTO: the mission runs; RTL: going home."""

MAV_CMD_DO_FLIGHTTERMINATION = 185
_ENDPOINT_PREFIXES = ("udpin:", "udpout:", "udp:", "tcp:", "tcpin:")


class MavlinkError(ValueError):
    """Bad configuration or bad arguments of the MAVLink link (says what and where)."""


@dataclass(frozen=True, slots=True)
class ParamSpec:
    """One tunable parameter as the ground station sees it.

    Attributes:
        value: Initial value.
        kind: ``"float"`` (MAV_PARAM_TYPE_REAL32) or ``"int"`` (MAV_PARAM_TYPE_INT32, sent
            as a C-cast float as ArduPilot and MAVProxy do).
        min_value: Smallest accepted value.
        max_value: Largest accepted value.
        doc: One line shown in the docs and logs.
    """

    value: float
    kind: Literal["float", "int"] = "float"
    min_value: float = -math.inf
    max_value: float = math.inf
    doc: str = ""


@dataclass(frozen=True, slots=True)
class MissionItem:
    """One mission item as stored on the boat, kept exactly as the ground station sent it.

    Attributes:
        lat_deg: Latitude, WGS84 degrees.
        lon_deg: Longitude, WGS84 degrees.
        alt_m: Altitude in the item's frame (ignored by the boat, echoed back).
        command: MAV_CMD id (only MAV_CMD_NAV_WAYPOINT = 16 is accepted).
        frame: MAV_FRAME of the item (kept for the download).
        params: param1..param4 of the item (hold time, acceptance radius, ...).
        autocontinue: Autocontinue flag of the item.
    """

    lat_deg: float
    lon_deg: float
    alt_m: float = 0.0
    command: int = 16
    frame: int = 6
    params: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    autocontinue: int = 1


@dataclass(frozen=True, slots=True)
class VehicleStatus:
    """What the runtime knows about the boat, turned into telemetry by the link.

    Unknown values are ``None`` and go out as the "unknown" value of each MAVLink field.

    Attributes:
        t_s: Time of the status on the run's clock.
        lat_deg: Latitude, WGS84 degrees.
        lon_deg: Longitude, WGS84 degrees.
        alt_m: Altitude above mean sea level.
        heading_rad: Heading, clockwise from north.
        course_rad: Course over ground, clockwise from north.
        sog_mps: Speed over ground.
        u_mps: Speed through the water (shown as the HUD's airspeed).
        roll_rad: Roll, positive starboard side down.
        pitch_rad: Pitch, positive bow up.
        yaw_rate_rps: Yaw rate, positive turning to starboard.
        armed: Thrusters armed.
        state_name: Name of the mission state (said as STATUSTEXT on each change; its
            1-based index in ``state_names`` is the HEARTBEAT custom_mode when ``mode``
            is not given).
        mode: One of :data:`ROVER_MODES` (HEARTBEAT custom_mode), or empty.
        fault: Active fault (HEARTBEAT system status CRITICAL), empty if none.
        waypoint_index: Index of the waypoint being steered to (MISSION_CURRENT.seq).
        waypoint_count: Number of waypoints of the active path.
        mission_active: The mission is running (MISSION_CURRENT state ACTIVE).
        mission_done: The mission is complete (MISSION_CURRENT state COMPLETE).
        xtrack_m: Cross-track error, positive to starboard of the path.
        wp_dist_m: Distance to the active waypoint.
        nav_bearing_rad: Desired course from guidance, clockwise from north.
        target_bearing_rad: Bearing to the active waypoint, clockwise from north.
        throttle_pct: Thrust command in percent.
        battery_v: Battery voltage.
        battery_pct: Battery remaining, 0-100.
        gps_fix_quality: NMEA GGA quality (0 invalid, 1 GPS, 2 DGPS, 4 RTK fixed,
            5 RTK float, 6 dead reckoning).
        num_sats: Satellites in use.
        hdop: Horizontal dilution of precision.
        links: The links the boat has (``broker``, ``ins``, ``camera``, ``lidar``,
            ``radar``): present in SYS_STATUS.
        links_down: Those of them down now: unhealthy in SYS_STATUS.
        home_lat_deg: Home (where RTL returns to), WGS84 degrees; None: not yet known.
        home_lon_deg: Its longitude.
        inside_fence: The boat is inside the mission's geofence (None: no geofence):
            SYS_STATUS's GEOFENCE bit present, enabled and healthy while inside.
    """

    t_s: float = 0.0
    lat_deg: float | None = None
    lon_deg: float | None = None
    alt_m: float = 0.0
    heading_rad: float | None = None
    course_rad: float = 0.0
    sog_mps: float = 0.0
    u_mps: float = 0.0
    roll_rad: float = 0.0
    pitch_rad: float = 0.0
    yaw_rate_rps: float = 0.0
    armed: bool = False
    state_name: str = ""
    mode: str = ""
    fault: str = ""
    waypoint_index: int = 0
    waypoint_count: int = 0
    mission_active: bool = False
    mission_done: bool = False
    xtrack_m: float = 0.0
    wp_dist_m: float = 0.0
    nav_bearing_rad: float = 0.0
    target_bearing_rad: float = 0.0
    throttle_pct: float = 0.0
    battery_v: float | None = None
    battery_pct: float | None = None
    gps_fix_quality: int | None = None
    num_sats: int | None = None
    hdop: float | None = None
    links: tuple[str, ...] = ()
    links_down: tuple[str, ...] = ()
    home_lat_deg: float | None = None
    home_lon_deg: float | None = None
    inside_fence: bool | None = None


@dataclass(frozen=True, slots=True)
class GcsCommand:
    """A command of the operator, delivered to the runtime as a named event.

    Attributes:
        name: One of :data:`EVENT_NAMES`.
        t_s: Reception time on the link's clock.
        command_id: MAV_CMD id it came from.
        source_system: System id of the ground station that sent it.
        position: ``set_home``: the new home (lat, lon degrees); None: where the boat is.
    """

    name: str
    t_s: float
    command_id: int
    source_system: int
    position: tuple[float, float] | None = None


def _default_rates() -> dict[str, float]:
    return {
        "HEARTBEAT": 1.0,
        "SYS_STATUS": 2.0,
        "GLOBAL_POSITION_INT": 5.0,
        "ATTITUDE": 5.0,
        "VFR_HUD": 2.0,
        "GPS_RAW_INT": 1.0,
        "MISSION_CURRENT": 1.0,
        "NAV_CONTROLLER_OUTPUT": 2.0,
    }


@dataclass(frozen=True, slots=True)
class MavlinkGcsConfig:
    """Configuration of the ground-station link.

    Attributes:
        endpoint: pymavlink connection string: ``udpin:HOST:PORT`` (listen, answer the
            last sender), ``udpout:HOST:PORT``, ``tcp:HOST:PORT`` (connect) or
            ``tcpin:HOST:PORT`` (listen for one ground station).
        system_id: MAVLink system id of the boat (1-255).
        component_id: MAVLink component id (1 = MAV_COMP_ID_AUTOPILOT1).
        rates_hz: Output rate of each telemetry message; 0 switches one off.
        params: The fixed parameter set, name (<= 16 chars) -> spec, in wire order.
        state_names: Mission state names; HEARTBEAT custom_mode is the 1-based index of the
            current state in this tuple (0 when unknown).
        gcs_timeout_s: A ground station counts as lost after this long without its
            HEARTBEAT (5 missed beats at 1 Hz).
        mission_timeout_s: Time to wait for the next mission message before re-asking.
        mission_retries: Re-asks before a mission transfer is abandoned.
        abort_command_id: MAV_CMD that maps to the "abort" event (default
            MAV_CMD_DO_FLIGHTTERMINATION with param1 = 1).
        signing_key: 32-byte MAVLink 2 signing key; ``None`` leaves signing off.
        unsigned_ok_ids: Message ids accepted unsigned while signing is on.
        poll_s: Longest wait of the receive thread for bytes (bounds stop() latency).
    """

    endpoint: str = "udpin:127.0.0.1:14550"
    system_id: int = 1
    component_id: int = 1
    rates_hz: Mapping[str, float] = field(default_factory=_default_rates)
    params: Mapping[str, ParamSpec] = field(default_factory=dict)
    state_names: tuple[str, ...] = ()
    gcs_timeout_s: float = 5.0
    mission_timeout_s: float = 1.5
    mission_retries: int = 5
    abort_command_id: int = MAV_CMD_DO_FLIGHTTERMINATION
    signing_key: bytes | None = None
    unsigned_ok_ids: frozenset[int] = frozenset()
    poll_s: float = 0.02

    def __post_init__(self) -> None:
        if not self.endpoint.startswith(_ENDPOINT_PREFIXES):
            raise MavlinkError(
                f"MavlinkGcsConfig.endpoint: {self.endpoint!r} must start with one of "
                f"{', '.join(_ENDPOINT_PREFIXES)}"
            )
        for name, ident in (("system_id", self.system_id), ("component_id", self.component_id)):
            if not 1 <= ident <= 255:
                raise MavlinkError(f"MavlinkGcsConfig.{name}: {ident} not in [1, 255]")
        for name, rate in self.rates_hz.items():
            if name not in _default_rates():
                raise MavlinkError(
                    f"MavlinkGcsConfig.rates_hz: unknown message {name!r}; "
                    f"known: {', '.join(sorted(_default_rates()))}"
                )
            if not 0.0 <= rate <= 50.0:
                raise MavlinkError(f"MavlinkGcsConfig.rates_hz[{name!r}]: {rate} not in [0, 50]")
        for name, value in (
            ("gcs_timeout_s", self.gcs_timeout_s),
            ("mission_timeout_s", self.mission_timeout_s),
            ("poll_s", self.poll_s),
        ):
            if not value > 0.0:
                raise MavlinkError(f"MavlinkGcsConfig.{name}: {value} must be > 0")
        if self.mission_retries < 0:
            raise MavlinkError(f"MavlinkGcsConfig.mission_retries: {self.mission_retries} < 0")
        if self.signing_key is not None and len(self.signing_key) != 32:
            raise MavlinkError(
                f"MavlinkGcsConfig.signing_key: {len(self.signing_key)} bytes, need 32"
            )


@dataclass(frozen=True, slots=True)
class MavlinkGcsStats:
    """Counters of the link since start().

    Attributes:
        sent: Messages sent.
        received: Messages decoded (any type, including unknown ids).
        bad_data: Bytes or frames that did not decode (bad prefix, CRC, length, signature).
        unknown: Frames of message ids outside the common dialect.
        signing_rejected: Messages refused because unsigned or badly signed.
        bad_signature: Signed messages whose signature did not check.
        handler_errors: Exceptions raised by callbacks or handlers (logged, not raised).
        gcs_heartbeats: HEARTBEATs received from ground stations.
        commands: COMMAND_LONG / COMMAND_INT received.
        param_sets_refused: PARAM_SETs refused (unknown name or out of range).
        missions_uploaded: Mission uploads completed.
        missions_downloaded: Mission downloads acknowledged by the ground station.
        mission_timeouts: Mission transfers abandoned after all retries.
        peer_mavlink1: The ground station speaks MAVLink 1 (the link answers in v1).
    """

    sent: int = 0
    received: int = 0
    bad_data: int = 0
    unknown: int = 0
    signing_rejected: int = 0
    bad_signature: int = 0
    handler_errors: int = 0
    gcs_heartbeats: int = 0
    commands: int = 0
    param_sets_refused: int = 0
    missions_uploaded: int = 0
    missions_downloaded: int = 0
    mission_timeouts: int = 0
    peer_mavlink1: bool = False
