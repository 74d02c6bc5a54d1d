"""Task 2 scorer: navigating around the obstacles (paper section 3.5.2, Fig. 15, 19).

The mission says what it expects through what its actions declare
(:mod:`missionkit.mission.declarations`), whichever plugins they are. The course is the
mission's line A -> B (its first declared course, ``FollowsCourse``, from its first to
its last waypoint; without one, start gate centre -> end gate centre, or the track's
first to last point). Balls are placed along it by their distance along the course.

- Gates: the balls of role ``gate`` (or, without a role, of the colour of the mission's
  first declared gate, ``PassesGate``, default black), in order along the course: the
  first two make the start gate, the last two the end gate. A gate is crossed when the
  track crosses the segment between its two balls' centres travelling along the course.
- Obstacles: balls of role ``obstacle`` (or, without a role, of the colours of the
  declared passes, ``PassesObject``), in order along the course, matched one to one
  with the mission's declared passes (its avoid actions) in state order. What the boat
  did at each: ``around`` if it made one full
  circle round it (:func:`~missionkit.scoring.geometry.winding`, within 10 m), else
  ``left`` / ``right``: its side of the ball at its first forward crossing, within
  10 m, of the line through the ball perpendicular to the course
  (:func:`~missionkit.scoring.geometry.passes`); ``none`` if it never went by.
- In order: the obstacles were dealt with one after another (each action's time, the
  pass or the circle's completion, after the previous one's), and the start gate was
  crossed before the end gate.
- Collisions: hull contacts with any ball.

Passes when the mission completed, both gates were crossed, every obstacle got its
expected action in order and the hull touched no ball.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from missionkit.mission.model import Mission

from .common import Figure, TaskScore, ball_contacts, completion_failures, pick_balls
from .geometry import Crossing, line_crossings, passes, winding
from .mission_info import course_line, expected_passes, gate_colour, time_limit_s
from .record import Ball, RunRecord, ScoringError

__all__ = ["DEFAULT_GATE_COLOUR", "ObstacleResult", "observed_action", "score_task2"]

DEFAULT_GATE_COLOUR = "black"


def _course(record: RunRecord, mission: Mission | None, gates: list[Ball]
            ) -> tuple[tuple[float, float], float]:
    """Origin and direction (clockwise from north) of the course."""
    line = course_line(mission)
    if line is not None:
        (ax, ay), (bx, by) = line
        return (ax, ay), math.atan2(by - ay, bx - ax)
    if len(gates) >= 4:
        # Gates sorted along the track's overall direction first, then centre to centre.
        hx, hy = record.x_m[-1] - record.x_m[0], record.y_m[-1] - record.y_m[0]
        gs = sorted(gates, key=lambda g: g.x_m * hx + g.y_m * hy)
        ax, ay = (gs[0].x_m + gs[1].x_m) / 2, (gs[0].y_m + gs[1].y_m) / 2
        bx, by = (gs[-2].x_m + gs[-1].x_m) / 2, (gs[-2].y_m + gs[-1].y_m) / 2
        if (ax, ay) != (bx, by):
            return (ax, ay), math.atan2(by - ay, bx - ax)
    x0, y0 = float(record.x_m[0]), float(record.y_m[0])
    dx, dy = float(record.x_m[-1]) - x0, float(record.y_m[-1]) - y0
    if dx == 0.0 and dy == 0.0:
        raise ScoringError(f"{record.source}: task 2: no course (no line A -> B in the "
                           "mission, no gates, the boat did not move)")
    return (x0, y0), math.atan2(dy, dx)


@dataclass(frozen=True, slots=True)
class ObstacleResult:
    """What the boat did at one obstacle: ``around``, ``left``, ``right`` or ``none``.

    Attributes:
        action: The observed action.
        t_s: When (the pass, or the first circle's completion); NaN for ``none``.
        circles: Full circles made round it.
        detail: Words for a failure message (``passed on its right at t=84.2 s``).
    """

    action: str
    t_s: float
    circles: int
    detail: str


def observed_action(record: RunRecord, ball: Ball, course_rad: float) -> ObstacleResult:
    """Classify what the track did at a ball (see the module docstring)."""
    w = winding(record.t_s, record.x_m, record.y_m, ball.x_m, ball.y_m)
    if w.count:
        return ObstacleResult("around", w.first_s, w.count,
                              f"circled it {w.direction} at t={w.first_s:.1f} s")
    for p in passes(record.t_s, record.x_m, record.y_m, ball.x_m, ball.y_m, course_rad):
        if p.forward:
            return ObstacleResult(p.side, p.t_s, 0, f"passed on its {p.side} at "
                                  f"t={p.t_s:.1f} s, {p.distance_m:.1f} m off")
    return ObstacleResult("none", math.nan, 0, "never went by it (within 10 m)")


def _gate(record: RunRecord, name: str, pair: tuple[Ball, Ball], course_rad: float,
          failures: list[str]) -> tuple[bool, float, float]:
    """(crossed, time, distance from the gate's centre) of one gate."""
    a, b = pair
    crossings: tuple[Crossing, ...] = line_crossings(
        record.t_s, record.x_m, record.y_m, (a.x_m, a.y_m), (b.x_m, b.y_m))
    forward = [c for c in crossings if math.cos(c.course_rad - course_rad) > 0.0]
    width = math.hypot(b.x_m - a.x_m, b.y_m - a.y_m)
    inside = [c for c in forward if c.between]
    if inside:
        c = inside[0]
        return True, c.t_s, abs(c.offset_m - width / 2)
    where = f"{name} ({a.label()}, {b.label()})"
    if forward:
        c = forward[0]
        beyond = -c.offset_m if c.offset_m < 0 else c.offset_m - width
        ball = a if c.offset_m < 0 else b
        failures.append(f"{where}: crossed its line {beyond:.1f} m outside ball "
                        f"{ball.label()} at t={c.t_s:.1f} s, not between the balls")
    else:
        failures.append(f"{where}: not crossed")
    return False, math.nan, math.nan


def score_task2(record: RunRecord, mission: Mission | None = None) -> TaskScore:
    """Score a Task 2 run (see the module docstring).

    Args:
        record: The run.
        mission: The mission: its declared passes give the expected actions.

    Raises:
        ScoringError: No mission (the expected actions come from it), or no course.
    """
    if mission is None:
        raise ScoringError(f"{record.source}: task 2 needs the mission (its avoid actions "
                           "are the expected ones)")
    expected = expected_passes(mission)
    gates_colour = gate_colour(mission) or DEFAULT_GATE_COLOUR
    gates = pick_balls(record.objects, "gate", [gates_colour])
    obstacles = pick_balls(record.objects, "obstacle", {e.colour for e in expected})
    origin, course = _course(record, mission, gates)
    cx, cy = math.cos(course), math.sin(course)

    def along(b: Ball) -> float:
        return (b.x_m - origin[0]) * cx + (b.y_m - origin[1]) * cy

    gates.sort(key=along)
    obstacles.sort(key=along)
    failures = completion_failures(record, time_limit_s(mission))

    figures: dict[str, Figure] = {"completed": record.completed}
    gate_times = []
    if len(gates) < 4:
        failures.append(f"gates: found {len(gates)} gate ball(s) (role gate or colour "
                        f"{gates_colour}), need 2 for each of the start and end gates")
    for name, pair in (("start gate", (gates[0], gates[1]) if len(gates) >= 4 else None),
                       ("end gate", (gates[-2], gates[-1]) if len(gates) >= 4 else None)):
        key = name.replace(" ", "_")
        if pair is None:
            crossed, t, off = False, math.nan, math.nan
        else:
            crossed, t, off = _gate(record, name, pair, course, failures)
        figures[f"{key}_crossed"] = crossed
        figures[f"{key}_t_s"] = t
        figures[f"{key}_centre_offset_m"] = off
        gate_times.append(t)
    if gate_times[0] == gate_times[0] and gate_times[1] == gate_times[1] \
            and gate_times[1] < gate_times[0]:
        failures.append(f"end gate crossed at t={gate_times[1]:.1f} s before the start gate "
                        f"at t={gate_times[0]:.1f} s")

    if len(obstacles) != len(expected):
        failures.append(f"obstacles: the mission has {len(expected)} avoid action(s), the run "
                        f"has {len(obstacles)} obstacle ball(s)")
    correct = 0
    in_order = True
    last_t = -math.inf
    for i, exp in enumerate(expected):
        n = i + 1
        if i >= len(obstacles):
            figures[f"obstacle_{n}_expected"] = exp.side
            figures[f"obstacle_{n}_action"] = "none"
            figures[f"obstacle_{n}_ok"] = False
            figures[f"obstacle_{n}_t_s"] = math.nan
            continue
        ball = obstacles[i]
        got = observed_action(record, ball, course)
        ok = got.action == exp.side
        if not ok:
            failures.append(f"obstacle {n} ({ball.label()}): {got.detail}, expected {exp.side}")
        elif got.t_s < last_t:
            in_order = False
            failures.append(f"obstacle {n} ({ball.label()}): {exp.side} at t={got.t_s:.1f} s, "
                            f"before the previous obstacle's action at t={last_t:.1f} s")
        else:
            correct += 1
        if got.t_s == got.t_s:
            last_t = max(last_t, got.t_s)
        figures[f"obstacle_{n}_expected"] = exp.side
        figures[f"obstacle_{n}_action"] = got.action
        figures[f"obstacle_{n}_ok"] = ok
        figures[f"obstacle_{n}_t_s"] = got.t_s
    figures["obstacles_total"] = len(expected)
    figures["obstacles_ok"] = correct
    figures["actions_in_order"] = in_order

    collisions = 0
    min_clear = math.inf
    for ball in record.objects:
        lowest, touches = ball_contacts(record, ball)
        min_clear = min(min_clear, lowest)
        collisions += len(touches)
        failures.extend(f"{ball.role or ball.colour} ball ({ball.label()}): collision at "
                        f"t={a.t_min_s:.1f} s" for a in touches)
    figures["collisions"] = collisions
    figures["min_clearance_m"] = min_clear if record.objects else math.nan
    figures["time_s"] = record.duration_s
    return TaskScore("task2", not failures, figures, tuple(failures))
