"""follow_line: LOS guidance along one line from `start` to `end` (Task 2's line A-B).

One leg from `start` to `end`, joined from wherever the boat is (LOS converges on
the line). States with the same line share its plan, so Task 2's `line_1..4`
go on along the same line after each gate or obstacle. Succeeds at `end`.
"""

from __future__ import annotations

from collections.abc import Iterator

from pydantic import Field

from missionkit.engine.plugin import (
    ActionSpec,
    CheckContext,
    Declaration,
    Finding,
    FollowsCourse,
    Point,
)

from ._common import Underway, leg_findings


class FollowLineParams(Underway):
    """Follow the line through `start` and `end`."""

    start: Point = Field(description="first point of the line (Task 2: GPS point A)")
    end: Point = Field(description="last point of the line (Task 2: GPS point B)")
    rejoin: bool = Field(
        True, description="rejoin the line from wherever the boat is, not from `start`"
    )


def _check(params: FollowLineParams, ctx: CheckContext) -> Iterator[Finding]:
    for f in leg_findings([params.start, params.end], "line"):
        yield Finding(("end",), f.code, "`start` and `end` are the same point")


def _declares(params: FollowLineParams) -> tuple[Declaration, ...]:
    # The line A-B is the course (Task 2's): from `start` to `end`.
    return (FollowsCourse((params.start, params.end), victory_radius_m=params.victory_radius),)


ACTION = ActionSpec(
    name="follow_line",
    behaviour="missionkit_plugins.bt_legs:FollowLine",
    params=FollowLineParams,
    summary="Follow one line from start to end with LOS guidance.",
    needs=("nav", "plan"),
    checker=_check,
    declares=_declares,
    declaration_kinds=(FollowsCourse,),
)
