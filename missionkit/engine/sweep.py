"""Sweeps that finish their area: back to the first stretch not yet swept, for any sweep.

A sweep (the built-in ``lawnmower``, a plugin's expanding square or zigzag) follows one
persisted plan (:meth:`~missionkit.engine.world.WorldModel.plan`), so re-entering its
state after an interruption (an approach and an orbit, an operator's pause) goes on
from the leg the plan had reached. That is not enough for coverage: the boat left the
lane somewhere along that leg, and the orbit may have carried it past the stretch it
had not driven yet. :class:`SweepRejoin` finds the first stretch of the plan the boat's
trail (:attr:`WorldModel.trail <missionkit.engine.world.WorldModel.trail>`, wherever the
boat went, in any state) has not come within ``tolerance_m`` of, and takes the boat
there, a little before it, on the lane, before the plan's own legs go on.

A plugin's behaviour uses it in three lines (docs/plugins.md, "Sweeps that resume")::

    def start(self):
        ...                                   # self.plan = self.world.plan(key, points)
        self.rejoin = SweepRejoin()
        self.rejoin.start(self.world, self.plan, tolerance_m=..., speed_mps=...,
                          victory_radius_m=...)

    def step(self):
        self.world.active_plan = self.plan
        if (req := self.rejoin.request(self.world)) is not None:
            self.request(req)                 # still on the way back to the gap
            return Status.RUNNING
        ...                                   # the plan's own request
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

from missionkit.guidance.requests import FollowLegs

from .world import Plan, WorldModel

__all__ = ["SweepRejoin", "first_uncovered", "position_on"]

XY = tuple[float, float]


def first_uncovered(
    waypoints: Sequence[XY], trail: Sequence[XY], tolerance_m: float, step_m: float = 1.0
) -> tuple[int, float] | None:
    """Where along a path the boat has not yet been: ``(leg, metres along it)`` of the
    first point, walking the legs in order every ``step_m``, farther than
    ``tolerance_m`` from every point of ``trail``; None when it has been everywhere."""
    import numpy as np

    if not trail:
        return (0, 0.0)
    track = np.asarray(trail, dtype=float)
    for k in range(len(waypoints) - 1):
        (x0, y0), (x1, y1) = waypoints[k], waypoints[k + 1]
        length = math.hypot(x1 - x0, y1 - y0)
        if length == 0.0:
            continue
        n = max(1, math.ceil(length / step_m))
        s = np.linspace(0.0, length, n + 1)
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        pts = np.stack([x0 + s * ux, y0 + s * uy], axis=1)
        near = np.zeros(len(pts), dtype=bool)
        for chunk in range(0, len(track), 2048):  # bounded memory on long runs
            part = track[chunk:chunk + 2048]
            d2 = ((pts[:, None, :] - part[None, :, :]) ** 2).sum(axis=2)
            near |= (d2 <= tolerance_m * tolerance_m).any(axis=1)
        missing = np.flatnonzero(~near)
        if missing.size:
            return (k, float(s[missing[0]]))
    return None


def position_on(waypoints: Sequence[XY], leg: int, point: XY) -> float:
    """Metres along leg ``leg`` of the point's projection on it."""
    (x0, y0), (x1, y1) = waypoints[leg], waypoints[leg + 1]
    length = math.hypot(x1 - x0, y1 - y0) or 1.0
    return ((point[0] - x0) * (x1 - x0) + (point[1] - y0) * (y1 - y0)) / length


class SweepRejoin:
    """The way back to a sweep's first stretch not yet swept (see the module docstring).

    Args:
        near_m: On the lane at the gap: within this of the lane, from this before the
            join point to three times this after it; the plan's own legs take over.
        back_m: The boat joins the lane this far before the gap.
    """

    def __init__(self, near_m: float = 3.0, back_m: float = 3.0) -> None:
        self.near_m = near_m
        self.back_m = back_m
        #: The way back (boat -> join point -> the leg's end), None when none is needed.
        self.rejoin: FollowLegs | None = None
        self._join: tuple[XY, float, float] = ((0.0, 0.0), 1.0, 0.0)

    def start(self, world: WorldModel, plan: Plan, *, tolerance_m: float, speed_mps: float,
              victory_radius_m: float, lookahead_m: float | None = None) -> str | None:
        """Plan the way back, if the plan has a stretch behind the boat not yet swept;
        the plan's progress is set to that stretch's leg. Returns a line for the
        behaviour's feedback when there is a way back, None otherwise."""
        self.rejoin = None
        nav = world.nav
        if plan.done or nav is None:
            return None
        gap = first_uncovered(plan.waypoints, world.trail, tolerance_m)
        if gap is None:
            return None
        leg, along = gap
        boat = (nav.x_m, nav.y_m)
        if plan.progress.updates == 0:
            # A sweep not yet begun starts at its start (joining the first lane half-way
            # would leave its first stretch unswept), unless the boat is there already.
            if math.dist(plan.waypoints[0], boat) < 2.0 * self.near_m:
                return None
        elif (leg, along) >= (plan.leg_index,
                              position_on(plan.waypoints, plan.leg_index, boat) - self.near_m):
            return None  # the gap is ahead: the plan's own way gets there
        (x0, y0), (x1, y1) = plan.waypoints[leg], plan.waypoints[leg + 1]
        length = math.hypot(x1 - x0, y1 - y0)
        back = max(0.0, along - self.back_m)  # join a little before the gap, on the lane
        join = (x0 + (x1 - x0) * back / length, y0 + (y1 - y0) * back / length)
        if math.dist(join, boat) < 1.0 or math.dist(join, (x1, y1)) < 1.0:
            return None
        plan.progress.resume_at(leg)
        self.rejoin = FollowLegs(waypoints=(boat, join, (x1, y1)),
                                 victory_radius_m=victory_radius_m, speed_mps=speed_mps,
                                 lookahead_m=lookahead_m)
        self._join = (join, (x1 - x0) / length, (y1 - y0) / length)
        return f"back to the unswept part of leg {leg + 1}"

    def request(self, world: WorldModel) -> FollowLegs | None:
        """The way back while the boat is not yet on the lane at the gap; None after
        (and for good: the plan's own legs go on from there)."""
        if self.rejoin is None:
            return None
        nav = world.nav
        if nav is not None:
            join, ux, uy = self._join
            dx, dy = nav.x_m - join[0], nav.y_m - join[1]
            along, across = dx * ux + dy * uy, abs(-dx * uy + dy * ux)
            if -self.near_m < along < 3.0 * self.near_m and across < self.near_m:
                self.rejoin = None
                return None
        return self.rejoin

    def retune(self, speed_mps: float, victory_radius_m: float) -> None:
        """The operator changed the cruise speed or victory radius."""
        if self.rejoin is not None:
            self.rejoin = dataclasses.replace(self.rejoin, speed_mps=speed_mps,
                                              victory_radius_m=victory_radius_m)
