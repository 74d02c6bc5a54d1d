"""`zigzag`: a zig-zag sweep along a centre line, `width` wide, in `legs` diagonal legs."""

from __future__ import annotations

import math
from collections.abc import Iterable

from pydantic import Field

from missionkit.engine.plugin import (
    ActionSpec,
    CheckContext,
    Finding,
    Length,
    Point,
    SweepsArea,
)
from zoo_search.geometry import corridor, inside, zigzag_points
from zoo_search.legs import LegsParams

MIN_LEG_M = 6.0  # shorter diagonal legs are inside the boat's turning circle


class ZigzagParams(LegsParams):
    """Diagonal legs between the two edges of a corridor round the line start-end."""

    start: Point = Field(description="start of the corridor's centre line")
    end: Point = Field(description="end of the corridor's centre line")
    width: Length = Field(20.0, gt=0, description="corridor width, edge to edge")
    legs: int = Field(6, ge=1, le=100, description="number of diagonal legs")


def points(params: ZigzagParams) -> list[tuple[float, float]]:
    s, e = params.start, params.end
    return zigzag_points((s.x, s.y), (e.x, e.y), params.width, params.legs)


def swept_within(params: ZigzagParams) -> float:
    """A turning point counts as swept when the boat came this near it (the sweep's
    resume, :class:`missionkit.engine.sweep.SweepRejoin`)."""
    return max(3.0, params.width / (2.0 * params.legs))


def check(params: ZigzagParams, ctx: CheckContext) -> Iterable[Finding]:
    s, e = params.start, params.end
    length = math.hypot(e.x - s.x, e.y - s.y)
    if length < MIN_LEG_M:
        return [Finding(("end",), "geometry", f"the centre line is only {length:.1f} m long")]
    leg = math.hypot(length / params.legs, params.width)
    findings: list[Finding] = []
    if leg < MIN_LEG_M:
        findings.append(
            Finding(
                ("legs",),
                "geometry",
                f"diagonal legs of {leg:.1f} m are shorter than {MIN_LEG_M:g} m",
                hint="fewer legs or a wider corridor",
            )
        )
    if ctx.geofence:
        fence = [(p.x, p.y) for p in ctx.geofence]
        outside = [i for i, p in enumerate(points(params)) if not inside(p, fence)]
        if outside:
            findings.append(
                Finding(
                    ("width",),
                    "geometry",
                    f"turning point {outside[0]} of the zig-zag lies outside the geofence",
                )
            )
    return findings


def declares(params: ZigzagParams) -> list[SweepsArea]:
    s, e = params.start, params.end
    area = tuple(Point(x=x, y=y) for x, y in corridor((s.x, s.y), (e.x, e.y), params.width))
    length = math.hypot(e.x - s.x, e.y - s.y)
    first = points(params)[0]
    return [
        SweepsArea(
            area=area,
            start=Point(x=first[0], y=first[1]),
            lane_spacing_m=2.0 * length / params.legs,
        )
    ]


ACTION = ActionSpec(
    name="zigzag",
    params=ZigzagParams,
    summary="Zig-zag sweep of a corridor round a centre line, edge to edge.",
    needs=("nav", "plan"),
    behaviour="zoo_search.behaviours:Zigzag",
    checker=check,
    declares=declares,
    declaration_kinds=(SweepsArea,),
)
