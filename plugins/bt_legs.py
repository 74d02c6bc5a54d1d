"""Behaviours of the built-in actions that follow legs or hold the boat.

follow_path, follow_line and lawnmower share :class:`LegsBehaviour`: a plan kept
in the world under a key made of its points, so a plan left and re-entered
(Task 3's sweep after circling a ball) goes on from the leg it had reached: the
control step hands guidance the plan's progress with the plan's request.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from missionkit.engine.behaviour import ActionBehaviour
from missionkit.engine.sweep import SweepRejoin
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
        from ._common import laps

        return [w.as_tuple() for w in laps(self.params.waypoints, self.params.repeat)]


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
        from .lawnmower import _declares, lane_spacing

        spacing = lane_spacing(self.params) or 10.0
        self.rejoin = SweepRejoin(self.near_m)
        message = self.rejoin.start(
            self.world, self.plan, tolerance_m=max(self.near_m, spacing / 3.0),
            speed_mps=self.param_or_default("speed"),
            victory_radius_m=self.param_or_default("victory_radius"),
            lookahead_m=getattr(self.params, "lookahead", None),
            sweep=_declares(self.params)[0])
        if message:
            self.feedback_message = message

    def step(self) -> Status:
        rejoin = self.rejoin.request(self.world)
        if rejoin is not None:
            self.world.active_plan = self.plan
            self.request(rejoin)
            self.feedback_message = ("to a part of the area not yet seen"
                                     if self.rejoin.finishing
                                     else "going back to the first unswept part")
            return Status.RUNNING
        return super().step()

    def retuned(self) -> None:
        super().retuned()
        self.rejoin.retune(self.param_or_default("speed"),
                           self.param_or_default("victory_radius"))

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


class ReturnHome(ActionBehaviour):
    """Approach the world's home; within the arrive radius: success, then hold on it."""

    def step(self) -> Status:
        home, nav = self.world.home, self.world.nav
        if home is None or nav is None:
            self.request(_STOP)
            self.feedback_message = "waiting for navigation (no home yet)"
            return Status.RUNNING
        radius = self.params.arrive_radius
        d = math.hypot(home[0] - nav.x_m, home[1] - nav.y_m)
        if d < radius:
            self.request(HoldPosition(home[0], home[1], radius))
            self.feedback_message = "home: holding"
            return Status.SUCCESS
        self.request(ApproachPoint(home[0], home[1], self.param_or_default("speed"), radius))
        self.feedback_message = f"{d:.1f} m to home"
        return Status.RUNNING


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

