"""What the scorers read of a validated mission: expected actions, colours, course, limits.

Only the mission's data is read (``mission.states[...]`` with their plugin actions and
params, ``mission.limits``, ``mission.guidance``); nothing here runs the engine. Each
helper returns None (or an empty list) when the mission does not say, and the scorer
then falls back on the run's own data or a documented default.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from missionkit.mission.model import Mission

__all__ = [
    "ExpectedAction",
    "course_line",
    "expected_avoid_actions",
    "follow_path_waypoints",
    "plugin_colour",
    "plugin_states",
    "time_limit_s",
]


@dataclass(frozen=True, slots=True)
class ExpectedAction:
    """One ``avoid`` action of the mission, in state order.

    Attributes:
        state: Name of the state running it.
        side: ``left``, ``right`` or ``around``.
        colour: Colour of the ball it acts on.
    """

    state: str
    side: str
    colour: str


def _walk(action: Any) -> Iterator[Any]:
    if action is None:
        return
    children = getattr(action, "children", None)
    if children is not None:
        for child in children:
            yield from _walk(child)
    elif getattr(action, "plugin", None) is not None:
        yield action


def plugin_states(mission: Mission, plugin: str) -> list[tuple[str, Any]]:
    """``(state name, params)`` of every state whose action uses ``plugin``, in order."""
    out = []
    for name, state in mission.states.items():
        for leaf in _walk(state.action):
            if leaf.plugin == plugin:
                out.append((name, leaf.params))
    return out


def expected_avoid_actions(mission: Mission) -> list[ExpectedAction]:
    """The mission's ``avoid`` actions in state order (Task 2's left / around / right)."""
    return [
        ExpectedAction(name, str(getattr(p, "side", "")), str(getattr(p, "colour", "")))
        for name, p in plugin_states(mission, "avoid")
    ]


def plugin_colour(mission: Mission | None, plugin: str) -> str | None:
    """The ``colour`` param of the first state using ``plugin`` (None if there is none)."""
    if mission is None:
        return None
    for _, params in plugin_states(mission, plugin):
        colour = getattr(params, "colour", None)
        if isinstance(colour, str):
            return colour
    return None


def _xy(point: Any) -> tuple[float, float]:
    return float(point.x), float(point.y)


def course_line(mission: Mission | None) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """Start and end of the mission's first ``follow_line`` (Task 2's line A -> B)."""
    if mission is None:
        return None
    for _, params in plugin_states(mission, "follow_line"):
        start, end = getattr(params, "start", None), getattr(params, "end", None)
        if start is not None and end is not None:
            a, b = _xy(start), _xy(end)
            if a != b:
                return a, b
    return None


def follow_path_waypoints(
    mission: Mission | None,
) -> tuple[tuple[tuple[float, float], ...], float] | None:
    """Waypoints and victory radius of the mission's first ``follow_path`` (Task 1)."""
    if mission is None:
        return None
    for _, params in plugin_states(mission, "follow_path"):
        wps = getattr(params, "waypoints", None)
        if wps:
            radius = getattr(params, "victory_radius", None)
            if radius is None:
                radius = mission.guidance.victory_radius
            return tuple(_xy(p) for p in wps), float(radius)
    return None


def time_limit_s(mission: Mission | None) -> float:
    """The mission's time limit (inf without one)."""
    if mission is None or mission.limits.time is None:
        return math.inf
    return float(mission.limits.time)
