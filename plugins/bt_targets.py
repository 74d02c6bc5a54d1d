"""Behaviours of the built-in actions that work on tracked balls: approach, orbit, gate, avoid.

Each picks its target through the world (the locked target of the state before,
else the nearest open track of its colour), and marks it (rescued, passed) when
it has done its job, so a ball circled once is never chased again.
"""

from __future__ import annotations

import itertools
import math

from py_trees.common import Status

from missionkit.engine.behaviour import ActionBehaviour
from missionkit.engine.clearance import Zone, enclosing_zone, group_zones, plan_distance_m
from missionkit.engine.world import Plan, TrackedObject
from missionkit.guidance.requests import ApproachPoint, FollowLegs, HoldHeading, Stop

from . import planning

XY = tuple[float, float]
_STOP = Stop()
_entries = itertools.count(1)


class _TargetLegs(ActionBehaviour):
    """Plans legs around a target when the action starts; marks it when they are done."""

    mark_as = "passed"

    def start(self) -> None:
        self.plan: Plan | None = None
        self.target: TrackedObject | None = None
        self.marked = False

    def _begin(self, target: TrackedObject, points: list[XY], first_numbered: int,
               numbered: tuple[int, ...] | None = None) -> None:
        key = (self.plugin, target.id, next(_entries))
        # No point of the plan in another ball's keep-clear zone.
        points = [self.world.outside_zones(p, ignore=target.id) for p in points]
        self.plan = self.world.plan(key, tuple(points), first_numbered, numbered)
        self.target = target
        self.world.lock(target)
        # Switch legs early by at most half the shortest leg, so a small circle is
        # not cut across its chords.
        self.req = self._request(self.plan)

    def _request(self, plan: Plan) -> FollowLegs:
        shortest = min(math.dist(a, b) for a, b in itertools.pairwise(plan.waypoints[1:]))
        return FollowLegs(
            waypoints=plan.waypoints,
            victory_radius_m=min(self.param_or_default("victory_radius"), 0.5 * shortest),
            speed_mps=self.param_or_default("speed"),
            lookahead_m=self.lookahead(),
        )

    def lookahead(self) -> float | None:
        """The LOS lookahead of the plan's legs: the params', else the mission's."""
        value = getattr(self.params, "lookahead", None)
        return float(value) if value is not None else None

    def retuned(self) -> None:
        if self.plan is not None:
            self.req = self._request(self.plan)

    def course(self) -> float:
        """The direction of the interrupted plan's leg, else the boat's heading."""
        plan = self.world.last_plan
        if plan is not None:
            (x0, y0), (x1, y1) = plan.leg()
            return math.atan2(y1 - y0, x1 - x0)
        nav = self.world.nav
        return nav.heading_rad if nav is not None else 0.0

    def step(self) -> Status:
        if self.plan is None and not self.plan_now():
            return Status.FAILURE if self.world.nav is not None else Status.RUNNING
        assert self.plan is not None
        self.world.active_plan = self.plan
        if self.plan.done:
            self._mark()
            self.request(_STOP)
            self.feedback_message = "done"
            return Status.SUCCESS
        self.request(self.req)
        self.feedback_message = f"point {self.plan.leg_index + 1}/{len(self.plan.waypoints) - 1}"
        return Status.RUNNING

    def plan_now(self) -> bool:
        """Pick the target and plan; False (with a feedback message) when impossible."""
        return False

    def end(self, new_status: Status) -> None:
        # The last waypoint's transition may leave the state before this behaviour
        # ticks again: mark the target as soon as the plan is done, whatever ends it.
        if self.plan is not None and self.plan.done:
            self._mark()

    def _mark(self) -> None:
        if not self.marked and self.target is not None:
            self.world.mark(self.target.id, getattr(self.params, "mark", self.mark_as),
                            at=self.target)
            self.marked = True


class Orbit(_TargetLegs):
    def plan_now(self) -> bool:
        p, nav = self.params, self.world.nav
        target = self.world.target(p.colour)
        if nav is None or target is None:
            self.feedback_message = f"no {p.colour} ball to circle"
            return False
        centre = (target.x_m, target.y_m)
        if p.direction == "auto":
            plan = self.world.last_plan
            boat = (nav.x_m, nav.y_m)
            if plan is not None and planning.distance_to_segment(boat, *plan.leg()) < 10.0:
                a, b = plan.leg()
                clockwise = planning.side_of(centre, a, b) > 0  # ball right of the path
            else:
                # Off the interrupted path (it went back to a leg behind, or there is
                # none): the way round the boat turns least for, from its heading.
                clockwise = planning.side_of(centre, boat, (
                    nav.x_m + math.cos(nav.heading_rad), nav.y_m + math.sin(nav.heading_rad)
                )) > 0
        else:
            clockwise = p.direction == "clockwise"
        centre, radius, between = self._circle(target)
        self._radius_m = radius
        bearing = math.atan2(nav.y_m - centre[1], nav.x_m - centre[0])
        distance = math.hypot(nav.x_m - centre[0], nav.y_m - centre[1])
        entry: list[XY] = []
        if distance > radius + 0.5:
            # Join the circle where the way from the boat touches it, not straight in
            # (a right-angle turn onto a small circle swings the boat in toward the ball).
            bearing += (1.0 if clockwise else -1.0) * math.acos(radius / distance)
            entry = [(centre[0] + radius * math.cos(bearing),
                      centre[1] + radius * math.sin(bearing))]
        points = planning.orbit(centre, radius, p.points * between, bearing, clockwise,
                                p.overlap)
        # The points counted (`arrived(n)`) are the params' N; those between them keep
        # the legs outside the target's own keep-clear zone.
        first = 1 + len(entry)
        numbered = tuple(first - 1 + between * (k + 1) for k in range(p.points))
        self._begin(target, [(nav.x_m, nav.y_m), *entry, *points], first_numbered=first,
                    numbered=numbered)
        self.feedback_message = (
            f"circling ball {target.id} {'clockwise' if clockwise else 'anticlockwise'}"
        )
        return True


    def _circle(self, target: TrackedObject) -> tuple[XY, float, int]:
        """Centre and radius of the circle to fly, and the legs per counted point.

        The params' radius round the target; the orbit aims outside the target's own
        clearance: at least the planner's zone of a kept-clear target plus 0.3 m, and
        enough points between the counted ones that even the legs (chords) stay outside
        it. When other kept-clear objects lie so close that no such circle passes
        between them and the target, the circle goes round the whole group (its
        enclosing circle), which still winds round the target.
        """
        p = self.params
        radius = float(p.radius)
        inner = 0.0  # nearest the legs may come to the circle's centre
        clearance = self.world.clearance_of(target.colour)
        if clearance is not None:
            inner = plan_distance_m(clearance, target.sigma_m) + 0.1
            radius = max(radius, inner + 0.3)
        centre = (target.x_m, target.y_m)
        # Zones the circle would cut or pass within a metre of (a boat in wind tracks a
        # small circle a metre or two wide), with their groups: fly round them too.
        zones = self.world.keep_clear_zones(target.id)
        cut = [g for g in group_zones(zones) if any(
            math.dist(z.centre, centre) < radius + z.radius_m + 1.0 for z in g)]
        if cut:
            own = Zone(frozenset((target.id,)), centre, radius)
            around = enclosing_zone([own, *(z for g in cut for z in g)])
            centre, inner = around.centre, around.radius_m
            radius = inner + 0.5
        step = (2.0 * math.pi + p.overlap) / p.points
        between = 1
        while radius * math.cos(0.5 * step / between) < inner and between < 12:
            between += 1
        return centre, radius, between


    def lookahead(self) -> float | None:
        # A lookahead longer than the circle is small (the mission's 3.8 m round a 4 m
        # orbit) cuts inside and drifts out on the chords: at most half the radius.
        own = super().lookahead()
        if own is not None:
            return own
        return min(float(self.ctx.guidance.lookahead), 0.5 * self._radius_m)


class Avoid(_TargetLegs):
    def plan_now(self) -> bool:
        p, nav = self.params, self.world.nav
        target = self.world.target(p.colour)
        if nav is None or target is None:
            self.feedback_message = f"no {p.colour} ball to pass"
            return False
        points = planning.pass_by((target.x_m, target.y_m), self.course(), p.side, p.clearance)
        self._begin(target, [(nav.x_m, nav.y_m), *points], first_numbered=1)
        self.feedback_message = f"passing ball {target.id} ({p.side})"
        return True


class GateCenter(_TargetLegs):
    def plan_now(self) -> bool:
        p, nav = self.params, self.world.nav
        if nav is None:
            return False
        balls = sorted(
            self.world.open_tracks(p.colour),
            key=lambda t: math.hypot(t.x_m - nav.x_m, t.y_m - nav.y_m),
        )
        pair = next(
            (
                (a, b)
                for a, b in itertools.combinations(balls[:4], 2)
                if p.min_width <= math.hypot(a.x_m - b.x_m, a.y_m - b.y_m) <= p.max_width
            ),
            None,
        )
        if pair is None:
            self.feedback_message = f"no pair of {p.colour} balls makes a gate"
            return False
        a, b = pair
        approach, mid, exit_point = planning.gate(
            (a.x_m, a.y_m), (b.x_m, b.y_m), (nav.x_m, nav.y_m), p.approach, p.exit
        )
        self._begin(a, [(nav.x_m, nav.y_m), approach, mid, exit_point], first_numbered=1)
        self.other = b
        self.feedback_message = f"crossing the gate of balls {a.id} and {b.id}"
        return True

    def _mark(self) -> None:
        if not self.marked:
            super()._mark()
            self.world.mark(self.other.id, self.mark_as, at=self.other)

    def step(self) -> Status:
        status = super().step()
        if status == Status.FAILURE:
            nav = self.world.nav
            if nav is not None:  # keep the course until a gate shows up
                self.request(HoldHeading(nav.heading_rad, self.param_or_default("speed")))
            return Status.RUNNING
        return status


class Approach(ActionBehaviour):
    """Head for the target ball, re-aiming when its estimate moves by more than 0.5 m."""

    def start(self) -> None:
        self.req: ApproachPoint | None = None

    def retuned(self) -> None:
        self.req = None  # re-aim at the new cruise speed

    def step(self) -> Status:
        p, nav = self.params, self.world.nav
        target = self.world.target(p.colour)
        if target is not None:
            self.world.lock(target)
            aim = (target.x_m, target.y_m)
            if self.req is None or math.hypot(aim[0] - self.req.x_m, aim[1] - self.req.y_m) > 0.5:
                # A target kept clear of is approached to its zone's edge, no nearer.
                clearance = self.world.clearance_of(target.colour)
                arrive = max(p.stop_distance, 0.5)
                if clearance is not None:
                    arrive = max(arrive, plan_distance_m(clearance, target.sigma_m))
                self.req = ApproachPoint(aim[0], aim[1], self.param_or_default("speed"), arrive)
        if self.req is None:
            self.request(_STOP)
            self.feedback_message = f"no {p.colour} ball in sight"
            return Status.RUNNING
        self.request(self.req)
        if nav is None:
            return Status.RUNNING
        d = math.hypot(self.req.x_m - nav.x_m, self.req.y_m - nav.y_m)
        self.feedback_message = f"{d:.1f} m to the {p.colour} ball"
        if p.stop_distance > 0 and d < p.stop_distance:
            return Status.SUCCESS
        return Status.RUNNING
