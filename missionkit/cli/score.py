"""`missionkit score RUN_DIR`: score a run folder the way the competition would.

The task's rules (Task 1-3, by the mission's name or ``--task``) and the checks the
mission's own declarations call for (:mod:`missionkit.scoring.checks`), one verdict.

Only argparse is imported at module level (``missionkit validate`` stays fast); the
scorers, and the plugin registry the mission is validated against, are imported by
the handler. Exit codes: 0 passed, 1 failed, 2 could not score (the reason on stderr).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

__all__ = ["EXIT_FAILED", "EXIT_NOT_SCORED", "EXIT_PASSED", "cmd_score", "register"]

EXIT_PASSED = 0
EXIT_FAILED = 1
EXIT_NOT_SCORED = 2
_TASK_CHOICES = ("task1", "task2", "task3", "generic")


def register(subparsers: Any) -> None:
    """Add the ``score`` subcommand to the ``missionkit`` parser."""
    p = subparsers.add_parser(
        "score",
        help="score a run folder by the competition's rules (exit 0 passed, 1 failed)",
        description="Score RUN_DIR (timeseries.csv, summary.json, scene.json) from the "
        "true track: Task 1 path following, Task 2 gates and obstacles, Task 3 rescue, and "
        "for any mission what it declares: keep_clear clearances, targets circled, holds, "
        "sweep coverage, geofence, time limit. Exit 0 passed, 1 failed, 2 could not score.",
    )
    p.add_argument("run_dir", metavar="RUN_DIR", help="run folder written by `missionkit sim`")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("--mission", metavar="FILE", default=None,
                   help="mission file (default: the one in scene.json's files.mission)")
    p.add_argument("--task", choices=_TASK_CHOICES, default=None,
                   help="scorer to use (default: from the mission's name)")
    p.set_defaults(func=cmd_score)


class _NotScored(Exception):
    """A reason the run cannot be scored, printed on stderr."""


def _load_mission(path: str) -> Any:
    from missionkit.engine.registry import Registry
    from missionkit.mission.diagnostics import format_text
    from missionkit.mission.validate import validate_file

    if not Path(path).is_file():
        raise _NotScored(f"{path}: mission file not found (give --mission FILE)")
    result = validate_file(path, Registry.discover())
    if result.mission is None:
        text = format_text(result.diagnostics, {result.path: result.lines})
        raise _NotScored(f"{text}\n{path}: the mission has errors")
    return result.mission


def _json_value(v: object) -> object:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _text_value(v: object) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if v != v:
            return "n/a"
        if math.isinf(v):
            return "none"
        return f"{v:.3f}"
    return str(v)


def cmd_score(args: argparse.Namespace) -> int:
    """Handler of ``missionkit score``; returns the exit code."""
    from missionkit.scoring import ScoringError, load_run, score_run

    try:
        record = load_run(args.run_dir)
        mission_file = args.mission or record.files.get("mission")
        mission = _load_mission(mission_file) if mission_file else None
        score = score_run(record, mission, args.task)
    except (ScoringError, _NotScored) as exc:
        print(f"missionkit score: {exc}", file=sys.stderr)
        return EXIT_NOT_SCORED
    if args.format == "json":
        doc = {
            "run": str(args.run_dir),
            "mission": record.mission,
            "task": score.task,
            "passed": score.passed,
            "figures": {k: _json_value(v) for k, v in score.figures.items()},
            "failures": list(score.failures),
        }
        print(json.dumps(doc, indent=2))
    else:
        verdict = "PASSED" if score.passed else "FAILED"
        print(f"{args.run_dir}: {record.mission} ({score.task}): {verdict}")
        width = max((len(k) for k in score.figures), default=0)
        for k, v in score.figures.items():
            print(f"  {k:<{width}}  {_text_value(v)}")
        for reason in score.failures:
            print(f"  failed: {reason}")
    return EXIT_PASSED if score.passed else EXIT_FAILED
