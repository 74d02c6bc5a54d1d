"""Waypoint planning for the built-in actions: pure geometry in the local frame (x north, y east).

Angles are clockwise from north; ``side`` conventions follow the boat's view
along its direction of travel (port = left, starboard = right).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

XY = tuple[float, float]


def unit(angle_rad: float) -> XY:
    """The unit vector of a direction clockwise from north."""
    return (math.cos(angle_rad), math.sin(angle_rad))


def lawnmower(
    area: Sequence[XY],
    spacing_m: float,
    direction_rad: float,
    start_corner: int = 0,
    margin_m: float = 0.0,
) -> list[XY]:
    """Boustrophedon lanes over a polygon, starting at the corner nearest ``start_corner``.

    Lanes run along ``direction_rad``, ``spacing_m`` apart, the first and last half
    a spacing inside the area (so a sensor footprint of ``spacing_m`` covers it),
    each clipped to the polygon and ``margin_m`` inside its edges. A polygon
    narrower than one spacing gets a single lane down its middle.

    Returns:
        Waypoints: both ends of every lane, lanes joined end to end.
    """
    ux, uy = unit(direction_rad)

    def along(p: XY) -> float:
        return p[0] * ux + p[1] * uy

    def across(p: XY) -> float:
        return -p[0] * uy + p[1] * ux

    cs = [across(p) for p in area]
    lo, hi = min(cs) + margin_m, max(cs) - margin_m
    width = hi - lo
    n = max(1, math.ceil(width / spacing_m - 1e-9))
    step = width / n
    offsets = [lo + step * (i + 0.5) for i in range(n)]
    corner = area[start_corner % len(area)]
    if abs(across(corner) - hi) < abs(across(corner) - lo):
        offsets.reverse()
    forward = abs(along(corner) - _span(area, offsets[0], ux, uy)[0]) <= abs(
        along(corner) - _span(area, offsets[0], ux, uy)[1]
    )
    points: list[XY] = []
    for c in offsets:
        a0, a1 = _span(area, c, ux, uy)
        a0, a1 = a0 + margin_m, a1 - margin_m
        if a1 <= a0:
            continue
        ends = (a0, a1) if forward else (a1, a0)
        for a in ends:
            points.append((a * ux - c * uy, a * uy + c * ux))
        forward = not forward
    return points


def _span(area: Sequence[XY], c: float, ux: float, uy: float) -> tuple[float, float]:
    """Along-lane extent of the polygon on the line `across == c`."""
    hits = []
    n = len(area)
    for i in range(n):
        p, q = area[i], area[(i + 1) % n]
        cp, cq = -p[0] * uy + p[1] * ux, -q[0] * uy + q[1] * ux
        if (cp - c) * (cq - c) <= 0 and cp != cq:
            s = (c - cp) / (cq - cp)
            x, y = p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])
            hits.append(x * ux + y * uy)
    if not hits:
        return (0.0, 0.0)
    return (min(hits), max(hits))


def side_of(point: XY, a: XY, b: XY) -> float:
    """Signed cross-track of ``point`` from the line a->b: > 0 to starboard, < 0 to port."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length = math.hypot(dx, dy) or 1.0
    return (-(point[0] - a[0]) * dy + (point[1] - a[1]) * dx) / length


def distance_to_segment(point: XY, a: XY, b: XY) -> float:
    """Distance from ``point`` to the segment a-b."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    f = 0.0 if length2 == 0.0 else min(1.0, max(0.0, (
        (point[0] - a[0]) * dx + (point[1] - a[1]) * dy) / length2))
    return math.hypot(point[0] - (a[0] + f * dx), point[1] - (a[1] + f * dy))


def orbit(
    centre: XY, radius_m: float, n: int, start_bearing_rad: float, clockwise: bool,
    overlap_rad: float = 0.0,
) -> list[XY]:
    """``n`` points on a circle, the last back at ``start_bearing_rad`` (one full turn)
    plus ``overlap_rad`` beyond it.

    Args:
        start_bearing_rad: Bearing from the centre of the point the circle starts
            (and ends) at, clockwise from north - usually the boat's bearing.
        clockwise: Direction around the centre as seen from above.
        overlap_rad: How far past the start the last point lies, so the track has
            wound a whole turn when the last point counts as reached (a victory
            radius short of it).
    """
    s = 1.0 if clockwise else -1.0
    sweep = 2 * math.pi + overlap_rad
    return [
        (
            centre[0] + radius_m * math.cos(start_bearing_rad + s * sweep * k / n),
            centre[1] + radius_m * math.sin(start_bearing_rad + s * sweep * k / n),
        )
        for k in range(1, n + 1)
    ]


def gate(
    ball_a: XY, ball_b: XY, boat: XY, approach_m: float, exit_m: float
) -> tuple[XY, XY, XY]:
    """Approach, centre and exit points that cross the gate a-b square to it, away from the boat."""
    mid = ((ball_a[0] + ball_b[0]) / 2, (ball_a[1] + ball_b[1]) / 2)
    dx, dy = ball_b[0] - ball_a[0], ball_b[1] - ball_a[1]
    length = math.hypot(dx, dy) or 1.0
    nx, ny = -dy / length, dx / length
    if (mid[0] - boat[0]) * nx + (mid[1] - boat[1]) * ny < 0:
        nx, ny = -nx, -ny
    return (
        (mid[0] - approach_m * nx, mid[1] - approach_m * ny),
        mid,
        (mid[0] + exit_m * nx, mid[1] + exit_m * ny),
    )


def pass_by(ball: XY, course_rad: float, side: str, clearance_m: float) -> list[XY]:
    """Detour points that leave ``ball`` on the given side of the boat's track.

    ``side`` is the side of the ball the boat passes on, as the rules say it:
    ``left`` - the boat goes by the ball's left (the ball stays to starboard);
    ``right`` - by its right (the ball to port); ``around`` - by its left, then one
    full clockwise circle with the ball to starboard, back to the point beside it, and
    on along the course (the exit never crosses the ball).
    """
    t = unit(course_rad)
    if side == "around":
        # Six points on a circle 1.5 x the clearance out: chords of 1.5 c (4.5 m for
        # 3 m), longer than a typical victory radius, so every point is flown rather
        # than counted reached from the one before; their midpoints keep 1.3 c.
        r = 1.5 * clearance_m
        beside_bearing = course_rad - math.pi / 2  # the ball's left, seen along the course
        beside = (ball[0] + r * math.cos(beside_bearing), ball[1] + r * math.sin(beside_bearing))
        approach = (beside[0] - 1.5 * r * t[0], beside[1] - 1.5 * r * t[1])
        exit_point = (beside[0] + 1.5 * r * t[0], beside[1] + 1.5 * r * t[1])
        circle = orbit(ball, r, 6, beside_bearing, clockwise=True)
        return [approach, beside, *circle, exit_point]
    n = unit(course_rad - math.pi / 2) if side == "left" else unit(course_rad + math.pi / 2)
    c = clearance_m
    return [
        (ball[0] - 1.5 * c * t[0] + c * n[0], ball[1] - 1.5 * c * t[1] + c * n[1]),
        (ball[0] + c * n[0], ball[1] + c * n[1]),
        (ball[0] + 1.5 * c * t[0] + c * n[0], ball[1] + 1.5 * c * t[1] + c * n[1]),
    ]


