"""The keep-clear filter on its own: detours around objects never to approach."""

from __future__ import annotations

import math

from missionkit.engine.keepclear import KeepClear, KeepClearRule
from missionkit.engine.world import TrackedObject, WorldModel
from missionkit.guidance.requests import ApproachPoint, FollowLegs, Stop, TurnInPlace
from missionkit.guidance.state import NavState


def world_at(x: float, y: float, heading: float = 0.0, *tracks: TrackedObject) -> WorldModel:
    w = WorldModel()
    w.update_nav(NavState(t_s=0.0, x_m=x, y_m=y, heading_rad=heading, sog_mps=1.0))
    w.update_tracks(tracks)
    return w


LINE = FollowLegs(waypoints=((0.0, 0.0), (100.0, 0.0)), speed_mps=1.5)


def test_no_rule_or_nothing_in_the_way_changes_nothing() -> None:
    w = world_at(0.0, 0.0, 0.0, TrackedObject(1, "black", 50.0, 20.0))
    assert KeepClear([]).apply(LINE, w) is LINE
    assert KeepClear([KeepClearRule("black", 3.0)]).apply(LINE, w) is LINE
    assert KeepClear([KeepClearRule("black", 3.0)]).apply(Stop(), w) == Stop()


def test_an_object_on_the_leg_gets_a_detour_beside_it() -> None:
    kc = KeepClear([KeepClearRule("black", 3.0)])
    w = world_at(0.0, 0.0, 0.0, TrackedObject(1, "black", 50.0, 0.5))
    req = kc.apply(LINE, w)
    assert isinstance(req, FollowLegs) and req is not LINE
    (_, before, after, target) = req.waypoints
    assert target == (100.0, 0.0)
    for p in (before, after):
        assert math.dist(p, (50.0, 0.5)) >= 3.0  # clearance kept at both points
    assert before[1] < 0 and after[1] < 0  # the side the track already passes on
    assert before[0] < 50.0 < after[0]
    assert kc.apply(LINE, w) is req  # kept while the boat has not passed it


def test_the_plan_resumes_on_its_leg_after_the_detour() -> None:
    kc = KeepClear([KeepClearRule("black", 3.0)])
    path = FollowLegs(waypoints=((0.0, 0.0), (40.0, 0.0), (40.0, 40.0)), speed_mps=1.5)
    obstacle = TrackedObject(1, "black", 40.0, 20.0)
    w = world_at(40.0, 2.0, math.pi / 2, obstacle)
    plan = w.plan("p", path.waypoints)
    plan.progress.leg_index = 1
    w.active_plan = plan
    detour = kc.apply(path, w)
    assert isinstance(detour, FollowLegs) and detour is not path
    assert detour.waypoints[-1] == (40.0, 40.0)  # judged on the plan's leg 1, not leg 0
    w.update_nav(NavState(t_s=1.0, x_m=43.0, y_m=26.0, heading_rad=math.pi / 2, sog_mps=1.0))
    # Past the object the plan's own request goes back to guidance; the plan's progress
    # (leg 1, which a detour never advances) tells guidance where to take it up.
    assert kc.apply(path, w) is path
    assert plan.leg_index == 1


def test_pointing_at_a_near_object_pivots_first() -> None:
    kc = KeepClear([KeepClearRule("black", 3.0)])
    target = ApproachPoint(20.0, 0.0, 1.5)
    w = world_at(0.0, 0.0, 0.0, TrackedObject(1, "black", 5.0, 0.0))
    w.update_nav(NavState(t_s=0.0, x_m=0.0, y_m=0.0, heading_rad=math.radians(170),
                          sog_mps=0.5))
    assert isinstance(kc.apply(target, w), TurnInPlace)


def test_a_goal_inside_the_zone_is_left_alone() -> None:
    kc = KeepClear([KeepClearRule("yellow", 2.0)])
    approach = ApproachPoint(30.0, 0.0, 1.5)
    w = world_at(0.0, 0.0, 0.0, TrackedObject(1, "yellow", 30.5, 0.0))
    assert kc.apply(approach, w) is approach


def test_a_second_detour_on_the_same_plan_resumes_on_the_right_leg() -> None:
    """Found in a full-dynamics Task 3 run: after a second detour the sweep restarted
    at its first lane, because the resumed request was keyed by the first detour's."""
    kc = KeepClear([KeepClearRule("black", 3.0)])
    path = FollowLegs(
        waypoints=((0.0, 0.0), (60.0, 0.0), (60.0, 10.0), (0.0, 10.0)), speed_mps=1.5
    )
    w = world_at(5.0, 0.0, 0.0, TrackedObject(1, "black", 30.0, 0.5),
                 TrackedObject(2, "black", 30.0, 10.5))
    plan = w.plan("p", path.waypoints)
    w.active_plan = plan
    assert kc.apply(path, w) is not path  # detour around the first ball
    w.update_nav(NavState(t_s=1.0, x_m=40.0, y_m=-4.8, heading_rad=0.0, sog_mps=1.0))
    assert kc.apply(path, w) is path  # released: the plan's own request again
    plan.progress.leg_index = 2  # guidance went on to the third leg (westbound)
    w.update_nav(NavState(t_s=2.0, x_m=55.0, y_m=10.0, heading_rad=math.pi, sog_mps=1.0))
    detour = kc.apply(path, w)  # the second ball is on leg 2
    assert isinstance(detour, FollowLegs) and detour.waypoints[-1] == (0.0, 10.0)
    w.update_nav(NavState(t_s=3.0, x_m=20.0, y_m=15.8, heading_rad=math.pi, sog_mps=1.0))
    assert kc.apply(path, w) is path
    assert plan.leg_index == 2  # nothing restarts the plan at its first lane


def test_re_planned_round_the_same_object_the_detour_keeps_its_side() -> None:
    # The goal dead behind the object: which side is a coin toss the first time, and
    # must not flip when the sea moves the boat a few decimetres across the line.
    kc = KeepClear([KeepClearRule("black", 3.0)])
    ball = TrackedObject(1, "black", 50.0, 0.0)
    w = world_at(30.0, 0.3, 0.0, ball)
    first = kc.apply(LINE, w)
    assert isinstance(first, FollowLegs)
    side = math.copysign(1.0, first.waypoints[1][1])
    for t, y in ((4.0, -0.4), (8.0, 0.6), (12.0, -0.8)):
        kc._detour = None  # as after a push into the zone: planned afresh from here
        w.t_s = t
        w.update_nav(NavState(t_s=t, x_m=31.0, y_m=y, heading_rad=0.0, sog_mps=1.0))
        again = kc.apply(LINE, w)
        assert isinstance(again, FollowLegs)
        assert math.copysign(1.0, again.waypoints[1][1]) == side
    # a new goal: judged afresh
    other = FollowLegs(waypoints=((0.0, 0.0), (100.0, -10.0)), speed_mps=1.5)
    kc._detour = None
    w.update_nav(NavState(t_s=13.0, x_m=31.0, y_m=0.5, heading_rad=0.0, sog_mps=1.0))
    fresh = kc.apply(other, w)
    assert isinstance(fresh, FollowLegs) and fresh.waypoints[1][1] < 0.0


def test_abeam_of_a_zone_the_detour_goes_on_round_it_not_back_behind_the_boat() -> None:
    # The boat just came out of the zone beside a ball (or a new goal starts there) and
    # its way on clips the zone: the detour goes on round the zone from where the boat
    # is. A point "before" the zone would lie behind the boat: it would pivot about at
    # the zone's edge, drift in, get a way out, and do it again (a livelock seen when a
    # sweep went back for a gap from beside a ball).
    kc = KeepClear([KeepClearRule("black", 3.0)])
    ball = TrackedObject(1, "black", 50.0, 5.4)
    w = world_at(50.0, 0.9, 0.6, ball)
    zone = kc.zones(w)[0]
    assert zone.radius_m < math.dist((50.0, 0.9), (50.0, 5.4))  # outside the zone
    req = kc.apply(ApproachPoint(60.0, 8.0, 1.5), w)
    assert isinstance(req, FollowLegs)  # no pivot: the boat already points the right way
    boat, after, target = req.waypoints
    assert boat == (50.0, 0.9) and target == (60.0, 8.0)
    ahead = (after[0] - 50.0) * 10.0 + (after[1] - 0.9) * 7.1
    assert ahead > 0.0 and math.dist(after, (50.0, 5.4)) >= zone.radius_m
