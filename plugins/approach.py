"""approach: steer to a tracked ball, following its estimate as it updates (the paper's S3).

Locks the nearest open ball of `colour` as the target and heads for its current
estimate, re-aiming whenever it moves by more than 0.5 m. Keeps going to the
last estimate through a dropout; `lost(c)` and `d_ball` triggers decide what
comes next. Succeeds within `stop_distance` when that is above 0.
"""

from __future__ import annotations

from pydantic import Field

from missionkit.engine.plugin import ActionSpec, ApproachesTargets, Colour, Declaration, Length

from ._common import Underway


class ApproachParams(Underway):
    """Head for the target ball's current estimate."""

    colour: Colour = Field("yellow", description="colour of the target ball")
    stop_distance: Length = Field(
        0.0, ge=0, description="succeed at this distance from the ball (0: leave it to triggers)"
    )


def _declares(params: ApproachParams) -> tuple[Declaration, ...]:
    return (ApproachesTargets(params.colour),)


ACTION = ActionSpec(
    name="approach",
    behaviour="missionkit_plugins.bt_targets:Approach",
    params=ApproachParams,
    summary="Steer towards the nearest tracked ball of a colour, re-aiming as it updates.",
    needs=("nav", "tracks"),
    declares=_declares,
    declaration_kinds=(ApproachesTargets,),
)
