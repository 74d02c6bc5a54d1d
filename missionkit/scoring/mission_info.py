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
    HoldsStation,
    PassesGate,
    PassesObject,
    SweepsArea,
)
from missionkit.mission.model import Mission
from missionkit.mission.types import Point

__all__ = [
    "ExpectedPass",
    "Sweep",
    "TargetRule",
    "approach_states",
    "circled_colour",
    "course_line",
    "course_waypoints",
    "expected_passes",
    "gate_colour",
    "geofence",
    "holds",
    "keep_clear_rules",
    "sweep_states",
    "sweeps",
    "target_rules",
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


def keep_clear_rules(mission: Mission) -> list[tuple[str, float]]:
    """``(colour, clearance_m)`` of the mission's ``keep_clear``, one per colour.

    A colour listed twice keeps the larger clearance; colours in file order.
    """
    out: dict[str, float] = {}
    for rule in mission.keep_clear:
        out[rule.colour] = max(out.get(rule.colour, 0.0), float(rule.clearance))
    return list(out.items())


@dataclass(frozen=True, slots=True)
class TargetRule:
    """The balls of one colour the mission goes for, and the ring they must be circled in.

    Attributes:
        colour: The colour its ``ApproachesTargets`` / ``CirclesTargets`` declare.
        states: The states whose actions declare it, in file order.
        inner_m: The circle counts only this far from the ball's centre or farther.
        outer_m: ... and this close or closer (see :func:`target_rules`).
        orbit_radius_m: The declared circle's radius; None when the colour is only
            approached (the ring is then Task 3's: within 10 m).
    """

    colour: str
    states: tuple[str, ...]
    inner_m: float
    outer_m: float
    orbit_radius_m: float | None


def target_rules(mission: Mission, default_outer_m: float) -> list[TargetRule]:
    """One :class:`TargetRule` per colour the mission approaches or circles, in file order.

    The ring of a circled colour runs from the first ``CirclesTargets`` of that colour's
    radius less the mission's ``guidance.victory_radius`` (the declaration does not
    carry the action's own) out to that radius plus the victory radius, or to
    ``default_outer_m`` when that is farther: an orbit as flown swings wider than its
    waypoints between them and on the way in (out to about radius + 2 victory radii on
    the IIVC rescue), and a stretch that leaves the ring ends the count. A colour only
    approached gets ``0 .. default_outer_m``.
    """
    states: dict[str, list[str]] = {}
    circles: dict[str, CirclesTargets] = {}
    found: list[tuple[str, ApproachesTargets | CirclesTargets]] = [
        *mission.declared(ApproachesTargets), *mission.declared(CirclesTargets)]
    for name, d in found:
        states.setdefault(d.colour, [])
        if name not in states[d.colour]:
            states[d.colour].append(name)
        if isinstance(d, CirclesTargets):
            circles.setdefault(d.colour, d)
    order = {name: i for i, name in enumerate(mission.states)}
    out = []
    for colour, names in states.items():
        names.sort(key=order.__getitem__)
        circle = circles.get(colour)
        if circle is None:
            out.append(TargetRule(colour, tuple(names), 0.0, default_outer_m, None))
            continue
        slack = float(mission.guidance.victory_radius)
        out.append(TargetRule(colour, tuple(names), max(0.0, circle.radius_m - slack),
                              max(circle.radius_m + slack, default_outer_m), circle.radius_m))
    return sorted(out, key=lambda r: order[r.states[0]])


def holds(mission: Mission) -> list[tuple[str, HoldsStation]]:
    """States whose actions hold station (:class:`HoldsStation`), first one per state."""
    out: dict[str, HoldsStation] = {}
    for name, d in mission.declared(HoldsStation):
        out.setdefault(name, d)
    return list(out.items())


@dataclass(frozen=True, slots=True)
class Sweep:
    """One area the mission sweeps, with the states that sweep it.

    Attributes:
        states: States whose actions declare this very sweep (Task 3's S1 and S2).
        area: Corners ``(x, y)`` in order.
        footprint_m: The declared footprint, else the lane spacing; None if neither.
    """

    states: tuple[str, ...]
    area: tuple[XY, ...]
    footprint_m: float | None


def sweeps(mission: Mission) -> list[Sweep]:
    """The mission's sweeps (:class:`SweepsArea`); equal declarations are one sweep."""
    found: dict[SweepsArea, list[str]] = {}
    for name, d in mission.declared(SweepsArea):
        found.setdefault(d, [])
        if name not in found[d]:
            found[d].append(name)
    out = []
    for d, names in found.items():
        footprint = d.footprint_m if d.footprint_m is not None else d.lane_spacing_m
        out.append(Sweep(tuple(names), tuple(_xy(p) for p in d.area), footprint))
    return out


def geofence(mission: Mission) -> tuple[XY, ...] | None:
    """The mission's geofence corners, or None without one."""
    fence = mission.limits.geofence
    return tuple(_xy(p) for p in fence) if fence else None
