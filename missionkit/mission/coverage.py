"""Polygons on a track: the share of a sweep's area the track covered, and geofence tests.

What a ``SweepsArea`` promises, measured once: the scorers judge the true track with
:func:`sweep_coverage`, the sweeps look for their own gaps on the navigated trail with
:func:`uncovered_cells`.

:func:`sweep_coverage` is a pure function of arrays (no run, no mission), so the
simulator's summary can call it as the scorers do. It rasterises the area: cells of
``cell_m`` whose centres lie inside the polygon (even-odd rule) are the area; a cell is
covered when its centre lies within ``footprint_m / 2`` of a point of the track. The
track is taken as a polyline: legs longer than half a cell are filled in, so a sparse
track covers what it passed between its points. The test is exact for the cell
centres (no rounding of the track to the grid): each track point covers, on every
grid row within reach, one interval of columns, and the intervals are summed as a
difference array. A 60 x 40 m area and a 20-minute track at 10 Hz take a few
milliseconds.

Coordinates are the local frame's (x north, y east, metres); nothing here depends on
which axis is which.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "CoverageGrid",
    "coverage_grid",
    "distance_to_boundary_m",
    "inside_polygon",
    "sweep_coverage",
    "uncovered_cells",
]

XY = tuple[float, float]


def _polygon(area: Sequence[XY] | np.ndarray) -> np.ndarray:
    poly = np.asarray(area, dtype=float)
    if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3:
        raise ValueError(f"a polygon needs at least 3 (x, y) corners, got shape {poly.shape}")
    if not np.all(np.isfinite(poly)):
        raise ValueError("a polygon's corners must be finite numbers")
    return poly


def inside_polygon(x_m: np.ndarray, y_m: np.ndarray, polygon: Sequence[XY] | np.ndarray
                   ) -> np.ndarray:
    """Which points lie inside a polygon (even-odd rule), vectorised over the points.

    Args:
        x_m: North positions (any shape).
        y_m: East positions (the same shape).
        polygon: Corners in order, ``(x, y)`` each.

    Returns:
        A boolean array of the points' shape. Points exactly on an edge may fall
        either side.
    """
    poly = _polygon(polygon)
    x = np.asarray(x_m, dtype=float)
    y = np.asarray(y_m, dtype=float)
    inside = np.zeros(np.broadcast(x, y).shape, dtype=bool)
    for (xi, yi), (xj, yj) in zip(poly, np.roll(poly, 1, axis=0), strict=True):
        if yi == yj:
            continue  # an edge along x never crosses a ray along x
        straddles = (yi > y) != (yj > y)
        crossing_x = (xj - xi) * (y - yi) / (yj - yi) + xi
        inside ^= straddles & (x < crossing_x)
    return inside


def distance_to_boundary_m(x_m: np.ndarray, y_m: np.ndarray,
                           polygon: Sequence[XY] | np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest edge of a polygon (inside or out)."""
    poly = _polygon(polygon)
    x = np.asarray(x_m, dtype=float)
    y = np.asarray(y_m, dtype=float)
    best = np.full(np.broadcast(x, y).shape, np.inf)
    for (ax, ay), (bx, by) in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        ux, uy = bx - ax, by - ay
        length2 = ux * ux + uy * uy
        if length2 == 0.0:
            f = np.zeros_like(best)
        else:
            f = np.clip(((x - ax) * ux + (y - ay) * uy) / length2, 0.0, 1.0)
        best = np.minimum(best, np.hypot(x - (ax + f * ux), y - (ay + f * uy)))
    return best


def _filled(track: np.ndarray, step_m: float) -> np.ndarray:
    """The track with points added along legs longer than ``step_m``."""
    if len(track) < 2:
        return track
    legs = np.diff(track, axis=0)
    pieces = np.maximum(1, np.ceil(np.hypot(legs[:, 0], legs[:, 1]) / step_m).astype(int))
    if int(pieces.max()) == 1:
        return track
    starts = np.repeat(track[:-1], pieces, axis=0)
    first = np.concatenate(([0], np.cumsum(pieces)[:-1]))
    frac = (np.arange(int(pieces.sum())) - np.repeat(first, pieces)) / np.repeat(pieces, pieces)
    return np.vstack((starts + np.repeat(legs, pieces, axis=0) * frac[:, None], track[-1:]))


def sweep_coverage(
    track_xy: np.ndarray,
    area: Sequence[XY] | np.ndarray,
    footprint_m: float,
    cell_m: float = 0.5,
) -> float:
    """The share of a sweep's area that came within ``footprint_m / 2`` of the track.

    Args:
        track_xy: The track, shape ``(n, 2)``: ``(x_m, y_m)`` per tick (the true
            position), in time order.
        area: The area's corners in order, ``(x, y)`` each (a ``SweepsArea``'s
            ``area`` as ``[(p.x, p.y) for p in sweep.area]``).
        footprint_m: Width of sea seen on one pass (the sweep's ``footprint_m``, else
            its lane spacing).
        cell_m: Raster cell size.

    Returns:
        The covered share of the area's cells, in [0, 1] (0 for an empty track).

    Raises:
        ValueError: A polygon of fewer than 3 corners, a footprint or cell size that
            is not a positive number, a track not of shape ``(n, 2)``, or an area
            smaller than one cell.
    """
    grid = coverage_grid(track_xy, area, footprint_m, cell_m)
    return float(np.count_nonzero(grid.covered & grid.inside)) / int(grid.inside.sum())


def uncovered_cells(
    track_xy: np.ndarray,
    area: Sequence[XY] | np.ndarray,
    footprint_m: float,
    cell_m: float = 1.0,
) -> np.ndarray:
    """Centres ``(x, y)`` of the area's cells not yet within ``footprint_m / 2`` of the
    track, shape ``(k, 2)``: where a sweep still has to go (:class:`~missionkit.engine.
    sweep.SweepRejoin`). Arguments and errors as :func:`sweep_coverage`."""
    grid = coverage_grid(track_xy, area, footprint_m, cell_m)
    rows, cols = np.nonzero(grid.inside & ~grid.covered)
    return np.column_stack((grid.cx[rows], grid.cy[cols]))


@dataclass(frozen=True, slots=True)
class CoverageGrid:
    """The raster of :func:`coverage_grid`: cell centres ``cx`` (rows, x) and ``cy``
    (columns, y), and per cell whether it lies inside the area and was covered."""

    cx: np.ndarray
    cy: np.ndarray
    inside: np.ndarray
    covered: np.ndarray


def coverage_grid(
    track_xy: np.ndarray,
    area: Sequence[XY] | np.ndarray,
    footprint_m: float,
    cell_m: float = 0.5,
) -> CoverageGrid:
    """The area's cells, and which of them came within ``footprint_m / 2`` of the
    track (arguments and errors as :func:`sweep_coverage`)."""
    if not (math.isfinite(footprint_m) and footprint_m > 0.0):
        raise ValueError(f"footprint_m must be a positive number, got {footprint_m!r}")
    if not (math.isfinite(cell_m) and cell_m > 0.0):
        raise ValueError(f"cell_m must be a positive number, got {cell_m!r}")
    poly = _polygon(area)
    track = np.asarray(track_xy, dtype=float)
    if track.size == 0:
        track = track.reshape(0, 2)
    if track.ndim != 2 or track.shape[1] != 2:
        raise ValueError(f"track_xy must have shape (n, 2), got {track.shape}")
    track = track[np.all(np.isfinite(track), axis=1)]
    reach = footprint_m / 2.0

    x0, y0 = poly.min(axis=0)
    x1, y1 = poly.max(axis=0)
    rows = max(1, math.ceil((x1 - x0) / cell_m))
    cols = max(1, math.ceil((y1 - y0) / cell_m))
    cx = x0 + (np.arange(rows) + 0.5) * cell_m
    cy = y0 + (np.arange(cols) + 0.5) * cell_m
    inside = inside_polygon(cx[:, None], cy[None, :], poly)
    if not inside.any():
        raise ValueError(f"the area is smaller than one {cell_m:g} m cell")
    nothing = CoverageGrid(cx, cy, inside, np.zeros_like(inside))

    points = _filled(track, cell_m / 2.0)
    near = ((points[:, 0] > x0 - reach) & (points[:, 0] < x1 + reach)
            & (points[:, 1] > y0 - reach) & (points[:, 1] < y1 + reach))
    points = points[near]
    if len(points) == 0:
        return nothing
    # One point per 1/4-cell square: a boat holding still adds nothing new.
    _, first = np.unique(np.floor(points / (cell_m / 4.0)).astype(np.int64), axis=0,
                         return_index=True)
    points = points[np.sort(first)]

    # Rows (x) each point reaches, then the interval of columns (y) it covers on each.
    lo = np.maximum(np.ceil((points[:, 0] - reach - x0) / cell_m - 0.5), 0).astype(np.int64)
    hi = np.minimum(np.floor((points[:, 0] + reach - x0) / cell_m - 0.5), rows - 1)
    count = np.maximum(hi.astype(np.int64) - lo + 1, 0)
    owner = np.repeat(np.arange(len(points)), count)
    offset = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    row = lo[owner] + offset
    dx = cx[row] - points[owner, 0]
    half = np.sqrt(np.maximum(reach * reach - dx * dx, 0.0))
    py = points[owner, 1]
    c0 = np.maximum(np.ceil((py - half - y0) / cell_m - 0.5), 0).astype(np.int64)
    c1 = np.minimum(np.floor((py + half - y0) / cell_m - 0.5), cols - 1).astype(np.int64)
    keep = c0 <= c1
    row, c0, c1 = row[keep], c0[keep], c1[keep]
    width = cols + 1
    diff = np.bincount(row * width + c0, minlength=rows * width) - np.bincount(
        row * width + c1 + 1, minlength=rows * width)
    covered = np.cumsum(diff.reshape(rows, width), axis=1)[:, :cols] > 0
    return CoverageGrid(cx, cy, inside, covered)
