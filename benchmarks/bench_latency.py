"""End-to-end latency: an NMEA sentence on the INS socket -> the matching /Ctrl frame.

Usage: .venv/bin/python benchmarks/bench_latency.py [--rate 100] [--count 10000] [--streams]

Starts a real mosquitto on a free loopback port, a TCP server standing in for the
serial server (one $GPFPD sentence per epoch at --rate Hz, a boat moving north at
1.5 m/s), `missionkit run` as a subprocess with the INS and broker addresses in a
vessel file, and a paho subscriber on /Ctrl. Each sentence's send time and each
frame's arrival are taken on this process's clock; a sentence is answered by the
first frame that arrives after it (the runtime makes one frame per fix).
Also reports the CPU time the `missionkit run` process used per wall second.

With --streams the same `missionkit run` also reads a 1280x720 10 fps camera over
RTSP (GStreamer's RTSP server, tests/links/rtsp_server.py, run with Debian's
/usr/bin/python3) and VLP-16 lidar packets over UDP (a sender process replaying
rendered revolutions at 10 Hz), and runs the camera and lidar pipelines on them.
"""

from __future__ import annotations

import argparse
import bisect
import importlib.util
import math
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import paho.mqtt.client as mqtt

from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.state import NavState
from missionkit.links.nmea_out import NmeaWriter, NmeaWriterConfig, fix_from_nav_state

ROOT = Path(__file__).resolve().parents[1]
MISSION = """\
version: 1
mission: latency
description: follow a long line north (never finishes during the benchmark)
origin: {lat: 22.0185, lon: 113.7120}
initial: go
states:
  go:
    description: follow
    action: {follow_path: {waypoints: [{x: 0, y: 0}, {x: 5000, y: 0}]}}
    final: true
"""


LIDAR_SENDER = """
import socket, sys, time
import numpy as np
from missionkit.sim.render_lidar import BallTarget, LidarPose, SyntheticLidar, render_vlp16_packets
port = int(sys.argv[1])
rev = render_vlp16_packets(SyntheticLidar(), LidarPose(), [BallTarget(12.0, 3.0, 1.0)],
                           np.random.default_rng(0), revolutions=1.0)
sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
t = time.monotonic()
while True:
    for i, packet in enumerate(rev):
        sock.sendto(packet, ("127.0.0.1", port))
        time.sleep(max(0.0, t + 0.1 * (i + 1) / len(rev) - time.monotonic()))
    t += 0.1
"""


def free_port(kind: int) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def load_broker() -> type:
    spec = importlib.util.spec_from_file_location(
        "_links_conftest", ROOT / "tests" / "links" / "conftest.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.Broker  # type: ignore[no-any-return]


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / 100.0  # utime + stime, in clock ticks


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rate", type=float, default=100.0, help="NMEA epochs per second")
    parser.add_argument("--count", type=int, default=10000, help="epochs measured")
    parser.add_argument("--streams", action="store_true", help="camera and lidar streams too")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="mk-latency-"))
    broker = load_broker()(tmp)
    broker.start()
    server = socket.create_server(("127.0.0.1", 0))
    ins_port = server.getsockname()[1]
    (tmp / "m.yaml").write_text(MISSION)
    helpers: list[subprocess.Popen[str]] = []
    sensors = ""
    if args.streams:
        rtsp_port, lidar_port = free_port(socket.SOCK_STREAM), free_port(socket.SOCK_DGRAM)
        helpers.append(subprocess.Popen(
            ["/usr/bin/python3", str(ROOT / "tests/links/rtsp_server.py"), "--port",
             str(rtsp_port), "--width", "1280", "--height", "720", "--fps", "10",
             "--source", "ball", "--lifetime-s", "900"],
            stdout=subprocess.PIPE, text=True,
        ))
        assert helpers[-1].stdout is not None and "READY" in helpers[-1].stdout.readline()
        helpers.append(subprocess.Popen(
            [sys.executable, "-c", LIDAR_SENDER, str(lidar_port)], text=True
        ))
        sensors = (
            f"  sensors: {{camera_url: 'rtsp://127.0.0.1:{rtsp_port}/test', "
            f"lidar_port: {lidar_port}, lidar_host: 127.0.0.1}}\n"
        )
    # the shipped boat's model with this benchmark's own `onboard:` section
    shipped = (ROOT / "vessels" / "iivc_catamaran.yaml").read_text()
    model = shipped[: shipped.index("\nonboard:")] if "\nonboard:" in shipped else shipped
    (tmp / "vessel.yaml").write_text(
        model + f"\nonboard:\n  ins: {{port: {ins_port}}}\n" + sensors +
        f"  mqtt: {{port: {broker.port}, client_id: mk-latency}}\n"
        "  gcs: {endpoint: 'udpin:127.0.0.1:0'}\n"
        "  require_arming: false\n"
        f"  failsafe: {{control_period_s: 0.1}}\n  log_dir: {tmp / 'runs'}\n"
    )
    arrivals: list[float] = []
    sub = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id="latency-sub")
    sub.on_message = lambda _c, _u, _m: arrivals.append(time.perf_counter())
    sub.connect("127.0.0.1", broker.port)
    sub.subscribe("/Ctrl", qos=0)
    sub.loop_start()
    proc = subprocess.Popen(
        [sys.executable, "-m", "missionkit", "run", str(tmp / "m.yaml"),
         "--vessel", str(tmp / "vessel.yaml")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    server.settimeout(20.0)
    conn, _ = server.accept()
    conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    frame = LocalFrame(22.0185, 113.7120)
    writer = NmeaWriter(NmeaWriterConfig())
    warmup = int(2 * args.rate)
    sent: list[float] = []
    period = 1.0 / args.rate
    t_next = time.perf_counter()
    cpu0 = wall0 = 0.0
    for k in range(warmup + args.count):
        t = k * period
        nav = NavState(t_s=t, x_m=1.5 * t, y_m=0.3 * math.sin(t / 5), heading_rad=0.0,
                       course_rad=0.0, sog_mps=1.5)
        data = writer.encode(fix_from_nav_state(nav, frame), ("FPD",))
        while time.perf_counter() < t_next:
            time.sleep(max(0.0, t_next - time.perf_counter() - 0.0005))
        if k == warmup:
            cpu0, wall0 = cpu_seconds(proc.pid), time.perf_counter()
            arrivals.clear()
        if k >= warmup:
            sent.append(time.perf_counter())
        conn.sendall(data)
        t_next += period
    time.sleep(0.5)
    cpu = cpu_seconds(proc.pid) - cpu0
    wall = time.perf_counter() - wall0
    proc.terminate()
    proc.communicate(timeout=15)
    for helper in helpers:
        helper.terminate()
        helper.wait(10)
    sub.loop_stop()
    broker.stop()
    # Each sentence is answered by the first frame that arrives after it was sent
    # (frames come at the sentence rate with latencies far below the period).
    lat = []
    for s in sent:
        i = bisect.bisect_left(arrivals, s)
        if i < len(arrivals):
            lat.append((arrivals[i] - s) * 1000.0)
    lat.sort()
    n = len(lat)
    p = lambda q: lat[min(n - 1, int(q * n))]  # noqa: E731
    print(f"NMEA sentence -> /Ctrl frame through mosquitto, {args.rate:g} Hz, {n} epochs "
          f"({len(arrivals)} frames for {len(sent)} sentences)")
    print(f"latency: p50 {statistics.median(lat):.2f} ms, p90 {p(0.9):.2f} ms, "
          f"p99 {p(0.99):.2f} ms, max {lat[-1]:.1f} ms")
    streams = " with camera (720p 10 fps) and lidar (10 Hz) streams" if args.streams else ""
    if args.streams:  # show that perception ran: the tracks it handed the engine
        logs = list((tmp / "runs").glob("*/log.jsonl"))
        n_tracks = sum(line.count('"kind": "tracks"') for f in logs for line in f.open())
        print(f"perception: {n_tracks} control steps had tracks from the streams")
    print(f"missionkit run CPU: {100 * cpu / wall:.1f} % of one core at {args.rate:g} Hz"
          f"{streams}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
