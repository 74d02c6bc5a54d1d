"""What an action does, in terms the rest of the framework reads: typed declarations.

An action plugin declares, from its parsed params, what it does for the mission: the
area it sweeps, the course it follows, the gate it crosses, the balls it circles.
The validator attaches the declarations to each plugin action of the
:class:`~missionkit.mission.model.Mission` it returns, so the layout generator, the
scorers and the onboard runtime ask the mission (``mission.declared(SweepsArea)``)
and never a plugin's name nor its params by duck typing: a third-party plugin that
declares a sweep gets balls laid in its area and is scored as a sweep.

Every kind is a frozen dataclass of plain data in the local frame (positions as
:class:`~missionkit.mission.types.Point`, x north, y east, metres; other quantities in
SI with the unit in the name). Each checks its own values on construction and raises
``ValueError`` or ``TypeError`` on a bad one; the validator turns that into a
diagnostic at the plugin's position. A consumer that wants a new kind subclasses
:class:`Declaration`; nothing here knows the engine or any plugin.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Literal, get_args

from .types import Point
from .vocabulary import COLOURS

__all__ = [
    "DECLARATION_KINDS",
    "ApproachesTargets",
    "CirclesTargets",
    "Declaration",
    "FollowsCourse",
    "HoldsStation",
    "PassSide",
    "PassesGate",
    "PassesObject",
    "SweepsArea",
    "TakesUploadedWaypoints",
]

#: The side of an object an action passes it on (``around``: one full circle round it).
PassSide = Literal["left", "right", "around"]


@dataclass(frozen=True, slots=True)
class Declaration:
    """Base of every declaration kind: one thing an action does for the mission."""


def _point(value: Any, what: str) -> Point:
    if isinstance(value, Point):
        return value
    if (
        isinstance(value, tuple | list)
        and len(value) == 2
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    ):
        return Point(x=float(value[0]), y=float(value[1]))
    raise TypeError(f"{what} must be a Point or an (x, y) pair of metres, got {value!r}")


def _points(value: Any, what: str, minimum: int) -> tuple[Point, ...]:
    if isinstance(value, str) or not isinstance(value, Iterable):
        raise TypeError(f"{what} must be a sequence of points, got {type(value).__name__}")
    points = tuple(_point(p, f"{what}[{i}]") for i, p in enumerate(value))
    if len(points) < minimum:
        raise ValueError(f"{what} needs at least {minimum} points, got {len(points)}")
    return points


def _positive(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"{what} must be a number, got {value!r}")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{what} must be a finite number above 0, got {value!r}")
    return float(value)


def _colour(value: Any, what: str = "colour") -> str:
    if value not in COLOURS:
        raise ValueError(f"{what} {value!r} is not a colour perception knows "
                         f"({', '.join(COLOURS)})")
    return str(value)


def _set(obj: object, name: str, value: object) -> None:
    object.__setattr__(obj, name, value)  # frozen: normalised once, in __post_init__


@dataclass(frozen=True, slots=True)
class SweepsArea(Declaration):
    """Sweeps an area to search it, as Task 3 searches its rescue area.

    Attributes:
        area: Corners of the area in order (a simple polygon, at least 3).
        start: Where the sweep begins (for a lane sweep, its start corner).
        lane_spacing_m: Distance between neighbouring lanes (or turns of a spiral);
            None when the action does not sweep in lanes.
        footprint_m: Width of sea the sensors cover on one lane; None if not given.
    """

    area: tuple[Point, ...]
    start: Point
    lane_spacing_m: float | None = None
    footprint_m: float | None = None

    def __post_init__(self) -> None:
        _set(self, "area", _points(self.area, "SweepsArea.area", 3))
        _set(self, "start", _point(self.start, "SweepsArea.start"))
        for name in ("lane_spacing_m", "footprint_m"):
            value = getattr(self, name)
            if value is not None:
                _set(self, name, _positive(value, f"SweepsArea.{name}"))


@dataclass(frozen=True, slots=True)
class FollowsCourse(Declaration):
    """Follows a course of straight legs: Task 1's path, Task 2's line A-B.

    Task 2's line A-B runs from the first waypoint to the last.

    Attributes:
        waypoints: The course's points in order (at least 2).
        victory_radius_m: Distance to go at which a leg counts as done; None: the
            mission's ``guidance.victory_radius``.
    """

    waypoints: tuple[Point, ...]
    victory_radius_m: float | None = None

    def __post_init__(self) -> None:
        _set(self, "waypoints", _points(self.waypoints, "FollowsCourse.waypoints", 2))
        if self.victory_radius_m is not None:
            _set(self, "victory_radius_m",
                 _positive(self.victory_radius_m, "FollowsCourse.victory_radius_m"))


@dataclass(frozen=True, slots=True)
class PassesGate(Declaration):
    """Passes between the two balls of a gate, as Task 2's start and end gates.

    Attributes:
        colour: Colour of the gate's balls.
        min_width_m: Narrowest pair of balls it takes for a gate.
        max_width_m: Widest pair of balls it takes for a gate.
    """

    colour: str
    min_width_m: float
    max_width_m: float

    def __post_init__(self) -> None:
        _set(self, "colour", _colour(self.colour, "PassesGate.colour"))
        low = _positive(self.min_width_m, "PassesGate.min_width_m")
        high = _positive(self.max_width_m, "PassesGate.max_width_m")
        if low >= high:
            raise ValueError(f"PassesGate.min_width_m {low:g} must be below "
                             f"max_width_m {high:g}")
        _set(self, "min_width_m", low)
        _set(self, "max_width_m", high)


@dataclass(frozen=True, slots=True)
class CirclesTargets(Declaration):
    """Circles target balls of a colour at a radius, as Task 3 rescues them.

    Attributes:
        colour: Colour of the balls it circles.
        radius_m: Radius of the circle round a ball's centre.
        points: Waypoints on the circle; None when it does not circle on waypoints.
    """

    colour: str
    radius_m: float
    points: int | None = None

    def __post_init__(self) -> None:
        _set(self, "colour", _colour(self.colour, "CirclesTargets.colour"))
        _set(self, "radius_m", _positive(self.radius_m, "CirclesTargets.radius_m"))
        if self.points is not None and (
            isinstance(self.points, bool) or not isinstance(self.points, int) or self.points < 3
        ):
            raise ValueError(f"CirclesTargets.points must be an int >= 3, got {self.points!r}")


@dataclass(frozen=True, slots=True)
class ApproachesTargets(Declaration):
    """Heads for tracked target balls of a colour, as Task 3 before it circles them.

    Attributes:
        colour: Colour of the balls it approaches.
    """

    colour: str

    def __post_init__(self) -> None:
        _set(self, "colour", _colour(self.colour, "ApproachesTargets.colour"))


@dataclass(frozen=True, slots=True)
class PassesObject(Declaration):
    """Passes a ball on a given side, or circles it, as Task 2 passes its obstacles.

    Attributes:
        colour: Colour of the ball it passes.
        side: ``left`` (the ball stays to starboard), ``right`` or ``around``.
        clearance_m: Closest distance to the ball's centre it keeps; None if not given.
    """

    colour: str
    side: PassSide
    clearance_m: float | None = None

    def __post_init__(self) -> None:
        _set(self, "colour", _colour(self.colour, "PassesObject.colour"))
        if self.side not in get_args(PassSide):
            raise ValueError(f"PassesObject.side must be one of "
                             f"{', '.join(get_args(PassSide))}, got {self.side!r}")
        if self.clearance_m is not None:
            _set(self, "clearance_m", _positive(self.clearance_m, "PassesObject.clearance_m"))


@dataclass(frozen=True, slots=True)
class HoldsStation(Declaration):
    """Keeps station within a radius of a point, as the `hold` action does.

    Attributes:
        position: The point held; None: where the boat is when the state is entered.
        radius_m: How far from the point the boat may be once it is there.
    """

    position: Point | None
    radius_m: float

    def __post_init__(self) -> None:
        if self.position is not None:
            _set(self, "position", _point(self.position, "HoldsStation.position"))
        _set(self, "radius_m", _positive(self.radius_m, "HoldsStation.radius_m"))


@dataclass(frozen=True, slots=True)
class TakesUploadedWaypoints(Declaration):
    """Takes a waypoint list uploaded from the ground station in place of its own.

    Attributes:
        param: Name of the action's param (a list of points) the uploaded list replaces.
    """

    param: str = "waypoints"

    def __post_init__(self) -> None:
        if not isinstance(self.param, str) or not self.param.isidentifier():
            raise ValueError(f"TakesUploadedWaypoints.param must name a param, "
                             f"got {self.param!r}")


#: The kinds missionkit itself reads (the layout generator, the scorers, the onboard
#: runtime), in the order the docs list them.
DECLARATION_KINDS: tuple[type[Declaration], ...] = (
    SweepsArea,
    FollowsCourse,
    PassesGate,
    PassesObject,
    ApproachesTargets,
    CirclesTargets,
    HoldsStation,
    TakesUploadedWaypoints,
)
