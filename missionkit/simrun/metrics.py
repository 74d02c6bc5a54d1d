"""Path-following scores of a run, on the true position (paper section 4.1).

- ``mean_cross_track_m``: the paper's metric, the mean distance to the active leg's
  line, samples within ``exclude_radius_m`` (5 m) of any waypoint of the path left out.
- ``straight_p95_m``: 95th percentile of the same distance on straight-leg samples,
  those farther than ``straight_margin_m`` (10 m) from every waypoint.
- ``corner_overshoot_m``: at each interior waypoint, the largest distance of the boat
  outside the corner (beyond the end of the incoming leg or on the outer side of the
  legs), over samples within ``corner_window_m`` (10 m) of it on the two legs that
  meet there; the maximum over corners.

Samples count while guidance follows a path (``follow`` or ``corner_turn`` mode).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["TrackScores", "corner_overshoots", "score_track", "true_cross_track"]

Path2 = tuple[tuple[float, float], ...]


@dataclass(frozen=True, slots=True)
class TrackScores:
    """Scores of one run (NaN where no sample counted).

    Attributes:
        mean_cross_track_m: Paper's metric (see the module docstring).
        straight_p95_m: 95th percentile on straight-leg samples.
        max_cross_track_m: Largest distance among the scored samples.
        corner_overshoot_m: Largest overshoot over all corners.
        corner_overshoots_m: Overshoot per interior waypoint, in path order.
        samples: Number of scored samples.
    """

    mean_cross_track_m: float
    straight_p95_m: float
    max_cross_track_m: float
    corner_overshoot_m: float
    corner_overshoots_m: tuple[float, ...]
    samples: int


def _leg_frame(path: Path2, leg: np.ndarray) -> tuple[np.ndarray, ...]:
    pts = np.asarray(path, dtype=float)
    k = np.clip(leg, 0, len(pts) - 2).astype(int)
    a, b = pts[k], pts[k + 1]
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    return a, d[:, 0] / length, d[:, 1] / length, length


def true_cross_track(
    x_m: np.ndarray, y_m: np.ndarray, leg: np.ndarray, path_id: np.ndarray, paths: Sequence[Path2]
) -> np.ndarray:
    """Signed cross-track distance of each sample to its active leg (positive starboard).

    Samples without a path (``path_id < 0`` or NaN) get NaN.
    """
    out = np.full(len(x_m), math.nan)
    for p, path in enumerate(paths):
        sel = (path_id == p) & (leg >= 0)
        if not sel.any():
            continue
        a, cx, cy, _ = _leg_frame(path, leg[sel])
        out[sel] = -(x_m[sel] - a[:, 0]) * cy + (y_m[sel] - a[:, 1]) * cx
    return out


def _near_waypoint(x_m: np.ndarray, y_m: np.ndarray, path: Path2, radius_m: float) -> np.ndarray:
    near = np.zeros(len(x_m), dtype=bool)
    for wx, wy in path:
        near |= np.hypot(x_m - wx, y_m - wy) < radius_m
    return near


def _segment_distance(
    px: np.ndarray, py: np.ndarray, a: tuple[float, float], b: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Distance to segment a-b and the along-track fraction (unclipped)."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    s = ((px - a[0]) * dx + (py - a[1]) * dy) / length2
    sc = np.clip(s, 0.0, 1.0)
    return np.hypot(px - (a[0] + sc * dx), py - (a[1] + sc * dy)), s


def _side(
    px: np.ndarray, py: np.ndarray, p: tuple[float, float], q: tuple[float, float]
) -> np.ndarray:
    """Cross product sign: > 0 when the point is to starboard of the line p -> q."""
    ux, uy = q[0] - p[0], q[1] - p[1]
    return -(px - p[0]) * uy + (py - p[1]) * ux


def corner_overshoots(
    x_m: np.ndarray,
    y_m: np.ndarray,
    leg: np.ndarray,
    path: Path2,
    window_m: float = 10.0,
) -> tuple[float, ...]:
    """Overshoot outside each interior corner of ``path`` (0 where the boat stayed inside).

    Args:
        x_m: True north positions of the samples on this path.
        y_m: True east positions.
        leg: Active leg index of each sample.
        path: The path's waypoints.
        window_m: Only samples this close to the corner count.
    """
    out = []
    for k in range(1, len(path) - 1):
        a, c, b = path[k - 1], path[k], path[k + 1]
        sel = ((leg == k - 1) | (leg == k)) & (np.hypot(x_m - c[0], y_m - c[1]) < window_m)
        if not sel.any():
            out.append(math.nan)
            continue
        px, py = x_m[sel], y_m[sel]
        d_in, s_in = _segment_distance(px, py, a, c)
        d_out, s_out = _segment_distance(px, py, c, b)
        # Turn direction: +1 starboard (clockwise), -1 port.
        cross = (c[0] - a[0]) * (b[1] - c[1]) - (c[1] - a[1]) * (b[0] - c[0])
        turn = 1.0 if cross >= 0.0 else -1.0
        y_in, y_out = _side(px, py, a, c), _side(px, py, c, b)
        nearest_in = d_in <= d_out
        # Outside: nearest point is the corner itself (the outer wedge), or the nearest
        # leg has the boat on the side away from the turn.
        at_vertex = (s_in >= 1.0) & (s_out <= 0.0)
        outer = np.where(nearest_in, turn * y_in < 0.0, turn * y_out < 0.0) | at_vertex
        dist = np.minimum(d_in, d_out)
        out.append(float(np.max(np.where(outer, dist, 0.0))))
    return tuple(out)


def score_track(
    x_m: np.ndarray,
    y_m: np.ndarray,
    cross_m: np.ndarray,
    leg: np.ndarray,
    path_id: np.ndarray,
    scored: np.ndarray,
    paths: Sequence[Path2],
    exclude_radius_m: float = 5.0,
    straight_margin_m: float = 10.0,
    corner_window_m: float = 10.0,
) -> TrackScores:
    """Scores of a run from its logged columns (see the module docstring).

    Args:
        x_m: True north positions.
        y_m: True east positions.
        cross_m: True cross-track distances (:func:`true_cross_track`).
        leg: Active leg per sample.
        path_id: Index into ``paths`` per sample (-1: none).
        scored: Boolean mask of samples taken while following a path.
        paths: The planned paths.
        exclude_radius_m: The paper's exclusion radius around waypoints.
        straight_margin_m: Straight-leg samples are at least this far from waypoints.
        corner_window_m: Corner samples are within this of the corner.
    """
    keep = np.zeros(len(x_m), dtype=bool)
    straight = np.zeros(len(x_m), dtype=bool)
    overshoots: list[float] = []
    for p, path in enumerate(paths):
        on = scored & (path_id == p)
        if not on.any():
            continue
        keep |= on & ~_near_waypoint(x_m, y_m, path, exclude_radius_m)
        straight |= on & ~_near_waypoint(x_m, y_m, path, straight_margin_m)
        overshoots.extend(corner_overshoots(x_m[on], y_m[on], leg[on], path, corner_window_m))
    err = np.abs(cross_m[keep])
    err_straight = np.abs(cross_m[straight])
    valid = [o for o in overshoots if o == o]
    return TrackScores(
        mean_cross_track_m=float(err.mean()) if err.size else math.nan,
        straight_p95_m=float(np.percentile(err_straight, 95)) if err_straight.size else math.nan,
        max_cross_track_m=float(err.max()) if err.size else math.nan,
        corner_overshoot_m=max(valid) if valid else math.nan,
        corner_overshoots_m=tuple(overshoots),
        samples=int(keep.sum()),
    )
