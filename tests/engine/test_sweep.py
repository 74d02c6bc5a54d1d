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


# -- finishing the area after the last leg ---------------------------------------------

from missionkit.engine.sweep import GAP_SLACK_S  # noqa: E402
from missionkit.engine.world import TrackedObject  # noqa: E402
from missionkit.mission.coverage import uncovered_cells  # noqa: E402
from missionkit.mission.declarations import SweepsArea  # noqa: E402
from missionkit.mission.types import Point  # noqa: E402

BOX = ((0.0, 0.0), (40.0, 0.0), (40.0, 20.0), (0.0, 20.0))
# two lanes 10 m apart with a 12 m footprint cover the box; the boat drove the first
# and the second only from x = 40 back to x = 15: the corner x < 9, y > 14 is unseen
DRIVEN = [(float(x), 5.0) for x in range(0, 41)] + [(float(x), 15.0) for x in range(40, 14, -1)]


def _box_sweep() -> SweepsArea:
    return SweepsArea(area=tuple(Point(x=x, y=y) for x, y in BOX), start=Point(x=0.0, y=0.0),
                      lane_spacing_m=10.0, footprint_m=12.0)


def _done_plan(w: WorldModel) -> object:
    plan = w.plan("box", ((0.0, 5.0), (40.0, 5.0), (40.0, 15.0), (0.0, 15.0)))
    plan.progress.updates = 5
    w.active_plan = plan
    return plan


def _finished_legs(w: WorldModel) -> tuple[object, SweepRejoin]:
    """The box sweep started with its area, then its last leg reached."""
    plan = _done_plan(w)
    rejoin = SweepRejoin()
    rejoin.start(w, plan, tolerance_m=3.0, speed_mps=1.5, victory_radius_m=2.0,
                 sweep=_box_sweep())
    for _ in range(3):
        plan.progress.skip_waypoint(3)
    return plan, rejoin


def test_uncovered_cells_are_the_scorers_measure() -> None:
    left = uncovered_cells(DRIVEN, BOX, 12.0, 1.0)
    assert len(left) and (left[:, 0] < 15.0).all() and (left[:, 1] > 11.0).all()
    assert len(uncovered_cells([*DRIVEN, (0.0, 15.0)], BOX, 12.0, 1.0)) == 0


def test_a_sweep_goes_back_for_the_part_of_its_area_not_seen_before_it_is_done() -> None:
    w = _world(DRIVEN, (15.0, 15.0))
    plan = _done_plan(w)
    rejoin = SweepRejoin()
    rejoin.start(w, plan, tolerance_m=3.0, speed_mps=1.5, victory_radius_m=2.0,
                 sweep=_box_sweep())
    assert plan.finishing and not plan.done  # path_done waits for the finish
    for _ in range(3):
        plan.progress.skip_waypoint(3)
    assert plan.progress.done and not plan.done and not w.path_done
    way = rejoin.request(w)
    assert way is not None and rejoin.finishing
    start, goal = way.waypoints
    assert start == (15.0, 15.0) and goal[0] < 15.0 and goal[1] > 10.0
    # the boat drives there: the corner is seen, the sweep is done
    t = 100.0
    x = 15.0
    while x > 0.0 and rejoin.request(w) is not None:
        x -= 1.0
        t += 0.7
        w.t_s = t
        w.update_nav(NavState(t_s=t, x_m=x, y_m=15.0, heading_rad=math.pi))
    assert x > 0.0  # seen from short of the corner (footprint / 2 less a metre)
    assert rejoin.request(w) is None and plan.done and w.path_done
    assert len(uncovered_cells(w.trail, BOX, 12.0 + 2.0, 1.0)) == 0


def test_a_gap_the_boat_cannot_get_to_is_given_up_and_the_finish_ends() -> None:
    w = _world(DRIVEN, (15.0, 15.0))
    plan, rejoin = _finished_legs(w)
    assert rejoin.request(w) is not None
    # held where it is (a current, a zone in the way) past every deadline
    t = 100.0
    for _ in range(50):  # each deadline gives up a disc of footprint / 4 of the corner
        t += 2.0 * 15.0 / 1.5 + GAP_SLACK_S + 1.0
        w.t_s = t  # the engine's clock
        w.update_nav(NavState(t_s=t, x_m=15.0, y_m=15.0, heading_rad=0.0))
        if rejoin.request(w) is None:
            break
    assert plan.done and not rejoin.finishing


def test_a_gap_behind_a_keep_clear_zone_is_seen_from_outside_it() -> None:
    w = _world(DRIVEN, (15.0, 15.0))
    w.zones = (("black", 3.0),)
    w.update_tracks([TrackedObject(1, "black", 4.0, 16.0)])  # in the unseen corner
    _plan, rejoin = _finished_legs(w)
    way = rejoin.request(w)
    assert way is not None
    goal = way.waypoints[-1]
    for zone in w.keep_clear_zones():
        assert math.dist(goal, zone.centre) >= zone.radius_m


def test_without_a_declared_area_a_sweep_ends_at_its_last_leg() -> None:
    w = _world(DRIVEN, (15.0, 15.0))
    plan = _done_plan(w)
    rejoin = SweepRejoin()
    rejoin.start(w, plan, tolerance_m=3.0, speed_mps=1.5, victory_radius_m=2.0)
    assert not plan.finishing
    for _ in range(3):
        plan.progress.skip_waypoint(3)
    assert rejoin.request(w) is None and plan.done
