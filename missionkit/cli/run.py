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
    from missionkit.mission.load import MissionFileError, load_mission
    from missionkit.onboard.config import load_onboard
    from missionkit.onboard.runtime import OnboardRuntime, RunLog
    from missionkit.sim.params import VesselError, load_vessel

    registry = Registry.discover()
    try:
        mission = load_mission(args.mission, registry)
    except MissionFileError as exc:
        print(exc, file=sys.stderr)
        print(f"missionkit run: {args.mission} has errors; not started", file=sys.stderr)
        return 1
    vessel = Path(args.vessel)
    config, diags, lines = load_onboard(vessel)
    if config is None:
        print(format_text(diags, {str(vessel): lines}), file=sys.stderr)
        print(f"missionkit run: {vessel} has errors; not started", file=sys.stderr)
        return 1
    try:  # the boat's model: the speed table and thrust balance the autopilot was tuned with
        model = load_vessel(vessel)
    except VesselError as exc:
        model = None
        print(f"missionkit run: warning: {vessel} has no usable vessel model ({exc}); the "
              "autopilot runs without its speed table and thrust balance", file=sys.stderr)
    folder = Path(config.log_dir) / time.strftime(f"{mission.name}-%Y%m%d-%H%M%S")
    runtime = OnboardRuntime(
        mission, config, registry, log=RunLog(folder), vessel_path=vessel, vessel=model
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
    print(f"missionkit run: {mission.name} running; log in {folder}", flush=True)
    done.wait(args.duration)
    runtime.stop()
    print("missionkit run: stopped (thrusters at zero)", flush=True)
    return 0
