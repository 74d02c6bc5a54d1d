"""Guidance requests: what the mission engine asks the autopilot to do.

Requests are frozen, hashable dataclasses validated on construction. The autopilot
keeps working on a request while it receives an equal one each tick and starts over
when the request changes; to restart an identical request call ``Autopilot.reset()``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from missionkit.guidance.errors import (
    RequestError,
    require_finite,
    require_non_negative,
    require_positive,
)
from missionkit.guidance.track import MIN_LEG_LENGTH_M

CornerStrategy = Literal["none", "turn_in_place"]

_TEN_DEG_RAD = math.radians(10.0)


@dataclass(frozen=True, slots=True)
class FollowLegs:
    """Follow the straight legs between waypoints (paper Algorithms 1 and 2).

    Attributes:
        waypoints: ``((x_m, y_m), ...)`` in the local frame, at least two, no two
            consecutive points equal.
        start_leg: Leg to start (or resume) on; leg k runs from waypoint k to k+1.
        victory_radius_m: Switch to the next leg when the distance still to go is below
            this (Algorithm 1, paper 5 m). Used when ``corner == "none"``.
        speed_mps: Desired speed over ground along the legs.
        corner: ``"none"`` (Algorithm 1) or ``"turn_in_place"`` (Algorithm 2).
        turn_threshold_m: With ``"turn_in_place"``, pivot when the distance to go is
            below this (paper 3 m); it also marks the final waypoint reached.
        heading_tolerance_rad: Leave the pivot within this of the next leg (paper 10 deg).
        slow_before_corners: Reduce speed before sharp corners (``v <= sqrt(a_max r)``).
        corner_overshoot_m: Overshoot accepted at a corner, used for the turn radius
            ``r = overshoot / (1 - cos theta)`` of the speed limit.
        lookahead_m: LOS lookahead Delta for these legs; None: the autopilot's.
    """

    waypoints: tuple[tuple[float, float], ...]
    start_leg: int = 0
    victory_radius_m: float = 5.0
    speed_mps: float = 1.0
    corner: CornerStrategy = "none"
    turn_threshold_m: float = 3.0
    heading_tolerance_rad: float = _TEN_DEG_RAD
    slow_before_corners: bool = False
    corner_overshoot_m: float = 1.0
    lookahead_m: float | None = None

    def __post_init__(self) -> None:
        try:
            points = tuple((float(p[0]), float(p[1])) for p in self.waypoints)
        except (TypeError, ValueError, IndexError):
            raise RequestError(
                "FollowLegs.waypoints must be a sequence of (x_m, y_m) pairs"
            ) from None
        if any(len(p) != 2 for p in self.waypoints):
            raise RequestError("FollowLegs.waypoints must hold (x_m, y_m) pairs only")
        if len(points) < 2:
            raise RequestError(f"FollowLegs needs at least 2 waypoints, got {len(points)}")
        for i, (x, y) in enumerate(points):
            require_finite(x, f"FollowLegs.waypoints[{i}] x_m", RequestError)
            require_finite(y, f"FollowLegs.waypoints[{i}] y_m", RequestError)
            if i and math.hypot(x - points[i - 1][0], y - points[i - 1][1]) < MIN_LEG_LENGTH_M:
                raise RequestError(
                    f"FollowLegs.waypoints[{i}] equals waypoints[{i - 1}]: zero-length leg"
                )
        object.__setattr__(self, "waypoints", points)
        if not isinstance(self.start_leg, int) or not 0 <= self.start_leg < len(points) - 1:
            raise RequestError(
                f"FollowLegs.start_leg must be an int in [0, {len(points) - 2}], "
                f"got {self.start_leg!r}"
            )
        require_positive(self.victory_radius_m, "FollowLegs.victory_radius_m", RequestError)
        require_non_negative(self.speed_mps, "FollowLegs.speed_mps", RequestError)
        if self.corner not in ("none", "turn_in_place"):
            raise RequestError(
                f"FollowLegs.corner must be 'none' or 'turn_in_place', got {self.corner!r}"
            )
        require_positive(self.turn_threshold_m, "FollowLegs.turn_threshold_m", RequestError)
        tol = require_positive(
            self.heading_tolerance_rad, "FollowLegs.heading_tolerance_rad", RequestError
        )
        if tol >= math.pi:
            raise RequestError(f"FollowLegs.heading_tolerance_rad must be < pi, got {tol}")
        require_positive(self.corner_overshoot_m, "FollowLegs.corner_overshoot_m", RequestError)
        if self.lookahead_m is not None:
            require_positive(self.lookahead_m, "FollowLegs.lookahead_m", RequestError)

    @property
    def switch_distance_m(self) -> float:
        """Distance to go at which a waypoint counts as reached for this strategy."""
        return self.turn_threshold_m if self.corner == "turn_in_place" else self.victory_radius_m


@dataclass(frozen=True, slots=True)
class HoldHeading:
    """Keep a heading at a speed (PID on heading, no position control).

    Attributes:
        heading_rad: Heading to hold, clockwise from north.
        speed_mps: Desired speed over ground (0 allowed).
    """

    heading_rad: float
    speed_mps: float = 0.0

    def __post_init__(self) -> None:
        require_finite(self.heading_rad, "HoldHeading.heading_rad", RequestError)
        require_non_negative(self.speed_mps, "HoldHeading.speed_mps", RequestError)


@dataclass(frozen=True, slots=True)
class TurnInPlace:
    """Pivot on the spot (differential thrust) to a heading.

    Attributes:
        heading_rad: Target heading, clockwise from north.
        tolerance_rad: Done when the heading error is below this (paper 10 deg).
        hold_surge: Hold the surge speed near zero while turning (a pivot beside an
            object, where creeping ahead would touch it). Corner pivots leave it off:
            the little way they keep helps the boat onto the next leg.
        hold_at: With ``hold_surge``, a point ``(x_m, y_m)`` to hold along the boat's
            axis while it turns (where the pivot began): a current or wind that carries
            the boat ahead or astern is worked against, not only its own creep. None
            holds the surge speed only.
    """

    heading_rad: float
    tolerance_rad: float = _TEN_DEG_RAD
    hold_surge: bool = False
    hold_at: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        require_finite(self.heading_rad, "TurnInPlace.heading_rad", RequestError)
        if self.hold_at is not None:
            try:
                x, y = (float(v) for v in self.hold_at)
            except (TypeError, ValueError):
                raise RequestError("TurnInPlace.hold_at must be an (x_m, y_m) pair") from None
            require_finite(x, "TurnInPlace.hold_at x_m", RequestError)
            require_finite(y, "TurnInPlace.hold_at y_m", RequestError)
            object.__setattr__(self, "hold_at", (x, y))
        tol = require_positive(self.tolerance_rad, "TurnInPlace.tolerance_rad", RequestError)
        if tol >= math.pi:
            raise RequestError(f"TurnInPlace.tolerance_rad must be < pi, got {tol}")


@dataclass(frozen=True, slots=True)
class ApproachPoint:
    """Steer straight at a point, slowing down near it; zero thrust once arrived.

    Attributes:
        x_m: North of the point.
        y_m: East of the point.
        speed_mps: Cruise speed.
        arrive_radius_m: Arrived when closer than this.
    """

    x_m: float
    y_m: float
    speed_mps: float = 1.0
    arrive_radius_m: float = 2.0

    def __post_init__(self) -> None:
        require_finite(self.x_m, "ApproachPoint.x_m", RequestError)
        require_finite(self.y_m, "ApproachPoint.y_m", RequestError)
        require_non_negative(self.speed_mps, "ApproachPoint.speed_mps", RequestError)
        require_positive(self.arrive_radius_m, "ApproachPoint.arrive_radius_m", RequestError)


@dataclass(frozen=True, slots=True)
class HoldPosition:
    """Station keeping inside a circle (active thrust, not zero thrust).

    Attributes:
        x_m: North of the centre.
        y_m: East of the centre.
        radius_m: Radius of the circle to stay in.
        heading_rad: Heading to pivot to while inside the circle, or None to idle.
    """

    x_m: float
    y_m: float
    radius_m: float = 3.0
    heading_rad: float | None = None

    def __post_init__(self) -> None:
        require_finite(self.x_m, "HoldPosition.x_m", RequestError)
        require_finite(self.y_m, "HoldPosition.y_m", RequestError)
        require_positive(self.radius_m, "HoldPosition.radius_m", RequestError)
        if self.heading_rad is not None:
            require_finite(self.heading_rad, "HoldPosition.heading_rad", RequestError)


@dataclass(frozen=True, slots=True)
class Stop:
    """Zero thrust."""


GuidanceRequest = FollowLegs | HoldHeading | TurnInPlace | ApproachPoint | HoldPosition | Stop
