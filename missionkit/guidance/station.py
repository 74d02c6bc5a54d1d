"""Station keeping for a boat with two fixed thrusters: hold a point against wind and current.

The boat cannot push sideways, so it holds a point the way a helmsman does: it points
its axis at the point (bow or stern, whichever turns less) and holds the distance along
that axis with a PID on the along-axis error, whose integral learns the steady push of
wind and current. A drift across the axis grows the error until the boat re-aims, so
the axis ends up along the disturbance (it weathervanes into it) and the push is met.

Two modes, with hysteresis on the distance to the point:

- **aim**, farther than ``leave_fraction`` of the radius: point the axis at the point
  (turning on the spot first when it is far off) and close the distance along it;
- **hold**, nearer than ``enter_fraction``: keep the heading asked for (or the one the
  boat had when it settled) and the along-axis PID; re-aim when pushed out.

The same along-axis hold keeps a pivot beside an object where it began
(:func:`along_axis_push`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from missionkit.guidance.angles import wrap_pi
from missionkit.guidance.state import NavState

__all__ = ["StationGains", "StationKeeper", "StationStep", "along_axis_push"]

StationMode = Literal["aim", "hold"]


@dataclass(frozen=True, slots=True)
class StationGains:
    """Gains of the along-axis hold (commands are /Ctrl speed units, -1..1).

    Attributes:
        kp_per_m: Command per metre of along-axis error.
        ki_per_m_s: Command per metre-second of integrated error.
        kd_per_mps: Command per m/s of along-axis speed over ground (damping).
        max_command: Largest along-axis command either way.
        integral_limit: Largest magnitude of the integral's command.
        enter_fraction: Settle (hold mode) nearer than this fraction of the radius.
        leave_fraction: Re-aim farther than this fraction of the radius.
        pivot_rad: In aim mode, turn on the spot while the axis is this far off.
        reverse_rad: Back toward the point (stern first) when it lies more than this
            off the bow and no farther than the radius.
    """

    kp_per_m: float = 0.12
    ki_per_m_s: float = 0.02
    kd_per_mps: float = 1.0
    max_command: float = 0.6
    integral_limit: float = 0.4
    enter_fraction: float = 0.3
    leave_fraction: float = 0.6
    pivot_rad: float = math.radians(45.0)
    reverse_rad: float = math.radians(110.0)


@dataclass(frozen=True, slots=True)
class StationStep:
    """One station-keeping decision.

    Attributes:
        mode: ``aim`` or ``hold``.
        surge: Along-axis command (/Ctrl speed), positive ahead.
        heading_rad: Heading the boat should have (its axis along it).
        pivot: Turn on the spot (the heading is far off).
        distance_m: Distance to the point.
    """

    mode: StationMode
    surge: float
    heading_rad: float
    pivot: bool
    distance_m: float


def along_axis_push(nav: NavState, point: tuple[float, float], gains: StationGains,
                    integral: float = 0.0) -> float:
    """The along-axis PD (+ integral term) command that holds ``point`` along the boat's
    axis: positive pushes ahead."""
    h = nav.heading_rad
    error = (point[0] - nav.x_m) * math.cos(h) + (point[1] - nav.y_m) * math.sin(h)
    speed = nav.sog_mps * math.cos(nav.course_rad - h)
    push = gains.kp_per_m * error - gains.kd_per_mps * speed + integral
    return max(-gains.max_command, min(gains.max_command, push))


class StationKeeper:
    """The state of one hold (see the module docstring).

    Args:
        gains: The :class:`StationGains`.
    """

    def __init__(self, gains: StationGains | None = None) -> None:
        self.gains = gains if gains is not None else StationGains()
        self.reset()

    def reset(self) -> None:
        """Forget the mode, the push learned and the heading held."""
        self.mode: StationMode = "aim"
        #: The push that holds the boat against wind and current, in command units in
        #: the local frame (north, east): the integral of the position error.
        self.push_ne = (0.0, 0.0)
        self.held_heading_rad: float | None = None
        self._astern = False

    @property
    def integral(self) -> float:
        """The size of the push learned."""
        return math.hypot(*self.push_ne)

    def step(self, nav: NavState, point: tuple[float, float], radius_m: float,
             heading_rad: float | None, dt_s: float) -> StationStep:
        """The decision for this tick (``heading_rad``: the heading asked for, or None)."""
        g = self.gains
        dx, dy = point[0] - nav.x_m, point[1] - nav.y_m
        dist = math.hypot(dx, dy)
        enter = max(0.5, g.enter_fraction * radius_m)
        leave = max(1.0, g.leave_fraction * radius_m)
        if self.mode == "hold" and dist > leave:
            self.mode = "aim"
        elif self.mode == "aim" and dist < enter:
            self.mode = "hold"
            self.held_heading_rad = nav.heading_rad
        if (self.mode == "hold" or dist < 2.0 * leave) and dt_s > 0.0 and g.ki_per_m_s > 0.0:
            # The push is learned in the local frame, both axes, so it still holds when
            # the boat turns (the wind does not turn with it).
            px, py = self.push_ne
            px += g.ki_per_m_s * dx * dt_s
            py += g.ki_per_m_s * dy * dt_s
            size = math.hypot(px, py)
            if size > g.integral_limit:
                px, py = px * g.integral_limit / size, py * g.integral_limit / size
            self.push_ne = (px, py)
        if self.mode == "aim":
            bearing = math.atan2(dy, dx)
            off = wrap_pi(bearing - nav.heading_rad)
            # Re-aim bow first (propellers are weak astern, and some boats barely go
            # astern at all); back stern first only from just outside the hold zone, and
            # keep the end chosen until the point is clearly on the other side.
            if dist > 2.0 * leave:
                self._astern = False
            elif self._astern:
                self._astern = abs(off) > math.pi - g.reverse_rad + 0.35
            else:
                self._astern = abs(off) > g.reverse_rad
            target = wrap_pi(bearing + math.pi) if self._astern else bearing
            pivot = abs(wrap_pi(target - nav.heading_rad)) > g.pivot_rad
        else:
            drift_away = nav.sog_mps > 0.1 and (
                dx * math.cos(nav.course_rad) + dy * math.sin(nav.course_rad) < 0.0)
            if heading_rad is not None:
                target = heading_rad
            elif self.integral > 0.15:
                # Bow into what pushes the boat: ahead is the stronger way to push.
                target = math.atan2(self.push_ne[1], self.push_ne[0])
            elif drift_away:
                # Before the push is learned: bow into the drift the sea gives the boat.
                target = wrap_pi(nav.course_rad + math.pi)
                self.held_heading_rad = target
            else:
                target = self.held_heading_rad if self.held_heading_rad is not None else (
                    nav.heading_rad)
            pivot = abs(wrap_pi(target - nav.heading_rad)) > g.pivot_rad
        h = nav.heading_rad
        learned = self.push_ne[0] * math.cos(h) + self.push_ne[1] * math.sin(h)
        surge = along_axis_push(nav, point, g, learned)
        if pivot:
            surge = max(-0.3, min(0.3, surge))  # mostly turning: hold the place along the axis
        return StationStep(self.mode, surge, wrap_pi(target), pivot, dist)
