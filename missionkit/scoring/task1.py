"""Task 1 scorer: path following (paper section 3.5.1, Fig. 17-18).

Figures: ``completed``; the paper's accuracy metric ``mean_tracking_error_m`` (the mean
distance to the active line, samples within 5 m of a waypoint left out: the summary's
mean cross-track), ``straight_p95_m``, ``corner_overshoot_m``, ``max_cross_track_m``;
``waypoints_reached`` of ``waypoints_total`` in order (each waypoint of the followed
path, in turn, came within its victory radius after the previous one did),
``worst_waypoint_distance_m`` (the largest, over the waypoints, of the closest
approach to each one, see :func:`waypoints_in_order`); ``time_s``.

Passes when the mission completed and every waypoint was reached in order.
"""

from __future__ import annotations

import math

import numpy as np

from missionkit.mission.model import Mission

from .common import Figure, TaskScore, completion_failures
from .mission_info import course_waypoints, time_limit_s
from .record import RunRecord, ScoringError

__all__ = ["score_task1", "waypoints_in_order"]


def waypoints_in_order(
    record: RunRecord, waypoints: tuple[tuple[float, float], ...], radius_m: float
) -> list[tuple[float, float]]:
    """For each waypoint: (time reached in order, closest approach to it).

    A waypoint is reached at the first tick, at or after the tick the previous waypoint
    was reached, within ``radius_m`` of it; one never reached gets time NaN and the
    search for the next goes on from the last one reached. The closest approach is the
    smallest distance from the tick its search started to the tick the next waypoint
    was reached (or the end of the run).
    """
    n = len(record.t_s)
    starts: list[int] = []
    reached: list[int | None] = []
    start = 0
    for wx, wy in waypoints:
        starts.append(start)
        d = np.hypot(record.x_m[start:] - wx, record.y_m[start:] - wy)
        hits = np.flatnonzero(d <= radius_m)
        if hits.size:
            start += int(hits[0])
            reached.append(start)
        else:
            reached.append(None)
    out = []
    for i, (wx, wy) in enumerate(waypoints):
        later = [k for k in reached[i + 1 :] if k is not None]
        end = max(later[0], starts[i]) + 1 if later else n
        d = np.hypot(record.x_m[starts[i] : end] - wx, record.y_m[starts[i] : end] - wy)
        k = reached[i]
        out.append((float(record.t_s[k]) if k is not None else math.nan, float(d.min())))
    return out


def score_task1(record: RunRecord, mission: Mission | None = None) -> TaskScore:
    """Score a Task 1 run (see the module docstring).

    Args:
        record: The run.
        mission: The mission (the waypoints of its first declared course,
            ``FollowsCourse``); without one the run's first planned path is used.

    Raises:
        ScoringError: Neither the mission nor the run has a path.
    """
    found = course_waypoints(mission)
    if found is None:
        if not record.paths:
            raise ScoringError(f"{record.source}: task 1: no path in the mission or the run")
        path = record.paths[0]
        radius = path.victory_radius_m
        if not math.isfinite(radius):
            radius = mission.guidance.victory_radius if mission is not None else 5.0
        found = (path.waypoints_m, radius)
    waypoints, radius = found
    reached = waypoints_in_order(record, waypoints, radius)
    failures = completion_failures(record, time_limit_s(mission))
    for i, (t, d) in enumerate(reached):
        if t != t:
            failures.append(f"waypoint {i} ({waypoints[i][0]:.1f}, {waypoints[i][1]:.1f}): not "
                            f"reached in order (closest {d:.2f} m, radius {radius:.1f} m)")
    n_reached = sum(t == t for t, _ in reached)
    closest = [d for _, d in reached]
    figures: dict[str, Figure] = {
        "completed": record.completed,
        "mean_tracking_error_m": record.mean_cross_track_m,
        "straight_p95_m": record.straight_p95_m,
        "corner_overshoot_m": record.corner_overshoot_m,
        "max_cross_track_m": record.max_cross_track_m,
        "waypoints_reached": n_reached,
        "waypoints_total": len(waypoints),
        "worst_waypoint_distance_m": max(closest) if closest else math.nan,
        "time_s": record.duration_s,
    }
    passed = not failures
    return TaskScore("task1", passed, figures, tuple(failures))
