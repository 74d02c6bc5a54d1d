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
    p.add_argument("--ins", metavar="HOST:PORT", default=None,
                   help="the INS's TCP server instead of the vessel file's `onboard.ins` "
                   "(e.g. 127.0.0.1:4001 for `missionkit lowlevel-sim` on this computer)")
    p.add_argument("--broker", metavar="HOST:PORT", default=None,
                   help="the MQTT broker instead of the vessel file's `onboard.mqtt`")
    p.add_argument("--gcs", metavar="ENDPOINT", default=None,
                   help="pymavlink endpoint of the ground-station link instead of "
                   "`onboard.gcs.endpoint` (e.g. udpin:127.0.0.1:14550)")
    p.add_argument("--camera", metavar="URL", default=None,
                   help="RTSP URL of the camera instead of `onboard.sensors.camera_url`")
    p.add_argument("--lidar", metavar="[HOST:]PORT", default=None,
                   help="UDP port of the lidar (and the address to bind, default the "
                   "file's) instead of `onboard.sensors.lidar_port`")
    p.add_argument("--radar", metavar="HOST:PORT", default=None,
                   help="TCP server of the radar instead of `onboard.sensors.radar_*`")
    p.add_argument("--log-dir", metavar="DIR", default=None,
                   help="where the run's log folder goes instead of `onboard.log_dir`")
    p.add_argument("--time-scale", metavar="X", type=float, default=1.0,
                   help="run the mission's clock X times faster than the wall clock, to "
                   "match `missionkit lowlevel-sim --time-scale X` (software in the loop "
                   "only; default 1)")
    p.set_defaults(func=run)


def _host_port(text: str, flag: str) -> tuple[str, int]:
    """``HOST:PORT`` (or ``:PORT``, loopback) of a command-line flag."""
    host, sep, port = text.rpartition(":")
    if not sep or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ValueError(f"{flag} {text!r}: give HOST:PORT, e.g. 127.0.0.1:4001")
    return host or "127.0.0.1", int(port)


def overridden(config: Any, args: argparse.Namespace) -> Any:
    """The vessel file's onboard config with the command line's addresses.

    Raises:
        ValueError: A malformed ``--ins``, ``--broker``, ``--lidar`` or ``--radar``.
    """
    if args.ins is not None:
        host, port = _host_port(args.ins, "--ins")
        config = config.model_copy(update={"ins": config.ins.model_copy(
            update={"host": host, "port": port})})
    if args.broker is not None:
        host, port = _host_port(args.broker, "--broker")
        config = config.model_copy(update={"mqtt": config.mqtt.model_copy(
            update={"host": host, "port": port})})
    if args.gcs is not None:
        config = config.model_copy(update={"gcs": config.gcs.model_copy(
            update={"endpoint": args.gcs})})
    sensors: dict[str, Any] = {}
    if args.camera is not None:
        sensors["camera_url"] = args.camera
    if args.lidar is not None:
        if ":" in args.lidar:
            sensors["lidar_host"], sensors["lidar_port"] = _host_port(args.lidar, "--lidar")
        else:  # a bare port: bound on the file's address (all interfaces by default)
            sensors["lidar_port"] = _host_port(f":{args.lidar}", "--lidar")[1]
    if args.radar is not None:
        sensors["radar_host"], sensors["radar_port"] = _host_port(args.radar, "--radar")
    if sensors:
        config = config.model_copy(update={"sensors": config.sensors.model_copy(update=sensors)})
    if args.log_dir is not None:
        config = config.model_copy(update={"log_dir": args.log_dir})
    return config


def run(args: argparse.Namespace) -> int:
    import signal
    import sys
    import threading
    import time
    from pathlib import Path

    from missionkit.engine.registry import Registry
    from missionkit.mission.diagnostics import format_text
    from missionkit.mission.load import MissionFileError, load_mission
    from missionkit.onboard.clock import run_clock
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
    try:
        config = overridden(config, args)
        if not (args.time_scale > 0.0 and args.time_scale <= 100.0):
            raise ValueError(f"--time-scale {args.time_scale:g}: give a factor in (0, 100]")
    except ValueError as exc:
        print(f"missionkit run: {exc}; not started", file=sys.stderr)
        return 1
    try:  # the boat's model: the speed table and thrust balance the autopilot was tuned with
        model = load_vessel(vessel)
    except VesselError as exc:
        model = None
        print(f"missionkit run: warning: {vessel} has no usable vessel model ({exc}); the "
              "autopilot runs without its speed table and thrust balance", file=sys.stderr)
    folder = Path(config.log_dir) / time.strftime(f"{mission.name}-%Y%m%d-%H%M%S")
    log = RunLog(folder)
    # what `missionkit score` and `report` read of the run folder besides the log
    log.run_folder.files = {"mission": str(Path(args.mission).resolve()),
                            "vessel": str(vessel.resolve())}
    if model is not None:
        log.run_folder.hull = (model.length_m, model.beam_m)
    runtime = OnboardRuntime(mission, config, registry, log=log, vessel_path=vessel,
                             vessel=model, clock=run_clock(args.time_scale))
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
