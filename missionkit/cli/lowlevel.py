"""`missionkit lowlevel-sim`: run the emulated embedded computer of the boat.

Only argparse is imported at module level (``missionkit validate`` stays fast); the
simulator, paho and the emulator are imported by the handler.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

DEFAULT_VESSEL = "vessels/iivc_catamaran.yaml"


def register(subparsers: Any) -> None:
    """Add the ``lowlevel-sim`` subcommand to the ``missionkit`` parser."""
    p = subparsers.add_parser(
        "lowlevel-sim",
        help="emulate the boat's embedded computer: MQTT /Ctrl, /Diff in, NMEA over TCP out",
        description="Run the simulated boat on the wall clock behind the interfaces of its "
        "embedded computer: /Ctrl and /Diff from an MQTT broker, the remote-control mode "
        "and battery published, the INS served as NMEA on a TCP port. Runs until SIGINT "
        "or SIGTERM, then stops the thrusters and closes. See docs/lowlevel-sim.md.",
    )
    p.add_argument(
        "--broker", metavar="HOST:PORT", default=None, help="MQTT broker (default 127.0.0.1:1883)"
    )
    p.add_argument(
        "--nmea-port",
        metavar="N",
        type=int,
        default=None,
        help="TCP port of the NMEA server (default 4001; 0: any free port)",
    )
    p.add_argument(
        "--vessel",
        metavar="V",
        default=DEFAULT_VESSEL,
        help=f"vessel file (default {DEFAULT_VESSEL})",
    )
    p.add_argument(
        "--world",
        metavar="W",
        default=None,
        help="world file (default worlds/iivc.yaml, else worlds/calm.yaml)",
    )
    p.add_argument(
        "--origin",
        metavar="LAT,LON",
        default=None,
        help="origin of the local frame, degrees (default: the mission's, else 22.0185,113.7120)",
    )
    p.add_argument(
        "--mission", metavar="M", default=None, help="take the origin from this mission file"
    )
    p.add_argument("--seed", metavar="N", type=int, default=0, help="seed (default 0)")
    p.add_argument(
        "--config",
        metavar="FILE",
        default=None,
        help="settings file (YAML, fields of LowLevelSimConfig); options win",
    )
    p.add_argument(
        "--nmea",
        metavar="TYPES",
        default=None,
        help="sentences per epoch, comma-separated (default FPD; e.g. GGA,RMC,VTG,HDT)",
    )
    p.add_argument(
        "--nmea-rate",
        metavar="HZ",
        type=float,
        default=None,
        help="NMEA epochs per second (default 10)",
    )
    p.add_argument(
        "--timeout",
        metavar="S",
        type=float,
        default=None,
        help="stop the thrusters after S s without a command (default 0.5)",
    )
    p.add_argument(
        "--radar-port",
        metavar="N",
        type=int,
        default=None,
        help="serve radar target lists of the world's balls on this TCP port (default off)",
    )
    p.add_argument(
        "--lidar-port",
        metavar="N",
        type=int,
        default=None,
        help="send VLP-16 lidar packets to this UDP port on 127.0.0.1 (default off; "
        "the sensor's is 2368)",
    )
    p.add_argument(
        "--camera-port",
        metavar="N",
        type=int,
        default=None,
        help="serve the synthetic camera over RTSP on this TCP port, at "
        "rtsp://127.0.0.1:N/camera (default off; 0: any free port; needs GStreamer's RTSP "
        "server, see docs/lowlevel-sim.md)",
    )
    p.add_argument(
        "--time-scale",
        metavar="X",
        type=float,
        default=1.0,
        help="simulated seconds per wall second (default 1)",
    )
    p.add_argument(
        "--duration",
        metavar="S",
        type=float,
        default=None,
        help="stop by itself after S wall seconds",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="print the start line only")
    p.set_defaults(func=cmd_lowlevel_sim)


def _host_port(text: str) -> tuple[str, int]:
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ValueError(f"--broker {text!r} must be HOST:PORT")
    return host, int(port)


def _lat_lon(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        lat, lon = (float(p) for p in parts)
    except ValueError:
        raise ValueError(f"--origin {text!r} must be LAT,LON in degrees") from None
    return lat, lon


def _settings(args: argparse.Namespace) -> Any:
    from missionkit.lowlevel.config import load_lowlevel_config, make_config

    fields: dict[str, Any] = {
        "nmea_port": args.nmea_port,
        "nmea_rate_hz": args.nmea_rate,
        "command_timeout_s": args.timeout,
        "radar_port": args.radar_port,
        "lidar_port": args.lidar_port,
        "camera_port": args.camera_port,
    }
    if args.broker is not None:
        fields["broker_host"], fields["broker_port"] = _host_port(args.broker)
    if args.nmea is not None:
        fields["nmea_sentences"] = tuple(t.strip() for t in args.nmea.split(",") if t.strip())
    origin = None
    if args.origin is not None:
        origin = _lat_lon(args.origin)
    elif args.mission is not None:
        from missionkit.lowlevel.config import LowLevelSimError
        from missionkit.simrun.run import SimRunError, load_mission

        try:
            spec = load_mission(args.mission).origin
        except SimRunError as exc:
            raise LowLevelSimError(str(exc)) from None
        origin = (spec.lat, spec.lon)
        fields["origin_alt_m"] = spec.alt
    if origin is not None:
        fields["origin_lat_deg"], fields["origin_lon_deg"] = origin
    if args.config is not None:
        return load_lowlevel_config(args.config, **fields)
    return make_config(**fields)


def _ball_count(objects: Any) -> str:
    """``4 balls: 2 black, 2 yellow`` (or ``no balls``)."""
    from collections import Counter

    if not objects:
        return "no balls"
    colours = Counter(str(o.colour) for o in objects)
    return f"{len(objects)} balls: " + ", ".join(f"{n} {c}" for c, n in sorted(colours.items()))


def _objects(world: Any, args: argparse.Namespace) -> tuple[Any, ...]:
    """The world's balls for this seed: the hand-placed ones and a layout's, which is
    drawn around the mission's course as ``missionkit sim`` draws it.

    Raises:
        WorldError: The world has a layout and no ``--mission`` was given, or the layout
            cannot be drawn.
    """
    from missionkit.sim import WorldError
    from missionkit.sim.layout import resolve_objects

    mission = None
    if world.layout is not None and args.mission is None:
        raise WorldError(f"world {world.name}: its balls are laid out around a mission's "
                         "course: give the mission with --mission M")
    if args.mission is not None:
        from missionkit.simrun.run import load_mission

        mission = load_mission(args.mission)
    return resolve_objects(world, mission, args.seed)


def cmd_lowlevel_sim(args: argparse.Namespace) -> int:
    """Handler of ``missionkit lowlevel-sim``; 0 after a clean stop, 1 if it cannot run."""
    import signal
    import threading
    import time
    from pathlib import Path

    import numpy as np

    from missionkit.cli.sim import default_world
    from missionkit.lowlevel.config import LowLevelSimError
    from missionkit.lowlevel.emulator import LowLevelEmulator
    from missionkit.lowlevel.sensors import balls_from_objects
    from missionkit.sim import Simulator, VesselError, WorldError, load_vessel, load_world
    from missionkit.simrun.run import SimRunError

    try:
        config = _settings(args)
        world_path = args.world or default_world()
        world = load_world(world_path)
        objects = _objects(world, args)
        simulator = Simulator(load_vessel(args.vessel), world, seed=args.seed)
        emulator = LowLevelEmulator(
            simulator,
            config,
            time_scale=args.time_scale,
            balls=balls_from_objects([o.model_dump() for o in objects], world_path),
            rng=np.random.default_rng([args.seed, 1]),  # sensors: apart from the boat's
            perception_path=Path(args.vessel),
        )
        emulator.start()
    except (ValueError, LowLevelSimError, VesselError, WorldError, SimRunError) as exc:
        print(f"missionkit lowlevel-sim: {exc}", file=sys.stderr)
        return 1
    done = threading.Event()

    def on_signal(signum: int, frame: object) -> None:
        done.set()

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    c = config
    print(
        f"lowlevel-sim: NMEA {','.join(c.nmea_sentences)} at {c.nmea_rate_hz:g} Hz on "
        f"tcp://{c.nmea_host}:{emulator.nmea_port}; MQTT {c.broker_host}:{c.broker_port} "
        f"({c.ctrl_topic}, {c.diff_topic} in; {c.mode_topic}, {c.thrusters_topic} out); "
        f"origin {c.origin_lat_deg:.7f},{c.origin_lon_deg:.7f}; world {world_path} "
        f"({_ball_count(objects)})"
        + (
            f"; radar on tcp://{c.radar_host}:{emulator.radar_port}"
            if c.radar_port is not None
            else ""
        )
        + (f"; lidar to udp://{c.lidar_host}:{c.lidar_port}" if c.lidar_port is not None else "")
        + (
            f"; camera {c.camera_width_px}x{c.camera_height_px} at {c.camera_fps:g} fps on "
            f"{emulator.camera.url}"
            if emulator.camera is not None
            else ""
        ),
        flush=True,
    )
    start_s = time.monotonic()
    next_report_s = start_s + 10.0
    try:
        while not done.wait(0.2):
            now_s = time.monotonic()
            if args.duration is not None and now_s - start_s >= args.duration:
                break
            if not args.quiet and now_s >= next_report_s:
                next_report_s += 10.0
                s = emulator.status
                print(
                    f"t={s.t_s:.1f} s mode={s.mode.name.lower()} thrusters="
                    f"({s.thrusters[0]:+.2f}, {s.thrusters[1]:+.2f}) mqtt="
                    f"{'up' if s.mqtt_connected else 'down'} nmea_clients={s.nmea_clients}",
                    flush=True,
                )
    finally:
        emulator.stop()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if not args.quiet:
        counts = emulator.status.counts
        print(f"lowlevel-sim: stopped, thrusters zero; counts {counts}", flush=True)
    return 0
