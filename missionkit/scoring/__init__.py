"""Competition scorers: judge a run from its log (the true track), the way the judges would.

:func:`load_run` reads a run folder (or :func:`record_from_run` takes a run in memory)
into a :class:`RunRecord`; :func:`score_run` picks the task's scorer, adds the checks
the mission's own declarations call for (:mod:`missionkit.scoring.checks`: keep-clear,
targets circled, holds, sweep coverage, geofence, time limit) and returns a
:class:`TaskScore` (passed, a flat table of figures, the reasons for failing). The
geometry (hull clearance, circles round a ball, gate crossings, sides of passing) is
in :mod:`missionkit.scoring.geometry`, the sweep coverage in
:mod:`missionkit.mission.coverage` (:func:`sweep_coverage`, pure: the simulator's
summary and the sweeps' own gap search use it too). This package reads missions but
never imports the engine or the runtime.
"""

from missionkit.mission.coverage import sweep_coverage

from .checks import MIN_COVERAGE, CheckResult, check_mission
from .common import TaskScore
from .record import Ball, PlannedPath, RunRecord, ScoringError, load_run, record_from_run
from .score import TASKS, score_generic, score_run, with_mission_checks
from .task1 import score_task1
from .task2 import score_task2
from .task3 import NEAR_MISS_M, score_task3

__all__ = [
    "MIN_COVERAGE",
    "NEAR_MISS_M",
    "TASKS",
    "Ball",
    "CheckResult",
    "PlannedPath",
    "RunRecord",
    "ScoringError",
    "TaskScore",
    "check_mission",
    "load_run",
    "record_from_run",
    "score_generic",
    "score_run",
    "score_task1",
    "score_task2",
    "score_task3",
    "sweep_coverage",
    "with_mission_checks",
]
