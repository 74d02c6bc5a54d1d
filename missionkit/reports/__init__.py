"""Reports: the figures of a run and the pages that show them.

A run folder is read once into a :class:`RunFolder` (:mod:`.runfolder`); one set of
figure functions draws from it: the map (:mod:`.trajectory`, also on the campaign page)
and the cross-track, state-curve and speed plots (:mod:`.figures`), which
:func:`write_run_figures` writes for ``missionkit sim`` and :func:`write_report` puts on
one self-contained HTML page (:mod:`.run_report`, :mod:`.html`) with the score of the
same data (:mod:`.score`).

Names are imported on first use.
"""

from __future__ import annotations

from missionkit._lazy import lazy_getattr

_LAZY = {
    "CIRCLE_RADIUS_M": "trajectory",
    "DEFAULT_CSS": "html",
    "FIGURE_FILES": "figures",
    "HTML_FILE": "run_report",
    "IMAGE_COUNT_SCRIPT": "html",
    "PATH_MODES": "runfolder",
    "REQUIRED_COLUMNS": "runfolder",
    "ReportError": "runfolder",
    "RunFolder": "runfolder",
    "ScoreView": "score",
    "cross_track_figure": "figures",
    "cross_track_stats": "runfolder",
    "data_uri": "html",
    "draw_trajectory": "trajectory",
    "escape": "html",
    "external_urls": "html",
    "figure": "html",
    "format_value": "html",
    "heading": "html",
    "key_value_table": "html",
    "load_run_folder": "runfolder",
    "page": "html",
    "paragraph": "html",
    "png_data_uri": "html",
    "run_record": "score",
    "score_view": "score",
    "scroll_box": "html",
    "speed_figure": "figures",
    "state_curve_figure": "figures",
    "state_indices": "states",
    "table": "html",
    "trajectory_figure": "trajectory",
    "waypoint_labels": "trajectory",
    "write_figures": "figures",
    "write_report": "run_report",
    "write_run_figures": "figures",
}

__all__ = sorted(_LAZY)

__getattr__ = lazy_getattr(__name__, _LAZY, globals())
