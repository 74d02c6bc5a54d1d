"""Track geometry for the scorers: hull clearance, circles round a ball, crossings, sides.

All functions take the logged track as arrays (``t_s``, ``x_m`` north, ``y_m`` east,
``heading_rad`` clockwise from north) and are vectorised over its ticks: a 20-minute run
has 12,000 of them.

- :func:`hull_clearance_m`: distance from a ball to the hull's rectangle (length x
  beam, centred on the position, along the heading), minus the ball's radius. Contact
  is a clearance <= 0.
- :func:`close_approaches`: the stretches of a clearance series below a threshold, each
  with its closest point (contacts and near misses).
- :func:`winding`: full circles round a ball, counted the way Virtual RobotX's wildlife
  task counts circling a marker with "virtual gates": the track is split into maximal
  stretches within :data:`CIRCLE_RADIUS_M` of the ball (or within a ring round it); in
  each, the bearing of the boat from the ball is unwrapped and accumulated; a circle
  counts each time one stretch's accumulated angle reaches a further multiple of 2*pi in
  magnitude. A straight pass, or a lawn-mower lane going by, turns less than pi and
  never counts.
- :func:`line_crossings` / :func:`segment_crossings`: where and when the track crossed a
  line (a gate between two balls).
- :func:`passes`: the side of a ball the boat was on when it crossed the line through
  the ball perpendicular to the course, relative to its own direction of travel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

__all__ = [
    "CIRCLE_RADIUS_M",
    "PASS_WINDOW_M",
    "Approach",
    "Circle",
    "Crossing",
    "Pass",
    "Winding",
    "close_approaches",
    "hull_clearance_m",
    "line_crossings",
    "passes",
    "segment_crossings",
    "stretches",
    "winding",
]

#: A stretch of track counts towards circling a ball while it is this close to it.
CIRCLE_RADIUS_M = 10.0
#: A crossing of a ball's perpendicular line farther than this from it is no pass of it.
PASS_WINDOW_M = 10.0

Direction = Literal["cw", "ccw"]
Side = Literal["left", "right"]


def hull_clearance_m(
    x_m: np.ndarray,
    y_m: np.ndarray,
    heading_rad: np.ndarray,
    ball_x_m: float,
    ball_y_m: float,
    ball_size_m: float,
    length_m: float,
    beam_m: float,
) -> np.ndarray:
    """Clearance between the hull's rectangle and a ball, per tick.

    Args:
        x_m: North position of the hull's centre.
        y_m: East position of the hull's centre.
        heading_rad: Heading (clockwise from north): the rectangle's long axis.
        ball_x_m: North position of the ball's centre.
        ball_y_m: East position of the ball's centre.
        ball_size_m: Ball diameter.
        length_m: Hull length (along the heading).
        beam_m: Hull beam (across it).

    Returns:
        Distance from the ball's centre to the rectangle, minus the ball's radius.
        Inside the rectangle the distance is negative (minus the depth to its nearest
        side), so a clearance <= 0 is a contact.
    """
    dx = ball_x_m - np.asarray(x_m, dtype=float)
    dy = ball_y_m - np.asarray(y_m, dtype=float)
    c, s = np.cos(heading_rad), np.sin(heading_rad)
    fwd = np.abs(dx * c + dy * s)  # body x: forward
    stbd = np.abs(-dx * s + dy * c)  # body y: starboard
    ex = fwd - length_m / 2.0
    ey = stbd - beam_m / 2.0
    outside = np.hypot(np.maximum(ex, 0.0), np.maximum(ey, 0.0))
    inside = np.minimum(np.maximum(ex, ey), 0.0)
    return outside + inside - ball_size_m / 2.0


@dataclass(frozen=True, slots=True)
class Approach:
    """A stretch of ticks with the clearance below a threshold.

    Attributes:
        start_s: First tick below the threshold.
        end_s: Last tick below it.
        t_min_s: Time of the smallest clearance.
        min_clearance_m: The smallest clearance.
    """

    start_s: float
    end_s: float
    t_min_s: float
    min_clearance_m: float

    @property
    def contact(self) -> bool:
        """The hull touched the ball (clearance <= 0) in this stretch."""
        return self.min_clearance_m <= 0.0


def stretches(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs of True in a boolean series, as (first, last) index pairs, inclusive."""
    if mask.size == 0:
        return []
    m = mask.astype(np.int8)
    edges = np.diff(np.concatenate(([0], m, [0])))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def close_approaches(
    t_s: np.ndarray, clearance_m: np.ndarray, threshold_m: float
) -> tuple[Approach, ...]:
    """The stretches where ``clearance_m < threshold_m`` (a contact is one with <= 0).

    Args:
        t_s: Time per tick.
        clearance_m: Clearance per tick (:func:`hull_clearance_m`).
        threshold_m: Stretches below this are returned; use a small positive value
            (e.g. 1e-9) to get contacts only.
    """
    out = []
    for i0, i1 in stretches(clearance_m < threshold_m):
        k = i0 + int(np.argmin(clearance_m[i0 : i1 + 1]))
        out.append(Approach(float(t_s[i0]), float(t_s[i1]), float(t_s[k]),
                            float(clearance_m[k])))
    return tuple(out)


@dataclass(frozen=True, slots=True)
class Circle:
    """One full circle round a ball.

    Attributes:
        t_s: Time the accumulated angle reached this circle's multiple of 2*pi.
        direction: ``cw`` (clockwise seen from above, north up) or ``ccw``.
        stretch_start_s: Start of the stretch (within the circle radius) it belongs to.
    """

    t_s: float
    direction: Direction
    stretch_start_s: float


@dataclass(frozen=True, slots=True)
class Winding:
    """How the track turned round one ball.

    Attributes:
        circles: Full circles, in time order (two loops in one stretch are two circles).
        max_turn_rad: Largest magnitude of accumulated angle over all stretches (a
            straight pass by gives less than pi; one circle 2*pi).
        stretches: Number of stretches the track spent within the radius.
    """

    circles: tuple[Circle, ...]
    max_turn_rad: float
    stretches: int

    @property
    def count(self) -> int:
        """Number of full circles."""
        return len(self.circles)

    @property
    def direction(self) -> Direction | None:
        """Direction of the first circle (None without one)."""
        return self.circles[0].direction if self.circles else None

    @property
    def first_s(self) -> float:
        """Time the first circle was completed (NaN without one)."""
        return self.circles[0].t_s if self.circles else math.nan


def winding(
    t_s: np.ndarray,
    x_m: np.ndarray,
    y_m: np.ndarray,
    ball_x_m: float,
    ball_y_m: float,
    radius_m: float = CIRCLE_RADIUS_M,
    inner_m: float = 0.0,
) -> Winding:
    """Count the full circles the track made round a ball (see the module docstring).

    The bearing of the boat from the ball, ``atan2(y, x)`` in the north-east frame,
    grows clockwise, so a positive accumulated angle is a clockwise circle. A stretch
    that winds one way and then back counts each new multiple of 2*pi it reaches on
    either side (a loop clockwise, then two anticlockwise past the start: one ``cw``
    and one ``ccw`` circle).

    Args:
        t_s: Time per tick.
        x_m: North position per tick.
        y_m: East position per tick.
        ball_x_m: North position of the ball.
        ball_y_m: East position of the ball.
        radius_m: Only stretches within this distance count.
        inner_m: ... and no closer than this (a ring ``inner_m <= d <= radius_m``; 0: a
            disc, as the tasks count).
    """
    dx = np.asarray(x_m, dtype=float) - ball_x_m
    dy = np.asarray(y_m, dtype=float) - ball_y_m
    distance = np.hypot(dx, dy)
    near = (distance <= radius_m) & (distance >= inner_m)
    spans = stretches(near)
    if not spans:
        return Winding((), 0.0, 0)
    bearing = np.arctan2(dy, dx)
    step = np.diff(bearing)
    step = (step + math.pi) % (2.0 * math.pi) - math.pi  # wrapped into [-pi, pi)
    circles: list[Circle] = []
    max_turn = 0.0
    tau = 2.0 * math.pi
    for i0, i1 in spans:
        if i1 == i0:
            continue
        cum = np.cumsum(step[i0:i1])  # cum[k]: angle turned at tick i0 + k + 1
        top, bottom = float(cum.max()), float(cum.min())
        max_turn = max(max_turn, top, -bottom)
        start = float(t_s[i0])
        for n in range(1, int(top // tau) + 1):
            k = int(np.argmax(cum >= n * tau))
            circles.append(Circle(float(t_s[i0 + k + 1]), "cw", start))
        for n in range(1, int(-bottom // tau) + 1):
            k = int(np.argmax(cum <= -n * tau))
            circles.append(Circle(float(t_s[i0 + k + 1]), "ccw", start))
    circles.sort(key=lambda c: c.t_s)
    return Winding(tuple(circles), max_turn, len(spans))


@dataclass(frozen=True, slots=True)
class Crossing:
    """The track crossing a line ``a -> b``.

    Attributes:
        t_s: Time of the crossing (interpolated between ticks).
        x_m: North position of the crossing point.
        y_m: East position.
        fraction: Position along ``a -> b`` (0 at a, 1 at b; outside [0, 1] beyond them).
        offset_m: Signed distance from a along ``a -> b`` (``fraction * |ab|``).
        course_rad: Direction of travel at the crossing (clockwise from north).
    """

    t_s: float
    x_m: float
    y_m: float
    fraction: float
    offset_m: float
    course_rad: float

    @property
    def between(self) -> bool:
        """The crossing point lies on the segment a-b."""
        return 0.0 <= self.fraction <= 1.0


def line_crossings(
    t_s: np.ndarray,
    x_m: np.ndarray,
    y_m: np.ndarray,
    a: tuple[float, float],
    b: tuple[float, float],
) -> tuple[Crossing, ...]:
    """Every crossing of the infinite line through ``a`` and ``b`` by the track.

    Raises:
        ValueError: ``a`` and ``b`` coincide.
    """
    ux, uy = b[0] - a[0], b[1] - a[1]
    length = math.hypot(ux, uy)
    if length == 0.0:
        raise ValueError(f"line_crossings: the two points coincide at {a}")
    px = np.asarray(x_m, dtype=float) - a[0]
    py = np.asarray(y_m, dtype=float) - a[1]
    side = ux * py - uy * px  # > 0: the point is to starboard of a -> b
    pos = side >= 0.0
    ks = np.flatnonzero(pos[:-1] != pos[1:])
    if ks.size == 0:
        return ()
    s0, s1 = side[ks], side[ks + 1]
    f = s0 / (s0 - s1)
    cx = px[ks] + f * (px[ks + 1] - px[ks])
    cy = py[ks] + f * (py[ks + 1] - py[ks])
    t = np.asarray(t_s, dtype=float)
    ct = t[ks] + f * (t[ks + 1] - t[ks])
    along = (cx * ux + cy * uy) / length
    course = np.arctan2(py[ks + 1] - py[ks], px[ks + 1] - px[ks])
    return tuple(
        Crossing(float(ct[i]), float(cx[i] + a[0]), float(cy[i] + a[1]),
                 float(along[i] / length), float(along[i]), float(course[i]))
        for i in range(ks.size)
    )


def segment_crossings(
    t_s: np.ndarray,
    x_m: np.ndarray,
    y_m: np.ndarray,
    a: tuple[float, float],
    b: tuple[float, float],
) -> tuple[Crossing, ...]:
    """The crossings of the segment a-b (a gate between two balls' centres)."""
    return tuple(c for c in line_crossings(t_s, x_m, y_m, a, b) if c.between)


@dataclass(frozen=True, slots=True)
class Pass:
    """The track going by a ball (crossing its perpendicular to the course).

    Attributes:
        t_s: Time of the crossing.
        side: The boat's side of the ball relative to its own direction of travel:
            ``left`` means the ball was to starboard, the boat on its left.
        distance_m: Distance from the ball's centre to the crossing point.
        forward: The boat was travelling along the course (not back against it).
    """

    t_s: float
    side: Side
    distance_m: float
    forward: bool


def passes(
    t_s: np.ndarray,
    x_m: np.ndarray,
    y_m: np.ndarray,
    ball_x_m: float,
    ball_y_m: float,
    course_rad: float,
    window_m: float = PASS_WINDOW_M,
) -> tuple[Pass, ...]:
    """The passes of a ball: crossings of the line through it perpendicular to the course.

    Args:
        t_s: Time per tick.
        x_m: North position per tick.
        y_m: East position per tick.
        ball_x_m: North position of the ball.
        ball_y_m: East position of the ball.
        course_rad: Course direction (clockwise from north), e.g. of line A -> B.
        window_m: Crossings farther than this from the ball are left out.
    """
    # The perpendicular through the ball, pointing to starboard of the course.
    nx, ny = -math.sin(course_rad), math.cos(course_rad)
    out = []
    for c in line_crossings(t_s, x_m, y_m, (ball_x_m, ball_y_m),
                            (ball_x_m + nx, ball_y_m + ny)):
        if abs(c.offset_m) > window_m:
            continue
        forward = math.cos(c.course_rad - course_rad) > 0.0
        starboard_of_course = c.offset_m > 0.0
        side: Side = "right" if starboard_of_course == forward else "left"
        out.append(Pass(c.t_s, side, abs(c.offset_m), forward))
    return tuple(out)
