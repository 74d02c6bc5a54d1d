"""`expanding_square`: the expanding-square search round a datum (IAMSAR vol. II).

Declared the way docs/plugins.md asks: a `Params` model, a `checker` for the geometry,
`declares` returning a `SweepsArea` (so the seeded `task3` layout puts balls in the
square and the scorers treat it as a sweep) and the behaviour named by string.
"""

from __future__ import annotations

from collections.abc import Iterable

from pydantic import Field

from missionkit.engine.plugin import (
    ActionSpec,
    Angle,
    CheckContext,
    Finding,
    Length,
    Point,
    SweepsArea,
)
from zoo_search.geometry import expanding_square_points, inside
from zoo_search.legs import LegsParams

MIN_SPACING_M = 4.0  # a leg shorter than this is inside the boat's turning circle


class ExpandingSquareParams(LegsParams):
    """Legs of s, s, 2s, 2s, 3s, ... from the datum, each turning 90 deg to starboard."""

    centre: Point = Field(description="the datum: where the search starts")
    legs: int = Field(8, ge=2, le=40, description="number of legs after the datum")
    spacing: Length = Field(8.0, gt=0, description="track spacing: the first leg's length")
    footprint: Length | None = Field(
        None, gt=0, description="sea width the sensors cover on one leg; default: the spacing"
    )
    first_course: Angle = Field(0.0, description="course of the first leg, clockwise from north")


def points(params: ExpandingSquareParams) -> list[tuple[float, float]]:
    c = params.centre
    return expanding_square_points((c.x, c.y), params.legs, params.spacing, params.first_course)


def swept_within(params: ExpandingSquareParams) -> float:
    """A turning point counts as swept when the boat came this near it (the sweep's
    resume, :class:`missionkit.engine.sweep.SweepRejoin`)."""
    return max(3.0, params.spacing / 3.0)


def check(params: ExpandingSquareParams, ctx: CheckContext) -> Iterable[Finding]:
    findings: list[Finding] = []
    if params.footprint is not None and params.footprint < params.spacing:
        findings.append(
            Finding(
                ("footprint",),
                "geometry",
                f"footprint {params.footprint:g} m is below the spacing {params.spacing:g} m: "
                "the search leaves strips of sea unseen between its legs",
                hint="a spacing of at most the footprint",
                severity="warning",
            )
        )
    if params.spacing < MIN_SPACING_M:
        findings.append(
            Finding(
                ("spacing",),
                "geometry",
                f"spacing {params.spacing:g} m is below {MIN_SPACING_M:g} m: the first legs "
                "are shorter than the boat turns",
                hint=f"use a spacing of at least {MIN_SPACING_M:g} m",
            )
        )
    if ctx.geofence:
        fence = [(p.x, p.y) for p in ctx.geofence]
        outside = [i for i, p in enumerate(points(params)) if not inside(p, fence)]
        if outside:
            findings.append(
                Finding(
                    ("legs",),
                    "geometry",
                    f"turning point {outside[0]} of the expanding square lies outside the geofence",
                    hint="fewer legs, a smaller spacing or a datum further inside",
                )
            )
    return findings


def declares(params: ExpandingSquareParams) -> list[SweepsArea]:
    # The square the pattern has closed: the last leg already starts the next ring, so the
    # area is the bounding box of every turning point but the last, grown by half the
    # footprint (the sea the sensors cover either side of the track).
    pts = points(params)[:-1]
    footprint = params.footprint if params.footprint is not None else params.spacing
    half = footprint / 2.0
    lo_x, hi_x = min(p[0] for p in pts) - half, max(p[0] for p in pts) + half
    lo_y, hi_y = min(p[1] for p in pts) - half, max(p[1] for p in pts) + half
    area = (
        Point(x=lo_x, y=lo_y),
        Point(x=hi_x, y=lo_y),
        Point(x=hi_x, y=hi_y),
        Point(x=lo_x, y=hi_y),
    )
    return [
        SweepsArea(
            area=area, start=params.centre, lane_spacing_m=params.spacing, footprint_m=footprint
        )
    ]


ACTION = ActionSpec(
    name="expanding_square",
    params=ExpandingSquareParams,
    summary="Expanding-square search round a datum: legs s, s, 2s, 2s, ... turning right.",
    needs=("nav", "plan"),
    behaviour="zoo_search.behaviours:ExpandingSquare",
    checker=check,
    declares=declares,
    declaration_kinds=(SweepsArea,),
)
