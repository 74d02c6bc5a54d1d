"""Pick the scorer of a run: by the task asked for, else by the mission's name."""

from __future__ import annotations

from collections.abc import Callable

from missionkit.mission.model import Mission

from .common import TaskScore, score_generic
from .record import RunRecord, ScoringError
from .task1 import score_task1
from .task2 import score_task2
from .task3 import score_task3

__all__ = ["TASKS", "score_run", "task_of"]

_Scorer = Callable[[RunRecord, Mission | None], TaskScore]
#: Scorer of each task name.
TASKS: dict[str, _Scorer] = {
    "task1": score_task1,
    "task2": score_task2,
    "task3": score_task3,
    "generic": lambda record, mission: score_generic(record),
}


def task_of(name: str) -> str:
    """``task1`` / ``task2`` / ``task3`` for a mission named ``task1...`` etc., else ``generic``."""
    for task in ("task1", "task2", "task3"):
        if name.startswith(task):
            return task
    return "generic"


def score_run(record: RunRecord, mission: Mission | None = None,
              task: str | None = None) -> TaskScore:
    """Score a run with the scorer of ``task``, or of the mission's (or the run's) name.

    Args:
        record: The run (:func:`~missionkit.scoring.load_run` or
            :func:`~missionkit.scoring.record_from_run`).
        mission: The validated mission the run flew (expected actions, limits).
        task: ``task1``, ``task2``, ``task3`` or ``generic``; None to pick by name.

    Raises:
        ScoringError: An unknown task, or the run cannot be scored on it.
    """
    if task is None:
        task = task_of(mission.name if mission is not None else record.mission)
    scorer = TASKS.get(task)
    if scorer is None:
        raise ScoringError(f"unknown task {task!r}: expected one of {', '.join(TASKS)}")
    return scorer(record, mission)
