"""Keep-clear zones: bend whatever plan is active around objects never to approach.

**Distances.** A clearance is kept between the boat's reference point (its navigation
position) and the object's centre. The command guard (:mod:`missionkit.control.guard`)
holds the boat at :func:`keep_distance_m`: the clearance plus a navigation margin and
the track's own uncertainty, so the true distance stays above the clearance. This
planner bends plans round zones :data:`PLAN_MARGIN_M` wider still
(:func:`plan_distance_m`), so a plan it made never runs into the guard.

Beside the state's own action (as MOOS-IvP's AvoidObstacle runs beside other
behaviours), the engine checks the stretch of the request ahead of the boat -
from the boat to the active waypoint of a leg request, or to the point of an
approach - against every keep-clear zone of the objects the world model knows.
Zones that overlap, or leave less than :data:`PASSAGE_M` of water between them, are
gone round as one (their enclosing circle) when a way round one of them would run into
the other: the boat goes round the group, not between.
When that stretch passes through a zone, the request is replaced by a detour:
boat -> two points beside the zone, ``margin_m`` outside it, one radius before and
one after it along the track -> the original target. Once the second point is passed
the original request resumes; guidance takes its plan up on the leg the plan had
reached (the plan's progress is not advanced by a detour). A detour planned again round
the same zone for the same goal keeps the side it chose first. A waypoint the zones
leave no way to (inside one, or no metre nearer for :attr:`KeepClear.stall_s`) is given
up: the plan goes on to the next, and :attr:`KeepClear.gave_up` says when.

The filter is one stage of the control step's safety layer
(:mod:`missionkit.control.safety`): it bends every request, the state's plan or an
override (a failsafe's return, the operator's pause) alike.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from missionkit.guidance.requests import ApproachPoint, FollowLegs, GuidanceRequest, TurnInPlace

from .clearance import Zone, enclosing_zone, group_zones, plan_distance_m
from .world import WorldModel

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
    zone: Zone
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
        margin_m: Extra distance beyond the zone for the detour points.
        reached_m: Distance at which the detour point counts as passed.
    """

    def __init__(
        self, rules: Sequence[KeepClearRule], margin_m: float = 1.0, reached_m: float = 2.0
    ) -> None:
        self.rules = tuple(rules)
        self._clearance = {r.colour: r.clearance_m for r in self.rules}
        self.margin_m = margin_m
        self.reached_m = reached_m
        self.pivot_done_rad = math.radians(20.0)
        self._detour: _Detour | None = None
        self.detours = 0
        #: Waypoints given up because a zone held them or no way led there.
        self.skipped = 0
        #: ``(t_s, waypoint index)`` of each waypoint given up.
        self.gave_up: list[tuple[float, int]] = []
        #: A waypoint not one metre nearer for this long is given up.
        self.stall_s = 60.0
        self._stall: tuple[object, float, float] | None = None
        #: Shortest time between two plans of a detour (see ``_new_on_the_way``).
        self.replan_s = 3.0
        #: The side each zone is being gone round on (+1: the track passes it with the
        #: zone to port), kept while the goal stays the same: a boat the sea pushes
        #: about at a zone's edge, its goal dead behind the object, must not re-plan
        #: round the other side every few seconds.
        self._sides: dict[frozenset[int], int] = {}
        self._sides_goal: XY | None = None

    @property
    def detouring(self) -> bool:
        return self._detour is not None

    def apply(self, request: GuidanceRequest, world: WorldModel) -> GuidanceRequest:
        """The request to hand guidance this tick."""
        nav = world.nav
        if not self.rules or nav is None:
            return request
        boat = (nav.x_m, nav.y_m)
        goal = _target_point(request, world)
        skipped = False
        if goal is not None:
            skipped = self._give_up_unreachable(request, boat, goal, world)
            if self._sides_goal is None or math.dist(goal, self._sides_goal) >= INTENT_SAME_M:
                self._sides.clear()
            self._sides_goal = goal
        if skipped:
            goal = _target_point(request, world)  # on to the plan's next waypoint
        det = self._detour
        if det is not None:
            if not _same_intent(det.original, request, world):
                self._detour = None  # the action changed its mind; judge afresh
            elif math.dist(boat, det.point) < self.reached_m or (
                math.dist(boat, det.exit_of[0]) >= det.exit_of[1] if det.exit_of
                else _passed(boat, det, self.reached_m)
            ):
                self._detour = None
                return request
            elif self._new_on_the_way(det, boat, world) or self._pushed_in(det, boat, world):
                # Another object lies on the way round, or the sea pushed the boat into
                # the zone it goes round: plan afresh from here, on the leg the plan has
                # reached (a boat inside a zone gets a way straight out first).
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
        target = goal
        if target is None:
            return request
        zone = self._first_conflict(boat, target, world)
        if zone is None:
            return request
        zone = self._around(zone, boat, target, world)
        centre, clearance = zone.centre, zone.radius_m
        before, after = self._detour_points(boat, target, zone)
        exit_of = None
        if math.dist(boat, centre) < clearance:
            # Inside the zone already: straight out to its edge beside the object, then
            # on to the goal (a point "after" the object could lie behind the boat).
            points: tuple[XY, ...] = (boat, before, target)
            after, exit_of = before, (centre, clearance)
        elif _short_of(target, boat, after):
            # The goal lies beside the zone, short of the point after it (an orbit's
            # next point): round the zone's near side to the goal itself.
            points = (boat, before, target) if math.dist(boat, before) > 0.5 else (
                before, target)
            after = target
        elif _behind(before, boat, target):
            # Abeam of the zone already (the boat came out of it, or a new goal starts
            # beside it): on round it, not back to a point behind the boat, which would
            # turn it about at the zone's edge and into the zone again.
            points = (boat, after, target)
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
        near = math.dist(boat, centre) < clearance + 2 * self.margin_m + 3
        if near and abs(math.remainder(heading - nav.heading_rad, 2 * math.pi)) > math.pi / 3:
            pivot = TurnInPlace(heading, self.pivot_done_rad, hold_surge=True, hold_at=boat)
        self._detour = _Detour(request, zone, after, detour, pivot, world.t_s, exit_of)
        self.detours += 1
        return pivot or detour

    def _give_up_unreachable(self, request: GuidanceRequest, boat: XY, target: XY,
                             world: WorldModel) -> bool:
        """A waypoint of the plan inside a keep-clear zone cannot be reached (the guard
        keeps the boat out): once the boat is as near it as the zone lets it, count it
        reached and go on to the next (a lane's end beside an obstacle, say). True when
        it gave one up."""
        plan = world.active_plan
        if not isinstance(request, FollowLegs) or plan is None or (
            plan.waypoints != request.waypoints or plan.done
        ):
            return False
        for zone in self.zones(world, None):
            if math.dist(zone.centre, target) < zone.radius_m and (
                math.dist(boat, target) < zone.radius_m + self.reached_m
            ):
                self._skip(plan, world)
                return True
        # No way there: no metre nearer the waypoint for `stall_s` (the zones round it
        # leave the boat going round in circles in this wind): give it up, say so.
        key = (id(plan), plan.leg_index)
        d = math.dist(boat, target)
        if self._stall is None or self._stall[0] != key or d < self._stall[1] - 1.0:
            self._stall = (key, d, world.t_s)
        elif world.t_s - self._stall[2] > self.stall_s:
            self._skip(plan, world)
            return True
        return False

    def _skip(self, plan: Any, world: WorldModel) -> None:
        waypoint = plan.leg_index + 1
        plan.progress.skip_waypoint(len(plan.waypoints) - 1)
        self.skipped += 1
        self.gave_up.append((world.t_s, waypoint))
        self._stall = None
        self._detour = None

    def _pushed_in(self, det: _Detour, boat: XY, world: WorldModel) -> bool:
        """The boat is inside the zone its detour goes round (wind, current, a wide
        turn): judged at most every second, or every :attr:`replan_s` when the detour
        is already a way out (from where the boat was then; the sea may have carried it
        round the object since)."""
        wait = self.replan_s if det.exit_of is not None else 1.0
        return (world.t_s - det.planned_t_s >= wait
                and math.dist(boat, det.zone.centre) < det.zone.radius_m)

    def _new_on_the_way(self, det: _Detour, boat: XY, world: WorldModel) -> bool:
        """Another object's zone lies on the way from the boat to the detour's end
        (seen since, or missed by a detour planned around one object only); judged at
        most every :attr:`replan_s`, so two objects cannot make it re-plan every tick."""
        if world.t_s - det.planned_t_s < self.replan_s:
            return False
        return self._first_conflict(boat, det.point, world, skip=det.zone.ids) is not None

    def _first_conflict(
        self, boat: XY, target: XY, world: WorldModel, skip: frozenset[int] = frozenset()
    ) -> Zone | None:
        best: tuple[float, Zone] | None = None
        for zone in self.zones(world, target, skip):
            s, d = _segment_distance(zone.centre, boat, target)
            if d >= zone.radius_m or s >= 1.0:
                continue
            if s == 0.0 and _leaving(boat, target, zone.centre):
                continue  # inside the zone already, and heading out of it
            if best is None or s < best[0]:
                best = (s, zone)
        return None if best is None else best[1]

    def zones(
        self, world: WorldModel, target: XY | None = None, skip: frozenset[int] = frozenset()
    ) -> list[Zone]:
        """The zones to bend round on the way to ``target``: every known object of a
        rule's colour (but ``skip``, and the target the state works on: its approach
        and its orbit are planned round its zone, and the command guard holds the
        boat out of it), one zone each; an object whose zone holds the target is left
        out (nothing to bend round then)."""
        out = []
        for obj in world.obstacles():
            clearance = self._clearance.get(obj.colour) if obj.colour is not None else None
            if clearance is None or obj.id in skip or world.is_target(obj):
                continue
            zone = Zone(frozenset((obj.id,)), (obj.x_m, obj.y_m),
                        plan_distance_m(clearance, obj.sigma_m))
            if target is None or math.dist(zone.centre, target) >= zone.radius_m:
                out.append(zone)
        return out

    def _around(self, zone: Zone, boat: XY, target: XY, world: WorldModel) -> Zone:
        """The zone a detour goes round: ``zone``, or its group's enclosing circle when a
        way round ``zone`` alone would run into a neighbour that leaves no passage (and
        the circle does not hold the goal or the boat)."""
        zones = self.zones(world, target)
        group = next((g for g in group_zones(zones) if zone in g), [zone])
        if len(group) == 1:
            return zone
        before, after = self._detour_points(boat, target, zone)
        legs = ((boat, before), (before, after), (after, target))
        blocked = any(_segment_distance(z.centre, a, b)[1] < z.radius_m
                      for z in group if z is not zone for a, b in legs)
        if not blocked:
            return zone
        merged = enclosing_zone(group)
        if math.dist(merged.centre, target) < merged.radius_m or (
            math.dist(merged.centre, boat) < merged.radius_m
        ):
            return zone
        return merged

    def _detour_points(self, boat: XY, target: XY, zone: Zone) -> tuple[XY, XY]:
        """Points abeam of the zone on the side the track passes, before and after it
        (the side it was gone round on before, for the same goal; see ``_sides``)."""
        centre, radius = zone.centre, zone.radius_m
        dx, dy = target[0] - boat[0], target[1] - boat[1]
        length = math.hypot(dx, dy) or 1.0
        tx, ty = dx / length, dy / length
        s, _ = _segment_distance(centre, boat, target)
        closest = (boat[0] + s * dx, boat[1] + s * dy)
        nx, ny = closest[0] - centre[0], closest[1] - centre[1]
        norm = math.hypot(nx, ny)
        hand = 1 if tx * ny - ty * nx > 0.0 else -1
        if norm < 1e-6:  # dead ahead: leave it to port (pass on its starboard side)
            hand = 1
        hand = self._sides.setdefault(zone.ids, hand)
        if norm < 1e-6 or (tx * ny - ty * nx > 0.0) != (hand > 0):
            nx, ny, norm = -ty * hand, tx * hand, 1.0
        k = (radius + self.margin_m) / norm
        side = (centre[0] + nx * k, centre[1] + ny * k)
        if s == 0.0:  # inside the zone: out to its edge first, square to the object
            return side, (side[0] + radius * tx, side[1] + radius * ty)
        return (
            (side[0] - radius * tx, side[1] - radius * ty),
            (side[0] + radius * tx, side[1] + radius * ty),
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


def _behind(point: XY, boat: XY, target: XY) -> bool:
    """``point`` lies behind the boat on its way to ``target``."""
    return (point[0] - boat[0]) * (target[0] - boat[0]) + (
        point[1] - boat[1]) * (target[1] - boat[1]) < 0.0


def _short_of(target: XY, boat: XY, after: XY) -> bool:
    """The target comes before ``after`` along the way from the boat."""
    dx, dy = target[0] - boat[0], target[1] - boat[1]
    return (after[0] - boat[0]) * dx + (after[1] - boat[1]) * dy > dx * dx + dy * dy


def _speed_of(request: GuidanceRequest) -> float:
    return float(getattr(request, "speed_mps", 1.0))


def _passed(boat: XY, det: _Detour, reached_m: float) -> bool:
    """The boat is beyond the detour point along the detour's last leg; when the point
    is the detour's own end (a goal beside the zone), within ``reached_m`` of it along
    the last leg, where guidance counts that leg done."""
    wps = det.request.waypoints
    (x0, y0), (x1, y1) = det.point, wps[-1]
    if math.dist(det.point, wps[-1]) < 1e-6:
        (xa, ya), (x1, y1) = wps[-2], wps[-1]
        dx, dy = x1 - xa, y1 - ya
        length = math.hypot(dx, dy) or 1.0
        return ((x1 - boat[0]) * dx + (y1 - boat[1]) * dy) / length < reached_m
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
