"""Campaigns: one mission flown over many seeded layouts, scored, summarised.

:func:`run_campaign` runs trials (:func:`run_trial`) in spawned processes or on Ray;
:func:`write_campaign` writes ``trials.csv``, ``summary.json``, the figures and one
self-contained HTML page.

Names are imported on first use.
"""

from __future__ import annotations

from missionkit._lazy import lazy_getattr

_LAZY = {
    "CampaignError": "campaign",
    "CampaignResult": "campaign",
    "HEADLINE": "page",
    "TrialResult": "campaign",
    "TrialSpec": "campaign",
    "figure_stats": "page",
    "rerun_command": "campaign",
    "run_campaign": "campaign",
    "run_trial": "campaign",
    "worst_trials": "page",
    "write_campaign": "page",
}

__all__ = sorted(_LAZY)

__getattr__ = lazy_getattr(__name__, _LAZY, globals())
