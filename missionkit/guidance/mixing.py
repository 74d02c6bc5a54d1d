"""Actuator commands and mixing between the /Ctrl and /Diff forms.

``CtrlCommand(speed, turn)``: speed -1 (full astern) .. 1 (full ahead), turn -1 (hard
port) .. 1 (hard starboard), plus a priority byte. ``DiffCommand(left, right)``: each
thruster -1 .. 1 with positive = forward *here*; the paper's /Diff wire format uses the
opposite sign and that conversion belongs to the links.

Mixing: ``left = speed + turn``, ``right = speed - turn`` (a starboard turn needs the
left thruster stronger). When ``|speed| + |turn| > 1`` the speed is reduced first, so
the turning authority is kept: ``|speed| <- 1 - |turn|``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from missionkit.guidance.errors import ControlError


def _check_unit(value: float, name: str) -> None:
    if not (-1.0 <= value <= 1.0):  # also rejects NaN
        raise ControlError(f"{name} must be in [-1, 1], got {value!r}")


def clamp_unit(value: float) -> float:
    """Clamp a number to [-1, 1]; NaN raises :class:`ControlError`."""
    if math.isnan(value):
        raise ControlError("clamp_unit: value is NaN")
    return 1.0 if value > 1.0 else (-1.0 if value < -1.0 else value)


@dataclass(frozen=True, slots=True)
class CtrlCommand:
    """/Ctrl command: desired speed and turn for the low-level controller.

    Attributes:
        speed: -1 full astern .. 1 full ahead.
        turn: -1 hard port .. 1 hard starboard.
        priority: Communication priority byte, 0-255.
    """

    speed: float
    turn: float
    priority: int = 1

    def __post_init__(self) -> None:
        _check_unit(self.speed, "CtrlCommand.speed")
        _check_unit(self.turn, "CtrlCommand.turn")
        if not (isinstance(self.priority, int) and 0 <= self.priority <= 255):
            raise ControlError(f"CtrlCommand.priority must be an int 0-255, got {self.priority!r}")


@dataclass(frozen=True, slots=True)
class DiffCommand:
    """/Diff command: left and right thruster demands, positive = forward.

    Attributes:
        left: Port thruster, -1 .. 1.
        right: Starboard thruster, -1 .. 1.
        priority: Communication priority byte, 0-255.
    """

    left: float
    right: float
    priority: int = 1

    def __post_init__(self) -> None:
        _check_unit(self.left, "DiffCommand.left")
        _check_unit(self.right, "DiffCommand.right")
        if not (isinstance(self.priority, int) and 0 <= self.priority <= 255):
            raise ControlError(f"DiffCommand.priority must be an int 0-255, got {self.priority!r}")


def mix(speed: float, turn: float) -> tuple[float, float]:
    """Mix speed and turn into (left, right) in [-1, 1], keeping the turn.

    Inputs are clamped to [-1, 1] first; then the speed magnitude is reduced to
    ``1 - |turn|`` if needed, so ``left - right == 2 * turn`` always holds.

    Raises:
        ControlError: An input is NaN.
    """
    s = clamp_unit(speed)
    t = clamp_unit(turn)
    room = 1.0 - abs(t)
    if s > room:
        s = room
    elif s < -room:
        s = -room
    return s + t, s - t


def thrust_balanced_speed(speed: float, turn: float, reverse_thrust_ratio: float) -> float:
    """The speed command that, mixed with ``turn``, pushes as ``speed`` alone would.

    With thrust ``k n^2`` ahead and ``rho^2 k n^2`` astern (``rho^2`` the reverse
    thrust ratio), thrusters at ``s + t`` and ``s - t`` push ``(s + t)^2 - rho^2 (t -
    s)^2`` (in units of the ahead coefficient) while the reverse side runs astern; the
    same push as both at ``speed`` is ``2 speed^2``. This solves that quadratic for
    ``s``. With ``rho^2 = 1`` (or no turn, or one thruster not astern) it returns
    ``speed``. The result is limited to the room the turn leaves (``1 - |turn|``).

    Raises:
        ControlError: An input is NaN.
    """
    s0 = clamp_unit(speed)
    t = abs(clamp_unit(turn))
    r2 = reverse_thrust_ratio
    if r2 >= 1.0 or t == 0.0 or s0 < 0.0:
        return s0
    a = 1.0 - r2
    b = 2.0 * t * (1.0 + r2)
    c = t * t * (1.0 - r2) - 2.0 * s0 * s0
    disc = b * b - 4.0 * a * c
    s = (-b + math.sqrt(disc)) / (2.0 * a) if disc >= 0.0 else s0
    if s >= t:  # both thrusters ahead: no asymmetry to balance
        return s0
    room = 1.0 - t
    return max(-room, min(room, s))


def ctrl_to_diff(ctrl: CtrlCommand) -> DiffCommand:
    """Convert a /Ctrl command to the equivalent /Diff command (same priority)."""
    left, right = mix(ctrl.speed, ctrl.turn)
    return DiffCommand(clamp_unit(left), clamp_unit(right), ctrl.priority)


def diff_to_ctrl(diff: DiffCommand) -> CtrlCommand:
    """Inverse of the mixing: speed = mean, turn = half difference (same priority)."""
    return CtrlCommand(
        clamp_unit(0.5 * (diff.left + diff.right)),
        clamp_unit(0.5 * (diff.left - diff.right)),
        diff.priority,
    )


def turn_in_place(turn: float, priority: int = 1, surge: float = 0.0) -> DiffCommand:
    """Pivot command: one thruster forward, the other reversed.

    Args:
        turn: -1 .. 1, positive pivots to starboard (left forward, right astern).
        priority: Priority byte of the command.
        surge: Common-mode part added to both thrusters (-1 .. 1): 0 demands no net
            surge; the autopilot sets it against the creep of propellers that push
            less astern than ahead.

    Returns:
        ``DiffCommand(turn + surge, -turn + surge)`` (each clamped).

    Raises:
        ControlError: ``turn`` or ``surge`` is NaN.
    """
    t = clamp_unit(turn)
    b = clamp_unit(surge)
    return DiffCommand(clamp_unit(t + b), clamp_unit(-t + b), priority)
