"""Binary payloads of the low-level controller's MQTT topics (paper section 2.2, Fig. 5).

``/Ctrl``: desired speed in [-1, 1] (-1 full astern, +1 full ahead), desired turn in
[-1, 1] (-1 hard to port, +1 hard to starboard), and a priority byte. ``/Diff``: the
same frame with the left and right thruster commands instead. The layout is fixed
(two floats then the priority byte, no padding); byte order and float width are
settings, float32 little-endian by default.

The paper's text gives /Diff the opposite sign to /Ctrl (-1 is full forward). In
missionkit a :class:`DiffFrame` is always +1 = full forward; ``diff_forward_negative``
(default True, as the paper says) only decides the sign on the wire.

Priority: higher wins between command sources at the controller; 255 is the radio
remote control's and is refused here. The remote-control mode topic carries one byte,
0 = autonomous (the computer's commands are obeyed), 1 = remote control (operator).
"""

from __future__ import annotations

import enum
import json
import math
import numbers
import re
import struct
from dataclasses import dataclass
from typing import Literal

from pydantic import BaseModel, ConfigDict

__all__ = [
    "PRIORITY_AUTONOMY",
    "PRIORITY_REMOTE",
    "ControlMode",
    "CtrlFrame",
    "DiffFrame",
    "FrameCodec",
    "FrameConfig",
    "MqttFrameError",
    "decode_battery_voltage",
    "decode_mode",
    "encode_mode",
]

_ASCII_NUMBER_RE = re.compile(rb"\s*[+-]?(?:\d+\.?\d*|\.\d+)\s*")

#: Default priority of the autonomy computer's commands.
PRIORITY_AUTONOMY = 100
#: Reserved for the radio remote control; the highest, never sent by missionkit.
PRIORITY_REMOTE = 255


class MqttFrameError(ValueError):
    """A frame that cannot be encoded or a payload that cannot be decoded."""


class FrameConfig(BaseModel):
    """Wire format of the /Ctrl and /Diff frames.

    Attributes:
        byte_order: ``little`` or ``big`` endian floats.
        float_type: ``float32`` (4 bytes each, default) or ``float64``.
        diff_forward_negative: On the wire, -1 means full forward in /Diff (the paper).
        diff_has_priority: /Diff carries the priority byte like /Ctrl ("the same
            frame"); set False for a controller expecting two floats only.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    byte_order: Literal["little", "big"] = "little"
    float_type: Literal["float32", "float64"] = "float32"
    diff_forward_negative: bool = True
    diff_has_priority: bool = True


def _check_unit(value: float, name: str, where: str) -> float:
    if not isinstance(value, numbers.Real) or isinstance(value, bool):
        raise MqttFrameError(f"{where}: {name} must be a number, got {type(value).__name__}")
    if not math.isfinite(value):
        raise MqttFrameError(f"{where}: {name} is {value}, must be finite")
    if not -1.0 <= value <= 1.0:
        raise MqttFrameError(f"{where}: {name} = {value} out of [-1, 1]")
    return float(value)


def _check_priority(value: int, where: str) -> int:
    if not isinstance(value, numbers.Integral) or isinstance(value, bool) or not 0 <= value <= 255:
        raise MqttFrameError(f"{where}: priority {value!r} must be an integer in [0, 255]")
    return int(value)


@dataclass(frozen=True, slots=True)
class CtrlFrame:
    """A /Ctrl command.

    Attributes:
        speed: Desired speed, -1 full astern .. +1 full ahead.
        turn: Desired turn, -1 hard to port .. +1 hard to starboard.
        priority: 0..255, higher wins at the controller (255: remote control).
    """

    speed: float
    turn: float
    priority: int = PRIORITY_AUTONOMY

    def __post_init__(self) -> None:
        # normalise numpy scalars to Python numbers so frames compare and print plainly
        object.__setattr__(self, "speed", _check_unit(self.speed, "speed", "CtrlFrame"))
        object.__setattr__(self, "turn", _check_unit(self.turn, "turn", "CtrlFrame"))
        object.__setattr__(self, "priority", _check_priority(self.priority, "CtrlFrame"))


@dataclass(frozen=True, slots=True)
class DiffFrame:
    """A /Diff command, in missionkit's sign convention (+1 = full forward).

    Attributes:
        left: Left thruster, -1 full reverse .. +1 full forward.
        right: Right thruster, -1 full reverse .. +1 full forward.
        priority: 0..255, higher wins at the controller (255: remote control).
    """

    left: float
    right: float
    priority: int = PRIORITY_AUTONOMY

    def __post_init__(self) -> None:
        object.__setattr__(self, "left", _check_unit(self.left, "left", "DiffFrame"))
        object.__setattr__(self, "right", _check_unit(self.right, "right", "DiffFrame"))
        object.__setattr__(self, "priority", _check_priority(self.priority, "DiffFrame"))


class FrameCodec:
    """Encodes and decodes /Ctrl and /Diff payloads for one :class:`FrameConfig`.

    Args:
        config: Wire format.
    """

    def __init__(self, config: FrameConfig | None = None) -> None:
        self.config = config or FrameConfig()
        order = "<" if self.config.byte_order == "little" else ">"
        width = "f" if self.config.float_type == "float32" else "d"
        self._ctrl = struct.Struct(f"{order}{width}{width}B")
        self._diff = (
            self._ctrl if self.config.diff_has_priority else struct.Struct(f"{order}{width}{width}")
        )
        self._sign = -1.0 if self.config.diff_forward_negative else 1.0

    @property
    def ctrl_size(self) -> int:
        """Bytes in a /Ctrl payload (9 for float32)."""
        return self._ctrl.size

    @property
    def diff_size(self) -> int:
        """Bytes in a /Diff payload (9 for float32 with priority)."""
        return self._diff.size

    def encode_ctrl(self, frame: CtrlFrame) -> bytes:
        """Payload of a /Ctrl frame."""
        return self._ctrl.pack(frame.speed, frame.turn, frame.priority)

    def encode_diff(self, frame: DiffFrame) -> bytes:
        """Payload of a /Diff frame, with the wire sign convention applied."""
        # 0.0 * -1 is -0.0; keep a clean zero on the wire
        left, right = self._sign * frame.left + 0.0, self._sign * frame.right + 0.0
        if self.config.diff_has_priority:
            return self._diff.pack(left, right, frame.priority)
        return self._diff.pack(left, right)

    def decode_ctrl(self, payload: bytes) -> CtrlFrame:
        """Parse a /Ctrl payload.

        Raises:
            MqttFrameError: Wrong length, NaN or out-of-range values.
        """
        speed, turn, priority = self._unpack(self._ctrl, payload, "/Ctrl")
        try:
            return CtrlFrame(speed, turn, int(priority))
        except MqttFrameError as err:
            raise MqttFrameError(f"/Ctrl payload {payload.hex()}: {err}") from None

    def decode_diff(self, payload: bytes) -> DiffFrame:
        """Parse a /Diff payload into missionkit's sign convention.

        Raises:
            MqttFrameError: Wrong length, NaN or out-of-range values.
        """
        values = self._unpack(self._diff, payload, "/Diff")
        priority = int(values[2]) if self.config.diff_has_priority else PRIORITY_AUTONOMY
        try:
            return DiffFrame(self._sign * values[0] + 0.0, self._sign * values[1] + 0.0, priority)
        except MqttFrameError as err:
            raise MqttFrameError(f"/Diff payload {payload.hex()}: {err}") from None

    @staticmethod
    def _unpack(layout: struct.Struct, payload: bytes, topic: str) -> tuple[float, ...]:
        if not isinstance(payload, bytes | bytearray | memoryview):
            raise MqttFrameError(f"{topic} payload must be bytes, got {type(payload).__name__}")
        if len(payload) != layout.size:
            raise MqttFrameError(f"{topic} payload is {len(payload)} bytes, expected {layout.size}")
        return layout.unpack(bytes(payload))


class ControlMode(enum.IntEnum):
    """Who commands the thrusters, as the remote-control mode topic says."""

    AUTONOMOUS = 0
    REMOTE = 1


_MODE_NAMES = {
    "auto": ControlMode.AUTONOMOUS,
    "autonomous": ControlMode.AUTONOMOUS,
    "remote": ControlMode.REMOTE,
    "rc": ControlMode.REMOTE,
    "manual": ControlMode.REMOTE,
}


def encode_mode(mode: ControlMode) -> bytes:
    """Canonical payload of the mode topic: one byte, 0 autonomous, 1 remote control."""
    return bytes([int(ControlMode(mode))])


def decode_mode(payload: bytes) -> ControlMode:
    """Parse a mode payload.

    Accepted: the canonical single byte ``0x00``/``0x01``; the ASCII digits ``0``/``1``;
    JSON ``{"mode": "auto"|"remote"}`` (also ``autonomous``, ``rc``, ``manual``).

    Raises:
        MqttFrameError: Anything else.
    """
    if len(payload) == 1:
        value = payload[0]
        if value in (0, 1):
            return ControlMode(value)
        if value in (0x30, 0x31):
            return ControlMode(value - 0x30)
        raise MqttFrameError(f"mode byte 0x{value:02x} is neither 0 (auto) nor 1 (remote)")
    if len(payload) > 256:
        raise MqttFrameError(f"mode payload of {len(payload)} bytes is too long")
    try:
        message = json.loads(bytes(payload).decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        raise MqttFrameError(
            f"mode payload {bytes(payload)[:40]!r} is not a byte or JSON"
        ) from None
    name = message.get("mode") if isinstance(message, dict) else None
    if not isinstance(name, str) or name.lower() not in _MODE_NAMES:
        raise MqttFrameError(f"mode payload {bytes(payload)[:40]!r}: 'mode' must be auto or remote")
    return _MODE_NAMES[name.lower()]


def decode_battery_voltage(payload: bytes, config: FrameConfig | None = None) -> float:
    """Parse a battery voltage payload: ASCII decimal, or a float32/float64 in the frame
    byte order.

    Raises:
        MqttFrameError: Not a finite voltage in [0, 1000] V.
    """
    order = "<" if (config or FrameConfig()).byte_order == "little" else ">"
    volts: float
    raw = bytes(payload)
    try:
        if _ASCII_NUMBER_RE.fullmatch(raw):  # "12.6" is 4 bytes too: text first
            volts = float(raw.decode("ascii"))
        elif len(raw) == 4:
            (volts,) = struct.unpack(f"{order}f", raw)
        elif len(raw) == 8:
            (volts,) = struct.unpack(f"{order}d", raw)
        else:
            raise ValueError(raw)
    except (UnicodeDecodeError, ValueError, struct.error):
        raise MqttFrameError(f"battery payload {bytes(payload)[:40]!r} is not a voltage") from None
    if not math.isfinite(volts) or not 0.0 <= volts <= 1000.0:
        raise MqttFrameError(f"battery voltage {volts} out of [0, 1000] V")
    return volts
