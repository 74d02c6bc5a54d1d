"""`missionkit replay RUN`: re-run the mission logic on a recorded run, report differences.

Only argparse is imported at module level; the reader, the engine and the autopilot are
imported by the handler. Exit codes: 0 every decision matches, 1 some differ, 2 the
replay could not run (the reason on one line of stderr).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

__all__ = ["cmd_replay", "register"]


def register(subparsers: Any) -> None:
    """Add the ``replay`` subcommand to the ``missionkit`` parser."""
    p = subparsers.add_parser(
        "replay",
        help="re-run a recorded run's mission logic on its sensor stream; report differences",
        description="Feed the INS solutions and tracks recorded in RUN (a run folder or its "
        "run.mcap, simulated or onboard) to a fresh engine and autopilot, tick by tick, and "
        "compare each tick's state, guidance request and command with the recording. "
        "Onboard runs step on their recorded times, with the recorded operator and failsafe "
        "inputs. Exit 0: identical, 1: differs, 2: error.",
    )
    p.add_argument("run", metavar="RUN", help="run folder (runs/<mission>-<seed>) or .mcap file")
    p.add_argument("--mission", metavar="FILE", default=None,
                   help="mission file to replay instead of the one attached to the log")
    p.add_argument("--set", metavar="NAME=VALUE", action="append", default=[], dest="overrides",
                   help="change a mission param (engage=8 m) or a key path (guidance.kp=1.2); "
                   "repeatable")
    p.add_argument("--tolerance", metavar="X", type=float, default=0.0,
                   help="numeric difference of the command counted as equal (default 0: exact)")
    p.add_argument("--all-ticks", action="store_true", dest="compare_all",
                   help="onboard runs: compare also the ticks under operator or failsafe "
                   "control (not AUTO), which are otherwise replayed but not compared")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.set_defaults(func=cmd_replay)


def cmd_replay(args: argparse.Namespace) -> int:
    """Handler of ``missionkit replay``; returns the exit code (0 same, 1 differs, 2 error)."""
    from missionkit.logs.replay import ReplayError, replay_run

    try:
        result = replay_run(args.run, mission=args.mission, overrides=args.overrides,
                            tolerance=args.tolerance, compare_all=args.compare_all)
    except ReplayError as exc:
        text = str(exc)
        if args.format == "json":
            print(json.dumps({"error": text}))
        print(f"missionkit replay: {text}", file=sys.stderr)
        return 2
    if args.format == "json":
        print(json.dumps(result.to_dict(), indent=2))
    else:
        print(result.format_text())
    return 0 if result.identical else 1
