"""A waypoint list uploaded from the ground station, turned into the mission to run.

The list becomes the plan of every action that declares it takes one
(:class:`~missionkit.mission.declarations.TakesUploadedWaypoints`: a `follow_path` with
`from_ground_station: true`, or any plugin that declares it), in the param the
declaration names; the action's declarations are made again from its new params. A
mission without such an action is replaced by a plain waypoint mission: wait for
start, follow the points, stop.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

from missionkit.engine.registry import Registry
from missionkit.mission.declarations import TakesUploadedWaypoints
from missionkit.mission.model import Action, CompositeAction, Mission, PluginAction
from missionkit.mission.types import Point
from missionkit.mission.validate import validate_text

XY = tuple[float, float]


def mission_with_waypoints(
    mission: Mission, points: Sequence[XY], registry: Registry | None = None
) -> Mission:
    """The mission to run with the uploaded ``points`` (local x north, y east metres).

    Raises:
        ValueError: The plugin of an action that takes the points is not installed,
            or cannot declare what it does with them.
    """
    if not mission.declared(TakesUploadedWaypoints):
        return waypoint_mission(mission, points, registry)
    registry = registry or Registry.discover()
    uploaded = [Point(x=x, y=y) for x, y in points]
    states = dict(mission.states)
    for name, state in mission.states.items():
        changed = {
            key: _with_waypoints(action, uploaded, registry)
            for key in ("action", "on_enter", "on_exit")
            if (action := getattr(state, key)) is not None
        }
        if any(new is not getattr(state, key) for key, new in changed.items()):
            states[name] = dataclasses.replace(state, **changed)  # type: ignore[arg-type]
    return dataclasses.replace(mission, states=states)


def _with_waypoints(action: Action, points: list[Point], registry: Registry) -> Action:
    """``action`` with ``points`` in every leaf that takes uploaded waypoints (the same
    object when none does)."""
    if isinstance(action, CompositeAction):
        children = tuple(_with_waypoints(c, points, registry) for c in action.children)
        if all(new is old for new, old in zip(children, action.children, strict=True)):
            return action
        return dataclasses.replace(action, children=children)
    takes = [d for d in action.declarations if isinstance(d, TakesUploadedWaypoints)]
    if not takes:
        return action
    params = action.params.model_copy(update={d.param: points for d in takes})
    spec = registry.get(action.plugin)
    if spec is None:
        raise ValueError(f"uploaded waypoints: action plugin `{action.plugin}` is not installed")
    try:
        declarations = tuple(spec.declarations(params))
    except Exception as exc:
        raise ValueError(f"uploaded waypoints: plugin `{action.plugin}` cannot declare what "
                         f"it does with them: {type(exc).__name__}: {exc}") from exc
    return PluginAction(action.plugin, params, action.path, declarations)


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


def upload_text(running: Mission, plan: Any, n_points: int, answer: str) -> str:
    """What the operator is told of an upload: what it replaces and what happens now.

    Args:
        running: The mission running when the upload came.
        plan: Its active plan (``waypoints``, ``leg_index``), or None.
        n_points: Waypoints uploaded.
        answer: The engine's answer to the swap.
    """
    was = f"mission `{running.name}`"
    if plan is not None:
        was += f" (plan of {len(plan.waypoints)} waypoints, on leg {plan.leg_index + 1})"
    return f"upload of {n_points} waypoints replaces {was}: {answer}"
