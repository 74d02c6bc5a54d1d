"""`missionkit report RUN`: paper-style figures and a self-contained HTML page of a run folder.

Only argparse is imported at module level (``missionkit validate`` stays fast);
matplotlib and the report code are imported by the handler.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["cmd_report", "register"]


def register(subparsers: Any) -> None:
    """Add the ``report`` subcommand to the ``missionkit`` parser."""
    p = subparsers.add_parser(
        "report",
        help="paper-style figures and one self-contained HTML page of a run folder",
        description="Read the run folder RUN (timeseries.csv, summary.json, scene.json, as "
        "`missionkit sim` writes it) and write trajectory.png, cross_track.png, "
        "states.png, speed.png and report.html (every image inline, no network needed) "
        "into RUN/report/.",
    )
    p.add_argument("run", metavar="RUN", help="run folder")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="output folder (default: RUN/report/)")
    p.add_argument("--circle-radius", metavar="M", type=float, default=None,
                   help="radius drawn dashed around target balls, metres (default 10, "
                   "the paper's d_ball < 10 m; 0: none)")
    p.add_argument("--mission", metavar="FILE", default=None,
                   help="mission to score against (default: scene.json's files.mission)")
    p.add_argument("--no-score", action="store_true",
                   help="do not try missionkit.scoring for a score table")
    p.set_defaults(func=cmd_report)


def cmd_report(args: argparse.Namespace) -> int:
    """Handler of ``missionkit report``; returns 0 when written, 2 when it cannot be."""
    import importlib.util

    if importlib.util.find_spec("matplotlib") is None:
        print("missionkit report: the report is its figures, and they need matplotlib: "
              "pip install 'missionkit[plots]' (`missionkit score RUN` needs nothing more)",
              file=sys.stderr)
        return 2
    from missionkit.reports.run_report import write_report
    from missionkit.reports.runfolder import ReportError
    from missionkit.reports.trajectory import CIRCLE_RADIUS_M

    radius = CIRCLE_RADIUS_M if args.circle_radius is None else args.circle_radius
    if not radius >= 0.0:
        print(f"missionkit report: --circle-radius must be >= 0, got {radius}", file=sys.stderr)
        return 2
    try:
        files = write_report(args.run, args.out, circle_radius_m=radius,
                             score=not args.no_score, mission_file=args.mission)
    except ReportError as exc:
        print(f"missionkit report: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"missionkit report: cannot write the report: {exc}", file=sys.stderr)
        return 2
    for path in files:
        print(path)
    return 0
