"""Simulated runs: the control step closed around the simulator on simulated time.

:func:`run_simulation` flies a mission in a world (sea, balls, perception) with a
vessel model and returns a :class:`SimRun` (time series, state changes, scores on the
true track); :func:`write_run_folder` writes it to ``runs/<mission>-<seed>/``.

Names are imported on first use.
"""

from __future__ import annotations

from missionkit._lazy import lazy_getattr

_LAZY = {
    "COLUMNS": "timeseries",
    "CONTROL_DT_S": "run",
    "CSV_FILE": "folder",
    "DETECTION_RANGE_M": "run",
    "MCAP_FILE": "folder",
    "RunRecorder": "run",
    "SCENE_FILE": "folder",
    "SUMMARY_FILE": "folder",
    "SimLog": "timeseries",
    "SimRun": "run",
    "SimRunError": "setup",
    "TEXT_COLUMNS": "timeseries",
    "TickRecord": "run",
    "TrackScores": "metrics",
    "Transition": "run",
    "autopilot_for_vessel": "setup",
    "corner_overshoots": "metrics",
    "load_mission": "setup",
    "load_vessel_file": "setup",
    "load_world_file": "setup",
    "run_simulation": "run",
    "scene": "folder",
    "score_track": "metrics",
    "true_cross_track": "metrics",
    "write_run_folder": "folder",
}

__all__ = sorted(_LAZY)

__getattr__ = lazy_getattr(__name__, _LAZY, globals())
