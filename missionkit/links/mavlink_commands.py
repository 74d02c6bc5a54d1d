"""COMMAND_LONG / COMMAND_INT -> named operator events, each answered by a COMMAND_ACK.

| MAV_CMD | param1 | event |
|---|---|---|
| COMPONENT_ARM_DISARM (400) | 1 / 0 | ``arm`` / ``disarm`` |
| MISSION_START (300) | - | ``start`` |
| DO_PAUSE_CONTINUE (193) | 0 / 1 | ``pause`` / ``resume`` (other values DENIED) |
| NAV_RETURN_TO_LAUNCH (20) | - | ``rtl`` |
| DO_SET_MODE (176) | param2: Rover mode 0, 4, 10, 11 | ``manual``, ``hold``, ``auto``, ``rtl`` |
| ``config.abort_command_id`` (default DO_FLIGHTTERMINATION, 185) | >= 0.5 for 185 | ``abort`` |

Other modes are DENIED. The SET_MODE message (MAVProxy's ``mode``, older ground stations)
is the same mode change,
answered with a COMMAND_ACK for command 11 as ArduPilot does. Without the custom-mode
flag, the base mode's AUTO flag asks for ``auto`` and its MANUAL_INPUT flag for ``manual``.

DO_SET_HOME (179): param1 1 = where the boat is, else param5/param6 latitude/longitude ->
``set_home``. REQUEST_AUTOPILOT_CAPABILITIES (520), GET_HOME_POSITION (410) and
REQUEST_MESSAGE (512) for AUTOPILOT_VERSION or HOME_POSITION are answered by the link
itself (HOME_POSITION DENIED while home is not known); every other command gets
MAV_RESULT_UNSUPPORTED.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pymavlink.dialects.v20 import common as mav

from missionkit.links.mavlink_types import (
    MAV_CMD_DO_FLIGHTTERMINATION,
    ROVER_MODES,
    GcsCommand,
    MavlinkGcsConfig,
    VehicleStatus,
)

__all__ = ["CAPABILITIES", "CommandRouter"]

CAPABILITIES = (
    mav.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT
    | mav.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
    | mav.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | mav.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | mav.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
    | mav.MAV_PROTOCOL_CAPABILITY_MAVLINK2
)
"""What AUTOPILOT_VERSION advertises: int and float missions, C-cast params, MAVLink 2."""

_MSG_AUTOPILOT_VERSION = 148
_MSG_HOME_POSITION = 242
_MSG_SET_MODE = 11
_MODE_EVENTS = {ROVER_MODES[name]: name.lower() for name in ROVER_MODES}


def mode_event(base_mode: int, custom_mode: int) -> str | None:
    """The event a mode change asks for (``manual``, ``hold``, ``auto``, ``rtl``), None
    for a mode the boat does not have."""
    if base_mode & mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
        return _MODE_EVENTS.get(int(custom_mode))
    if base_mode & mav.MAV_MODE_FLAG_AUTO_ENABLED:
        return "auto"
    if base_mode & mav.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED:
        return "manual"
    return None


class CommandRouter:
    """Maps commands to events, asks the runtime, acknowledges.

    Args:
        config: Ids and the abort mapping.
        send: Sends one pymavlink message.
        on_event: Gets the event; False -> DENIED, an exception -> FAILED, else ACCEPTED.
    """

    def __init__(
        self,
        config: MavlinkGcsConfig,
        send: Callable[[Any], None],
        on_event: Callable[[GcsCommand], bool | None],
        status: Callable[[], VehicleStatus] | None = None,
    ) -> None:
        self._config = config
        self._send = send
        self._on_event = on_event
        self._status = status or VehicleStatus
        self.count = 0
        self.last_result: dict[int, int] = {}

    def event_of(self, command: int, param1: float, param2: float = 0.0
                 ) -> tuple[str | None, int]:
        """The event a command maps to, or None with the MAV_RESULT to answer instead."""
        if command == self._config.abort_command_id:
            if command == MAV_CMD_DO_FLIGHTTERMINATION and param1 < 0.5:
                return None, mav.MAV_RESULT_DENIED
            return "abort", mav.MAV_RESULT_ACCEPTED
        if command == mav.MAV_CMD_COMPONENT_ARM_DISARM:
            return ("arm" if param1 >= 0.5 else "disarm"), mav.MAV_RESULT_ACCEPTED
        if command == mav.MAV_CMD_MISSION_START:
            return "start", mav.MAV_RESULT_ACCEPTED
        if command == mav.MAV_CMD_DO_PAUSE_CONTINUE:
            if param1 == 0.0:
                return "pause", mav.MAV_RESULT_ACCEPTED
            if param1 == 1.0:
                return "resume", mav.MAV_RESULT_ACCEPTED
            return None, mav.MAV_RESULT_DENIED
        if command == mav.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            return "rtl", mav.MAV_RESULT_ACCEPTED
        if command == mav.MAV_CMD_DO_SET_MODE:
            event = mode_event(int(param1), int(param2))
            return (event, mav.MAV_RESULT_ACCEPTED) if event else (None, mav.MAV_RESULT_DENIED)
        return None, mav.MAV_RESULT_UNSUPPORTED

    def handle(self, msg: Any, src: tuple[int, int], now_s: float) -> None:
        """Answer one COMMAND_LONG or COMMAND_INT."""
        self.count += 1
        command = int(msg.command)
        param1 = float(msg.param1)
        wanted = int(param1) if command == mav.MAV_CMD_REQUEST_MESSAGE else None
        if command == mav.MAV_CMD_GET_HOME_POSITION or wanted == _MSG_HOME_POSITION:
            home = home_position(self._status())
            self._ack(command, mav.MAV_RESULT_DENIED if home is None else mav.MAV_RESULT_ACCEPTED,
                      src)
            if home is not None:
                self._send(home)
            return
        if command == mav.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES or wanted is not None:
            if wanted is not None and wanted != _MSG_AUTOPILOT_VERSION:
                self._ack(command, mav.MAV_RESULT_UNSUPPORTED, src)
                return
            self._ack(command, mav.MAV_RESULT_ACCEPTED, src)
            self._send(_autopilot_version(self._config.system_id))
            return
        if command == mav.MAV_CMD_DO_SET_HOME:
            where = None if param1 >= 0.5 else _lat_lon(msg)
            if param1 < 0.5 and where is None:
                self._ack(command, mav.MAV_RESULT_DENIED, src)
                return
            self._raise("set_home", mav.MAV_RESULT_ACCEPTED, command, src, now_s, where)
            return
        name, result = self.event_of(command, param1, float(msg.param2))
        self._raise(name, result, command, src, now_s)

    def handle_set_mode(self, msg: Any, src: tuple[int, int], now_s: float) -> None:
        """Answer one SET_MODE message (a mode change, as DO_SET_MODE)."""
        self.count += 1
        event = mode_event(int(msg.base_mode), int(msg.custom_mode))
        result = mav.MAV_RESULT_ACCEPTED if event else mav.MAV_RESULT_DENIED
        self._raise(event, result, _MSG_SET_MODE, src, now_s)

    def _raise(self, name: str | None, result: int, command: int, src: tuple[int, int],
               now_s: float, position: tuple[float, float] | None = None) -> None:
        if name is not None:
            try:
                answer = self._on_event(GcsCommand(name, now_s, command, src[0], position))
            except Exception:
                result = mav.MAV_RESULT_FAILED
            else:
                result = mav.MAV_RESULT_DENIED if answer is False else mav.MAV_RESULT_ACCEPTED
        self._ack(command, result, src)

    def _ack(self, command: int, result: int, src: tuple[int, int]) -> None:
        self.last_result[command] = result
        self._send(mav.MAVLink_command_ack_message(command, result, 0, 0, src[0], src[1]))


def home_position(status: VehicleStatus) -> Any | None:
    """HOME_POSITION of the status's home (None while it is not known)."""
    if status.home_lat_deg is None or status.home_lon_deg is None:
        return None
    return mav.MAVLink_home_position_message(
        round(status.home_lat_deg * 1e7), round(status.home_lon_deg * 1e7),
        round(status.alt_m * 1e3), 0.0, 0.0, 0.0, [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0)


def _lat_lon(msg: Any) -> tuple[float, float] | None:
    """param5/param6 (COMMAND_LONG degrees) or x/y (COMMAND_INT degE7) as lat, lon."""
    if msg.get_type() == "COMMAND_INT":
        lat, lon = msg.x / 1e7, msg.y / 1e7
    else:
        lat, lon = float(msg.param5), float(msg.param6)
    if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0) or (lat == 0.0 and lon == 0.0):
        return None
    return lat, lon


def _autopilot_version(system_id: int) -> Any:
    return mav.MAVLink_autopilot_version_message(
        CAPABILITIES, 0, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, system_id
    )
