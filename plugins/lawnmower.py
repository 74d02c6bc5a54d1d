"""lawnmower: a boustrophedon sweep of a rectangle or polygon (the paper's Task 3 search).

Lanes run along `direction` (default: the area's longest edge), `spacing` apart
(default: `footprint` x (1 - `overlap`), the sea the camera and lidar cover on
one lane), the first and last half a spacing inside the area, each clipped to
the polygon and `margin` inside its edges; the sweep starts at the corner
`start_corner` and joins the lanes end to end. Succeeds at the last lane's end
(the paper's `Arrive H`). Re-entering the state resumes on the lane left.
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
    Length,
    Point,
    SweepsArea,
)
from missionkit.mission.geometry import polygon_area, self_intersection

from ._common import Underway


class LawnmowerParams(Underway):
    """Sweep an area in parallel lanes joined at their ends."""

    area: list[Point] = Field(
        description="corners of the area in order (4 for a rectangle, 3 or more for a polygon)"
    )
    spacing: Length | None = Field(
        None, gt=0, description="distance between lanes; default: footprint x (1 - overlap)"
    )
    footprint: Length | None = Field(
        None, gt=0, description="width of sea the sensors cover on one lane (camera and lidar)"
    )
    overlap: float = Field(0.2, ge=0, lt=1, description="fraction of footprint lanes share")
    start_corner: int = Field(1, ge=1, description="corner (1-based, in `area` order) to start")
    direction: Angle | None = Field(
        None, description="lane direction, clockwise from north; default: the longest edge"
    )
    margin: Length = Field(0.0, ge=0, description="keep lanes this far inside the area edge")
    corners: Literal["none", "turn_in_place"] = Field(
        "none", description="corner strategy at lane ends, as in follow_path"
    )


def lane_spacing(params: LawnmowerParams) -> float | None:
    """The lane spacing in metres the params ask for, or None if they give no way to tell."""
    if params.spacing is not None:
        return params.spacing
    if params.footprint is not None:
        return params.footprint * (1.0 - params.overlap)
    return None


def lane_direction(params: LawnmowerParams) -> float:
    """Lane direction in radians: the given one, or that of the longest edge of the area."""
    if params.direction is not None:
        return params.direction
    pts = params.area
    best, best_len = 0.0, -1.0
    for i in range(len(pts)):
        a, b = pts[i], pts[(i + 1) % len(pts)]
        length = math.hypot(b.x - a.x, b.y - a.y)
        if length > best_len:
            best, best_len = math.atan2(b.y - a.y, b.x - a.x), length
    return best


def width_across(params: LawnmowerParams) -> float:
    """Width of the area across the lanes (perpendicular to the lane direction)."""
    d = lane_direction(params)
    across = [-p.x * math.sin(d) + p.y * math.cos(d) for p in params.area]
    return max(across) - min(across)


def _check(params: LawnmowerParams, ctx: CheckContext) -> Iterator[Finding]:
    pts = params.area
    if len(pts) < 3:
        yield Finding(("area",), "geometry", f"`area` needs at least 3 corners, got {len(pts)}")
        return
    if self_intersection([p.as_tuple() for p in pts]) is not None:
        yield Finding(("area",), "geometry", "`area` edges cross; list corners in order")
        return
    if abs(polygon_area([p.as_tuple() for p in pts])) < 1.0:
        yield Finding(("area",), "geometry", "`area` encloses less than 1 square metre")
        return
    if params.start_corner > len(pts):
        yield Finding(
            ("start_corner",),
            "geometry",
            f"`start_corner` {params.start_corner} but `area` has {len(pts)} corners",
        )
    spacing = lane_spacing(params)
    if spacing is None:
        yield Finding(
            ("area",),
            "missing-key",
            "give `spacing`, or `footprint` to derive it from the sensors",
        )
        return
    width = width_across(params) - 2 * params.margin
    if width <= 0:
        yield Finding(("margin",), "geometry", "`margin` leaves no room inside the area")
    elif spacing > width:
        yield Finding(
            ("spacing",) if params.spacing is not None else ("footprint",),
            "geometry",
            f"lane spacing {spacing:.1f} m is wider than the area across the lanes "
            f"({width:.1f} m): the sweep would have one lane",
            "reduce `spacing` or use `follow_path`",
        )


def _declares(params: LawnmowerParams) -> tuple[Declaration, ...]:
    start = params.area[(params.start_corner - 1) % len(params.area)]
    return (
        SweepsArea(
            area=tuple(params.area),
            start=start,
            lane_spacing_m=lane_spacing(params),
            footprint_m=params.footprint,
        ),
    )


ACTION = ActionSpec(
    name="lawnmower",
    behaviour="missionkit_plugins.bt_legs:Lawnmower",
    params=LawnmowerParams,
    summary="Sweep a rectangle or polygon in lanes spaced by the sensor footprint.",
    needs=("nav", "plan"),
    checker=_check,
    declares=_declares,
    declaration_kinds=(SweepsArea,),
)
