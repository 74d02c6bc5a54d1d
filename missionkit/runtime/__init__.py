"""Runtime wiring for onboard and simulated runs: threads, clock, failsafes, logging.

For simulated runs, :func:`run_simulation` closes the loop between the mission engine,
the autopilot and the built-in simulator on simulated time (control 10 Hz, physics
20 Hz) and returns a :class:`SimRun` with its preallocated time-series log
(:class:`SimLog`), state changes and path-following scores on the true position
(:class:`TrackScores`); :func:`write_run_folder` writes the CSV, ``summary.json`` and
the PNG plots that ``missionkit sim`` leaves in ``runs/<mission>-<seed>/``, and the
MCAP log (:class:`McapRecorder`). Around it: the perception models of the closed loop
(:func:`make_perception`), replay (:func:`replay_run`), reports (:func:`write_report`)
and campaigns (:func:`run_campaign`). This is
the only layer, with the links, that reads the wall clock (for the real-time factor).

Names are imported on first use: the command line imports this package to register
its subcommands, and `missionkit validate` must not pay for the engine or matplotlib.
"""

from __future__ import annotations

from missionkit._lazy import lazy_getattr

_LAZY = {
    "COLUMNS": "simlog",
    "CONTROL_DT_S": "simrun",
    "CSV_FILE": "runfolder",
    "DETECTION_RANGE_M": "simrun",
    "PLOT_FILES": "plots",
    "SUMMARY_FILE": "runfolder",
    "SimLog": "simlog",
    "SimRun": "simrun",
    "SimRunError": "simsetup",
    "TrackScores": "metrics",
    "Transition": "simrun",
    "autopilot_for_vessel": "simsetup",
    "corner_overshoots": "metrics",
    "load_mission": "simsetup",
    "load_vessel_file": "simsetup",
    "load_world_file": "simsetup",
    "run_simulation": "simrun",
    "score_track": "metrics",
    "true_cross_track": "metrics",
    "world_tracks": "simsetup",
    "write_plots": "plots",
    "write_run_folder": "runfolder",
    "RunRecorder": "simrun",
    "TickRecord": "simrun",
    "make_perception": "simperception",
    "TrackLevelPerception": "simperception",
    "BurstDropout": "simperception",
    "SensorPerception": "simsensors",
    "McapRecorder": "mcaplog",
    "read_run": "mcapread",
    "replay_run": "replay",
    "write_report": "report",
    "load_run_folder": "report",
    "run_campaign": "campaign",
    "run_trial": "campaign",
    "write_campaign": "campaign_report",
}

__all__ = sorted(_LAZY)


__getattr__ = lazy_getattr(__name__, _LAZY, globals())
