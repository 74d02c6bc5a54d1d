"""Keep-clear zones: bend whatever plan is active around objects never to approach.

Beside the state's own action (as MOOS-IvP's AvoidObstacle runs beside other
behaviours), the engine checks the stretch of the request ahead of the boat -
from the boat to the active waypoint of a leg request, or to the point of an
approach - against every tracked object of a keep-clear colour. When that
stretch passes closer than the clearance, the request is replaced by a detour:
boat -> two points beside the object, at clearance + margin from it, one
clearance before and one after it along the track -> the original target. Once
the second point is passed the original request resumes; guidance takes its plan up
on the leg the plan had reached (the plan's progress is not advanced by a detour).

The filter is one stage of the control step's safety layer
(:mod:`missionkit.control.safety`): it bends every request, the state's plan or an
override (a failsafe's return, the operator's pause) alike.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from missionkit.guidance.requests import ApproachPoint, FollowLegs, GuidanceRequest, TurnInPlace

from .world import TrackedObject, WorldModel

XY = tuple[float, float]
#: Two requests whose goals are closer than this are the same goal re-planned.
INTENT_SAME_M = 3.0


@dataclass(frozen=True, slots=True)
class KeepClearRule:
    """Objects of ``colour`` must stay at least ``clearance_m`` from the boat."""

    colour: str
    clearance_m: float


@dataclass
class _Detour:
    original: GuidanceRequest
    obstacle_id: int
    point: XY
    request: FollowLegs
    pivot: TurnInPlace | None = None
    planned_t_s: float = 0.0
    #: Set for a way out of a zone the boat is inside: (centre, clearance); the detour
    #: ends once the boat is out, not at a point beyond the object.
    exit_of: tuple[XY, float] | None = None


class KeepClear:
    """The engine's keep-clear filter; one per engine (it remembers an active detour).

    Args:
        rules: The mission's `keep_clear` entries.
        margin_m: Extra distance beyond the clearance for the detour point.
        reached_m: Distance at which the detour point counts as passed.
    """

    def __init__(
        self, rules: Sequence[KeepClearRule], margin_m: float = 1.5, reached_m: float = 2.0
    ) -> None:
        self.rules = tuple(rules)
        self.margin_m = margin_m
        self.reached_m = reached_m
        self.pivot_done_rad = math.radians(20.0)
        self._detour: _Detour | None = None
        self.detours = 0
        self.pivots = 0
        #: The bow's ray checked against the zones: this many seconds of travel, and
        #: at least ``ray_min_m``.
        self.ray_s = 2.5
        self.ray_min_m = 4.0
        #: Shortest time between two plans of a detour (see ``_new_on_the_way``).
        self.replan_s = 3.0

    @property
    def detouring(self) -> bool:
        return self._detour is not None

    def apply(self, request: GuidanceRequest, world: WorldModel) -> GuidanceRequest:
        """The request to hand guidance this tick."""
        nav = world.nav
        if not self.rules or nav is None:
            return request
        boat = (nav.x_m, nav.y_m)
        det = self._detour
        if det is not None:
            if not _same_intent(det.original, request, world):
                self._detour = None  # the action changed its mind; judge afresh
            elif math.dist(boat, det.point) < self.reached_m or (
                math.dist(boat, det.exit_of[0]) >= det.exit_of[1] if det.exit_of
                else _passed(boat, det)
            ):
                self._detour = None
                return request
            elif self._new_on_the_way(det, boat, world):
                # Another object lies on the way round: plan afresh from here, on the
                # leg the plan has reached.
                self._detour = None
            else:
                det.original = request  # the same goal, re-planned on a newer fix
                if det.pivot is not None:
                    err = abs(math.remainder(det.pivot.heading_rad - nav.heading_rad,
                                             2 * math.pi))
                    if err > self.pivot_done_rad:
                        return det.pivot
                    det.pivot = None
                return det.request
        target = _target_point(request, world)
        if target is None:
            return request
        hit = self._first_conflict(boat, target, world)
        if hit is None:
            return self._turning_into_zone(request, boat, target, world)
        obstacle, clearance = hit
        centre = (obstacle.x_m, obstacle.y_m)
        before, after = self._detour_points(boat, target, obstacle, clearance)
        exit_of = None
        if math.dist(boat, centre) < clearance:
            # Inside the zone already: straight out to its edge beside the object, then
            # on to the goal (a point "after" the object could lie behind the boat).
            points: tuple[XY, ...] = (boat, before, target)
            after, exit_of = before, (centre, clearance)
        elif math.dist(boat, before) > 0.5:
            points = (boat, before, after, target)
        else:
            points = (before, after, target)
        detour = FollowLegs(
            waypoints=points, speed_mps=_speed_of(request), victory_radius_m=self.reached_m
        )
        # Close to the object and pointing the wrong way (leaving an orbit, say): turn
        # on the spot first, since turning under way would carry the boat into it.
        first = points[1] if points[0] == boat else points[0]
        heading = math.atan2(first[1] - boat[1], first[0] - boat[0])
        pivot = None
        near = math.dist(boat, (obstacle.x_m, obstacle.y_m)) < clearance + 2 * self.margin_m + 3
        if near and abs(math.remainder(heading - nav.heading_rad, 2 * math.pi)) > math.pi / 3:
            pivot = TurnInPlace(heading, self.pivot_done_rad, hold_surge=True)
        self._detour = _Detour(request, obstacle.id, after, detour, pivot, world.t_s, exit_of)
        self.detours += 1
        return pivot or detour

    def _new_on_the_way(self, det: _Detour, boat: XY, world: WorldModel) -> bool:
        """Another object's zone lies on the way from the boat to the detour's end
        (seen since, or missed by a detour planned around one object only); judged at
        most every :attr:`replan_s`, so two objects cannot make it re-plan every tick."""
        if world.t_s - det.planned_t_s < self.replan_s:
            return False
        return self._first_conflict(boat, det.point, world, skip=det.obstacle_id) is not None

    def _turning_into_zone(
        self, request: GuidanceRequest, boat: XY, target: XY, world: WorldModel
    ) -> GuidanceRequest:
        """The way to the goal is clear but the bow points into a zone close ahead (the
        boat is turning toward the goal through it, say, after an orbit): turn on the
        spot to face the goal, then go on. Nothing is remembered: the next tick judges
        afresh."""
        nav = world.nav
        assert nav is not None
        reach = max(self.ray_min_m, self.ray_s * nav.sog_mps)
        ahead = (boat[0] + reach * math.cos(nav.heading_rad),
                 boat[1] + reach * math.sin(nav.heading_rad))
        bearing = math.atan2(target[1] - boat[1], target[0] - boat[0])
        if abs(math.remainder(bearing - nav.heading_rad, 2 * math.pi)) < self.pivot_done_rad:
            return request
        for _obj, centre, clearance in self._zones(world, target):
            s, d = _segment_distance(centre, boat, ahead)
            if d < clearance and s > 0.0:
                self.pivots += 1
                return TurnInPlace(bearing, self.pivot_done_rad, hold_surge=True)
        return request

    def _first_conflict(
        self, boat: XY, target: XY, world: WorldModel, skip: int | None = None
    ) -> tuple[TrackedObject, float] | None:
        best: tuple[float, TrackedObject, float] | None = None
        for track, centre, clearance in self._zones(world, target, skip):
            s, d = _segment_distance(centre, boat, target)
            if d >= clearance or s >= 1.0:
                continue
            if s == 0.0 and _leaving(boat, target, centre):
                continue  # inside the zone already, and heading out of it
            if best is None or s < best[0]:
                best = (s, track, clearance)
        return None if best is None else (best[1], best[2])

    def _zones(
        self, world: WorldModel, target: XY, skip: int | None = None
    ) -> Iterator[tuple[TrackedObject, XY, float]]:
        """(object, centre, clearance) of every keep-clear zone to bend around: objects
        of a rule's colour, except ``skip`` and those whose zone holds the goal itself
        (nothing to bend around then)."""
        obstacles = world.obstacles()
        for rule in self.rules:
            for obj in obstacles:
                if obj.colour != rule.colour or obj.id == skip:
                    continue
                centre = (obj.x_m, obj.y_m)
                if math.dist(centre, target) >= rule.clearance_m:
                    yield obj, centre, rule.clearance_m

    def _detour_points(
        self, boat: XY, target: XY, obstacle: TrackedObject, clearance: float
    ) -> tuple[XY, XY]:
        """Points abeam of the obstacle on the side the track passes, before and after it."""
        centre = (obstacle.x_m, obstacle.y_m)
        dx, dy = target[0] - boat[0], target[1] - boat[1]
        length = math.hypot(dx, dy) or 1.0
        tx, ty = dx / length, dy / length
        s, _ = _segment_distance(centre, boat, target)
        closest = (boat[0] + s * dx, boat[1] + s * dy)
        nx, ny = closest[0] - centre[0], closest[1] - centre[1]
        norm = math.hypot(nx, ny)
        if norm < 1e-6:  # dead ahead: leave it to port (pass on its starboard side)
            nx, ny, norm = -ty, tx, 1.0
        k = (clearance + self.margin_m) / norm
        side = (centre[0] + nx * k, centre[1] + ny * k)
        if s == 0.0:  # inside the zone: out to its edge first, square to the object
            return side, (side[0] + clearance * tx, side[1] + clearance * ty)
        return (
            (side[0] - clearance * tx, side[1] - clearance * ty),
            (side[0] + clearance * tx, side[1] + clearance * ty),
        )


def _target_point(request: GuidanceRequest, world: WorldModel) -> XY | None:
    if isinstance(request, ApproachPoint):
        return (request.x_m, request.y_m)
    if isinstance(request, FollowLegs):
        plan = world.active_plan
        leg = plan.leg_index if plan is not None and plan.waypoints == request.waypoints else (
            request.start_leg
        )
        leg = min(leg, len(request.waypoints) - 2)
        return request.waypoints[leg + 1]
    return None


def _same_intent(a: GuidanceRequest, b: GuidanceRequest, world: WorldModel) -> bool:
    """Whether two requests of an action aim at the same place (a re-plan on a newer fix
    of the same ball moves it by centimetres; a new goal moves it by metres)."""
    if a == b:
        return True
    if type(a) is not type(b):
        return False
    pa, pb = _target_point(a, world), _target_point(b, world)
    return pa is not None and pb is not None and math.dist(pa, pb) < INTENT_SAME_M


def _leaving(boat: XY, target: XY, centre: XY) -> bool:
    return (target[0] - boat[0]) * (boat[0] - centre[0]) + (
        target[1] - boat[1]) * (boat[1] - centre[1]) > 0.0


def _speed_of(request: GuidanceRequest) -> float:
    return float(getattr(request, "speed_mps", 1.0))


def _passed(boat: XY, det: _Detour) -> bool:
    """The boat is beyond the detour point along the detour's last leg."""
    (x0, y0), (x1, y1) = det.point, det.request.waypoints[-1]
    dx, dy = x1 - x0, y1 - y0
    return (boat[0] - x0) * dx + (boat[1] - y0) * dy > 0.0


def _segment_distance(p: XY, a: XY, b: XY) -> tuple[float, float]:
    """(s, distance): the closest point of segment ab to p is a + s (b - a)."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    if length2 == 0.0:
        return 0.0, math.dist(p, a)
    s = max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2))
    return s, math.dist(p, (a[0] + s * dx, a[1] + s * dy))
