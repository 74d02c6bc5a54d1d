"""Scoring geometry on synthetic tracks: circles, hull clearance, gate crossings, pass sides."""

from __future__ import annotations

import math

import numpy as np
import pytest

from missionkit.scoring.geometry import (
    CIRCLE_RADIUS_M,
    close_approaches,
    hull_clearance_m,
    line_crossings,
    passes,
    segment_crossings,
    winding,
)

BALL = (50.0, 10.0)
DT = 0.1


def _loop(turns: float, radius_m: float, clockwise: bool = True, n_per_turn: int = 400
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A track on a circle round BALL, starting due north of it."""
    n = max(2, round(abs(turns) * n_per_turn))
    theta = np.linspace(0.0, 2.0 * math.pi * turns, n)
    if not clockwise:
        theta = -theta
    t = np.arange(n) * DT
    # Bearing atan2(east, north) grows clockwise on a north-up map.
    return t, BALL[0] + radius_m * np.cos(theta), BALL[1] + radius_m * np.sin(theta)


def _line(x0: float, y0: float, x1: float, y1: float, n: int = 500
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.arange(n) * DT, np.linspace(x0, x1, n), np.linspace(y0, y1, n)


def test_full_loop_at_5_m_counts_one_clockwise_circle() -> None:
    t, x, y = _loop(1.02, 5.0)
    w = winding(t, x, y, *BALL)
    assert w.count == 1 and w.direction == "cw"
    # Completed when the bearing came back to north: 1/1.02 of the way round.
    assert w.first_s == pytest.approx(t[-1] / 1.02, abs=2 * DT)
    assert w.stretches == 1


def test_anticlockwise_loop_is_ccw() -> None:
    t, x, y = _loop(1.05, 5.0, clockwise=False)
    w = winding(t, x, y, *BALL)
    assert w.count == 1 and w.direction == "ccw"


def test_nine_tenths_of_a_loop_counts_nothing() -> None:
    t, x, y = _loop(0.9, 5.0)
    w = winding(t, x, y, *BALL)
    assert w.count == 0 and w.direction is None and math.isnan(w.first_s)
    assert w.max_turn_rad == pytest.approx(0.9 * 2 * math.pi, rel=1e-3)


def test_loop_at_12_m_is_outside_the_circle_radius() -> None:
    t, x, y = _loop(1.5, 12.0)
    w = winding(t, x, y, *BALL)
    assert CIRCLE_RADIUS_M < 12.0
    assert w.count == 0 and w.stretches == 0


def test_straight_pass_3_m_by_counts_nothing_and_turns_less_than_pi() -> None:
    t, x, y = _line(20.0, BALL[1] + 3.0, 80.0, BALL[1] + 3.0)
    w = winding(t, x, y, *BALL)
    assert w.count == 0
    assert 2.0 < w.max_turn_rad < math.pi  # 2 acos(0.3) = 2.53 rad


def test_two_loops_in_one_stretch_count_two_circles() -> None:
    t, x, y = _loop(2.1, 5.0)
    w = winding(t, x, y, *BALL)
    assert w.count == 2
    assert [c.direction for c in w.circles] == ["cw", "cw"]
    assert w.circles[0].t_s < w.circles[1].t_s
    assert w.circles[1].t_s == pytest.approx(2 * w.circles[0].t_s, abs=2 * DT)


def test_lawnmower_lanes_either_side_do_not_count() -> None:
    # Up a lane 4 m west of the ball, a turn outside the 10 m circle, down 4 m east.
    t1, x1, y1 = _line(20.0, BALL[1] - 4.0, 80.0, BALL[1] - 4.0)
    t2, x2, y2 = _line(80.0, BALL[1] + 4.0, 20.0, BALL[1] + 4.0)
    t = np.concatenate([t1, t2 + t1[-1] + DT])
    x, y = np.concatenate([x1, x2]), np.concatenate([y1, y2])
    w = winding(t, x, y, *BALL)
    assert w.count == 0 and w.stretches == 2
    assert w.max_turn_rad < math.pi


def test_a_loop_that_leaves_the_radius_midway_is_two_stretches_and_no_circle() -> None:
    # The stretch rule: leaving the 10 m circle restarts the count (VRX virtual gates).
    n = 800
    theta = np.linspace(0.0, 2.2 * math.pi, n)
    r = np.where((theta > math.pi) & (theta < 1.2 * math.pi), 11.0, 6.0)
    t = np.arange(n) * DT
    w = winding(t, BALL[0] + r * np.cos(theta), BALL[1] + r * np.sin(theta), *BALL)
    assert w.stretches == 2 and w.count == 0


def test_cw_loop_then_two_ccw_counts_one_each_way() -> None:
    t1, x1, y1 = _loop(1.02, 5.0)
    t2, x2, y2 = _loop(2.1, 5.0, clockwise=False)
    t = np.concatenate([t1, t2 + t1[-1] + DT])
    w = winding(t, np.concatenate([x1, x2]), np.concatenate([y1, y2]), *BALL)
    assert sorted(c.direction for c in w.circles) == ["ccw", "cw"]


# Hull 2.5 x 1.4 m: half length 1.25, half beam 0.7; ball diameter 0.5.
L, B, D = 2.5, 1.4, 0.5


def _clear(heading_rad: float, fwd: float, stbd: float, x0: float = 3.0, y0: float = -2.0
           ) -> float:
    """Clearance of a ball placed at body coordinates (fwd, stbd) of a hull at (x0, y0)."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    bx, by = x0 + fwd * c - stbd * s, y0 + fwd * s + stbd * c
    return float(hull_clearance_m(np.array([x0]), np.array([y0]), np.array([heading_rad]),
                                  bx, by, D, L, B)[0])


def test_hull_clearance_ahead_and_abeam_heading_east() -> None:
    east = math.pi / 2
    # Ball 3 m east of a hull heading east: 3 - 1.25 - 0.25.
    v = hull_clearance_m(np.array([0.0]), np.array([0.0]), np.array([east]), 0.0, 3.0, D, L, B)
    assert float(v[0]) == pytest.approx(1.5)
    # Ball 3 m north of it: on its beam, 3 - 0.7 - 0.25.
    v = hull_clearance_m(np.array([0.0]), np.array([0.0]), np.array([east]), 3.0, 0.0, D, L, B)
    assert float(v[0]) == pytest.approx(2.05)


def test_hull_clearance_of_a_rotated_rectangle_off_its_corner() -> None:
    # 0.3 m beyond the bow and 0.4 m beyond the starboard side: 0.5 m from the corner.
    for heading in (0.0, math.radians(35.0), math.radians(-120.0)):
        assert _clear(heading, 1.25 + 0.3, 0.7 + 0.4) == pytest.approx(0.25)
        assert _clear(heading, -(1.25 + 0.3), -(0.7 + 0.4)) == pytest.approx(0.25)


def test_ball_touching_a_corner_is_a_contact() -> None:
    a = math.atan2(0.4, 0.3)
    heading = math.radians(35.0)
    touching = _clear(heading, 1.25 + 0.25 * math.cos(a), 0.7 + 0.25 * math.sin(a))
    assert touching == pytest.approx(0.0, abs=1e-12)
    assert _clear(heading, 1.25 + 0.2 * math.cos(a), 0.7 + 0.2 * math.sin(a)) < 0.0
    assert _clear(heading, 1.25 + 0.3 * math.cos(a), 0.7 + 0.3 * math.sin(a)) > 0.0


def test_ball_centre_inside_the_hull_is_negative_by_the_depth() -> None:
    assert _clear(1.0, 0.5, 0.2) == pytest.approx(-0.5 - 0.25)


def test_close_approaches_split_contacts_from_near_misses() -> None:
    t = np.arange(10) * 1.0
    clearance = np.array([3, 0.8, 0.5, 0.9, 3, 3, 0.4, -0.1, 0.2, 3.0])
    found = close_approaches(t, clearance, 1.0)
    assert [(a.start_s, a.end_s, a.t_min_s) for a in found] == [(1, 3, 2), (6, 8, 7)]
    assert [a.contact for a in found] == [False, True]
    assert found[1].min_clearance_m == pytest.approx(-0.1)


GATE_A, GATE_B = (20.0, -2.5), (20.0, 2.5)


def test_gate_crossing_between_the_balls() -> None:
    t, x, y = _line(0.0, 1.0, 40.0, 1.0, n=401)  # 0.1 m per tick northbound
    (c,) = segment_crossings(t, x, y, GATE_A, GATE_B)
    assert c.fraction == pytest.approx(0.7)
    assert c.offset_m == pytest.approx(3.5)
    assert c.t_s == pytest.approx(20.0)
    assert (c.x_m, c.y_m) == (pytest.approx(20.0), pytest.approx(1.0))
    assert c.course_rad == pytest.approx(0.0)


def test_gate_line_crossed_outside_the_balls_is_no_gate_crossing() -> None:
    t, x, y = _line(0.0, 4.0, 40.0, 4.0, n=401)
    assert segment_crossings(t, x, y, GATE_A, GATE_B) == ()
    (c,) = line_crossings(t, x, y, GATE_A, GATE_B)
    assert not c.between and c.fraction == pytest.approx(1.3)


def test_a_track_that_never_reaches_the_gate_has_no_crossing() -> None:
    t, x, y = _line(0.0, 0.0, 15.0, 0.0)
    assert line_crossings(t, x, y, GATE_A, GATE_B) == ()


def test_pass_side_northbound() -> None:
    ball = (50.0, 0.0)
    for east, side in ((-3.0, "left"), (3.0, "right")):
        t, x, y = _line(0.0, east, 100.0, east)
        (p,) = passes(t, x, y, *ball, course_rad=0.0)
        assert p.side == side and p.forward and p.distance_m == pytest.approx(3.0)


def test_pass_side_southbound() -> None:
    ball = (50.0, 0.0)
    for east, side in ((-3.0, "right"), (3.0, "left")):  # travelling south: west is right
        t, x, y = _line(100.0, east, 0.0, east)
        (p,) = passes(t, x, y, *ball, course_rad=0.0)
        assert p.side == side and not p.forward
        (p,) = passes(t, x, y, *ball, course_rad=math.pi)  # a southbound course
        assert p.side == side and p.forward


def test_pass_farther_than_the_window_is_left_out() -> None:
    t, x, y = _line(0.0, 14.0, 100.0, 14.0)
    assert passes(t, x, y, 50.0, 0.0, course_rad=0.0) == ()
    assert len(passes(t, x, y, 50.0, 0.0, course_rad=0.0, window_m=20.0)) == 1
