"""gate_center: cross a gate of two balls square through its midpoint (Task 2's gates).

Takes the two nearest open balls of `colour` that lie `min_width`-`max_width`
apart, and follows three points: `approach` metres before the gate's midpoint,
the midpoint, and `exit` metres beyond it, all on the gate's perpendicular, so
the boat crosses the gate square to it. Both balls are marked `passed`; it
succeeds at the exit point. Until a gate shows up it keeps its heading.
"""

from __future__ import annotations

from collections.abc import Iterator

from pydantic import Field

from missionkit.engine.plugin import (
    ActionSpec,
    CheckContext,
    Colour,
    Declaration,
    Finding,
    Length,
    PassesGate,
)

from ._common import Underway


class GateCenterParams(Underway):
    """Plan approach, centre and exit points from the two nearest balls of a colour."""

    colour: Colour = Field("black", description="colour of the gate's balls")
    approach: Length = Field(
        5.0, ge=0, description="distance before the gate of the approach point"
    )
    exit: Length = Field(5.0, ge=0, description="distance beyond the gate of the exit point")
    min_width: Length = Field(1.0, gt=0, description="narrowest pair that counts as a gate")
    max_width: Length = Field(20.0, gt=0, description="widest pair that counts as a gate")


def _check(params: GateCenterParams, ctx: CheckContext) -> Iterator[Finding]:
    if params.min_width >= params.max_width:
        yield Finding(("max_width",), "geometry", "`max_width` must exceed `min_width`")


def _declares(params: GateCenterParams) -> tuple[Declaration, ...]:
    return (PassesGate(params.colour, params.min_width, params.max_width),)


ACTION = ActionSpec(
    name="gate_center",
    behaviour="missionkit_plugins.bt_targets:GateCenter",
    params=GateCenterParams,
    summary="Cross the gate of the two nearest balls of a colour, square through its middle.",
    needs=("nav", "tracks"),
    checker=_check,
    declares=_declares,
    declaration_kinds=(PassesGate,),
)
