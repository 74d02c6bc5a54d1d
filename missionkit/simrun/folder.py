"""The run folder of a simulated run: its data (time series, summary, scene).

    runs/task1_path-0/
        timeseries.csv   one row per control tick, unit-suffixed columns (simlog.COLUMNS)
        summary.json     scores, outcome, seed, world, vessel, real-time factor
        scene.json       what the scorers and the report need besides the time series:
                         the balls, the planned paths, the mission's keep-clear
                         rules, the hull, the files run
        run.mcap         the MCAP log (Foxglove; ``missionkit replay``), written during
                         the run by ``missionkit sim`` (docs/logs.md)

This module writes data only. The figures (``trajectory.png``, ``cross_track.png``,
``states.png``, ``speed.png``) are drawn from the folder by the layer above,
:func:`missionkit.reports.figures.write_run_figures`, which ``missionkit sim`` calls
after writing it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from missionkit.simrun.run import SimRun

__all__ = [
    "CSV_FILE",
    "MCAP_FILE",
    "SCENE_FILE",
    "SUMMARY_FILE",
    "keep_clear_rules",
    "scene",
    "write_run_folder",
]

CSV_FILE = "timeseries.csv"
SUMMARY_FILE = "summary.json"
SCENE_FILE = "scene.json"
#: The MCAP log, written during the run by :class:`~missionkit.logs.recorder.McapRecorder`.
MCAP_FILE = "run.mcap"


def keep_clear_rules(mission_file: str | Path | None) -> list[dict[str, Any]]:
    """The ``keep_clear`` entries of a mission file, as ``scene.json`` lists them.

    Args:
        mission_file: The mission the run was started from (None: a mission given in
            memory, whose file is not known).

    Returns:
        ``{"colour", "clearance_m"}`` per entry; empty when the mission has none, or
        when the file can no longer be read (the figures then draw no keep-clear zones).
    """
    from missionkit.simrun.setup import SimRunError, load_mission

    if mission_file is None:
        return []
    try:
        mission = load_mission(mission_file)
    except (SimRunError, OSError):
        return []
    return [{"colour": k.colour, "clearance_m": float(k.clearance)} for k in mission.keep_clear]


def scene(run: SimRun) -> dict[str, Any]:
    """The ``scene.json`` content: balls, planned paths, keep-clear, hull, files of a run."""
    return {
        "mission": run.mission,
        "world": run.world,
        "vessel": run.vessel,
        "seed": run.seed,
        "files": dict(run.files),
        "perception": run.perception,
        "hull": {"length_m": run.hull_length_m, "beam_m": run.hull_beam_m},
        "objects": [o.model_dump() for o in run.objects],
        "keep_clear": keep_clear_rules(run.files.get("mission")),
        "paths": [
            {"waypoints_m": [list(p) for p in wps], "victory_radius_m": r}
            for wps, r in zip(run.paths, run.victory_radii_m, strict=True)
        ],
    }


def write_run_folder(run: SimRun, out_dir: str | Path, *, plots: bool = False) -> list[Path]:
    """Write the CSV, the summary and the scene of ``run`` into ``out_dir``.

    Args:
        run: The finished run.
        out_dir: The run folder (created if missing).
        plots: Only False: the folder holds data, and the figures are drawn from it by
            :func:`missionkit.reports.figures.write_run_figures`. (Kept for callers from
            when this drew them, who pass ``plots=False``.)

    Returns:
        The files written.

    Raises:
        ValueError: ``plots`` is True.
        OSError: The folder cannot be created or written.
    """
    if plots:
        raise ValueError("write_run_folder writes data only: draw the figures with "
                         "missionkit.reports.figures.write_run_figures(folder)")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / CSV_FILE, out / SUMMARY_FILE, out / SCENE_FILE]
    run.log.write_csv(written[0])
    summary = run.summary()
    written[1].write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    written[2].write_text(json.dumps(scene(run), indent=2) + "\n", encoding="utf-8")
    return written
