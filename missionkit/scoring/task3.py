"""Task 3 scorer: rescuing the drowning (paper section 3.5, Tables 1-2, Fig. 16, 20).

- Yellow balls (role ``target``, or without a role the colour of the balls the mission
  first declares it circles, ``CirclesTargets``, default yellow): a ball is rescued when
  the track made one full circle round
  it (:func:`~missionkit.scoring.geometry.winding`: one stretch within 10 m turning 2*pi;
  the sweep's lanes going by turn less than pi and do not count).
- Black balls (role ``hazard``, or without a role colour black): hull contacts (each
  stretch of clearance <= 0 is one), near misses (stretches closer than
  :data:`NEAR_MISS_M` without contact) and the smallest clearance.
- The hull touching a yellow ball (running the person over) is counted too and fails.
- Lost-ball events: the paper's S3 -> S4 failure (Fig. 20b), the approach giving up
  because the ball's position was lost: transitions from a state that approaches target
  balls (its action declares ``ApproachesTargets``) back to one that sweeps
  (``SweepsArea``); without a mission, or one that declares neither, S3 -> S1.

What the mission expects comes from what its actions declare
(:mod:`missionkit.mission.declarations`), never from plugin names, so a third-party
sweep or rescue plugin is scored as one. The failure lines name the targets by their
colour (``red ball (id 3) ...`` on a mission that circles red balls); the figures keep
their names (``yellow_total``, ``yellow_circled``, ...: the targets, whatever their
colour), the columns a campaign's table is read by.
- Time: the run's duration against the mission's time limit.

Passes when every yellow ball was circled, no black ball (nor yellow one) was touched,
and the mission completed within its time limit.
"""

from __future__ import annotations

import math

from missionkit.mission.model import Mission

from .common import Figure, TaskScore, ball_contacts, completion_failures, pick_balls
from .geometry import winding
from .mission_info import approach_states, circled_colour, sweep_states, time_limit_s
from .record import RunRecord

__all__ = ["DEFAULT_HAZARD_COLOUR", "DEFAULT_TARGET_COLOUR", "NEAR_MISS_M", "score_task3"]

#: A pass of a black ball closer than this (hull to ball surface) is a near miss.
NEAR_MISS_M = 1.0
DEFAULT_TARGET_COLOUR = "yellow"
DEFAULT_HAZARD_COLOUR = "black"


def _lost_ball_events(record: RunRecord, mission: Mission | None) -> list[float]:
    if mission is not None:
        approach, sweep = approach_states(mission), sweep_states(mission)
    else:
        approach, sweep = set(), set()
    if not approach or not sweep:
        approach, sweep = {"S3"}, {"S1"}
    return [tr.t_s for tr in record.transitions if tr.source in approach and tr.dest in sweep]


def score_task3(record: RunRecord, mission: Mission | None = None) -> TaskScore:
    """Score a Task 3 run (see the module docstring).

    Args:
        record: The run.
        mission: The mission (target colour, states, time limit); optional.
    """
    target_colour = circled_colour(mission) or DEFAULT_TARGET_COLOUR
    limit = time_limit_s(mission)
    failures = completion_failures(record, limit)
    targets = pick_balls(record.objects, "target", [target_colour])
    hazards = pick_balls(record.objects, "hazard", [DEFAULT_HAZARD_COLOUR])

    circled = 0
    circles_total = 0
    yellow_contacts = 0
    min_target_clear = math.inf
    for ball in targets:
        w = winding(record.t_s, record.x_m, record.y_m, ball.x_m, ball.y_m)
        circles_total += w.count
        if w.count:
            circled += 1
        else:
            failures.append(f"{target_colour} ball ({ball.label()}) at ({ball.x_m:.1f}, "
                            f"{ball.y_m:.1f}): not circled (turned at most "
                            f"{math.degrees(w.max_turn_rad):.0f} deg round it within 10 m)")
        lowest, touches = ball_contacts(record, ball)
        min_target_clear = min(min_target_clear, lowest)
        yellow_contacts += len(touches)
        failures.extend(f"{target_colour} ball ({ball.label()}): run over at "
                        f"t={a.t_min_s:.1f} s" for a in touches)

    contacts = 0
    near_misses = 0
    min_hazard_clear = math.inf
    for ball in hazards:
        lowest, approaches = ball_contacts(record, ball, NEAR_MISS_M)
        min_hazard_clear = min(min_hazard_clear, lowest)
        for a in approaches:
            if a.contact:
                contacts += 1
                failures.append(f"{DEFAULT_HAZARD_COLOUR} ball ({ball.label()}) at "
                                f"({ball.x_m:.1f}, {ball.y_m:.1f}): contact at "
                                f"t={a.t_min_s:.1f} s")
            else:
                near_misses += 1

    lost = _lost_ball_events(record, mission)
    figures: dict[str, Figure] = {
        "completed": record.completed,
        "yellow_total": len(targets),
        "yellow_circled": circled,
        "circles_total": circles_total,
        "yellow_contacts": yellow_contacts,
        "min_yellow_clearance_m": min_target_clear if targets else math.nan,
        "black_total": len(hazards),
        "black_contacts": contacts,
        "black_near_misses": near_misses,
        "min_black_clearance_m": min_hazard_clear if hazards else math.nan,
        "lost_ball_events": len(lost),
        "time_s": record.duration_s,
        "time_limit_s": limit,
    }
    return TaskScore("task3", not failures, figures, tuple(failures))
