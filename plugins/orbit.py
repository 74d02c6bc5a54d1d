"""orbit: circle a target on N points (the paper's S4, 5 points, rescuing a yellow ball).

Plans `points` waypoints on a circle of `radius` around the target ball (the one
the state before locked, else the nearest open ball of `colour`), the last
waypoint `overlap` (30 deg) past the bearing the boat came from, so the track has
wound once around the ball by the time the last waypoint counts as reached (within
the victory radius, short of it). `direction: auto` goes anticlockwise when the ball
lies left of the interrupted path and clockwise when right (paper S4); a boat more
than 10 m off that path's leg goes the way its heading turns least. When the last waypoint is
reached (`arrived(5)` for 5 points) the ball is marked `mark` (default
`rescued`) and is never chased again.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field

from missionkit.engine.plugin import (
    ActionSpec,
    Angle,
    CirclesTargets,
    Colour,
    Declaration,
    Length,
)

from ._common import Underway


class OrbitParams(Underway):
    """Plan N points on a circle around the target ball and follow them."""

    colour: Colour = Field("yellow", description="colour of the target ball")
    points: int = Field(5, ge=3, le=72, description="waypoints on the circle")
    radius: Length = Field(4.0, gt=0, description="circle radius around the ball centre")
    overlap: Angle = Field(
        math.radians(30.0), ge=0.0, le=math.pi,
        description="how far past the starting bearing the last waypoint lies, so the "
        "track has wound a full turn when it counts as reached",
    )
    direction: Literal["auto", "clockwise", "anticlockwise"] = Field(
        "auto",
        description="`auto`: anticlockwise when the ball is left of the path, clockwise "
        "when right (paper S4); more than 10 m off the path, the way the boat's heading "
        "turns least",
    )
    mark: Literal["rescued", "passed", "visited"] = Field(
        "rescued", description="status the ball gets when the orbit closes"
    )


def _declares(params: OrbitParams) -> tuple[Declaration, ...]:
    return (CirclesTargets(params.colour, radius_m=params.radius, points=params.points),)


ACTION = ActionSpec(
    name="orbit",
    behaviour="missionkit_plugins.bt_targets:Orbit",
    params=OrbitParams,
    summary="Circle the target ball on N points; marks it rescued when the circle closes.",
    needs=("nav", "tracks"),
    declares=_declares,
    declaration_kinds=(CirclesTargets,),
)
