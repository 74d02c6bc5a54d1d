"""What the scorers read of a validated mission: expected passes, colours, course, limits.

Only the mission's data is read: what its actions declare they do
(``mission.declared(kind)``, :mod:`missionkit.mission.declarations`), its ``limits``
and ``guidance``; never a plugin's name, and nothing here runs the engine. So a
third-party plugin that declares a sweep or a circling is scored as one. Each helper
returns None (or an empty list) when the mission does not say, and the scorer then
falls back on the run's own data or a documented default.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from missionkit.mission.declarations import (
    ApproachesTargets,
    CirclesTargets,
    FollowsCourse,
    PassesGate,
    PassesObject,
    SweepsArea,
)
from missionkit.mission.model import Mission
from missionkit.mission.types import Point

__all__ = [
    "ExpectedPass",
    "approach_states",
    "circled_colour",
    "course_line",
    "course_waypoints",
    "expected_passes",
    "gate_colour",
    "sweep_states",
    "time_limit_s",
]

XY = tuple[float, float]


@dataclass(frozen=True, slots=True)
class ExpectedPass:
    """One declared pass of an object (:class:`PassesObject`), in state order.

    Attributes:
        state: Name of the state whose action passes it.
        side: ``left``, ``right`` or ``around``.
        colour: Colour of the ball it acts on.
    """

    state: str
    side: str
    colour: str


def expected_passes(mission: Mission) -> list[ExpectedPass]:
    """The mission's declared passes in state order (Task 2's left / around / right)."""
    return [ExpectedPass(name, d.side, d.colour) for name, d in mission.declared(PassesObject)]


def gate_colour(mission: Mission | None) -> str | None:
    """Colour of the mission's first declared gate (:class:`PassesGate`), or None."""
    gates = mission.declared(PassesGate) if mission is not None else []
    return gates[0][1].colour if gates else None


def circled_colour(mission: Mission | None) -> str | None:
    """Colour of the balls the mission first declares it circles (:class:`CirclesTargets`)."""
    circles = mission.declared(CirclesTargets) if mission is not None else []
    return circles[0][1].colour if circles else None


def approach_states(mission: Mission) -> set[str]:
    """States whose actions approach target balls (:class:`ApproachesTargets`)."""
    return {name for name, _ in mission.declared(ApproachesTargets)}


def sweep_states(mission: Mission) -> set[str]:
    """States whose actions sweep an area (:class:`SweepsArea`)."""
    return {name for name, _ in mission.declared(SweepsArea)}


def _xy(point: Point) -> XY:
    return float(point.x), float(point.y)


def course_line(mission: Mission | None) -> tuple[XY, XY] | None:
    """First to last waypoint of the mission's first declared course (Task 2's line A -> B).

    Courses that end where they start are passed over (they give no direction).
    """
    if mission is None:
        return None
    for _, course in mission.declared(FollowsCourse):
        a, b = _xy(course.waypoints[0]), _xy(course.waypoints[-1])
        if a != b:
            return a, b
    return None


def course_waypoints(mission: Mission | None) -> tuple[tuple[XY, ...], float] | None:
    """Waypoints and victory radius of the mission's first declared course (Task 1)."""
    if mission is None:
        return None
    for _, course in mission.declared(FollowsCourse):
        radius = course.victory_radius_m
        if radius is None:
            radius = mission.guidance.victory_radius
        return tuple(_xy(p) for p in course.waypoints), float(radius)
    return None


def time_limit_s(mission: Mission | None) -> float:
    """The mission's time limit (inf without one)."""
    if mission is None or mission.limits.time is None:
        return math.inf
    return float(mission.limits.time)
