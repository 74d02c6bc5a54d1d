"""return_home: go back to where the boat started and hold there.

Home is where the boat had its first navigation solution, or where the operator set
it (DO_SET_HOME onboard). The action steers straight at it (the same approach as
`goto`), succeeds within `arrive_radius` (`done`) and from then holds station on it
while the state lasts. The way home a mission declares for itself: after a
`time_limit` or on the operator's `return` (an `on: return` transition); without
such a transition the engine does the same on `return` by itself.
"""

from __future__ import annotations

from pydantic import Field

from missionkit.engine.plugin import ActionSpec, Length

from ._common import Underway


class ReturnHomeParams(Underway):
    """Go home, then hold there."""

    arrive_radius: Length = Field(3.0, gt=0, description="distance at which home is reached")


ACTION = ActionSpec(
    name="return_home",
    behaviour="missionkit_plugins.bt_legs:ReturnHome",
    params=ReturnHomeParams,
    summary="Go back to where the boat started (its first fix) and hold there.",
    needs=("nav",),
)
