"""Plain geometry shared by the two actions and their checkers (no missionkit imports)."""

from __future__ import annotations

import math
from collections.abc import Sequence

XY = tuple[float, float]


def expanding_square_points(
    centre: XY, legs: int, spacing_m: float, first_course_rad: float
) -> list[XY]:
    """The datum, then `legs` legs of length s, s, 2s, 2s, 3s, ... turning 90 deg right."""
    x, y = centre
    points: list[XY] = [(x, y)]
    course = first_course_rad
    for k in range(legs):
        length = spacing_m * (k // 2 + 1)
        x += length * math.cos(course)
        y += length * math.sin(course)
        points.append((round(x, 6), round(y, 6)))
        course += math.pi / 2  # clockwise from north: a right turn
    return points


def zigzag_points(start: XY, end: XY, width_m: float, legs: int) -> list[XY]:
    """`legs` + 1 turning points alternating `width_m`/2 left and right of start-end."""
    dx, dy = end[0] - start[0], end[1] - start[1]
    length = math.hypot(dx, dy)
    ux, uy = dx / length, dy / length
    # right of the course in the north-east frame: rotate the unit vector +90 deg
    rx, ry = -uy, ux
    points: list[XY] = []
    for k in range(legs + 1):
        along = length * k / legs
        side = -1.0 if k % 2 == 0 else 1.0
        off = side * width_m / 2.0
        points.append(
            (round(start[0] + ux * along + rx * off, 6), round(start[1] + uy * along + ry * off, 6))
        )
    return points


def corridor(start: XY, end: XY, width_m: float) -> list[XY]:
    """The rectangle of half-width `width_m`/2 round the segment start-end, corners in order."""
    dx, dy = end[0] - start[0], end[1] - start[1]
    length = math.hypot(dx, dy)
    rx, ry = -dy / length * width_m / 2.0, dx / length * width_m / 2.0
    return [
        (start[0] - rx, start[1] - ry),
        (end[0] - rx, end[1] - ry),
        (end[0] + rx, end[1] + ry),
        (start[0] + rx, start[1] + ry),
    ]


def inside(point: XY, polygon: Sequence[XY]) -> bool:
    """Even-odd rule point-in-polygon."""
    x, y = point
    result = False
    n = len(polygon)
    for i in range(n):
        x1, y1 = polygon[i]
        x2, y2 = polygon[(i + 1) % n]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            result = not result
    return result
