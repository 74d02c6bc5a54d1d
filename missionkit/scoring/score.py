"""Pick the scorer of a run, and add the checks the mission's declarations call for.

:func:`score_run` scores with the task's rules (by the task asked for, else by the
mission's name) and then, given the mission, with every check of
:mod:`missionkit.scoring.checks` (keep-clear, targets, holds, sweep coverage,
geofence, time limit): their figures are added after the task's, their failures after
the task's (a reason the task already gave is not repeated). :func:`score_generic` is
those checks alone, with hull contacts, for a mission of no known task.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from missionkit.mission.model import Mission

from .checks import check_mission
from .common import Figure, TaskScore, ball_contacts, completion_failures
from .mission_info import time_limit_s
from .record import RunRecord, ScoringError
from .task1 import score_task1
from .task2 import score_task2
from .task3 import score_task3

__all__ = ["TASKS", "score_generic", "score_run", "task_of", "with_mission_checks"]


def score_generic(record: RunRecord, mission: Mission | None = None) -> TaskScore:
    """Any mission: completed, time, hull contacts with any ball, and the mission's checks.

    Without a mission: ``completed``, ``time_s``, ``balls_total``, ``contacts``,
    ``min_clearance_m``; passes when the mission completed and the hull touched no
    ball. With one, its time limit and every check of :mod:`~missionkit.scoring.checks`
    as well (see :func:`with_mission_checks`).
    """
    failures = completion_failures(record, time_limit_s(mission))
    contacts = 0
    min_clear = math.inf
    for ball in record.objects:
        lowest, touches = ball_contacts(record, ball)
        min_clear = min(min_clear, lowest)
        contacts += len(touches)
        failures.extend(
            f"{ball.colour} ball ({ball.label()}): contact at t={a.t_min_s:.1f} s" for a in touches
        )
    figures: dict[str, Figure] = {
        "completed": record.completed,
        "time_s": record.duration_s,
        "balls_total": len(record.objects),
        "contacts": contacts,
        "min_clearance_m": min_clear if record.objects else math.nan,
    }
    score = TaskScore("generic", not failures, figures, tuple(failures))
    return with_mission_checks(score, record, mission) if mission is not None else score


def with_mission_checks(score: TaskScore, record: RunRecord, mission: Mission) -> TaskScore:
    """``score`` with the mission's checks added (figures and failures it lacks).

    A figure the task already has keeps the task's value; a failure line the task
    already gave (``not completed``, the time limit) is not repeated.
    """
    checked = check_mission(record, mission)
    figures = dict(score.figures)
    for name, value in checked.figures.items():
        figures.setdefault(name, value)
    failures = list(score.failures)
    failures += [f for f in checked.failures if f not in score.failures]
    return TaskScore(score.task, score.passed and not checked.failures, figures,
                     tuple(failures))


_Scorer = Callable[[RunRecord, Mission | None], TaskScore]
#: Scorer of each task name (the task's rules only; :func:`score_run` adds the checks).
TASKS: dict[str, _Scorer] = {
    "task1": score_task1,
    "task2": score_task2,
    "task3": score_task3,
    "generic": score_generic,
}


def task_of(name: str) -> str:
    """``task1`` / ``task2`` / ``task3`` for a mission named ``task1...`` etc., else ``generic``."""
    for task in ("task1", "task2", "task3"):
        if name.startswith(task):
            return task
    return "generic"


def score_run(record: RunRecord, mission: Mission | None = None,
              task: str | None = None) -> TaskScore:
    """Score a run with the scorer of ``task`` (or of the mission's, or the run's, name),
    plus the checks the mission's declarations call for.

    Args:
        record: The run (:func:`~missionkit.scoring.load_run` or
            :func:`~missionkit.scoring.record_from_run`).
        mission: The validated mission the run flew (expected actions, limits, what its
            actions declare); without one only the task's rules apply.
        task: ``task1``, ``task2``, ``task3`` or ``generic``; None to pick by name.

    Raises:
        ScoringError: An unknown task, or the run cannot be scored on it.
    """
    if task is None:
        task = task_of(mission.name if mission is not None else record.mission)
    scorer = TASKS.get(task)
    if scorer is None:
        raise ScoringError(f"unknown task {task!r}: expected one of {', '.join(TASKS)}")
    score = scorer(record, mission)
    if mission is None or scorer is score_generic:
        return score
    return with_mission_checks(score, record, mission)
