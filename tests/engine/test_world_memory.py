"""The world model's memory: marks kept by place across track ids, landmarks out of
sight for keep-clear, `seen` after a declared loss, plans pushed out of zones."""

from __future__ import annotations

import math

import pytest

from missionkit.engine.clearance import plan_distance_m
from missionkit.engine.keepclear import KeepClear, KeepClearRule
from missionkit.engine.world import MARK_RADIUS_M, SEEN_HOLD_S, TrackedObject, WorldModel
from missionkit.guidance.requests import ApproachPoint, FollowLegs
from missionkit.guidance.state import NavState


def world(*tracks: TrackedObject, x: float = 0.0, y: float = 0.0, t: float = 0.0) -> WorldModel:
    w = WorldModel()
    w.t_s = t
    w.update_nav(NavState(t_s=t, x_m=x, y_m=y, heading_rad=0.0, sog_mps=1.0))
    w.update_tracks(tracks)
    return w


def test_a_rescued_ball_under_a_new_track_id_stays_rescued() -> None:
    w = world(TrackedObject(1, "yellow", 40.0, 5.0, last_detection_t_s=0.0))
    assert w.seen("yellow")
    w.mark(1, "rescued")
    assert not w.seen("yellow")
    # The tracker lost it and numbers it anew, a little off (noise): still rescued.
    w.update_tracks([TrackedObject(7, "yellow", 40.8, 5.6, last_detection_t_s=0.0)])
    assert not w.seen("yellow") and w.status_of(w.tracks[7]) == "rescued"
    assert w.count("rescued") == 2  # both ids carry it now
    # Another yellow ball farther than the radius is a new ball.
    far = TrackedObject(8, "yellow", 41.0 + MARK_RADIUS_M, 5.6, last_detection_t_s=0.0)
    w.update_tracks([far])
    assert w.seen("yellow")
    # A black ball at the rescued place is not the yellow one.
    w.update_tracks([TrackedObject(9, "black", 40.0, 5.0, last_detection_t_s=0.0)])
    assert w.seen("black")


def test_the_place_follows_the_live_track_of_a_marked_ball() -> None:
    w = world(TrackedObject(1, "yellow", 40.0, 5.0))
    w.mark(1, "rescued")
    w.update_tracks([TrackedObject(1, "yellow", 42.5, 5.0)])  # better fix, 2.5 m on
    w.update_tracks([TrackedObject(2, "yellow", 44.5, 5.0)])  # 2 m from the new place
    assert w.status_of(w.tracks[2]) == "rescued"


def test_seen_does_not_count_a_track_long_predicted() -> None:
    ball = TrackedObject(1, "yellow", 20.0, 0.0, last_detection_t_s=10.0)
    w = world(ball, t=10.0 + SEEN_HOLD_S)
    assert w.seen("yellow") and w.tracked("yellow") == 1
    w.t_s = 10.0 + SEEN_HOLD_S + 0.1
    assert not w.seen("yellow")  # held by the tracker, but not detected lately
    assert w.tracked("yellow") == 1


def test_a_black_ball_out_of_sight_still_bends_the_plan() -> None:
    black = TrackedObject(3, "black", 50.0, 0.5)
    w = world(black)
    w.update_tracks([])  # the tracker dropped it (out of range, a long dropout)
    assert [o.id for o in w.obstacles()] == [3]
    kc = KeepClear([KeepClearRule("black", 3.0)])
    line = FollowLegs(waypoints=((0.0, 0.0), (100.0, 0.0)), speed_mps=1.5)
    assert kc.apply(line, w) is not line  # still detoured around the remembered ball
    # A live track of the same ball takes the landmark's place (no double).
    w.update_tracks([TrackedObject(11, "black", 50.3, 0.2)])
    assert [o.id for o in w.obstacles()] == [11]


def test_a_re_planned_goal_keeps_the_detour() -> None:
    kc = KeepClear([KeepClearRule("black", 3.0)])
    w = world(TrackedObject(3, "black", 25.0, 0.2))
    first = kc.apply(ApproachPoint(50.0, 0.0, 1.5), w)
    assert kc.detouring and isinstance(first, FollowLegs)
    # The approach point moves by centimetres (a newer fix of the target): same detour.
    again = kc.apply(ApproachPoint(50.1, -0.05, 1.5), w)
    assert again is first and kc.detouring
    # A goal metres away is a new intent: judged afresh.
    kc.apply(ApproachPoint(10.0, 40.0, 1.5), w)
    assert not kc.detouring


def test_inside_a_zone_heading_in_gets_a_way_out_and_heading_out_is_left_alone() -> None:
    kc = KeepClear([KeepClearRule("black", 3.0)])
    w = world(TrackedObject(3, "black", 2.0, 0.0))  # 2 m ahead: inside the 3 m zone
    towards = FollowLegs(waypoints=((0.0, 0.0), (40.0, 0.5)), speed_mps=1.5)
    out = kc.apply(towards, w)
    assert out is not towards
    # The goal lies behind: the way there leaves the zone, nothing to bend (the command
    # guard keeps the turn from carrying the boat onto the ball).
    away = FollowLegs(waypoints=((0.0, 0.0), (-40.0, 0.0)), speed_mps=1.5)
    assert KeepClear([KeepClearRule("black", 3.0)]).apply(away, w) is away


def test_plan_points_are_pushed_out_of_other_balls_zones() -> None:
    w = world(TrackedObject(3, "black", 10.0, 0.0), TrackedObject(4, "yellow", 14.0, 0.0))
    w.zones = (("black", 3.0),)
    p = w.outside_zones((11.0, 0.0), ignore=4)
    assert math.dist(p, (10.0, 0.0)) == pytest.approx(plan_distance_m(3.0, 0.5) + 0.3)
    assert p[0] > 10.0
    assert w.outside_zones((20.0, 0.0)) == (20.0, 0.0)
    assert w.outside_zones((11.0, 0.0), ignore=3) == (11.0, 0.0)  # its own ball


def test_a_ball_seen_on_the_way_round_replans_the_detour() -> None:
    kc = KeepClear([KeepClearRule("black", 3.0)])
    w = world(TrackedObject(3, "black", 40.0, 0.0))
    line = FollowLegs(waypoints=((0.0, 0.0), (100.0, 0.0)), speed_mps=1.5)
    first = kc.apply(line, w)
    assert kc.detouring and isinstance(first, FollowLegs)
    # A second black ball turns up right on the detour's way round the first.
    after = first.waypoints[-2]
    w.update_tracks([TrackedObject(3, "black", 40.0, 0.0),
                     TrackedObject(4, "black", after[0] - 5.0, after[1])])
    assert kc.apply(line, w) is first  # not within kc.replan_s of the last plan
    w.t_s += kc.replan_s
    second = kc.apply(line, w)
    assert second is not first and isinstance(second, FollowLegs)
    for p in second.waypoints[1:-1]:
        assert math.dist(p, (after[0] - 5.0, after[1])) >= 3.0


def test_a_ball_renumbered_during_the_action_is_marked_where_the_action_saw_it() -> None:
    seen_at_plan = TrackedObject(30, "yellow", 74.8, -0.2)
    w = world(TrackedObject(34, "yellow", 74.7, -0.1))  # id 30 is gone, 34 took its place
    w.mark(30, "passed", at=seen_at_plan)
    assert not w.seen("yellow") and w.status_of(w.tracks[34]) == "passed"


def test_a_far_camera_track_near_a_done_ball_is_that_ball_and_ends_an_approach() -> None:
    w = world(TrackedObject(1, "yellow", 40.0, 5.0, last_detection_t_s=0.0))
    w.mark(1, "rescued")
    # Seen again from 45 m by the camera alone: 4.5 m short, and its sigma says so.
    far = TrackedObject(9, "yellow", 35.5, 5.0, sigma_m=3.0, last_detection_t_s=0.0)
    w.update_tracks([far])
    assert not w.seen("yellow")
    # A target locked before its track moved onto the marked place: lost at once.
    w2 = world(TrackedObject(1, "yellow", 40.0, 5.0, last_detection_t_s=0.0))
    w2.mark(1, "rescued")
    w2.update_tracks([TrackedObject(5, "yellow", 30.0, 5.0, last_detection_t_s=0.0)])
    w2.lock(w2.tracks[5])
    assert w2.lost("yellow") == 0.0
    w2.update_tracks([TrackedObject(5, "yellow", 39.0, 5.0, last_detection_t_s=0.0)])
    assert w2.lost("yellow") == math.inf


def test_the_way_out_of_a_zone_ends_once_out() -> None:
    kc = KeepClear([KeepClearRule("black", 3.0)])
    w = world(TrackedObject(3, "black", 2.0, 0.5))  # 2 m ahead, inside its 3 m zone
    goal = FollowLegs(waypoints=((0.0, 0.0), (40.0, 1.0)), speed_mps=1.5)
    out = kc.apply(goal, w)
    assert kc.detouring
    legs = out.waypoints if isinstance(out, FollowLegs) else kc._detour.request.waypoints
    exit_point = legs[1]
    assert math.dist(exit_point, (2.0, 0.5)) >= 3.0 and legs[-1] == (40.0, 1.0)
    # Out of the zone (not yet at the exit point): the plan goes on.
    out_of_zone = 0.5 - plan_distance_m(3.0, 0.5) - 0.2  # the planner's zone, not only 3 m
    w.update_nav(NavState(t_s=0.0, x_m=2.0, y_m=out_of_zone, heading_rad=0.0, sog_mps=1.0))
    assert kc.apply(goal, w) is goal and not kc.detouring
