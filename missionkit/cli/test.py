"""`missionkit test SCENARIO...`: run scenario files (or folders of them) and judge them."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def register(sub: Any) -> None:
    p = sub.add_parser("test", help="run scenario files against their missions and check them")
    p.add_argument("paths", nargs="+", metavar="SCENARIO", help="scenario files or folders")
    p.add_argument("-v", "--verbose", action="store_true", help="print each run's states")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from missionkit.mission.diagnostics import format_text
    from missionkit.testing.scenario_file import run_scenario_file

    files: list[Path] = []
    for raw in args.paths:
        path = Path(raw)
        if path.is_dir():
            files += sorted(path.glob("*.yaml")) + sorted(path.glob("*.yml"))
        else:
            files.append(path)
    if not files:
        print("missionkit test: no scenario files found", file=sys.stderr)
        return 2
    failed = 0
    for path in files:
        outcome, diags, lines = run_scenario_file(path)
        if diags:
            print(format_text(diags, {str(path): lines}))
        verdict = "PASS" if outcome.passed else "FAIL"
        extra = ""
        if outcome.trace is not None:
            extra = f"  ({outcome.trace.duration_s:.0f} s simulated, " + (
                f"{len(outcome.trace.states)} states)"
            )
        print(f"{verdict}  {path}{extra}")
        for why in outcome.failures:
            print(f"      {why}")
        if args.verbose and outcome.trace is not None:
            print("      states: " + " -> ".join(outcome.trace.state_sequence))
        failed += not outcome.passed
    print(f"{len(files) - failed} passed, {failed} failed")
    return 1 if failed else 0
