"""Path-following scores on synthetic tracks with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from missionkit.simrun.metrics import corner_overshoots, score_track, true_cross_track

# North 40 m, then east 40 m: a 90 deg starboard turn at (40, 0).
PATH = ((0.0, 0.0), (40.0, 0.0), (40.0, 40.0))


def test_cross_track_sign_and_size() -> None:
    x = np.array([10.0, 10.0, 40.0])
    y = np.array([0.3, -0.2, 20.0])
    leg = np.array([0, 0, 1])
    pid = np.zeros(3)
    # leg 1 runs east: a point north of it (x = 40 + 0) is on it; starboard of east is south.
    out = true_cross_track(x, y, leg, pid, [PATH])
    assert out == pytest.approx([0.3, -0.2, 0.0])
    out = true_cross_track(np.array([39.0]), np.array([20.0]), np.array([1]), np.zeros(1), [PATH])
    assert out[0] == pytest.approx(1.0)  # 1 m south of an eastward leg: starboard


def test_no_path_gives_nan() -> None:
    out = true_cross_track(np.array([1.0]), np.array([1.0]), np.array([-1]), np.array([-1]),
                           [PATH])
    assert math.isnan(out[0])


def test_overshoot_beyond_and_outside_the_corner() -> None:
    # Runs 2 m past the corner to the north, then comes back to the second leg.
    x = np.array([35.0, 40.0, 42.0, 41.0, 40.0, 40.0])
    y = np.array([0.0, 0.0, 0.5, 3.0, 6.0, 9.0])
    leg = np.array([0, 0, 0, 1, 1, 1])
    (over,) = corner_overshoots(x, y, leg, PATH)
    assert over == pytest.approx(math.hypot(2.0, 0.0), abs=1e-9)


def test_cutting_the_corner_is_not_overshoot() -> None:
    x = np.array([35.0, 37.0, 38.0, 39.0, 40.0])
    y = np.array([0.0, 1.0, 2.5, 4.0, 6.0])
    leg = np.array([0, 0, 1, 1, 1])
    assert corner_overshoots(x, y, leg, PATH) == (0.0,)


def test_outer_side_of_the_outgoing_leg_counts() -> None:
    # North of the eastward leg is the outside of a starboard turn.
    x = np.array([40.0, 41.5, 40.0])
    y = np.array([2.0, 5.0, 8.0])
    leg = np.array([1, 1, 1])
    assert corner_overshoots(x, y, leg, PATH)[0] == pytest.approx(1.5)


def test_score_excludes_samples_near_waypoints() -> None:
    # 1 m off everywhere except near the waypoints, where it is 10 m off.
    x = np.arange(0.0, 40.0, 0.5)
    y = np.where((x < 5.0) | (x > 35.0), 10.0, 1.0)
    near = (x < 5.0) | (x > 35.0)
    y[near & (x > 35.0)] = 0.0  # keep the corner clean
    leg = np.zeros_like(x)
    pid = np.zeros_like(x)
    cross = true_cross_track(x, y, leg, pid, [PATH])
    s = score_track(x, y, cross, leg, pid, np.ones(len(x), bool), [PATH])
    # Points at x < 5 are 10 m east of the start waypoint: farther than 5 m, so they count.
    inside = (np.hypot(x, y) >= 5.0) & (np.hypot(x - 40.0, y) >= 5.0)
    assert s.mean_cross_track_m == pytest.approx(np.abs(y[inside]).mean())
    assert s.samples == int(inside.sum())
    straight = (np.hypot(x, y) >= 10.0) & (np.hypot(x - 40.0, y) >= 10.0)
    assert s.straight_p95_m == pytest.approx(np.percentile(np.abs(y[straight]), 95))
