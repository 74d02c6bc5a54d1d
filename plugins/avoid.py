"""avoid: pass a ball on a given side, or circle it, with a clearance, then rejoin the path.

Plans detour points around the target ball relative to the interrupted plan's
direction: `left` passes it on its left (the ball stays to starboard), `right`
on its right, `around` passes it on its left and circles it once clockwise (the
ball to starboard) on six points 1.5 x the clearance out, then goes on along the
course. Marks the ball `mark` (default `passed`) and succeeds at the last point;
the state after it goes back to the interrupted plan.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from missionkit.engine.plugin import ActionSpec, Colour, Declaration, Length, PassesObject

from ._common import Underway


class AvoidParams(Underway):
    """Plan detour points around the target ball and rejoin the interrupted plan."""

    colour: Colour = Field(description="colour of the ball to pass")
    side: Literal["left", "right", "around"] = Field(
        description="the ball's side the boat passes on: `left` (the ball stays to "
        "starboard), `right` (to port), or `around` (by its left, then one full "
        "clockwise circle)"
    )
    clearance: Length = Field(3.0, gt=0, description="closest distance to the ball's centre")
    mark: Literal["rescued", "passed", "visited"] = Field(
        "passed", description="status the ball gets once passed"
    )


def _declares(params: AvoidParams) -> tuple[Declaration, ...]:
    return (PassesObject(params.colour, params.side, clearance_m=params.clearance),)


ACTION = ActionSpec(
    name="avoid",
    behaviour="missionkit_plugins.bt_targets:Avoid",
    params=AvoidParams,
    summary="Pass a ball on the left or right (or circle it) with a clearance, then rejoin.",
    needs=("nav", "tracks", "plan"),
    declares=_declares,
    declaration_kinds=(PassesObject,),
)
