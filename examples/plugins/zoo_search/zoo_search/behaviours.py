"""py_trees behaviours of the two actions (imported only when a mission runs)."""

from __future__ import annotations

from py_trees.common import Status

from missionkit.engine.behaviour import ActionBehaviour
from missionkit.guidance.requests import FollowLegs
from zoo_search import expanding_square, zigzag


class _Legs(ActionBehaviour):
    """Follow a fixed list of turning points as one persisted plan."""

    key = "legs"

    def points(self) -> list[tuple[float, float]]:
        raise NotImplementedError

    def start(self) -> None:
        pts = tuple(self.points())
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

    def step(self) -> Status:
        self.world.active_plan = self.plan  # y_e, x_e, arrived(n), path_done read this plan
        if self.plan.done:
            return Status.SUCCESS
        self.request(self.req)
        self.feedback_message = f"leg {self.plan.leg_index + 1}"
        return Status.RUNNING

    def end(self, new_status: Status) -> None:
        pass


class ExpandingSquare(_Legs):
    key = "expanding_square"

    def points(self) -> list[tuple[float, float]]:
        return expanding_square.points(self.params)


class Zigzag(_Legs):
    key = "zigzag"

    def points(self) -> list[tuple[float, float]]:
        return zigzag.points(self.params)
