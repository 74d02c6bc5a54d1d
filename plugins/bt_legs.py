"""Behaviours of the built-in actions that follow legs or hold the boat.

follow_path, follow_line and lawnmower share :class:`LegsBehaviour`: a plan kept
in the world under a key made of its points, so a plan left and re-entered
(Task 3's sweep after circling a ball) goes on from the leg it had reached: the
control step hands guidance the plan's progress with the plan's request.
"""

from __future__ import annotations

import dataclasses
import math

from py_trees.common import Status

from missionkit.engine.behaviour import ActionBehaviour
from missionkit.engine.world import Plan
from missionkit.guidance.requests import (
    ApproachPoint,
    FollowLegs,
    HoldPosition,
    Stop,
    TurnInPlace,
)

from . import planning

XY = tuple[float, float]
_STOP = Stop()


class LegsBehaviour(ActionBehaviour):
    """Follow a plan of legs; succeeds when its last waypoint is reached."""

    first_numbered = 0

    def points(self) -> list[XY]:
        """The plan's waypoints (subclasses)."""
        return []

    def plan_key(self, points: tuple[XY, ...]) -> object:
        return (self.plugin, points)

    def start(self) -> None:
        pts = tuple(self.points())
        plan = self.world.plan(self.plan_key(pts), pts, self.first_numbered)
        if not getattr(self.params, "resume", True):
            plan.restart()
        self.plan = plan
        self.world.active_plan = plan
        self.req = self._request(plan)
        self.feedback_message = f"{len(pts)} waypoints, leg {plan.leg_index + 1}"

    def _request(self, plan: Plan) -> FollowLegs:
        # No start_leg: guidance takes the plan up on the leg its progress stands at, and
        # the same params give an equal request (S1 and S2 of Task 3 hand the same one,
        # so guidance carries on without a restart).
        p = self.params
        corner = getattr(p, "corners", "none")
        return FollowLegs(
            waypoints=plan.waypoints,
            victory_radius_m=self.param_or_default("victory_radius"),
            speed_mps=self.param_or_default("speed"),
            corner=corner,
            turn_threshold_m=getattr(p, "turn_threshold", 3.0),
            heading_tolerance_rad=getattr(p, "heading_tolerance", math.radians(10.0)),
            slow_before_corners=getattr(p, "slow_down", False),
            lookahead_m=getattr(p, "lookahead", None),
        )

    def retuned(self) -> None:
        self.req = self._request(self.plan)  # the new cruise speed or victory radius

    def step(self) -> Status:
        self.world.active_plan = self.plan
        if self.plan.done:
            self.request(_STOP)
            self.feedback_message = "path done"
            return Status.SUCCESS
        self.request(self.req)
        self.feedback_message = f"leg {self.plan.leg_index + 1}/{len(self.plan.waypoints) - 1}"
        return Status.RUNNING


class FollowPath(LegsBehaviour):
    def points(self) -> list[XY]:
        return [w.as_tuple() for w in self.params.waypoints]


class FollowLine(LegsBehaviour):
    def points(self) -> list[XY]:
        return [self.params.start.as_tuple(), self.params.end.as_tuple()]


class Lawnmower(LegsBehaviour):
    """The sweep: on re-entry (after an approach and an orbit, say) it goes back to the
    first part of its lanes the boat has not yet been near, then on with the pattern,
    so an interruption never leaves a strip unswept."""

    #: A lane point counts as swept when the boat came this near it: at least this,
    #: or a third of the lane spacing.
    near_m = 3.0

    def start(self) -> None:
        super().start()
        self.rejoin: FollowLegs | None = None
        plan = self.plan
        if plan.done:
            return
        nav = self.world.nav
        if nav is None:
            return
        from .lawnmower import lane_spacing

        spacing = lane_spacing(self.params) or 10.0
        gap = planning.first_uncovered(plan.waypoints, self.world.trail,
                                       max(self.near_m, spacing / 3.0))
        if gap is None:
            return
        leg, along = gap
        here = _position_on(plan.waypoints, plan.leg_index, (nav.x_m, nav.y_m))
        if plan.progress.updates == 0:
            # A sweep not yet begun starts at its start (joining the first lane half-way
            # would leave its first stretch unswept), unless the boat is there already.
            if math.dist(plan.waypoints[0], (nav.x_m, nav.y_m)) < 2.0 * self.near_m:
                return
        elif (leg, along) >= (plan.leg_index, here - self.near_m):
            return  # the gap is ahead: the plan's own way gets there
        (x0, y0), (x1, y1) = plan.waypoints[leg], plan.waypoints[leg + 1]
        length = math.hypot(x1 - x0, y1 - y0)
        back = max(0.0, along - 3.0)  # join a little before the gap, on the lane
        join = (x0 + (x1 - x0) * back / length, y0 + (y1 - y0) * back / length)
        if math.dist(join, (nav.x_m, nav.y_m)) < 1.0 or math.dist(join, (x1, y1)) < 1.0:
            return
        plan.progress.resume_at(leg)
        self.rejoin = FollowLegs(
            waypoints=((nav.x_m, nav.y_m), join, (x1, y1)),
            victory_radius_m=self.param_or_default("victory_radius"),
            speed_mps=self.param_or_default("speed"),
            lookahead_m=getattr(self.params, "lookahead", None),
        )
        self._join = (join, (x1 - x0) / length, (y1 - y0) / length)
        self.feedback_message = f"back to the unswept part of lane leg {leg + 1}"

    def step(self) -> Status:
        if self.rejoin is not None:
            nav = self.world.nav
            join, ux, uy = self._join
            dx, dy = (nav.x_m - join[0], nav.y_m - join[1]) if nav is not None else (0.0, 0.0)
            along, across = dx * ux + dy * uy, abs(-dx * uy + dy * ux)
            if nav is not None and -self.near_m < along < 3.0 * self.near_m and (
                across < self.near_m
            ):
                self.rejoin = None  # on the lane at the gap: the plan's own legs again
            else:
                self.world.active_plan = self.plan
                self.request(self.rejoin)
                self.feedback_message = "going back to the first unswept part"
                return Status.RUNNING
        return super().step()

    def retuned(self) -> None:
        super().retuned()
        if self.rejoin is not None:
            self.rejoin = dataclasses.replace(
                self.rejoin, speed_mps=self.param_or_default("speed"),
                victory_radius_m=self.param_or_default("victory_radius"))

    def points(self) -> list[XY]:
        from .lawnmower import lane_direction, lane_spacing

        p = self.params
        spacing = lane_spacing(p)
        if spacing is None:  # the validator refuses such params; say so if it was bypassed
            raise ValueError("lawnmower needs `spacing` or `footprint`")
        return planning.lawnmower(
            [a.as_tuple() for a in p.area],
            spacing,
            lane_direction(p),
            p.start_corner - 1,
            p.margin,
        )


def _position_on(waypoints: tuple[XY, ...], leg: int, point: XY) -> float:
    """Metres along leg ``leg`` of the point's projection on it."""
    (x0, y0), (x1, y1) = waypoints[leg], waypoints[leg + 1]
    length = math.hypot(x1 - x0, y1 - y0) or 1.0
    return ((point[0] - x0) * (x1 - x0) + (point[1] - y0) * (y1 - y0)) / length


class Goto(ActionBehaviour):
    def start(self) -> None:
        t = self.params.target
        self.req = ApproachPoint(
            t.x, t.y, self.param_or_default("speed"), self.params.arrive_radius
        )

    def retuned(self) -> None:
        self.start()

    def step(self) -> Status:
        nav = self.world.nav
        self.request(self.req)
        if nav is None:
            self.feedback_message = "waiting for navigation"
            return Status.RUNNING
        d = math.hypot(self.req.x_m - nav.x_m, self.req.y_m - nav.y_m)
        self.feedback_message = f"{d:.1f} m to go"
        return Status.SUCCESS if d < self.req.arrive_radius_m else Status.RUNNING


class StopBehaviour(ActionBehaviour):
    def step(self) -> Status:
        self.request(_STOP)
        self.feedback_message = "thrusters at zero"
        return Status.RUNNING


class Hold(ActionBehaviour):
    def start(self) -> None:
        self.req: HoldPosition | None = None

    def step(self) -> Status:
        nav = self.world.nav
        if self.req is None:
            p = self.params
            if p.position is not None:
                x, y = p.position.x, p.position.y
            elif nav is not None:
                x, y = nav.x_m, nav.y_m
            else:
                self.request(_STOP)
                self.feedback_message = "waiting for navigation"
                return Status.RUNNING
            self.req = HoldPosition(x, y, p.radius, p.heading)
        self.request(self.req)
        self.feedback_message = f"holding within {self.req.radius_m:g} m"
        return Status.RUNNING


class TurnInPlaceBehaviour(ActionBehaviour):
    def start(self) -> None:
        self.t0 = self.world.t_s
        self.req: TurnInPlace | None = None

    def _target(self) -> float | None:
        if self.params.heading is not None:
            return float(self.params.heading)
        for plan in (self.world.active_plan, self.world.last_plan):
            if plan is not None and (h := plan.next_leg_heading()) is not None:
                return h
        nav = self.world.nav
        return nav.heading_rad if nav is not None else None

    def step(self) -> Status:
        nav = self.world.nav
        if self.req is None:
            target = self._target()
            if target is None:
                self.request(_STOP)
                self.feedback_message = "waiting for navigation"
                return Status.RUNNING
            self.req = TurnInPlace(target, self.params.tolerance)
        self.request(self.req)
        if nav is None:
            return Status.RUNNING
        err = abs(math.remainder(self.req.heading_rad - nav.heading_rad, 2 * math.pi))
        self.feedback_message = f"{math.degrees(err):.0f} deg to turn"
        if err < self.req.tolerance_rad:
            return Status.SUCCESS
        if self.world.t_s - self.t0 > self.params.timeout:
            self.feedback_message = f"gave up after {self.params.timeout:g} s"
            return Status.FAILURE
        return Status.RUNNING

