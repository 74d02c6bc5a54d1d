"""The world model serves every word of the trigger vocabulary, with the declared meaning."""

from __future__ import annotations

import math

from missionkit.engine.world import TrackedObject, WorldModel
from missionkit.guidance.path import PathManager
from missionkit.guidance.state import NavState
from missionkit.mission.expr import compile_trigger
from missionkit.mission.vocabulary import COLOURS, FUNCTIONS, NAMES, STATUSES


def test_every_name_and_function_is_served() -> None:
    w = WorldModel()
    for name in NAMES:
        value = getattr(w, name)
        assert isinstance(value, bool | int | float), name
    for fn in FUNCTIONS.values():
        arg = {"colour": COLOURS[0], "status": next(iter(STATUSES)), "count": 1}[fn.arg]
        assert isinstance(getattr(w, fn.name)(arg), bool | int | float), fn.name


def test_unknown_values_are_nan_so_triggers_stay_false() -> None:
    w = WorldModel()
    for text in ("y_e < 3 m", "x_e < 3 m", "d_ball < 10 m", "lost(yellow) > 2 s",
                 "dist(red) < 5 m", "speed > 0.5 m/s", "heading_error < 10 deg"):
        assert compile_trigger(text).evaluate(w) is False, text


def test_cross_and_along_track_on_the_active_leg() -> None:
    w = WorldModel()
    w.update_nav(NavState(t_s=0.0, x_m=30.0, y_m=-2.0, heading_rad=0.0, sog_mps=1.2))
    plan = w.active_plan = w.plan("p", ((0.0, 0.0), (100.0, 0.0)))
    # Unknown until guidance has followed the plan: the triggers read what it computed.
    assert math.isnan(w.y_e) and math.isnan(w.x_e)
    PathManager(plan.waypoints, progress=plan.progress).update(30.0, -2.0, 0.0)
    assert math.isclose(w.y_e, 2.0) and math.isclose(w.x_e, 70.0)
    assert math.isclose(w.d_wp, math.hypot(70.0, 2.0))
    assert w.leg == 1 and not w.path_done and w.arrived(1) and not w.arrived(2)


def test_targets_statuses_and_lost_time() -> None:
    w = WorldModel()
    w.t_s = 10.0
    w.update_nav(NavState(t_s=10.0, x_m=0.0, y_m=0.0, heading_rad=0.0))
    w.state_colour = "yellow"
    near = TrackedObject(1, "yellow", 5.0, 0.0, last_detection_t_s=9.0)
    far = TrackedObject(2, "yellow", 20.0, 0.0, last_detection_t_s=10.0)
    w.update_tracks([near, far, TrackedObject(3, "black", 3.0, 0.0)])
    assert w.seen("yellow") and w.tracked("yellow") == 2 and w.tracked("black") == 1
    assert math.isclose(w.d_ball, 5.0) and math.isclose(w.lost("yellow"), 1.0)
    w.lock(far)
    assert math.isclose(w.d_ball, 20.0)  # the locked target, not the nearest
    w.update_tracks([near])  # the tracker dropped the target: its last detection counts
    w.t_s = 14.0
    assert math.isclose(w.lost("yellow"), 4.0)
    w.mark(1, "rescued")
    assert not w.seen("yellow") and w.count("rescued") == 1


def test_a_target_the_tracker_now_calls_another_colour_is_lost_at_once() -> None:
    # A black ball a few frames took for yellow: the approach locked it; once the
    # tracker's colour vote turns back to black it is no yellow target any more, even
    # with no other yellow ball to fall back on (which left `lost` NaN, the state stuck).
    w = WorldModel()
    w.t_s = 10.0
    w.update_nav(NavState(t_s=10.0, x_m=0.0, y_m=0.0, heading_rad=0.0))
    ghost = TrackedObject(4, "yellow", 8.0, 0.0, last_detection_t_s=10.0)
    w.update_tracks([ghost])
    w.lock(ghost)
    assert w.lost("yellow") == 0.0
    w.update_tracks([TrackedObject(4, "black", 8.0, 0.0, last_detection_t_s=10.0)])
    assert w.lost("yellow") == math.inf
    # a track without a colour (any more) is not a change of mind: still the target,
    # its lost time counts on from its last detection (it was NaN, so `lost` never fired)
    w.update_tracks([TrackedObject(4, None, 8.0, 0.0, last_detection_t_s=10.0)])
    assert w.lost("yellow") == 0.0
    w.t_s = 13.0
    assert w.lost("yellow") == 3.0


def test_the_target_under_a_new_track_id_is_still_the_target() -> None:
    # The tracker lost the ball in a dropout and took it up again as track 9: the
    # orbit's legs round it must not be bent round it as if it were another ball.
    w = WorldModel()
    w.t_s = 5.0
    ball = TrackedObject(4, "yellow", 20.0, 0.0, last_detection_t_s=5.0)
    w.update_tracks([ball])
    w.lock(ball)
    again = TrackedObject(9, "yellow", 20.6, 0.4, last_detection_t_s=8.0)
    w.update_tracks([again])
    assert w.is_target(again)
    assert not w.is_target(TrackedObject(10, "black", 20.6, 0.4))  # another colour
    assert not w.is_target(TrackedObject(11, "yellow", 26.0, 0.0))  # another ball
    w.mark(4, "rescued")
    assert not w.is_target(again)
