"""A waypoint list uploaded from the ground station goes into the actions that declare
they take one (TakesUploadedWaypoints), whichever plugin they are."""

from __future__ import annotations

from pydantic import Field

from missionkit.engine.plugin import ActionSpec, FollowsCourse, Params, Point
from missionkit.engine.registry import Registry
from missionkit.mission.declarations import TakesUploadedWaypoints
from missionkit.mission.model import CompositeAction, Mission, PluginAction
from missionkit.mission.validate import validate_text
from missionkit.onboard.uploaded import mission_with_waypoints

MISSION = """\
version: 1
mission: survey
description: a survey whose path the ground station may replace
origin: {lat: 22.0, lon: 113.0}
initial: ready
states:
  ready: {description: wait, action: stop}
  survey:
    description: follow the path
    action:
      PATH_ACTION
  done: {description: finished, action: stop, final: true}
transitions:
  - {from: ready, to: survey, on: start}
  - {from: survey, to: done, when: done}
"""

FOLLOW = ("{follow_path: {waypoints: [{x: 0, y: 0}, {x: 50, y: 0}], "
          "from_ground_station: true}}")
UPLOAD = [(10.0, 0.0), (10.0, 30.0), (40.0, 30.0)]
UPLOADED = tuple(Point(x=x, y=y) for x, y in UPLOAD)


def _mission(action: str, registry: Registry) -> Mission:
    result = validate_text(MISSION.replace("PATH_ACTION", action), registry)
    assert result.mission is not None, result.diagnostics
    return result.mission


def test_the_declared_state_gets_the_points_and_declares_them() -> None:
    registry = Registry.discover()
    mission = _mission(FOLLOW, registry)
    new = mission_with_waypoints(mission, UPLOAD, registry)
    assert new.name == "survey" and new.states["ready"] is mission.states["ready"]
    action = new.states["survey"].action
    assert isinstance(action, PluginAction)
    assert tuple(action.params.waypoints) == UPLOADED  # type: ignore[attr-defined]
    assert new.declared(FollowsCourse) == [("survey", FollowsCourse(UPLOADED))]
    assert new.declared(TakesUploadedWaypoints) == [("survey", TakesUploadedWaypoints())]


def test_inside_a_composite_too() -> None:
    registry = Registry.discover()
    mission = _mission(f"{{sequence: [{{turn_in_place: {{heading: 90 deg}}}}, {FOLLOW}]}}",
                       registry)
    new = mission_with_waypoints(mission, UPLOAD, registry)
    action = new.states["survey"].action
    assert isinstance(action, CompositeAction)
    turn, follow = action.children
    old_turn = mission.states["survey"].action.children[0]  # type: ignore[union-attr]
    assert turn is old_turn
    assert isinstance(follow, PluginAction)
    assert tuple(follow.params.waypoints) == UPLOADED  # type: ignore[attr-defined]


class TrackParams(Params):
    """A track to run, which the ground station may replace."""

    track: list[Point] = Field(description="the points of the track")


def test_a_third_party_plugin_names_its_own_param() -> None:
    spec = ActionSpec(
        "track", TrackParams, "run a track",
        declares=lambda p: [FollowsCourse(p.track), TakesUploadedWaypoints(param="track")],
        declaration_kinds=(FollowsCourse, TakesUploadedWaypoints),
    )
    registry = Registry.of(spec, *Registry.discover().load_all()[0])
    mission = _mission("{track: {track: [{x: 0, y: 0}, {x: 5, y: 5}]}}", registry)
    new = mission_with_waypoints(mission, UPLOAD, registry)
    assert new.declared(FollowsCourse) == [("survey", FollowsCourse(UPLOADED))]


def test_without_such_a_state_a_plain_waypoint_mission() -> None:
    registry = Registry.discover()
    mission = _mission(FOLLOW.replace(", from_ground_station: true", ""), registry)
    new = mission_with_waypoints(mission, UPLOAD, registry)
    assert new.name == "uploaded_waypoints"
    assert [d.waypoints for _, d in new.declared(FollowsCourse)] == [UPLOADED]
