"""The command guard on its own: it limits, brakes, escapes and says so."""

from __future__ import annotations

import math

from missionkit.control.guard import CommandGuard, GuardLimits
from missionkit.engine.clearance import keep_distance_m
from missionkit.engine.keepclear import KeepClearRule
from missionkit.engine.world import TrackedObject, WorldModel
from missionkit.guidance.mixing import CtrlCommand, DiffCommand
from missionkit.guidance.state import NavState

BALL = TrackedObject(7, "black", 0.0, 0.0, sigma_m=0.1)
RULES = [KeepClearRule("black", 3.0)]


def world(*tracks: TrackedObject) -> WorldModel:
    w = WorldModel()
    w.update_tracks(tracks or (BALL,))
    return w


def nav(x: float, y: float, heading_deg: float, sog: float = 0.0,
        course_deg: float | None = None) -> NavState:
    course = math.radians(heading_deg if course_deg is None else course_deg)
    return NavState(0.0, x, y, math.radians(heading_deg), course_rad=course, sog_mps=sog)


def test_far_away_or_passing_by_the_command_is_untouched() -> None:
    guard = CommandGuard(RULES)
    ahead = CtrlCommand(0.8, 0.1)
    assert guard.filter(ahead, nav(-30.0, 0.0, 0.0, 1.5), world(), 0.0) is ahead
    # abeam at 5 m, moving past it: not closing
    assert guard.filter(ahead, nav(0.0, -5.0, 0.0, 1.5), world(), 0.0) is ahead
    assert guard.mode == "pass" and guard.events == []


def test_heading_at_it_the_thrust_is_limited_then_braking() -> None:
    guard = CommandGuard(RULES, GuardLimits(brake_mps2=0.5, response_s=0.5))
    keep = keep_distance_m(3.0, 0.1)
    # 2 m outside the kept distance, bow on, closing at 1.5 m/s: more than it can stop from
    out = guard.filter(CtrlCommand(0.8, 0.2), nav(-(keep + 2.0), 0.0, 0.0, 1.5), world(), 1.0)
    assert isinstance(out, CtrlCommand) and out.speed < 0.0  # astern: braking
    assert out.turn == 0.2  # the plan's steering is kept
    assert guard.mode == "limit" and "black ball 7" in guard.text
    # slow and far enough: ahead is allowed, but less than asked
    out = guard.filter(CtrlCommand(1.0, 0.0), nav(-(keep + 3.0), 0.0, 0.0, 0.2), world(), 2.0)
    assert isinstance(out, CtrlCommand) and 0.0 < out.speed < 1.0


def test_backing_into_it_astern_is_limited() -> None:
    guard = CommandGuard(RULES)
    keep = keep_distance_m(3.0, 0.1)
    # stern toward the ball (heading away), going astern toward it
    out = guard.filter(CtrlCommand(-0.8, 0.0), nav(-(keep + 1.0), 0.0, 180.0, 1.0, 0.0),
                       world(), 0.0)
    assert isinstance(out, CtrlCommand) and out.speed > -0.8


def test_inside_the_kept_distance_it_backs_away_the_short_way() -> None:
    guard = CommandGuard(RULES)
    # bow at the ball, 3.2 m off (inside 3 m + margins): astern, not a turn round
    out = guard.filter(CtrlCommand(0.5, 0.0), nav(-3.2, 0.0, 0.0, 0.3), world(), 0.0)
    assert isinstance(out, CtrlCommand) and out.speed < 0.0 and abs(out.turn) < 0.1
    assert guard.mode == "escape" and "backing away" in guard.text
    # stern at the ball: ahead
    guard = CommandGuard(RULES)
    out = guard.filter(CtrlCommand(-0.5, 0.0), nav(-3.2, 0.0, 180.0, 0.3), world(), 0.0)
    assert isinstance(out, CtrlCommand) and out.speed > 0.0


def test_a_pivot_drifting_beam_on_into_it_is_taken_over_with_diff_commands() -> None:
    guard = CommandGuard(RULES)
    keep = keep_distance_m(3.0, 0.1)
    pivot = DiffCommand(0.6, -0.6)
    # beam-on (heading north, ball to the east), drifting east onto it at 0.6 m/s:
    # near the edge the guard goes round it (its own command), deep in it drives out
    out = guard.filter(pivot, nav(0.0, -(keep + 0.3), 0.0, 0.6, 90.0), world(), 0.0)
    assert isinstance(out, DiffCommand) and out != pivot
    assert guard.mode == "round" and "going round it" in guard.text
    out = guard.filter(pivot, nav(0.0, -(keep - 0.5), 0.0, 0.6, 90.0), world(), 0.1)
    assert isinstance(out, DiffCommand) and guard.mode == "escape"


def test_heading_into_a_zone_at_its_edge_the_boat_goes_round_it() -> None:
    guard = CommandGuard(RULES)
    keep = keep_distance_m(3.0, 0.1)
    # at the edge, south of the ball, bow 40 deg to starboard of it, guidance wanting
    # 20 deg (into the zone)
    here = nav(-(keep + 0.3), 0.0, 40.0, 0.2)
    out = guard.filter(CtrlCommand(0.7, -0.3), here, world(), 0.0,
                       desired_rad=math.radians(20.0))
    assert isinstance(out, CtrlCommand) and out.speed > 0.0  # it keeps moving ...
    assert out.turn > 0.3  # ... turning along the edge on the side it faces (starboard)
    # the same, coming in faster than it could stop from 0.3 m: it brakes as it turns
    fast = guard.filter(CtrlCommand(0.7, -0.3), nav(-(keep + 0.3), 0.0, 40.0, 0.6),
                        world(), 0.05, desired_rad=math.radians(20.0))
    assert isinstance(fast, CtrlCommand) and fast.speed < 0.0 and fast.turn > 0.3
    # turned out, guidance heading out again: the plan's command passes
    cmd = CtrlCommand(0.7, -0.2)
    out = guard.filter(cmd, nav(-(keep + 0.3), 0.0, 180.0, 0.6), world(), 0.1,
                       desired_rad=math.pi)
    assert out is cmd


def test_pushed_in_for_long_it_says_it_cannot_keep_clear_once() -> None:
    guard = CommandGuard(RULES, GuardLimits(breach_after_s=2.0))
    inside = nav(-2.5, 0.0, 180.0, 0.4, 0.0)  # inside the clearance itself, pushed in
    for k in range(40):
        guard.filter(CtrlCommand(0.0, 0.0), inside, world(), 0.1 * k)
    kinds = [e.mode for e in guard.events]
    assert kinds == ["escape", "breach"]
    assert "cannot keep clear of black ball 7" in guard.events[-1].text
    assert guard.events[-1].t_s >= 2.0


def test_letting_go_is_said_after_a_second_of_passing() -> None:
    guard = CommandGuard(RULES)
    guard.filter(CtrlCommand(0.5, 0.0), nav(-3.2, 0.0, 0.0, 0.3), world(), 0.0)
    free = nav(-30.0, 0.0, 180.0, 1.0)
    for k in range(1, 15):
        guard.filter(CtrlCommand(0.5, 0.0), free, world(), 0.1 * k)
    assert [e.mode for e in guard.events] == ["escape", "pass"]
    assert guard.events[-1].t_s >= 1.0


def test_colours_without_a_rule_are_ignored_and_a_tracks_sigma_widens_the_zone() -> None:
    guard = CommandGuard(RULES)
    red = TrackedObject(1, "red", 0.0, 0.0)
    cmd = CtrlCommand(0.5, 0.0)
    assert guard.filter(cmd, nav(-2.0, 0.0, 0.0, 0.5), world(red), 0.0) is cmd
    vague = TrackedObject(2, "black", 0.0, 0.0, sigma_m=2.0)  # capped at 1 m
    guard.filter(cmd, nav(-4.0, 0.0, 0.0, 0.1), world(vague), 0.0)
    assert guard.mode == "escape"  # 4 m < 3 + 0.3 + 1


def test_an_escape_goes_on_until_the_boat_is_clear_of_the_edge() -> None:
    guard = CommandGuard(RULES)
    keep = keep_distance_m(3.0, 0.1)
    # deep in, bow at the ball: escape (astern)
    guard.filter(CtrlCommand(0.5, 0.0), nav(-(keep - 0.5), 0.0, 0.0, 0.3), world(), 0.0)
    assert guard.mode == "escape"
    # backed out to just inside the edge, not closing: an edge that is let go at once
    # lets a pivot turn the boat back in; the escape holds till ESCAPE_EXIT_M out
    still = nav(-(keep + 0.05), 0.0, 0.0, 0.0)
    out = guard.filter(CtrlCommand(0.5, 0.0), still, world(), 0.1)
    assert guard.mode == "escape" and isinstance(out, CtrlCommand) and out.speed < 0.0
    # well out, heading away: the plan's own command goes to the thrusters again
    cmd = CtrlCommand(0.2, 0.0)
    assert guard.filter(cmd, nav(-(keep + 2.5), 0.0, 180.0, 0.0), world(), 0.2) is cmd


def test_slipping_in_sideways_at_the_edge_the_bow_turns_out() -> None:
    keep = keep_distance_m(3.0, 0.1)
    # south of the ball, heading east along the edge (the tangent), guidance wanting
    # north-east (into the zone); once slipping north toward the ball faster than it
    # could stop, the guard turns the bow further out (to starboard, away from the ball)
    def turn_when(sog: float) -> float:
        guard = CommandGuard(RULES)
        here = nav(-(keep + 0.3), 0.0, 90.0, sog, 0.0 if sog else 90.0)
        out = guard.filter(CtrlCommand(0.6, 0.0), here, world(), 0.0,
                           desired_rad=math.radians(45.0))
        assert guard.mode == "round" and isinstance(out, CtrlCommand)
        return out.turn
    assert turn_when(0.8) > turn_when(0.0) + 0.3
