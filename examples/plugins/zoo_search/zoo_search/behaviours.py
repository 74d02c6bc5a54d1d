"""py_trees behaviours of the two actions (imported only when a mission runs)."""

from __future__ import annotations

from types import ModuleType

from py_trees.common import Status

from missionkit.engine.behaviour import ActionBehaviour
from missionkit.engine.sweep import SweepRejoin
from missionkit.guidance.requests import FollowLegs
from zoo_search import expanding_square, zigzag


class _Legs(ActionBehaviour):
    """Follow the turning points of an action module (its ``points(params)``) as one
    persisted plan, resuming at the first stretch not yet swept (its
    ``swept_within(params)``)."""

    key = "legs"
    action: ModuleType

    def start(self) -> None:
        pts = tuple(self.action.points(self.params))
        # The same key and points give the same plan: re-entering the state (after an
        # orbit, say) goes on from the leg left.
        self.plan = self.world.plan((self.key, pts), pts)
        self.req = FollowLegs(
            self.plan.waypoints,
            start_leg=self.plan.leg_index,
            speed_mps=self.param_or_default("speed"),
            victory_radius_m=self.param_or_default("victory_radius"),
            corner=self.params.corners,
            turn_threshold_m=self.params.turn_threshold,
            heading_tolerance_rad=self.params.heading_tolerance,
        )
        # Back to the first stretch not yet swept (the boat left the legs for an orbit,
        # say), then on with the legs, then to whatever part of the declared area the
        # boat has not yet seen: the framework's sweep resume, as the lawnmower's.
        self.rejoin = SweepRejoin()
        self.rejoin.start(self.world, self.plan,
                          tolerance_m=self.action.swept_within(self.params),
                          speed_mps=self.req.speed_mps,
                          victory_radius_m=self.req.victory_radius_m,
                          sweep=self.action.declares(self.params)[0])

    def step(self) -> Status:
        self.world.active_plan = self.plan  # y_e, x_e, arrived(n), path_done read this plan
        rejoin = self.rejoin.request(self.world)
        if rejoin is not None:
            self.request(rejoin)
            self.feedback_message = ("to a part of the area not yet seen"
                                     if self.rejoin.finishing
                                     else "back to the first stretch not yet swept")
            return Status.RUNNING
        if self.plan.done:
            return Status.SUCCESS
        self.request(self.req)
        self.feedback_message = f"leg {self.plan.leg_index + 1}"
        return Status.RUNNING

    def end(self, new_status: Status) -> None:
        pass


class ExpandingSquare(_Legs):
    key = "expanding_square"
    action = expanding_square


class Zigzag(_Legs):
    key = "zigzag"
    action = zigzag
