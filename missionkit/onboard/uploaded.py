"""A waypoint list uploaded from the ground station, turned into the mission to run.

The list becomes the plan of the mission's path state that declares it takes one
(a `follow_path` with `from_ground_station: true`); a mission without such a
state is replaced by a plain waypoint mission: wait for start, follow the
points, stop.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

from missionkit.engine.registry import Registry
from missionkit.mission.model import Mission, PluginAction
from missionkit.mission.types import Point
from missionkit.mission.validate import validate_text

XY = tuple[float, float]


def mission_with_waypoints(
    mission: Mission, points: Sequence[XY], registry: Registry | None = None
) -> Mission:
    """The mission to run with the uploaded ``points`` (local x north, y east metres)."""
    states = dict(mission.states)
    replaced = False
    for name, state in mission.states.items():
        action = state.action
        if (
            isinstance(action, PluginAction)
            and action.plugin == "follow_path"
            and getattr(action.params, "from_ground_station", False)
        ):
            params = action.params.model_copy(
                update={"waypoints": [Point(x=x, y=y) for x, y in points]}
            )
            states[name] = dataclasses.replace(state, action=dataclasses.replace(
                action, params=params))
            replaced = True
    if replaced:
        return dataclasses.replace(mission, states=states)
    return waypoint_mission(mission, points, registry)


def waypoint_mission(
    mission: Mission, points: Sequence[XY], registry: Registry | None = None
) -> Mission:
    """A plain waypoint mission at ``mission``'s origin and guidance."""
    o, g = mission.origin, mission.guidance
    wps = "\n".join(f"        - {{x: {x:.3f}, y: {y:.3f}}}" for x, y in points)
    text = f"""\
version: 1
mission: uploaded_waypoints
description: waypoints uploaded from the ground station
origin: {{lat: {o.lat!r}, lon: {o.lon!r}}}
guidance: {{speed: {g.speed!r}, lookahead: {g.lookahead!r}, kp: {g.kp!r}, ki: {g.ki!r},
           kd: {g.kd!r}, victory_radius: {g.victory_radius!r}}}
initial: ready
states:
  ready: {{description: wait for the start command, action: stop}}
  follow:
    description: follow the uploaded waypoints
    action:
      follow_path:
        waypoints:
{wps}
  finished: {{description: done, action: stop, final: true}}
transitions:
  - {{from: ready, to: follow, on: start}}
  - {{from: follow, to: finished, when: path_done}}
  - {{from: follow, to: ready, on: abort}}
"""
    result = validate_text(text, registry or Registry.discover(), "<uploaded waypoints>")
    if result.mission is None:
        problems = "; ".join(d.message for d in result.diagnostics if d.severity == "error")
        raise ValueError(f"uploaded waypoints do not make a mission: {problems}")
    return result.mission
