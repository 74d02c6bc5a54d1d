"""The competition score on a report, from the run data the report already read.

:func:`run_record` turns a :class:`~.runfolder.RunFolder` into the
:class:`~missionkit.scoring.RunRecord` that :func:`missionkit.scoring.load_run` would
read from the same folder, so the report parses ``timeseries.csv`` once;
:func:`score_view` scores it against the mission and keeps what the page shows. A run
that cannot be scored is a note on the page, never an error of the report.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .runfolder import RunFolder

if TYPE_CHECKING:
    from missionkit.mission.model import Mission
    from missionkit.scoring.record import RunRecord

__all__ = ["ScoreView", "run_record", "score_view"]

#: The columns the scorers read (``missionkit.scoring.record.REQUIRED_COLUMNS``).
_SCORED_COLUMNS = ("t_s", "true_x_m", "true_y_m", "true_heading_rad")


@dataclass(frozen=True)
class ScoreView:
    """What the report shows of :mod:`missionkit.scoring`'s verdict.

    Attributes:
        available: Whether a score was computed.
        task: Scorer used (``task3``...), empty when not available.
        passed: Verdict.
        figures: Figure name -> value.
        failures: Human-readable failure reasons.
        note: Why there is no score, when ``available`` is False.
    """

    available: bool
    task: str = ""
    passed: bool = False
    figures: Mapping[str, object] = field(default_factory=dict)
    failures: tuple[str, ...] = ()
    note: str = ""


def _need(data: Mapping[str, Any], key: str, where: str, kind: type | tuple[type, ...]) -> Any:
    from missionkit.scoring import ScoringError

    value = data.get(key)
    if key not in data or isinstance(value, bool) != (kind is bool) or not isinstance(value, kind):
        raise ScoringError(f"{where}: missing or bad '{key}'")
    return value


def _opt(value: object) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    return float(value) if ok else math.nan  # type: ignore[arg-type]


def run_record(run: RunFolder) -> RunRecord:
    """The scorers' record of a run, from the data already loaded (no second CSV read).

    Field for field what :func:`missionkit.scoring.load_run` reads from the folder.

    Raises:
        ScoringError: The data lacks what a scorer needs (a column, the hull, the
            outcome) or holds a bad value there.
    """
    from missionkit.scoring import Ball, PlannedPath, RunRecord, ScoringError
    from missionkit.scoring.record import RecordTransition

    source = str(run.path) if run.path is not None else "<memory>"
    missing = [c for c in _SCORED_COLUMNS if c not in run.columns]
    if missing:
        raise ScoringError(f"{source}: missing column(s) {', '.join(missing)}")
    for name in _SCORED_COLUMNS:
        if not np.all(np.isfinite(run.columns[name])):
            raise ScoringError(f"{source}: column {name}: empty or not a number")
    summary, scene = run.summary, run.scene
    hull = _need(scene, "hull", "scene.json", dict)
    balls = []
    for i, o in enumerate(_need(scene, "objects", "scene.json", list)):
        ident = o.get("id")
        if ident is not None and (isinstance(ident, bool) or not isinstance(ident, int)):
            raise ScoringError(f"scene.json: objects[{i}]: 'id' must be an integer or null")
        balls.append(Ball(ident, _need(o, "colour", f"scene.json: objects[{i}]", str),
                          float(o["x_m"]), float(o["y_m"]), float(o.get("size_m", 0.5)),
                          o.get("role")))
    paths = tuple(PlannedPath(tuple((float(w[0]), float(w[1])) for w in wps), r)
                  for wps, r in zip(run.paths, run.victory_radii_m, strict=True))
    transitions = tuple(
        RecordTransition(float(tr["t_s"]), _need(tr, "from", "summary.json", str),
                         _need(tr, "to", "summary.json", str), str(tr.get("trigger", "")))
        for tr in _need(summary, "transitions", "summary.json", list))
    files = scene.get("files") or {}
    if not isinstance(files, dict) or not all(isinstance(v, str) for v in files.values()):
        raise ScoringError("scene.json: 'files' must map names to paths")
    seed = summary.get("seed", scene.get("seed", -1))
    return RunRecord(
        t_s=run.columns["t_s"], x_m=run.columns["true_x_m"], y_m=run.columns["true_y_m"],
        heading_rad=run.columns["true_heading_rad"], state=run.texts("state"),
        transitions=transitions, objects=tuple(balls), paths=paths,
        hull_length_m=float(_need(hull, "length_m", "scene.json: hull", (int, float))),
        hull_beam_m=float(_need(hull, "beam_m", "scene.json: hull", (int, float))),
        mission=str(scene.get("mission") or _need(summary, "mission", "summary.json", str)),
        completed=_need(summary, "completed", "summary.json", bool),
        duration_s=float(_need(summary, "duration_s", "summary.json", (int, float))),
        final_state=str(summary.get("final_state", "")),
        mean_cross_track_m=_opt(summary.get("mean_cross_track_m")),
        straight_p95_m=_opt(summary.get("straight_p95_m")),
        corner_overshoot_m=_opt(summary.get("corner_overshoot_m")),
        max_cross_track_m=_opt(summary.get("max_cross_track_m")),
        seed=seed if isinstance(seed, int) and not isinstance(seed, bool) else -1,
        world=str(summary.get("world", scene.get("world", ""))),
        files=dict(files), source=source,
    )


def _load_mission(run: RunFolder, mission_file: str | Path | None) -> tuple[Mission | None, str]:
    """The mission to score against, and a note saying which (or why none).

    ``mission_file`` when given, else ``scene.json``'s ``files.mission``.
    """
    name: object = mission_file
    if name is None:
        files = run.scene.get("files")
        name = files.get("mission") if isinstance(files, dict) else None
    if not isinstance(name, str | Path) or not str(name):
        return None, "no mission file in scene.json: scored without the mission"
    if not Path(name).is_file():
        return None, f"mission file {name} not found: scored without the mission"
    try:
        from missionkit.engine.registry import Registry
        from missionkit.mission.validate import validate_file

        mission = validate_file(name, Registry.discover()).mission
    except Exception as exc:  # the score goes on without the mission's expectations
        return None, f"mission file {name} cannot be read ({exc}): scored without it"
    if mission is None:
        return None, f"mission file {name} has errors: scored without the mission"
    return mission, f"scored against the mission file {name}"


def score_view(run: RunFolder, mission_file: str | Path | None = None) -> ScoreView:
    """The competition score by :mod:`missionkit.scoring`, when it can be imported.

    Scores :func:`run_record` with ``missionkit.scoring.score_run(record, mission)``
    (``score_run(record)`` when the mission cannot be loaded); any failure there
    becomes a note on the page, never an error of the report.

    Args:
        run: The run's data, as loaded for the figures.
        mission_file: Mission to score against (default: ``scene.json``'s).
    """
    try:
        from missionkit.scoring import score_run
    except ModuleNotFoundError as exc:
        if exc.name is not None and "missionkit.scoring.".startswith(exc.name + "."):
            return ScoreView(False, note="missionkit.scoring is not installed")
        return ScoreView(False, note=f"missionkit.scoring cannot be imported: {exc}")
    except Exception as exc:
        return ScoreView(False, note=f"missionkit.scoring cannot be imported: {exc}")
    try:
        record = run_record(run)
        mission, note = _load_mission(run, mission_file)
        score = score_run(record, mission) if mission is not None else score_run(record)
        return ScoreView(True, task=score.task, passed=bool(score.passed),
                         figures=dict(score.figures), failures=tuple(map(str, score.failures)),
                         note=note)
    except Exception as exc:  # shown on the page: the figures are still worth having
        return ScoreView(False, note=f"not scored: {type(exc).__name__}: {exc}")
