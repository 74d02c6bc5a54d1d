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

Given the area the sweep declares (its ``SweepsArea``), it also finishes the area: a
detour round a keep-clear zone skips a stretch of lane within one visit of the state,
and a boat that cuts its corners leaves the pattern's outer corners unseen. Once the
plan's last leg is reached the plan stays :attr:`~missionkit.engine.world.Plan.
finishing` (not ``path_done``) while the trail leaves cells of the area farther than
footprint / 2 from it by more than :data:`GAP_DEPTH_M`
(:func:`~missionkit.mission.coverage.uncovered_cells`, the scorers' own measure, on the
navigated trail): the boat goes to where it sees the nearest such cell (the cell, or a
point footprint / 2 less a metre from it, inside the area and outside the keep-clear
zones, whichever is nearest), and on to the next, till none is left. A cell the boat
could not get to see within its time (twice the straight run at the sweep's speed,
plus :data:`GAP_SLACK_S`) is given up with every cell within footprint / 4 of it, so
the finish ends.

A plugin's behaviour uses it in three lines (docs/plugins.md, "Sweeps that resume")::

    def start(self):
        ...                                   # self.plan = self.world.plan(key, points)
        self.rejoin = SweepRejoin()
        self.rejoin.start(self.world, self.plan, tolerance_m=..., speed_mps=...,
                          victory_radius_m=..., sweep=declares(self.params)[0])

    def step(self):
        self.world.active_plan = self.plan
        if (req := self.rejoin.request(self.world)) is not None:
            self.request(req)                 # on the way back to a gap
            return Status.RUNNING             # (plan.done stays False till finished)
        ...                                   # the plan's own request
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

from missionkit.guidance.requests import FollowLegs
from missionkit.mission.coverage import inside_polygon, uncovered_cells
from missionkit.mission.declarations import SweepsArea

from .clearance import Zone
from .world import Plan, WorldModel

__all__ = [
    "GAP_CELL_M",
    "GAP_DEPTH_M",
    "GAP_SLACK_S",
    "SweepRejoin",
    "first_uncovered",
    "position_on",
]

XY = tuple[float, float]
#: Raster of the area a sweep finishes (the scorers use 0.5 m; 1 m is 4x cheaper).
GAP_CELL_M = 1.0
#: A gap is given up when not seen within twice its straight run plus this.
GAP_SLACK_S = 20.0
#: The sweep goes back only for cells this much farther than footprint / 2 from the
#: trail (the scorers count the slivers too, against a 97 % floor).
GAP_DEPTH_M = 1.0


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
        self._plan = Plan(key=None, waypoints=())
        self._speed: tuple[float, float, float | None] = (1.0, 2.0, None)
        self._gaps: _Gaps | None = None

    def start(self, world: WorldModel, plan: Plan, *, tolerance_m: float, speed_mps: float,
              victory_radius_m: float, lookahead_m: float | None = None,
              sweep: SweepsArea | None = None) -> str | None:
        """Plan the way back, if the plan has a stretch behind the boat not yet swept;
        the plan's progress is set to that stretch's leg. With ``sweep`` (the area the
        action declares), the plan is also held :attr:`~Plan.finishing` till every
        part of the area the boat can see has been seen (:meth:`request` takes it
        there). Returns a line for the behaviour's feedback when there is a way back,
        None otherwise."""
        self.rejoin = None
        self._plan = plan
        self._speed = (speed_mps, victory_radius_m, lookahead_m)
        self._gaps = None
        if sweep is not None and not plan.progress.done:
            plan.finishing = True  # till the area is seen (a plan done before stays done)
        seen = None if sweep is None else (sweep.footprint_m or sweep.lane_spacing_m)
        if plan.finishing and sweep is not None and seen is not None:
            self._gaps = _Gaps(tuple(p.as_tuple() for p in sweep.area), seen / 2.0)
        elif plan.finishing:
            plan.finishing = False  # nothing tells what the sweep sees: its legs are all
        nav = world.nav
        if plan.progress.done or nav is None:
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
        """The way back while the boat is not yet on the lane at the gap; after the
        plan's last leg, the way to the area's next cell not yet seen (with ``sweep``
        given to :meth:`start`); None otherwise: the plan's own legs go on, or the
        sweep is finished (the plan is then :attr:`~Plan.done`)."""
        if self._gaps is not None and self._plan.progress.done:
            speed, victory, lookahead = self._speed
            way = self._gaps.next_way(world, speed)
            if way is None:
                self._gaps = None
                self._plan.finishing = False
                return None
            return FollowLegs(waypoints=way, victory_radius_m=victory, speed_mps=speed,
                              lookahead_m=lookahead)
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

    @property
    def finishing(self) -> bool:
        """Going for the area's gaps after the plan's last leg."""
        return self._gaps is not None and self._plan.progress.done

    def retune(self, speed_mps: float, victory_radius_m: float) -> None:
        """The operator changed the cruise speed or victory radius."""
        self._speed = (speed_mps, victory_radius_m, self._speed[2])
        if self.rejoin is not None:
            self.rejoin = dataclasses.replace(self.rejoin, speed_mps=speed_mps,
                                              victory_radius_m=victory_radius_m)


class _Gaps:
    """The cells of an area not yet seen, and the way to the nearest (see the module)."""

    def __init__(self, area: tuple[XY, ...], reach_m: float) -> None:
        self.area = area
        self.reach_m = reach_m
        self.given_up: list[XY] = []
        #: Cells this near one given up are given up with it.
        self.give_up_within = 2.0
        #: (from, to, the cell it sees, the time it is given up at)
        self.way: tuple[XY, XY, XY, float] | None = None

    def next_way(self, world: WorldModel, speed_mps: float) -> tuple[XY, XY] | None:
        nav = world.nav
        if nav is None:
            return None if self.way is None else self.way[:2]
        boat = (nav.x_m, nav.y_m)
        if self.way is not None:
            start, goal, cell, deadline = self.way
            # The cell is seen (the boat is within reach of it, with a margin for the
            # trail's step), the goal reached, or time is up: on to the next.
            if (math.dist(boat, cell) > self.reach_m - 0.5 and math.dist(boat, goal) > 1.5
                    and world.t_s < deadline):
                return (start, goal)
            if world.t_s >= deadline:
                # No way there in its time (zones in the way, wind): nothing within
                # sight of it is tried again.
                self.given_up.append(cell)
                self.give_up_within = max(self.give_up_within, self.reach_m / 2.0)
            self.way = None
        import numpy as np

        # Cells deeper than GAP_DEPTH_M beyond what the boat has seen: a strip a detour
        # skipped, a corner cut; not the slivers at the footprint's edge, which
        # navigation error and rounded turns leave along any pattern.
        left = uncovered_cells(np.asarray([*world.trail, boat]), self.area,
                               2.0 * (self.reach_m + GAP_DEPTH_M), GAP_CELL_M)
        if len(left) and self.given_up:
            dropped = np.asarray(self.given_up)
            far = ((left[:, None, :] - dropped[None, :, :]) ** 2).sum(axis=2).min(axis=1)
            left = left[far > self.give_up_within ** 2]  # given up with a neighbour
        order = np.argsort(((left - np.asarray(boat)) ** 2).sum(axis=1))
        zones = world.keep_clear_zones()
        for i in order[:64]:  # the nearest that can be seen from outside every zone
            cell = (float(left[i, 0]), float(left[i, 1]))
            view = self._viewpoint(cell, boat, zones)
            if view is None:
                self.given_up.append(cell)  # no place outside the zones sees it
                continue
            run_s = math.dist(boat, view) / max(speed_mps, 0.3)
            self.way = (boat, view, cell, world.t_s + 2.0 * run_s + GAP_SLACK_S)
            return (boat, view)
        return None

    def _viewpoint(self, cell: XY, boat: XY, zones: list[Zone]) -> XY | None:
        """Where to see ``cell`` from: the cell itself or a point footprint / 2 less a
        metre from it, inside the area and outside every keep-clear zone, the nearest
        the boat; None when there is none (or the boat is there and still has not
        seen it: a raster edge)."""
        import numpy as np

        see_m = self.reach_m - 1.0
        angles = np.linspace(0.0, 2.0 * math.pi, 12, endpoint=False)
        xs = np.concatenate(([cell[0]], cell[0] + see_m * np.cos(angles)))
        ys = np.concatenate(([cell[1]], cell[1] + see_m * np.sin(angles)))
        ok = inside_polygon(xs, ys, self.area)
        ok[0] = True  # the cell is in the area
        for z in zones:
            ok &= np.hypot(xs - z.centre[0], ys - z.centre[1]) >= z.radius_m + 0.3
        if not ok.any():
            return None
        d = np.hypot(xs - boat[0], ys - boat[1])
        d[~ok] = np.inf
        k = int(np.argmin(d))
        if d[k] < 1.0:
            return None
        return (float(xs[k]), float(ys[k]))
