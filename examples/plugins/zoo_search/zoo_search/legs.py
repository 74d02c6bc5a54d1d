"""The params both actions share: how their legs are flown (as follow_path's)."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field

from missionkit.engine.plugin import Angle, Length, Params, Speed


class LegsParams(Params):
    """Speed, victory radius and corner strategy of a pattern's legs."""

    speed: Speed | None = Field(None, gt=0, description="cruise speed; default: the mission's")
    victory_radius: Length | None = Field(
        None, gt=0, description="distance to go at which a leg is done; default: the mission's"
    )
    corners: Literal["none", "turn_in_place"] = Field(
        "none", description="corner strategy at each turn, as in follow_path"
    )
    turn_threshold: Length = Field(
        3.0, gt=0, description="with turn_in_place: distance to go at which the pivot starts"
    )
    heading_tolerance: Angle = Field(
        math.radians(10.0),
        gt=0,
        description="with turn_in_place: heading error to the next leg that ends the pivot",
    )
