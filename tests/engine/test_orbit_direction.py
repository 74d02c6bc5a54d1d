"""`orbit` with `direction: auto`: the side of the interrupted path (paper S4), or, off
that path, the way the boat turns least."""

from __future__ import annotations

import math

import py_trees

from missionkit.engine.behaviour import ActionContext
from missionkit.engine.registry import Registry
from missionkit.engine.world import TrackedObject, WorldModel
from missionkit.guidance.requests import FollowLegs
from missionkit.guidance.state import NavState
from missionkit.mission.model import GuidanceSpec

BALL = (50.0, 6.0)


def _circled(world: WorldModel) -> float:
    """+1 clockwise, -1 anticlockwise: the sense of the orbit's planned points round
    the ball (x north, y east: bearings grow clockwise)."""
    spec = Registry.discover().get("orbit")
    assert spec is not None
    params = spec.params.model_validate({"colour": "yellow", "points": 5, "radius": "4 m"})
    namespace = f"/orbit-test/{id(world)}"
    bb = py_trees.blackboard.Client(name="orbit-test", namespace=namespace)
    for key in ("world", "request", "plans", "target"):
        bb.register_key(key, access=py_trees.common.Access.WRITE)
    bb.world, bb.request, bb.plans, bb.target = world, None, world.plans, None
    faults: list[BaseException] = []
    ctx = ActionContext(namespace, GuidanceSpec(), lambda _b, exc: faults.append(exc), "S4")
    behaviour = spec.behaviour_class()("orbit", params, ctx, spec.needs)
    behaviour.tick_once()
    assert not faults
    req = bb.request
    assert isinstance(req, FollowLegs)
    ring = req.waypoints[2:5]
    a, b, c = (math.atan2(y - BALL[1], x - BALL[0]) for x, y in ring)
    return math.copysign(1.0, math.remainder(b - a, 2 * math.pi)
                         + math.remainder(c - b, 2 * math.pi))


def _world(boat: tuple[float, float], heading_deg: float) -> WorldModel:
    w = WorldModel()
    w.update_nav(NavState(t_s=0.0, x_m=boat[0], y_m=boat[1],
                          heading_rad=math.radians(heading_deg), sog_mps=1.0))
    w.update_tracks([TrackedObject(1, "yellow", *BALL, last_detection_t_s=0.0)])
    return w


def test_on_the_path_the_side_of_the_path_decides() -> None:
    # northbound lane along y = 0; the ball east of it (starboard): clockwise, even with
    # the boat's bow swung the other way for a moment
    w = _world((42.0, 0.5), -40.0)
    w.last_plan = w.plan("lanes", ((0.0, 0.0), (100.0, 0.0)))  # the sweep it left
    assert _circled(w) == 1.0


def test_off_the_path_the_boat_turns_the_least_way() -> None:
    # The interrupted plan's leg runs far to the west (a sweep that went back to a leg
    # behind); the boat heads north-east with the ball to port: anticlockwise, not the
    # clockwise the far leg's side would give (the boat would turn about by the ball).
    w = _world((44.0, 9.0), 20.0)
    w.last_plan = w.plan("lanes", ((0.0, -30.0), (100.0, -30.0)))
    assert _circled(w) == -1.0
