"""hold: station keeping within a radius of a point (not zero thrust; that is `stop`).

Keeps the boat within `radius` of `position` (default: where the boat was when
the state was entered): idles inside half the radius, steers back once outside
it, and turns to `heading` if one is given. Never finishes by itself. Declares
`HoldsStation` (the point, or None for the entry point, and the radius), so the
scorers check the station was kept.
"""

from __future__ import annotations

from pydantic import Field

from missionkit.engine.plugin import ActionSpec, Angle, Declaration, Length, Params, Point
from missionkit.mission.declarations import HoldsStation


class HoldParams(Params):
    """Keep the boat within `radius` of a point."""

    position: Point | None = Field(
        None, description="the point to hold; default: where the boat is on entry"
    )
    radius: Length = Field(3.0, gt=0, description="allowed distance from the point")
    heading: Angle | None = Field(None, description="heading to hold inside the circle")


def _declares(params: HoldParams) -> tuple[Declaration, ...]:
    return (HoldsStation(params.position, radius_m=params.radius),)


ACTION = ActionSpec(
    name="hold",
    behaviour="missionkit_plugins.bt_legs:Hold",
    params=HoldParams,
    summary="Station keeping: stay within a radius of a point (default: the entry point).",
    needs=("nav",),
    declares=_declares,
    declaration_kinds=(HoldsStation,),
)
