"""follow_path: LOS guidance along a list of waypoints (paper Algorithm 1, and 2 at corners).

Follows the legs between consecutive waypoints with LOS guidance (paper Eq. 1) and
the heading autopilot; a leg is done when the distance still to go along it is
below the victory radius. With `corners: turn_in_place` (Algorithm 2) the boat
stops at `turn_threshold` before each corner and pivots on opposite thrusters
(/Diff) until it points within `heading_tolerance` of the next leg - the same
pivot the `turn_in_place` action uses. With `repeat: N` the path is flown N times
(a closed path goes on from its first leg, an open one goes back to its first
waypoint): one plan of every lap's waypoints, numbered on, so progress, the
ground station's mission and MISSION_CURRENT count through the laps. Succeeds at the
last waypoint of the last lap (`path_done`). The plan is kept: re-entering the
state resumes on the leg left.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Literal

from pydantic import Field

from missionkit.engine.plugin import (
    ActionSpec,
    Angle,
    CheckContext,
    Declaration,
    Finding,
    FollowsCourse,
    Length,
    Point,
    TakesUploadedWaypoints,
)

from ._common import Repeats, Underway, laps, leg_findings


class FollowPathParams(Underway, Repeats):
    """Follow the legs between consecutive waypoints."""

    waypoints: list[Point] = Field(description="at least 2 points; legs join them in order")
    corners: Literal["none", "turn_in_place"] = Field(
        "none",
        description="corner strategy: `none` (Algorithm 1) or `turn_in_place` (Algorithm 2: "
        "stop and pivot on opposite thrusters before the next leg)",
    )
    turn_threshold: Length = Field(
        3.0, description="with turn_in_place: distance to go at which the pivot starts"
    )
    heading_tolerance: Angle = Field(
        math.radians(10.0),
        description="with turn_in_place: heading error to the next leg that ends the pivot",
    )
    slow_down: bool = Field(False, description="reduce speed before sharp corners")
    resume: bool = Field(
        True, description="on re-entry, go on from the leg left rather than the first"
    )
    from_ground_station: bool = Field(
        False,
        description="a waypoint list uploaded from the ground station replaces `waypoints`",
    )


def _check(params: FollowPathParams, ctx: CheckContext) -> Iterator[Finding]:
    yield from leg_findings(params.waypoints, "waypoints")


def _declares(params: FollowPathParams) -> tuple[Declaration, ...]:
    # every lap: the checks of clearance and coverage and the scorers see the whole course
    course = FollowsCourse(tuple(laps(params.waypoints, params.repeat)),
                           victory_radius_m=params.victory_radius)
    if params.from_ground_station:
        return course, TakesUploadedWaypoints(param="waypoints")
    return (course,)


ACTION = ActionSpec(
    name="follow_path",
    behaviour="missionkit_plugins.bt_legs:FollowPath",
    params=FollowPathParams,
    summary="Follow straight legs through waypoints with LOS guidance; corner strategy option.",
    needs=("nav", "plan"),
    checker=_check,
    declares=_declares,
    declaration_kinds=(FollowsCourse, TakesUploadedWaypoints),
)
