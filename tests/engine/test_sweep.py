"""The sweep resume any sweep plugin can use: back to the first stretch not yet swept."""

from __future__ import annotations

import math

from missionkit.engine.sweep import SweepRejoin, first_uncovered
from missionkit.engine.world import WorldModel
from missionkit.guidance.state import NavState

LANES = ((0.0, 0.0), (60.0, 0.0), (60.0, 10.0), (0.0, 10.0))


def _world(trail: list[tuple[float, float]], at: tuple[float, float]) -> WorldModel:
    w = WorldModel()
    for k, (x, y) in enumerate(trail):
        w.update_nav(NavState(t_s=0.1 * k, x_m=x, y_m=y, heading_rad=0.0))
    w.update_nav(NavState(t_s=99.0, x_m=at[0], y_m=at[1], heading_rad=0.0))
    return w


def test_first_uncovered_walks_the_legs_in_order() -> None:
    trail = [(float(x), 0.0) for x in range(0, 31)]
    assert first_uncovered(LANES, trail, 3.0) == (0, 34.0)
    assert first_uncovered(LANES, [], 3.0) == (0, 0.0)
    everywhere = [(float(x), 0.0) for x in range(61)] + [(60.0, float(y)) for y in range(11)] + [
        (float(x), 10.0) for x in range(61)]
    assert first_uncovered(LANES, everywhere, 3.0) is None


def test_a_sweep_left_half_way_goes_back_to_the_gap_then_on_with_its_legs() -> None:
    # The boat drove the first lane to x = 30, left it for an orbit and is now out at
    # (45, 20), past the end of the lanes it had not driven; the plan's progress is on
    # leg 1 (it had advanced while the orbit carried the boat along).
    trail = [(float(x), 0.0) for x in range(0, 31)] + [(40.0, 15.0), (45.0, 20.0)]
    w = _world(trail, (45.0, 20.0))
    plan = w.plan("sweep", LANES)
    plan.progress.resume_at(1)
    plan.progress.updates = 5
    rejoin = SweepRejoin()
    message = rejoin.start(w, plan, tolerance_m=3.0, speed_mps=1.5, victory_radius_m=2.0)
    assert message is not None and "leg 1" in message
    assert plan.leg_index == 0  # the plan goes on from the gap's leg
    back = rejoin.request(w)
    assert back is not None
    boat, join, end = back.waypoints
    assert boat == (45.0, 20.0) and end == (60.0, 0.0)
    assert math.isclose(join[0], 31.0) and join[1] == 0.0  # 3 m before the gap at 34 m
    # on the lane at the join point: the way back is done, the plan's legs take over
    w.update_nav(NavState(t_s=120.0, x_m=32.0, y_m=0.5, heading_rad=0.0))
    assert rejoin.request(w) is None
    assert rejoin.request(w) is None  # for good


def test_a_gap_ahead_on_the_plans_own_way_needs_no_way_back() -> None:
    trail = [(float(x), 0.0) for x in range(0, 21)]
    w = _world(trail, (20.0, 0.0))
    plan = w.plan("sweep", LANES)
    plan.progress.updates = 5
    rejoin = SweepRejoin()
    assert rejoin.start(w, plan, tolerance_m=3.0, speed_mps=1.5, victory_radius_m=2.0) is None
    assert rejoin.request(w) is None
