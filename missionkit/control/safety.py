"""The safety layer: what every request passes before guidance, and every command after it.

Whatever asks (the state's action, the operator's pause, a failsafe's hold or return
to launch), the request goes through the same two checks, in this order:

1. **Geofence.** A point to go to or hold (:class:`ApproachPoint`,
   :class:`HoldPosition`) outside the mission's geofence is moved to the nearest point
   ``fence_margin_m`` inside it: a return to a home outside the fence stops at its edge.
2. **Keep-clear.** :class:`~missionkit.engine.keepclear.KeepClear` bends the request
   around every object of a ``keep_clear`` colour the world model knows (tracked now
   or remembered where it was).

Then the autopilot's command goes through the **command guard**
(:mod:`missionkit.control.guard`): keep-clear as a hard limit on the thrusters, for when
plans, currents or a turning hull would carry the boat closer than the clearance.

The layer is rebuilt when the engine swaps its mission (new rules, new fence).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

from missionkit.engine.keepclear import KeepClear, KeepClearRule
from missionkit.engine.world import WorldModel
from missionkit.guidance.mixing import CtrlCommand, DiffCommand
from missionkit.guidance.requests import ApproachPoint, GuidanceRequest, HoldPosition
from missionkit.guidance.state import NavState
from missionkit.mission.geometry import point_in_polygon
from missionkit.mission.model import Mission

from .guard import CommandGuard, GuardLimits

__all__ = ["SafetyLayer", "nearest_inside"]

XY = tuple[float, float]


class SafetyLayer:
    """Geofence, then keep-clear, on every request (see the module docstring).

    Args:
        mission: The mission whose ``keep_clear`` rules and geofence apply.
        fence_margin_m: How far inside the fence a moved point goes.
        guard_limits: What the command guard assumes of the boat.
    """

    def __init__(self, mission: Mission, fence_margin_m: float = 3.0,
                 guard_limits: GuardLimits | None = None) -> None:
        self.mission = mission
        rules = [KeepClearRule(k.colour, float(k.clearance)) for k in mission.keep_clear]
        self.keep_clear = KeepClear(rules)
        self.guard = CommandGuard(rules, guard_limits)
        fence = mission.limits.geofence
        self.fence: tuple[XY, ...] | None = (
            tuple(p.as_tuple() for p in fence) if fence else None
        )
        self.fence_margin_m = fence_margin_m
        #: Requests whose point the fence moved, so far.
        self.fenced = 0

    def apply(self, request: GuidanceRequest, world: WorldModel) -> GuidanceRequest:
        """The request guidance gets this tick."""
        if self.fence is not None and isinstance(request, ApproachPoint | HoldPosition):
            point = (request.x_m, request.y_m)
            if not point_in_polygon(point, self.fence):
                x, y = nearest_inside(point, self.fence, self.fence_margin_m)
                request = dataclasses.replace(request, x_m=x, y_m=y)
                self.fenced += 1
        return self.keep_clear.apply(request, world)

    def filter_command(self, command: CtrlCommand | DiffCommand, nav: NavState,
                       world: WorldModel, t_s: float,
                       desired_rad: float | None = None) -> CtrlCommand | DiffCommand:
        """The command to send: the autopilot's, unless the guard must change it."""
        return self.guard.filter(command, nav, world, t_s, desired_rad)


def nearest_inside(point: XY, polygon: Sequence[XY], margin_m: float) -> XY:
    """The point of the polygon's edge nearest ``point``, moved ``margin_m`` inwards:
    square to that edge, or towards the centroid where that would not be inside (a
    corner)."""
    best: tuple[float, XY, XY, XY] | None = None
    n = len(polygon)
    for i in range(n):
        a, b = polygon[i], polygon[(i + 1) % n]
        dx, dy = b[0] - a[0], b[1] - a[1]
        length2 = dx * dx + dy * dy
        s = 0.0 if length2 == 0.0 else max(0.0, min(1.0, (
            (point[0] - a[0]) * dx + (point[1] - a[1]) * dy) / length2))
        q = (a[0] + s * dx, a[1] + s * dy)
        d = math.dist(point, q)
        if best is None or d < best[0]:
            best = (d, q, a, b)
    assert best is not None
    _, edge, a, b = best
    cx = sum(p[0] for p in polygon) / n
    cy = sum(p[1] for p in polygon) / n
    length = math.dist(a, b)
    if length > 0.0:
        nx, ny = -(b[1] - a[1]) / length, (b[0] - a[0]) / length
        if nx * (cx - edge[0]) + ny * (cy - edge[1]) < 0.0:
            nx, ny = -nx, -ny
        square = (edge[0] + margin_m * nx, edge[1] + margin_m * ny)
        if point_in_polygon(square, polygon):
            return square
    to_centre = math.dist(edge, (cx, cy))
    if to_centre < 1e-9:
        return edge
    k = min(margin_m, 0.5 * to_centre) / to_centre
    return (edge[0] + (cx - edge[0]) * k, edge[1] + (cy - edge[1]) * k)
