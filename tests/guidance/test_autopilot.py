"""Closed-loop and dispatch tests of the autopilot on a small kinematic boat."""

from __future__ import annotations

import itertools
import math

import pytest
from guidance_sim import KinematicBoat

from missionkit.guidance import (
    ApproachPoint,
    Autopilot,
    AutopilotConfig,
    AutopilotOutput,
    ControlError,
    CtrlCommand,
    DiffCommand,
    EventKind,
    FollowLegs,
    GuidanceRequest,
    HoldHeading,
    HoldPosition,
    NavState,
    RequestError,
    Stop,
    TurnInPlace,
    wrap_pi,
)

SQUARE = ((0.0, 0.0), (60.0, 0.0), (60.0, 60.0), (0.0, 60.0))
DT = 0.1


def run(
    ap: Autopilot,
    request: GuidanceRequest,
    boat: KinematicBoat,
    t_end_s: float,
    stop_on: str | None = None,
) -> tuple[list[AutopilotOutput], list[tuple[EventKind, int | None]]]:
    """Run the loop for at most t_end_s (bounded count), optionally until a mode shows."""
    outputs: list[AutopilotOutput] = []
    events: list[tuple[EventKind, int | None]] = []
    for _ in range(round(t_end_s / DT)):
        out = ap.step(boat.nav(), request, DT)
        boat.apply(out.command, DT)
        outputs.append(out)
        events.extend((e.kind, e.waypoint_index) for e in out.events)
        if stop_on is not None and out.mode == stop_on:
            break
    return outputs, events


def straight_line_mean_error(config: AutopilotConfig, drift_e_mps: float) -> float:
    boat = KinematicBoat(drift_e_mps=drift_e_mps, u_mps=1.0)
    outputs, _ = run(Autopilot(config), FollowLegs(((0.0, 0.0), (400.0, 0.0))), boat, 250.0)
    tail = [abs(o.cross_track_m or 0.0) for o in outputs[1000:]]
    return sum(tail) / len(tail)


def test_heading_feedback_keeps_the_crab_offset_and_course_feedback_removes_it() -> None:
    heading = straight_line_mean_error(AutopilotConfig(feedback="heading"), 0.3)
    course = straight_line_mean_error(AutopilotConfig(feedback="course"), 0.3)
    ilos = straight_line_mean_error(AutopilotConfig(los_law="ilos"), 0.3)
    # Heading feedback: psi settles on chi_d = -atan(y_e / Delta) while the ground track
    # is straight, tan(psi) = -Vc / SOG, and the surge loop holds SOG = 1 m/s:
    # y_e = Delta Vc / SOG = 1.14 m (REFERENCE: ~Delta Vc / U).
    assert heading == pytest.approx(3.8 * 0.3 / 1.0, rel=0.01)
    assert course < 0.01
    assert ilos < 0.01
    # ALOS slow mode ~1 / (gamma Delta) = 26 s here: mostly converged after 100 s.
    alos = straight_line_mean_error(AutopilotConfig(los_law="alos", alos_gamma=0.01), 0.3)
    assert alos < 0.1 * heading


def test_straight_line_error_in_calm_water_is_small() -> None:
    assert straight_line_mean_error(AutopilotConfig(), 0.0) < 1e-3


def test_algorithm2_sequence_on_a_square() -> None:
    ap = Autopilot()
    outputs, events = run(
        ap, FollowLegs(SQUARE, corner="turn_in_place"), KinematicBoat(), 400.0, stop_on="path_done"
    )
    assert events == [
        (EventKind.WAYPOINT_REACHED, 1),
        (EventKind.TURN_STARTED, 1),
        (EventKind.TURN_DONE, 1),
        (EventKind.WAYPOINT_REACHED, 2),
        (EventKind.TURN_STARTED, 2),
        (EventKind.TURN_DONE, 2),
        (EventKind.WAYPOINT_REACHED, 3),
        (EventKind.PATH_DONE, 3),
    ]
    turning = [o for o in outputs if o.mode == "corner_turn"]
    assert turning and all(isinstance(o.command, DiffCommand) for o in turning)
    # A 90 deg starboard pivot: left thruster ahead, right astern, no net surge.
    assert all(o.command.left > 0.0 > o.command.right for o in turning)  # type: ignore[union-attr]
    following = [o for o in outputs if o.mode == "follow"]
    assert all(isinstance(o.command, CtrlCommand) for o in following)

    # After a pivot the boat glides on a little, then settles on the new leg quickly.
    def worst(min_along_m: float) -> float:
        return max(
            abs(o.cross_track_m or 0.0)
            for o in following
            if (o.to_go_m or 0.0) < 60.0 - min_along_m
        )

    assert worst(0.0) < 1.5  # at most the glide during the pivot, below the 3 m threshold
    assert worst(5.0) < 0.5
    assert worst(15.0) < 0.15
    assert outputs[-1].mode == "path_done"
    assert outputs[-1].command == CtrlCommand(0.0, 0.0, 1)


def test_algorithm1_cuts_corners_more_than_algorithm2() -> None:
    def worst_offset(corner: str) -> float:
        outputs, _ = run(
            Autopilot(),
            FollowLegs(SQUARE, corner=corner),  # type: ignore[arg-type]
            KinematicBoat(),
            400.0,
            stop_on="path_done",
        )
        return max(abs(o.cross_track_m or 0.0) for o in outputs if o.mode == "follow")

    plain, pivot = worst_offset("none"), worst_offset("turn_in_place")
    assert plain > 2.0  # starts turning 5 m early with a lag: metres off the next leg
    assert pivot < 0.5 * plain


def test_resume_mid_path_through_start_leg() -> None:
    boat = KinematicBoat(x_m=60.0, y_m=30.0, heading_rad=math.pi / 2, u_mps=1.0)
    outputs, events = run(
        Autopilot(), FollowLegs(SQUARE, start_leg=1), boat, 200.0, stop_on="path_done"
    )
    assert outputs[0].leg_index == 1
    assert outputs[0].to_go_m == pytest.approx(30.0)
    assert [e for e in events if e[0] is EventKind.WAYPOINT_REACHED] == [
        (EventKind.WAYPOINT_REACHED, 2),
        (EventKind.WAYPOINT_REACHED, 3),
    ]


def test_turn_in_place_request() -> None:
    ap = Autopilot()
    boat = KinematicBoat(heading_rad=0.0)
    request = TurnInPlace(math.radians(-120.0), tolerance_rad=math.radians(5.0))
    first = ap.step(boat.nav(), request, DT)
    assert isinstance(first.command, DiffCommand)
    assert first.command.left == pytest.approx(-0.6) and first.command.right == pytest.approx(0.6)
    outputs, events = run(ap, request, boat, 30.0)
    assert events == [(EventKind.TURN_DONE, None)]
    assert abs(math.degrees(boat.psi) + 120.0) < 15.0  # residual yaw after release
    assert outputs[-1].command == CtrlCommand(0.0, 0.0, 1)


def test_hold_heading_request() -> None:
    boat = KinematicBoat(heading_rad=0.5, u_mps=0.5)
    outputs, _ = run(Autopilot(), HoldHeading(1.5, speed_mps=1.0), boat, 60.0)
    assert boat.psi == pytest.approx(1.5, abs=0.01)
    assert boat.nav().sog_mps == pytest.approx(1.0, abs=0.02)
    assert outputs[0].command.turn > 0.0  # type: ignore[union-attr]


def test_approach_point_arrives_once_and_stops() -> None:
    boat = KinematicBoat(heading_rad=math.pi)  # facing away: pivots first
    request = ApproachPoint(20.0, 15.0, speed_mps=1.5, arrive_radius_m=2.0)
    outputs, events = run(Autopilot(), request, boat, 120.0)
    assert events == [(EventKind.ARRIVED, None)]
    assert isinstance(outputs[0].command, DiffCommand)
    arrived = next(i for i, o in enumerate(outputs) if o.desired_rad is None)
    assert (outputs[arrived].to_go_m or 99.0) < 2.0
    assert all(o.command == CtrlCommand(0.0, 0.0, 1) for o in outputs[arrived:])


def test_hold_position_recentres_after_drift() -> None:
    boat = KinematicBoat(x_m=-12.0, y_m=5.0, drift_e_mps=0.05)
    request = HoldPosition(0.0, 0.0, radius_m=3.0)
    outputs, _ = run(Autopilot(), request, boat, 600.0)
    tail = [o.to_go_m or 0.0 for o in outputs[-3000:]]
    assert max(tail) < 3.0  # stays inside its circle against the drift
    assert any(isinstance(o.command, CtrlCommand) and abs(o.command.speed) > 0.02
               for o in outputs[-3000:])  # thrust, not idle only


def test_stop_and_request_change_reset_controllers() -> None:
    ap = Autopilot()
    boat = KinematicBoat(y_m=3.0, u_mps=1.0)
    run(ap, FollowLegs(((0.0, 0.0), (500.0, 0.0))), boat, 20.0)
    assert ap.pid.integral != 0.0
    out = ap.step(boat.nav(), Stop(), DT)
    assert out.command == CtrlCommand(0.0, 0.0, 1) and out.mode == "stop"
    assert ap.pid.integral == 0.0 and ap.path is None


def test_equal_request_continues_new_request_restarts() -> None:
    ap = Autopilot()
    nav = NavState(0.0, 56.0, 0.0, 0.0, sog_mps=1.0)
    ap.step(nav, FollowLegs(SQUARE), DT)
    assert ap.path is not None and ap.path.leg_index == 1
    ap.step(nav, FollowLegs(SQUARE), DT)  # equal value: keeps its progress
    assert ap.path.leg_index == 1
    ap.step(nav, FollowLegs(SQUARE, speed_mps=2.0), DT)  # different: starts over
    assert ap.path.leg_index == 1  # leg 0 switched again at once (2 m to go)


def test_diff_output_mode() -> None:
    ap = Autopilot(AutopilotConfig(output="diff", priority=9))
    out = ap.step(NavState(0.0, 0.0, 1.0, 0.0, sog_mps=1.0), FollowLegs(SQUARE), DT)
    assert isinstance(out.command, DiffCommand) and out.command.priority == 9
    assert out.command.left < out.command.right  # starboard of path: turn to port


def test_outputs_are_plain_floats() -> None:
    out = Autopilot().step(NavState(0.0, 1.0, 1.0, 0.1, sog_mps=0.5), FollowLegs(SQUARE), DT)
    assert type(out.command.speed) is float  # type: ignore[union-attr]
    assert type(out.command.turn) is float  # type: ignore[union-attr]
    assert type(out.desired_rad) is float and type(out.cross_track_m) is float


def test_bad_inputs_raise() -> None:
    ap = Autopilot()
    nav = NavState(0.0, 0.0, 0.0, 0.0)
    with pytest.raises(ControlError, match="dt_s"):
        ap.step(nav, Stop(), -0.1)
    with pytest.raises(ControlError, match="nav must be a NavState, got NoneType"):
        ap.step(None, Stop(), DT)  # type: ignore[arg-type]
    with pytest.raises(ControlError, match="non-finite"):
        ap.step(NavState(0.0, math.nan, 0.0, 0.0), Stop(), DT)
    with pytest.raises(RequestError, match="unsupported request type"):
        ap.step(nav, "go north", DT)  # type: ignore[arg-type]
    with pytest.raises(ControlError, match="lookahead_m"):
        AutopilotConfig(lookahead_m=0.0)
    with pytest.raises(ControlError, match="los_law"):
        AutopilotConfig(los_law="magic")  # type: ignore[arg-type]


def test_paper_defaults() -> None:
    c = AutopilotConfig()
    assert (c.lookahead_m, c.kp, c.ki, c.kd) == (3.8, 0.8, 0.05, 0.2)
    assert (c.los_law, c.feedback, c.course_rate_limit_rps) == ("los", "heading", None)


def test_same_inputs_same_outputs() -> None:
    a, _ = run(Autopilot(), FollowLegs(SQUARE), KinematicBoat(drift_e_mps=0.1), 60.0)
    b, _ = run(Autopilot(), FollowLegs(SQUARE), KinematicBoat(drift_e_mps=0.1), 60.0)
    assert a == b


def test_course_smoother_spreads_the_switch() -> None:
    def desired_jump(config: AutopilotConfig) -> float:
        outputs, _ = run(Autopilot(config), FollowLegs(SQUARE), KinematicBoat(u_mps=1.0), 80.0)
        switch = next(i for i, o in enumerate(outputs) if o.leg_index == 1)
        window = outputs[switch - 5 : switch + 5]
        return max(
            abs(wrap_pi((b.desired_rad or 0.0) - (a.desired_rad or 0.0)))
            for a, b in itertools.pairwise(window)
        )

    assert desired_jump(AutopilotConfig()) > 0.6  # pi/2 - atan(5 / 3.8) = 0.65 rad jump
    assert desired_jump(AutopilotConfig(course_rate_limit_rps=0.3)) <= 0.03 + 1e-9


def test_half_turn_pivot_does_not_dither_on_heading_noise() -> None:
    ap = Autopilot()
    request = TurnInPlace(math.pi)
    signs = set()
    for i in range(20):  # heading noise of +-0.01 rad around the exact opposite
        heading = 0.01 if i % 2 else -0.01
        out = ap.step(NavState(i * DT, 0.0, 0.0, heading), request, DT)
        assert isinstance(out.command, DiffCommand)
        signs.add(out.command.left > 0.0)
    assert len(signs) == 1
    starboard = signs.pop()
    # 60 deg from the ambiguity on the side opposite the chosen way: the memory lets go
    # and the shortest way wins.
    heading = -1.0 if starboard else 1.0
    out = ap.step(NavState(3.0, 0.0, 0.0, heading), request, DT)
    assert isinstance(out.command, DiffCommand)
    assert (out.command.left > 0.0) is not starboard
