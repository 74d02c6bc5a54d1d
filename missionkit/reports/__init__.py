"""Reports: the figures of a run and the pages that show them.

One set of figure functions (:mod:`.figures`) draws a run's trajectory, cross-track
error, states and thrusters from its run folder; :func:`write_report` puts them on one
self-contained HTML page (:mod:`.html`).

Names are imported on first use.
"""

from __future__ import annotations

from missionkit._lazy import lazy_getattr

_LAZY = {
    "CIRCLE_RADIUS_M": "run_report",
    "DEFAULT_CSS": "html",
    "FIGURE_FILES": "run_report",
    "HTML_FILE": "run_report",
    "IMAGE_COUNT_SCRIPT": "html",
    "PATH_MODES": "run_report",
    "PLOT_FILES": "figures",
    "REQUIRED_COLUMNS": "run_report",
    "ReportError": "run_report",
    "RunFolder": "run_report",
    "ScoreView": "run_report",
    "cross_track_stats": "run_report",
    "data_uri": "html",
    "escape": "html",
    "external_urls": "html",
    "figure": "html",
    "format_value": "html",
    "heading": "html",
    "key_value_table": "html",
    "load_run_folder": "run_report",
    "page": "html",
    "paragraph": "html",
    "png_data_uri": "html",
    "score_view": "run_report",
    "state_indices": "run_report",
    "table": "html",
    "write_plots": "figures",
    "write_report": "run_report",
}

__all__ = sorted(_LAZY)

__getattr__ = lazy_getattr(__name__, _LAZY, globals())
