"""Params shared by several built-in actions, and their geometry checks."""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence

from pydantic import Field

from missionkit.engine.plugin import Finding, Length, Params, Point, Speed


class Underway(Params):
    """Params of actions that steer along legs with LOS guidance."""

    speed: Speed | None = Field(None, description="cruise speed; default: the mission's")
    victory_radius: Length | None = Field(
        None, description="distance to go at which a leg is done; default: the mission's"
    )
    lookahead: Length | None = Field(
        None, description="LOS lookahead Delta; default: the mission's"
    )


class Repeats(Params):
    """Params of actions whose plan can be flown more than once."""

    repeat: int = Field(
        1, ge=1, le=100,
        description="times the path is flown, one after the other (3: three laps of a "
        "patrol); a closed path (last waypoint = first) goes on from its first leg, an "
        "open one goes back from its last waypoint to its first; the plan numbers every "
        "lap's waypoints on (WP0..WP12 for 3 laps of a closed square)",
    )


def laps(points: Sequence[Point], repeat: int) -> list[Point]:
    """``points`` flown ``repeat`` times (see :class:`Repeats`)."""
    pts = list(points)
    if repeat <= 1 or len(pts) < 2:
        return pts
    first, last = pts[0], pts[-1]
    closed = math.hypot(last.x - first.x, last.y - first.y) < 0.01
    lap = pts[1:] if closed else pts
    return pts + lap * (repeat - 1)


def leg_findings(points: Sequence[Point], field: str, minimum: int = 2) -> Iterator[Finding]:
    """Findings for a waypoint list: too few points, or two equal points in a row."""
    if len(points) < minimum:
        yield Finding(
            (field,),
            "geometry",
            f"`{field}` needs at least {minimum} points, got {len(points)}",
        )
        return
    for i in range(1, len(points)):
        a, b = points[i - 1], points[i]
        if math.hypot(b.x - a.x, b.y - a.y) < 0.01:
            yield Finding(
                (field, i),
                "geometry",
                f"points {i} and {i + 1} of `{field}` are the same: a leg needs a length",
            )
