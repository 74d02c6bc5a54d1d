"""End-to-end latency: an NMEA sentence on the INS socket -> the /Ctrl frame made from it.

Usage: .venv/bin/python benchmarks/bench_latency.py [--rate 100] [--count 10000] [--streams]
       [--floor-count N]

Starts a real mosquitto on a free loopback port, a TCP server standing in for the
serial server (one $GPFPD sentence per epoch at --rate Hz, a boat moving north at
1.5 m/s), `missionkit run` as a subprocess with the INS and broker addresses in a
vessel file, and a paho subscriber on /Ctrl. Send and arrival times are taken on this
process's clock (``perf_counter``, CLOCK_MONOTONIC on Linux).

**How a frame is matched with its sentence.** Every command's own fix, never "the
next frame that arrives": each sentence's content is unique (its GPS time of week
field, the epoch's time to the millisecond), and `missionkit run`'s run log already
writes a ``command`` record after each publish; that record carries the publish's
sequence number (``seq``, 1 for the run's first frame) and the INS's own time of the
fix the control step computed the command from (``fix_tow_s``, ``fix_utc_s``), plus
when that fix was received (``fix_rx_s``). The subscriber, connected before the
runtime starts, numbers the frames it receives in order (one TCP connection, QoS 0,
in order), so frame ``seq`` is the record ``seq``, checked frame by frame against the
values in the record (a frame whose speed/turn differ from its record's stops the
benchmark: the pairing would be wrong). Two figures: **per command**, the arrival of
the first frame computed from a fix minus the send time of that fix's sentence (every
command against its own fix); **per sentence**, the arrival of the first frame computed
from the sentence's fix or a newer one (a fix superseded by the next before a control
step read it has no command of its own; such sentences are counted and reported, and
a sentence nothing answered counts as infinitely late). Nothing is added to the /Ctrl
frame (its layout is the low-level controller's) and the runtime runs its production
path: the fields ride on the log record it already writes, after the publish. The same
records let a field engineer read the latency of a run at sea from its log and a
capture of the broker's traffic.

**The floor.** In the same run, before `missionkit run` starts, a separate Python
process publishes a small frame through paho (``loop_start``, as the runtime's MQTT
link does) at the same rate to the same mosquitto, stamped with its send time and a
sequence number; the same subscriber receives it: the bare paho -> mosquitto -> paho
round trip on loopback, after the same 2 s warm-up, printed beside the runtime's
figures.

Also reports the CPU time the `missionkit run` process (and its perception child
processes, if any) used per wall second, and the old "next frame after the sentence"
figure for comparison with earlier measurements.

With --streams the same `missionkit run` also reads a 1280x720 10 fps camera over
RTSP (GStreamer's RTSP server, tests/links/rtsp_server.py, run with Debian's
/usr/bin/python3) and VLP-16 lidar packets over UDP (a sender process replaying
rendered revolutions at 10 Hz), and runs the camera and lidar pipelines on them. The
two stand-ins run under SCHED_IDLE (`chrt --idle`; --sensor-nice N runs them at nice N
instead): on the boat the camera encodes and the lidar sends on their own hardware,
here they share the two cores with the system under test; the RTSP server's encoding
alone takes a good part of a core.
"""

from __future__ import annotations

import argparse
import bisect
import importlib.util
import json
import math
import os
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import paho.mqtt.client as mqtt

from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.state import NavState
from missionkit.links.mqtt_frames import FrameCodec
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

# The floor: paho in its own process, network thread started as MqttLink does, a
# frame of the send time and a sequence number; the first 2 s are a warm-up (the
# first few frames after a connection take 10-35 ms here), as for the runtime.
FLOOR_PUBLISHER = """
import struct, sys, time
import paho.mqtt.client as mqtt
port, rate, count = int(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
client = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id="latency-floor")
client.connect("127.0.0.1", port)
client.loop_start()
time.sleep(0.5)
period, t_next = 1.0 / rate, time.perf_counter()
for _ in range(count):
    while time.perf_counter() < t_next:
        time.sleep(max(0.0, t_next - time.perf_counter() - 0.0005))
    client.publish("/Floor", struct.pack("<dI", time.perf_counter(), _), qos=0)
    t_next += period
time.sleep(0.5)
client.disconnect()
client.loop_stop()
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
    """utime + stime of a process, in seconds (0 when it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def children(pid: int) -> list[int]:
    """Child processes of ``pid`` (the perception processes of `missionkit run`)."""
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(p) for p in text.split()]


def percentiles(values_ms: list[float]) -> str:
    lat = sorted(values_ms)
    n = len(lat)
    if n == 0:
        return "no samples"

    def p(q: float) -> float:
        return lat[min(n - 1, int(q * n))]

    def ms(v: float) -> str:
        return "inf" if math.isinf(v) else f"{v:.2f} ms"

    return (f"p50 {ms(p(0.5))}, p90 {ms(p(0.9))}, p99 {ms(p(0.99))}, max {ms(lat[-1])} "
            f"({n} samples)")


class Frames:
    """The subscriber: every message of a topic with its arrival time, in order."""

    def __init__(self, port: int, topics: tuple[str, ...]) -> None:
        self.arrivals: dict[str, list[tuple[float, bytes]]] = {t: [] for t in topics}
        self._subscribed = threading.Event()
        self.client = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id="latency-sub")
        self.client.on_message = self._on_message
        self.client.on_subscribe = lambda *_a: self._subscribed.set()
        self.client.connect("127.0.0.1", port)
        self.client.subscribe([(t, 0) for t in topics])
        self.client.loop_start()
        if not self._subscribed.wait(10.0):
            raise RuntimeError("the subscriber's SUBACK did not come")

    def _on_message(self, _c: object, _u: object, message: mqtt.MQTTMessage) -> None:
        self.arrivals[message.topic].append((time.perf_counter(), bytes(message.payload)))

    def stop(self) -> None:
        self.client.disconnect()
        self.client.loop_stop()


def measure_floor(port: int, rate: float, count: int,
                  frames: Frames) -> list[tuple[float, float]]:
    """The bare paho -> mosquitto -> paho latencies (ms) of ``count`` frames (after
    a 2 s warm-up), each with its send time (s after the first frame)."""
    warmup = int(2 * rate)
    subprocess.run([sys.executable, "-c", FLOOR_PUBLISHER, str(port), str(rate),
                    str(warmup + count)], check=True, timeout=count / rate + 60)
    out = []
    for t, payload in frames.arrivals["/Floor"]:
        sent, seq = struct.unpack("<dI", payload)
        if seq >= warmup:
            out.append(((t - sent) * 1000.0, seq / rate))
    if len(out) != count:
        print(f"floor: {count - len(out)} of {count} frames lost")
    return out


def command_records(log_dir: Path) -> list[dict[str, object]]:
    """The run log's ``command`` records (one per /Ctrl publish), in order."""
    (log,) = list(log_dir.glob("*/log.jsonl"))
    records = []
    with log.open(encoding="utf-8") as fh:
        for line in fh:
            if '"kind": "command"' in line:
                records.append(json.loads(line))
    return records


def pair(sent: dict[float, float], frames: list[tuple[float, bytes]],
         records: list[dict[str, object]]) -> dict[str, list[float]]:
    """Latencies in ms: ``command`` - each fix's first command against that fix's
    sentence; ``sentence`` - each sentence against the first command computed from it
    or from a newer fix (a sentence whose fix was superseded before a step read it);
    ``inside`` - fix received -> publish returned, inside the runtime; ``skipped`` -
    one entry per sentence no command was computed from."""
    codec = FrameCodec()
    first: dict[float, float] = {}
    inside: list[float] = []
    seen_tow: list[float] = []  # running newest fix over the publishes, and its arrival
    seen_at: list[float] = []
    for rec in records:
        seq = int(rec["seq"])  # type: ignore[call-overload]
        if seq > len(frames):  # published as the runtime stopped, after the subscriber
            continue
        arrival, payload = frames[seq - 1]
        got = codec.decode_ctrl(payload)
        want = rec["values"]
        assert isinstance(want, list)
        if abs(got.speed - want[0]) > 2e-4 or abs(got.turn - want[1]) > 2e-4:
            raise SystemExit(f"frame {seq} ({got.speed:.4f}, {got.turn:.4f}) is not its "
                             f"record's {want}: frames and records out of step")
        tow = rec.get("fix_tow_s")
        if tow is None:
            continue
        key = round(float(tow), 3)  # type: ignore[arg-type]
        if key in first:  # a second step on the same fix (a watchdog or GCS wake)
            continue
        first[key] = arrival
        if not seen_tow or key > seen_tow[-1]:
            seen_tow.append(key)
            seen_at.append(arrival)
        if key in sent:
            inside.append((float(rec["t_s"]) - float(rec["fix_rx_s"])) * 1000.0)  # type: ignore[arg-type]
    command = [(first[key] - t) * 1000.0 for key, t in sent.items() if key in first]
    t0 = min(sent.values())
    when = [t - t0 for key, t in sent.items() if key in first]
    sentence = []
    for key, t in sent.items():
        i = bisect.bisect_left(seen_tow, key)
        sentence.append((seen_at[i] - t) * 1000.0 if i < len(seen_at) else math.inf)
    skipped = [1.0 for key in sent if key not in first]
    return {"command": command, "sentence": sentence, "inside": inside, "skipped": skipped,
            "when": when}


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rate", type=float, default=100.0, help="NMEA epochs per second")
    parser.add_argument("--count", type=int, default=10000, help="epochs measured")
    parser.add_argument("--floor-count", type=int, default=None,
                        help="frames of the bare broker round trip (default: --count)")
    parser.add_argument("--streams", action="store_true", help="camera and lidar streams too")
    parser.add_argument("--sensor-nice", type=int, default=None,
                        help="run the camera and lidar stand-ins at this niceness "
                             "(default: SCHED_IDLE, as other hardware would be)")
    parser.add_argument("--worst", type=int, default=0,
                        help="also list the N slowest commands with their send time")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="mk-latency-"))
    broker = load_broker()(tmp)
    broker.start()
    helpers: list[subprocess.Popen[str]] = []
    try:
        return measure(args, tmp, broker, helpers)
    finally:  # also after a failure: no mosquitto, sender or runtime left behind
        for helper in helpers:
            if helper.poll() is None:
                helper.kill()
                helper.wait(10)
        broker.stop()


def measure(args: argparse.Namespace, tmp: Path, broker: Any,
            helpers: list[subprocess.Popen[str]]) -> int:
    frames = Frames(broker.port, ("/Ctrl", "/Floor"))
    floor = measure_floor(broker.port, args.rate, args.floor_count or args.count, frames)
    server = socket.create_server(("127.0.0.1", 0))
    ins_port = server.getsockname()[1]
    (tmp / "m.yaml").write_text(MISSION)
    sensors = ""
    if args.streams:
        rtsp_port, lidar_port = free_port(socket.SOCK_STREAM), free_port(socket.SOCK_DGRAM)
        nice = (["chrt", "--idle", "0"] if args.sensor_nice is None
                else ["nice", "-n", str(args.sensor_nice)])
        helpers.append(subprocess.Popen(
            [*nice, "/usr/bin/python3", str(ROOT / "tests/links/rtsp_server.py"), "--port",
             str(rtsp_port), "--width", "1280", "--height", "720", "--fps", "10",
             "--source", "ball", "--lifetime-s", "900"],
            stdout=subprocess.PIPE, text=True,
        ))
        assert helpers[-1].stdout is not None and "READY" in helpers[-1].stdout.readline()
        helpers.append(subprocess.Popen(
            [*nice, sys.executable, "-c", LIDAR_SENDER, str(lidar_port)], text=True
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
    proc = subprocess.Popen(
        [sys.executable, "-m", "missionkit", "run", str(tmp / "m.yaml"),
         "--vessel", str(tmp / "vessel.yaml")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    helpers.append(proc)
    server.settimeout(20.0)
    conn, _ = server.accept()
    conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    frame = LocalFrame(22.0185, 113.7120)
    writer = NmeaWriter(NmeaWriterConfig())
    warmup = int(2 * args.rate)
    sent: dict[float, float] = {}  # the sentence's GPS time of week -> its send time
    period = 1.0 / args.rate
    t_next = time.perf_counter()
    cpu0 = wall0 = cpu_kids0 = 0.0
    kids: list[int] = []
    for k in range(warmup + args.count):
        t = k * period
        nav = NavState(t_s=t, x_m=1.5 * t, y_m=0.3 * math.sin(t / 5), heading_rad=0.0,
                       course_rad=0.0, sog_mps=1.5)
        data = writer.encode(fix_from_nav_state(nav, frame), ("FPD",))
        tow = round(writer.gps_time(t)[1], 3)
        while time.perf_counter() < t_next:
            time.sleep(max(0.0, t_next - time.perf_counter() - 0.0005))
        if k == warmup:
            kids = children(proc.pid)
            cpu0, wall0 = sum(map(cpu_seconds, [proc.pid, *kids])), time.perf_counter()
            cpu_kids0 = sum(map(cpu_seconds, kids))
        stamp = time.perf_counter()
        conn.sendall(data)
        if k >= warmup:
            sent[tow] = stamp
        t_next += period
    time.sleep(0.5)
    cpu_kids = sum(map(cpu_seconds, kids)) - cpu_kids0
    cpu = sum(map(cpu_seconds, [proc.pid, *kids])) - cpu0
    wall = time.perf_counter() - wall0
    proc.terminate()
    _, err = proc.communicate(timeout=30)
    for helper in helpers[:-1]:
        helper.terminate()
        helper.wait(10)
    frames.stop()
    ctrl = frames.arrivals["/Ctrl"]
    records = command_records(tmp / "runs")
    lat = pair(sent, ctrl, records)
    print(f"NMEA sentence -> /Ctrl frame through mosquitto, {args.rate:g} Hz: {len(sent)} "
          f"sentences, {len(ctrl)} frames, {len(records)} command records; "
          f"{len(lat['skipped'])} sentences superseded by a newer fix before a step read them")
    print(f"per command (its own fix): {percentiles(lat['command'])}")
    print(f"per sentence (first command from it or a newer fix): "
          f"{percentiles(lat['sentence'])}")
    print(f"broker floor:        {percentiles([v for v, _ in floor])}  (paho -> mosquitto -> paho, "
          f"another process, same rate)")
    print(f"inside the runtime:  {percentiles(lat['inside'])}  (fix received -> publish "
          "returned, runtime clock)")
    if args.worst:
        slow = sorted(zip(lat["command"], lat["when"], strict=True), reverse=True)
        print("slowest: " + ", ".join(f"{v:.1f} ms at {w:.3f} s" for v, w in
                                      slow[: args.worst]))
        print("slowest of the floor: " + ", ".join(
            f"{v:.1f} ms at {w:.3f} s" for v, w in sorted(floor, reverse=True)[: args.worst]))
    arrivals = [t for t, _ in ctrl]  # the old pairing, for comparison with older figures
    old = []
    for s in sorted(sent.values()):
        i = bisect.bisect_left(arrivals, s)
        if i < len(arrivals):
            old.append((arrivals[i] - s) * 1000.0)
    print(f"old 'next frame':    {percentiles(old)}")
    streams = " with camera (720p 10 fps) and lidar (10 Hz) streams" if args.streams else ""
    if args.streams:  # show that perception ran: the tracks it handed the engine
        logs = list((tmp / "runs").glob("*/log.jsonl"))
        n_tracks = sum(line.count('"kind": "tracks"') for f in logs for line in f.open())
        print(f"perception: {n_tracks} control steps had tracks from the streams")
    print(f"missionkit run CPU: {100 * cpu / wall:.1f} % of one core at {args.rate:g} Hz"
          f"{streams} ({100 * cpu_kids / wall:.1f} % in {len(kids)} child processes)")
    if len(lat["command"]) < len(sent) // 2:
        print(err[-3000:], file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
