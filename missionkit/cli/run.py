"""`missionkit run MISSION --vessel vessel.yaml`: the mission onboard (or against an emulator)."""

from __future__ import annotations

import argparse
from typing import Any


def register(sub: Any) -> None:
    p = sub.add_parser("run", help="run a mission on the boat (links from the vessel file)")
    p.add_argument("mission", metavar="MISSION")
    p.add_argument("--vessel", required=True, help="vessel file with an `onboard:` section")
    p.add_argument("--duration", type=float, default=None,
                   help="stop after this many seconds (default: run until signalled)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import signal
    import sys
    import threading
    import time
    from pathlib import Path

    from missionkit.engine.registry import Registry
    from missionkit.mission.diagnostics import format_text
    from missionkit.mission.validate import validate_file
    from missionkit.onboard.config import load_onboard
    from missionkit.onboard.runtime import OnboardRuntime, RunLog

    registry = Registry.discover()
    result = validate_file(args.mission, registry)
    if result.mission is None:
        print(format_text(result.diagnostics, {result.path: result.lines}), file=sys.stderr)
        print(f"missionkit run: {args.mission} has errors; not started", file=sys.stderr)
        return 1
    vessel = Path(args.vessel)
    config, diags, lines = load_onboard(vessel)
    if config is None:
        print(format_text(diags, {str(vessel): lines}), file=sys.stderr)
        print(f"missionkit run: {vessel} has errors; not started", file=sys.stderr)
        return 1
    folder = Path(config.log_dir) / time.strftime(f"{result.mission.name}-%Y%m%d-%H%M%S")
    runtime = OnboardRuntime(
        result.mission, config, registry, log=RunLog(folder), vessel_path=vessel
    )
    done = threading.Event()

    def stop(_sig: int, _frame: Any) -> None:
        done.set()

    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    try:
        runtime.start()
    except Exception as exc:
        print(f"missionkit run: cannot start: {exc}", file=sys.stderr)
        runtime.stop()
        return 1
    print(f"missionkit run: {result.mission.name} running; log in {folder}", flush=True)
    done.wait(args.duration)
    runtime.stop()
    print("missionkit run: stopped (thrusters at zero)", flush=True)
    return 0
