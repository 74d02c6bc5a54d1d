"""VehicleStatus -> the pymavlink messages that put a boat on a ground station's map.

Pure functions, no socket: each takes the status (and the time since boot) and returns one
message of the ``common`` dialect. Angles go out in MAVLink's north-east-down convention,
which is missionkit's own (heading clockwise from north, yaw rate positive to starboard).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from pymavlink.dialects.v20 import common as mav

from missionkit.links.mavlink_types import ROVER_MODES, Severity, VehicleStatus

__all__ = [
    "MAX_STATUSTEXT_CHUNKS",
    "SEVERITY",
    "STATUSTEXT_LEN",
    "TELEMETRY",
    "custom_mode_of",
    "heartbeat",
    "statustext_chunks",
]

STATUSTEXT_LEN = 50
MAX_STATUSTEXT_CHUNKS = 255
SEVERITY: dict[str, int] = {
    "info": mav.MAV_SEVERITY_INFO,
    "warning": mav.MAV_SEVERITY_WARNING,
    "critical": mav.MAV_SEVERITY_CRITICAL,
}
_U16_UNKNOWN = 0xFFFF
_INT16_MAX = 32767
# NMEA GGA quality -> GPS_FIX_TYPE. Dead reckoning (6) is shown as a 2D fix: a position
# exists but no satellite solution backs it.
_FIX_TYPE = {0: 1, 1: 3, 2: 4, 4: 6, 5: 5, 6: 2}
_GPS_SENSOR = mav.MAV_SYS_STATUS_SENSOR_GPS
_AHRS_SENSOR = mav.MAV_SYS_STATUS_AHRS


def _cdeg_0_360(angle_rad: float) -> int:
    return round(math.degrees(angle_rad) * 100.0) % 36000


def _deg_0_360(angle_rad: float) -> int:
    return round(math.degrees(angle_rad)) % 360


def _wrap_pi(angle_rad: float) -> float:
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def _clamp(value: float, low: int, high: int) -> int:
    return int(min(max(round(value), low), high))


def custom_mode_of(status: VehicleStatus, state_names: tuple[str, ...]) -> int:
    """HEARTBEAT custom_mode: the Rover number of ``status.mode``
    (:data:`~missionkit.links.mavlink_types.ROVER_MODES`); without a mode, the 1-based
    index of the state in ``state_names``, 0 if unknown."""
    if status.mode:
        return ROVER_MODES[status.mode]
    try:
        return state_names.index(status.state_name) + 1
    except ValueError:
        return 0


def heartbeat(status: VehicleStatus, state_names: tuple[str, ...]) -> Any:
    """HEARTBEAT of a surface boat with a generic autopilot."""
    base_mode = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    if status.armed:
        base_mode |= mav.MAV_MODE_FLAG_SAFETY_ARMED
    if status.mode == "MANUAL":
        base_mode |= mav.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
    elif status.mode in ("AUTO", "RTL") or (not status.mode and status.mission_active):
        base_mode |= mav.MAV_MODE_FLAG_AUTO_ENABLED
    if status.fault:
        system_status = mav.MAV_STATE_CRITICAL
    elif status.armed:
        system_status = mav.MAV_STATE_ACTIVE
    else:
        system_status = mav.MAV_STATE_STANDBY
    return mav.MAVLink_heartbeat_message(
        mav.MAV_TYPE_SURFACE_BOAT,
        mav.MAV_AUTOPILOT_GENERIC,
        base_mode,
        custom_mode_of(status, state_names),
        system_status,
        3,
    )


#: SYS_STATUS sensor bit of each link the runtime watches (the INS is GPS and AHRS).
LINK_SENSORS = {
    "ins": mav.MAV_SYS_STATUS_SENSOR_GPS | mav.MAV_SYS_STATUS_AHRS,
    "broker": mav.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS,
    "camera": mav.MAV_SYS_STATUS_SENSOR_VISION_POSITION,
    "lidar": mav.MAV_SYS_STATUS_SENSOR_LASER_POSITION,
    "radar": mav.MAV_SYS_STATUS_SENSOR_PROXIMITY,
}


def sys_status(status: VehicleStatus, time_boot_ms: int) -> Any:
    """SYS_STATUS: the GPS and AHRS health (the INS), the links' health, the battery if
    known."""
    sensors = _GPS_SENSOR | _AHRS_SENSOR
    healthy = _AHRS_SENSOR if status.heading_rad is not None else 0
    if status.gps_fix_quality not in (None, 0):
        healthy |= _GPS_SENSOR
    for link in status.links:
        bits = LINK_SENSORS.get(link, 0)
        sensors |= bits
        if link in status.links_down:
            healthy &= ~bits
        elif link != "ins":  # the INS's bits say its fix and heading, above
            healthy |= bits
    # The fence bit is healthy unless the boat is outside a fence (as ArduPilot sets it:
    # MAVProxy says "fence breach" when it turns unhealthy, from its start on).
    if status.inside_fence is not None:
        sensors |= mav.MAV_SYS_STATUS_GEOFENCE
    if status.inside_fence is not False:
        healthy |= mav.MAV_SYS_STATUS_GEOFENCE
    voltage_mv = _U16_UNKNOWN
    if status.battery_v is not None:
        voltage_mv = _clamp(status.battery_v * 1e3, 0, 65534)
    remaining = -1 if status.battery_pct is None else _clamp(status.battery_pct, 0, 100)
    return mav.MAVLink_sys_status_message(
        sensors, sensors, healthy, 0, voltage_mv, -1, remaining, 0, 0, 0, 0, 0, 0
    )


def global_position_int(status: VehicleStatus, time_boot_ms: int) -> Any:
    """GLOBAL_POSITION_INT: position, ground velocity north/east, heading."""
    lat = 0 if status.lat_deg is None else round(status.lat_deg * 1e7)
    lon = 0 if status.lon_deg is None else round(status.lon_deg * 1e7)
    vx = _clamp(100.0 * status.sog_mps * math.cos(status.course_rad), -_INT16_MAX, _INT16_MAX)
    vy = _clamp(100.0 * status.sog_mps * math.sin(status.course_rad), -_INT16_MAX, _INT16_MAX)
    hdg = _U16_UNKNOWN if status.heading_rad is None else _cdeg_0_360(status.heading_rad)
    alt_mm = round(status.alt_m * 1e3)
    return mav.MAVLink_global_position_int_message(
        time_boot_ms, lat, lon, alt_mm, 0, vx, vy, 0, hdg
    )


def attitude(status: VehicleStatus, time_boot_ms: int) -> Any:
    """ATTITUDE: roll, pitch, yaw in [-pi, pi) and the yaw rate (positive to starboard)."""
    yaw = 0.0 if status.heading_rad is None else _wrap_pi(status.heading_rad)
    return mav.MAVLink_attitude_message(
        time_boot_ms, status.roll_rad, status.pitch_rad, yaw, 0.0, 0.0, status.yaw_rate_rps
    )


def vfr_hud(status: VehicleStatus, time_boot_ms: int) -> Any:
    """VFR_HUD: water speed as airspeed, ground speed, heading in whole degrees, throttle."""
    heading = 0 if status.heading_rad is None else _deg_0_360(status.heading_rad)
    throttle = _clamp(status.throttle_pct, 0, 100)
    return mav.MAVLink_vfr_hud_message(
        status.u_mps, status.sog_mps, heading, throttle, status.alt_m, 0.0
    )


def gps_raw_int(status: VehicleStatus, time_boot_ms: int) -> Any:
    """GPS_RAW_INT from the INS fix (NMEA quality mapped to GPS_FIX_TYPE)."""
    if status.gps_fix_quality is None:
        fix_type = mav.GPS_FIX_TYPE_NO_GPS
    else:
        fix_type = _FIX_TYPE.get(status.gps_fix_quality, mav.GPS_FIX_TYPE_3D_FIX)
    lat = 0 if status.lat_deg is None else round(status.lat_deg * 1e7)
    lon = 0 if status.lon_deg is None else round(status.lon_deg * 1e7)
    eph = _U16_UNKNOWN if status.hdop is None else _clamp(status.hdop * 100.0, 0, 65534)
    sats = 255 if status.num_sats is None else _clamp(status.num_sats, 0, 254)
    vel = _clamp(status.sog_mps * 100.0, 0, 65534)
    cog = _cdeg_0_360(status.course_rad)
    return mav.MAVLink_gps_raw_int_message(
        time_boot_ms * 1000, fix_type, lat, lon, round(status.alt_m * 1e3),
        eph, _U16_UNKNOWN, vel, cog, sats,
    )  # fmt: skip


def mission_current(status: VehicleStatus, time_boot_ms: int) -> Any:
    """MISSION_CURRENT: active waypoint index, total and mission state."""
    if status.mission_done:  # even in a final state that follows no plan
        state = mav.MISSION_STATE_COMPLETE
    elif status.waypoint_count == 0:
        state = mav.MISSION_STATE_NO_MISSION
    elif status.mission_active:
        state = mav.MISSION_STATE_ACTIVE
    else:
        state = mav.MISSION_STATE_NOT_STARTED
    seq = _clamp(status.waypoint_index, 0, 65534)
    total = _clamp(status.waypoint_count, 0, 65534)
    return mav.MAVLink_mission_current_message(seq, total, state, 0)


def nav_controller_output(status: VehicleStatus, time_boot_ms: int) -> Any:
    """NAV_CONTROLLER_OUTPUT: desired course, bearing and distance to the waypoint, xtrack.

    ``xtrack_error`` is missionkit's signed cross-track error y_e (positive: the boat is to
    starboard of the path).
    """
    return mav.MAVLink_nav_controller_output_message(
        0.0,
        0.0,
        _clamp(math.degrees(_wrap_pi(status.nav_bearing_rad)), -180, 180),
        _clamp(math.degrees(_wrap_pi(status.target_bearing_rad)), -180, 180),
        _clamp(status.wp_dist_m, 0, 65535),
        0.0,
        0.0,
        status.xtrack_m,
    )


TELEMETRY: dict[str, Callable[[VehicleStatus, int], Any]] = {
    "SYS_STATUS": sys_status,
    "GLOBAL_POSITION_INT": global_position_int,
    "ATTITUDE": attitude,
    "VFR_HUD": vfr_hud,
    "GPS_RAW_INT": gps_raw_int,
    "MISSION_CURRENT": mission_current,
    "NAV_CONTROLLER_OUTPUT": nav_controller_output,
}
"""Builders of the periodic messages besides HEARTBEAT, by message name."""


def statustext_chunks(text: str, severity: Severity, chunk_id: int) -> list[Any]:
    """Split a text into STATUSTEXT messages following the MAVLink 2 chunking rules.

    A text of up to 50 characters is one message with ``id`` 0. A longer one goes out in
    50-character chunks sharing ``id = chunk_id`` (non-zero) with ``chunk_seq`` 0, 1, ...;
    the last chunk holds a NUL, so an extra empty chunk follows a text whose length is a
    multiple of 50. Non-ASCII characters become ``?``; at most 255 chunks are sent.

    Raises:
        ValueError: Unknown severity or a chunk_id outside 1-65535.
    """
    if severity not in SEVERITY:
        raise ValueError(f"statustext severity {severity!r} not in {sorted(SEVERITY)}")
    level = SEVERITY[severity]
    data = text.encode("ascii", errors="replace")
    if len(data) <= STATUSTEXT_LEN:
        return [mav.MAVLink_statustext_message(level, data, 0, 0)]
    if not 1 <= chunk_id <= 0xFFFF:
        raise ValueError(f"statustext chunk_id {chunk_id} not in [1, 65535]")
    data = data[: STATUSTEXT_LEN * MAX_STATUSTEXT_CHUNKS - 1]
    pieces = [data[i : i + STATUSTEXT_LEN] for i in range(0, len(data), STATUSTEXT_LEN)]
    if len(pieces[-1]) == STATUSTEXT_LEN:
        pieces.append(b"")
    return [
        mav.MAVLink_statustext_message(level, piece, chunk_id, seq)
        for seq, piece in enumerate(pieces)
    ]
