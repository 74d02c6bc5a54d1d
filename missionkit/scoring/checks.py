"""The checks a mission's own declarations call for, whatever task it is.

Each check reads what the validated mission says (``keep_clear``, ``limits``, what its
actions declare, :mod:`missionkit.mission.declarations`) and judges the run's true
track against it; together they are the generic scorer, and :func:`~missionkit.
scoring.score_run` adds them to the Task 1-3 rules. Every check returns its figures
(stable names, the colour or state in the name) and its failures (one line each,
naming the ball or the state, the distance and the time).

- :func:`keep_clear_check`: per ``keep_clear`` colour, the nearest approach of the
  boat's reference point (its navigation position, the logged ``true_x_m, true_y_m``)
  to the centre of each ball of that colour, against the clearance. The engine keeps
  clear in the same terms.
- :func:`targets_check`: per colour an ``ApproachesTargets`` or ``CirclesTargets``
  targets, each ball of that colour (role ``target`` or none) circled at least once
  (:func:`~missionkit.scoring.geometry.winding`) within a ring round it: from the
  declared circle's radius less its victory radius out to that radius plus the victory
  radius or :data:`~missionkit.scoring.geometry.CIRCLE_RADIUS_M` (Task 3's 10 m),
  whichever is farther (:func:`~missionkit.scoring.mission_info.target_rules`); a
  colour only approached: within 10 m, as Task 3 counts.
- :func:`hold_check`: per state that holds station (``HoldsStation``), the farthest the
  boat got from the hold point once it was first inside the radius, in each visit of
  the state (the hold point is the declared one, else the true position at the tick
  the state was entered).
- :func:`coverage_check`: per sweep (``SweepsArea``), the share of its area that came
  within footprint / 2 of the true track (:func:`~missionkit.mission.coverage.
  sweep_coverage`); below :data:`MIN_COVERAGE` fails when the run completed.
- :func:`geofence_check`: every stretch of the true track outside the geofence.
- :func:`time_check`: completed, and within the time limit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from missionkit.mission.coverage import distance_to_boundary_m, inside_polygon, sweep_coverage
from missionkit.mission.model import Mission

from .common import Figure, completion_failures
from .geometry import CIRCLE_RADIUS_M, stretches, winding
from .mission_info import geofence, holds, keep_clear_rules, sweeps, target_rules, time_limit_s
from .record import RunRecord

__all__ = [
    "MAX_LINES",
    "MIN_COVERAGE",
    "MISSION_CHECKS",
    "CheckResult",
    "check_mission",
    "coverage_check",
    "geofence_check",
    "hold_check",
    "keep_clear_check",
    "targets_check",
    "time_check",
]

#: A sweep of a completed run covering less of its area than this fails.
MIN_COVERAGE = 0.97
#: At most this many failure lines per rule (the rest are counted in one more line).
MAX_LINES = 5


@dataclass(frozen=True, slots=True)
class CheckResult:
    """Figures and failures of one check (or of several, merged).

    Attributes:
        figures: Flat name -> value table, as :attr:`TaskScore.figures`.
        failures: One readable line per broken rule, with the time.
    """

    figures: dict[str, Figure]
    failures: tuple[str, ...] = ()


def _capped(lines: list[str], what: str) -> list[str]:
    if len(lines) <= MAX_LINES:
        return lines
    return [*lines[:MAX_LINES], f"{what}: and {len(lines) - MAX_LINES} more"]


def time_check(record: RunRecord, mission: Mission) -> CheckResult:
    """``completed``, ``time_s``, ``time_limit_s``; fails when not completed or over time."""
    limit = time_limit_s(mission)
    figures: dict[str, Figure] = {"completed": record.completed, "time_s": record.duration_s,
                                  "time_limit_s": limit}
    return CheckResult(figures, tuple(completion_failures(record, limit)))


def keep_clear_check(record: RunRecord, mission: Mission) -> CheckResult:
    """``clearance_<colour>_min_m`` / ``_required_m`` per ``keep_clear`` colour."""
    figures: dict[str, Figure] = {}
    failures: list[str] = []
    for colour, clearance in keep_clear_rules(mission):
        nearest = math.inf
        lines = []
        for ball in (b for b in record.objects if b.colour == colour):
            d = np.hypot(record.x_m - ball.x_m, record.y_m - ball.y_m)
            k = int(np.argmin(d))
            nearest = min(nearest, float(d[k]))
            if d[k] >= clearance:
                continue
            spans = stretches(d < clearance)
            first = f"t={record.t_s[spans[0][0]]:.1f} to {record.t_s[spans[0][1]]:.1f} s"
            when = (f"inside it from {first}" if len(spans) == 1
                    else f"inside it {len(spans)} times, first from {first}")
            lines.append(f"keep_clear {colour}: {colour} ball ({ball.label()}) at "
                         f"({ball.x_m:.1f}, {ball.y_m:.1f}): the boat came {d[k]:.2f} m from "
                         f"its centre at t={record.t_s[k]:.1f} s, closer than the "
                         f"{clearance:g} m clearance ({when})")
        failures += _capped(lines, f"keep_clear {colour}")
        figures[f"clearance_{colour}_min_m"] = nearest if math.isfinite(nearest) else math.nan
        figures[f"clearance_{colour}_required_m"] = clearance
    return CheckResult(figures, tuple(failures))


def targets_check(record: RunRecord, mission: Mission) -> CheckResult:
    """``targets_<colour>_total`` / ``_circled`` per colour the mission approaches or circles."""
    figures: dict[str, Figure] = {}
    failures: list[str] = []
    for rule in target_rules(mission, CIRCLE_RADIUS_M):
        balls = [b for b in record.objects
                 if b.colour == rule.colour and b.role in (None, "target")]
        if rule.orbit_radius_m is None:
            ring = f"within {rule.outer_m:g} m of its centre"
        else:
            ring = (f"{rule.inner_m:g}-{rule.outer_m:g} m from its centre (the "
                    f"{rule.orbit_radius_m:g} m orbit of {rule.states[-1]})")
        circled = 0
        lines = []
        for ball in balls:
            w = winding(record.t_s, record.x_m, record.y_m, ball.x_m, ball.y_m,
                        radius_m=rule.outer_m, inner_m=rule.inner_m)
            if w.count:
                circled += 1
                continue
            lines.append(f"{rule.colour} ball ({ball.label()}) at ({ball.x_m:.1f}, "
                         f"{ball.y_m:.1f}): not circled {ring}; the track turned at most "
                         f"{math.degrees(w.max_turn_rad):.0f} deg round it there")
        failures += _capped(lines, f"{rule.colour} targets")
        figures[f"targets_{rule.colour}_total"] = len(balls)
        figures[f"targets_{rule.colour}_circled"] = circled
    return CheckResult(figures, tuple(failures))


def hold_check(record: RunRecord, mission: Mission) -> CheckResult:
    """``hold_<state>_max_m`` / ``_radius_m`` per state that holds station."""
    figures: dict[str, Figure] = {}
    failures: list[str] = []
    states = np.asarray(record.state)
    for name, hold in holds(mission):
        radius = hold.radius_m
        worst = math.nan
        lines = []
        for i0, i1 in stretches(states == name):
            if hold.position is not None:
                px, py = hold.position.x, hold.position.y
            else:
                px, py = float(record.x_m[i0]), float(record.y_m[i0])
            d = np.hypot(record.x_m[i0 : i1 + 1] - px, record.y_m[i0 : i1 + 1] - py)
            arrived = np.flatnonzero(d <= radius)
            t0, t1 = record.t_s[i0], record.t_s[i1]
            if arrived.size == 0:
                lines.append(f"hold {name}: never within {radius:g} m of ({px:.1f}, "
                             f"{py:.1f}) while {name} was active (t={t0:.1f}-{t1:.1f} s; "
                             f"closest {float(d.min()):.2f} m)")
                continue
            k = int(arrived[0]) + int(np.argmax(d[arrived[0] :]))
            worst = float(d[k]) if math.isnan(worst) else max(worst, float(d[k]))
            if d[k] > radius:
                lines.append(f"hold {name}: {d[k]:.2f} m from the hold point ({px:.1f}, "
                             f"{py:.1f}) at t={record.t_s[i0 + k]:.1f} s, outside its "
                             f"{radius:g} m radius")
        failures += _capped(lines, f"hold {name}")
        figures[f"hold_{name}_max_m"] = worst
        figures[f"hold_{name}_radius_m"] = radius
    return CheckResult(figures, tuple(failures))


def coverage_check(record: RunRecord, mission: Mission) -> CheckResult:
    """``coverage`` (the lowest over the sweeps), and ``coverage_<state>`` with several."""
    found = sweeps(mission)
    if not found:
        return CheckResult({})
    track = np.column_stack((record.x_m, record.y_m))
    figures: dict[str, Figure] = {}
    failures: list[str] = []
    shares = []
    for sweep in found:
        share = (math.nan if sweep.footprint_m is None
                 else sweep_coverage(track, sweep.area, sweep.footprint_m))
        shares.append(share)
        if len(found) > 1:
            figures[f"coverage_{sweep.states[0]}"] = share
        if record.completed and sweep.footprint_m is not None and share < MIN_COVERAGE:
            failures.append(f"sweep of {', '.join(sweep.states)}: covered {share:.1%} of its "
                            f"area (within {sweep.footprint_m / 2:g} m of the track), less "
                            f"than {MIN_COVERAGE:.0%}")
    known = [s for s in shares if not math.isnan(s)]
    return CheckResult({"coverage": min(known) if known else math.nan, **figures},
                       tuple(failures))


def geofence_check(record: RunRecord, mission: Mission) -> CheckResult:
    """``geofence_exits`` and ``geofence_max_outside_m``; every stretch outside fails."""
    fence = geofence(mission)
    if fence is None:
        return CheckResult({})
    outside = ~inside_polygon(record.x_m, record.y_m, fence)
    spans = stretches(outside)
    lines = []
    deepest = 0.0
    for i0, i1 in spans:
        depth = distance_to_boundary_m(record.x_m[i0 : i1 + 1], record.y_m[i0 : i1 + 1], fence)
        k = i0 + int(np.argmax(depth))
        deepest = max(deepest, float(depth.max()))
        back = (f"back in at t={record.t_s[i1 + 1]:.1f} s" if i1 + 1 < len(record.t_s)
                else "still outside at the end")
        lines.append(f"geofence: left it at t={record.t_s[i0]:.1f} s, up to "
                     f"{float(depth.max()):.2f} m outside at t={record.t_s[k]:.1f} s "
                     f"({record.x_m[k]:.1f}, {record.y_m[k]:.1f}), {back}")
    figures: dict[str, Figure] = {"geofence_exits": len(spans), "geofence_max_outside_m": deepest}
    return CheckResult(figures, tuple(_capped(lines, "geofence")))


#: Every check, in the order their figures are listed.
MISSION_CHECKS: tuple[Callable[[RunRecord, Mission], CheckResult], ...] = (
    time_check,
    keep_clear_check,
    targets_check,
    hold_check,
    coverage_check,
    geofence_check,
)


def check_mission(record: RunRecord, mission: Mission) -> CheckResult:
    """Every check of :data:`MISSION_CHECKS`, merged in order."""
    figures: dict[str, Figure] = {}
    failures: list[str] = []
    for check in MISSION_CHECKS:
        result = check(record, mission)
        figures.update(result.figures)
        failures.extend(result.failures)
    return CheckResult(figures, tuple(failures))
