"""The operator's part of a run: ground-station events at given times.

One form for every place a run is scripted: a world's ``timeline:``, a scenario's
``events:`` and ``missionkit sim --event 60s:pause`` all give ``(time, event)`` pairs
of :data:`OPERATOR_EVENTS`, which the drivers send to the engine as the ground station
would (``return`` is mode RTL / MAV_CMD_NAV_RETURN_TO_LAUNCH).
"""

from __future__ import annotations

from typing import Literal, get_args

from pydantic import BaseModel, ConfigDict, Field

from missionkit.mission.types import Duration
from missionkit.mission.units import QuantityError, parse_quantity

__all__ = ["OPERATOR_EVENTS", "OperatorEvent", "TimelineError", "parse_event"]

#: What an operator can send: the ground station's commands the engine takes.
OperatorEventName = Literal["start", "abort", "pause", "resume", "return"]
OPERATOR_EVENTS: tuple[str, ...] = get_args(OperatorEventName)


class TimelineError(ValueError):
    """An event written ``TIME:EVENT`` that cannot be read."""


class OperatorEvent(BaseModel):
    """One event of the operator: ``{at: 60 s, send: pause}``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    at: Duration = Field(ge=0, description="time after the run's start")
    send: OperatorEventName = Field(description="the ground station's command")

    def pair(self) -> tuple[float, str]:
        """``(t_s, event)``, as the drivers take it."""
        return (float(self.at), self.send)


def parse_event(text: str) -> OperatorEvent:
    """``60s:pause``, ``1.5 min:return`` or ``90:resume`` (seconds) as an event.

    Raises:
        TimelineError: Not ``TIME:EVENT``, a time that is not a duration, or an event
            the operator cannot send (the message lists those that can).
    """
    when, sep, event = text.rpartition(":")
    if not sep or not when.strip() or not event.strip():
        raise TimelineError(f"{text!r}: write TIME:EVENT, e.g. 60s:pause")
    event = event.strip()
    if event not in OPERATOR_EVENTS:
        raise TimelineError(f"{text!r}: no operator event {event!r} "
                            f"(one of {', '.join(OPERATOR_EVENTS)})")
    try:
        at = parse_quantity(when.strip(), "time", "s")
    except QuantityError as exc:
        raise TimelineError(f"{text!r}: {exc}") from None
    if not at >= 0.0:
        raise TimelineError(f"{text!r}: the time must be >= 0")
    return OperatorEvent(at=at, send=event)
