"""Low-level emulator benchmarks: command latency, NMEA timing, CPU load, top speed.

Usage (from the repository root):

    .venv/bin/python benchmarks/bench_lowlevel.py               # all, 10 s live runs
    .venv/bin/python benchmarks/bench_lowlevel.py --seconds 30

- command latency: ``MqttLink.publish_ctrl`` at 10 Hz through a private mosquitto (free
  port on 127.0.0.1); "heard" is the emulator's ``receive`` call, "applied" the first
  physics step that uses the command (steps are 50 ms apart);
- NMEA timing: a TCP client timestamps each ``$GPFPD`` epoch; interval mean and
  deviation from 100 ms;
- CPU: process time over wall time of the live run at real time (paho, servers and the
  20 Hz physics together), without and with the lidar feed;
- top speed: simulated seconds per wall second when stepping in-process
  (``advance_to``, no sockets), NMEA only and with radar + lidar rendering.
"""

from __future__ import annotations

import argparse
import itertools
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from missionkit.links.mqtt_frames import CtrlFrame  # noqa: E402
from missionkit.links.mqtt_link import MqttLink, MqttLinkConfig  # noqa: E402
from missionkit.lowlevel.config import make_config  # noqa: E402
from missionkit.lowlevel.core import EmbeddedController  # noqa: E402
from missionkit.lowlevel.emulator import LowLevelEmulator  # noqa: E402
from missionkit.lowlevel.sensors import balls_from_objects  # noqa: E402
from missionkit.sim import Simulator, load_vessel, load_world  # noqa: E402

BALLS = balls_from_objects([{"x_m": 20.0, "y_m": 0.0}, {"x_m": 35.0, "y_m": -10.0}])


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def make_sim() -> Simulator:
    return Simulator(load_vessel("vessels/iivc_catamaran.yaml"), load_world("worlds/iivc.yaml"), 1)


def pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


class Probe(LowLevelEmulator):
    """The emulator, noting when each /Ctrl is heard and first applied."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.heard: list[tuple[float, float]] = []  # (speed, wall time)
        self.applied: dict[float, float] = {}

    def receive(self, topic: str, payload: bytes) -> str:
        now = time.monotonic()
        result = super().receive(topic, payload)
        if result == "ctrl":
            self.heard.append((self.codec.decode_ctrl(payload).speed, now))
        return result

    def _step_locked(self) -> None:
        super()._step_locked()
        left, right = self._applied
        key = round((left + right) / 2.0, 4)
        self.applied.setdefault(key, time.monotonic())


def live_run(broker_port: int, seconds: float, lidar: bool) -> dict[str, float]:
    udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    udp.bind(("127.0.0.1", 0))
    config = make_config(
        broker_port=broker_port,
        nmea_port=0,
        lidar_port=udp.getsockname()[1] if lidar else None,
    )
    emu = Probe(make_sim(), config, balls=BALLS)
    emu.start()
    emu.wait_connected(5.0)
    link = MqttLink(MqttLinkConfig(host="127.0.0.1", port=broker_port, client_id="bench"))
    link.start()
    link.wait_connected(5.0)
    epochs: list[float] = []
    stop = threading.Event()

    def read_nmea() -> None:
        with socket.create_connection(("127.0.0.1", emu.nmea_port), timeout=1.0) as sock:
            while not stop.is_set():
                try:
                    chunk = sock.recv(4096)
                except TimeoutError:
                    continue
                if not chunk:
                    return
                epochs.extend([time.monotonic()] * chunk.count(b"$GPFPD"))

    def drain_udp() -> None:
        udp.settimeout(0.2)
        while not stop.is_set():
            try:
                udp.recv(2048)
            except TimeoutError:
                continue
            except OSError:
                return

    readers = [threading.Thread(target=read_nmea), threading.Thread(target=drain_udp)]
    for reader in readers:
        reader.start()
    sent: dict[float, float] = {}
    cpu0, wall0 = time.process_time(), time.monotonic()
    n = round(seconds * 10)
    for k in range(n):
        # distinct speeds so each command can be told apart when applied
        speed = round(0.2 + 0.5 * k / n, 4)
        sent[speed] = time.monotonic()
        link.publish_ctrl(speed=speed, turn=0.0)
        time.sleep(max(0.0, wall0 + 0.1 * (k + 1) - time.monotonic()))
    cpu = (time.process_time() - cpu0) / (time.monotonic() - wall0)
    stop.set()
    link.stop()
    emu.stop()
    for reader in readers:
        reader.join(2.0)
    udp.close()
    heard = [t - sent[round(s, 4)] for s, t in emu.heard if round(s, 4) in sent]
    applied = [emu.applied[s] - sent[s] for s in sent if s in emu.applied]
    gaps = [b - a for a, b in itertools.pairwise(epochs)]
    return {
        "commands": len(sent),
        "heard": len(heard),
        "heard_p50_ms": 1000 * statistics.median(heard),
        "heard_p99_ms": 1000 * pct(heard, 0.99),
        "applied_p50_ms": 1000 * statistics.median(applied),
        "applied_max_ms": 1000 * max(applied),
        "epochs": len(epochs),
        "gap_mean_ms": 1000 * statistics.fmean(gaps),
        "gap_dev_p99_ms": 1000 * pct([abs(g - 0.1) for g in gaps], 0.99),
        "cpu_fraction": cpu,
    }


def top_speed(radar_lidar: bool, sim_seconds: float) -> float:
    config = make_config(
        radar_port=0 if radar_lidar else None, lidar_port=2368 if radar_lidar else None
    )
    ctl = EmbeddedController(make_sim(), config, BALLS)
    payload = ctl.codec.encode_ctrl(CtrlFrame(0.5, 0.1))
    start = time.perf_counter()
    t = 0.0
    while t < sim_seconds:
        ctl.receive("/Ctrl", payload)
        t += 0.1
        ctl.advance_to(t)
    return sim_seconds / (time.perf_counter() - start)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="length of each live run")
    args = parser.parse_args()
    print(f"top speed, NMEA only: {top_speed(False, 120.0):.0f}x real time (in-process)")
    print(f"top speed, + radar and lidar: {top_speed(True, 20.0):.1f}x real time (in-process)")
    mosquitto = shutil.which("mosquitto") or "/usr/sbin/mosquitto"
    if not Path(mosquitto).exists():
        print("mosquitto not installed: live runs skipped")
        return 0
    port = free_port()
    with tempfile.TemporaryDirectory() as tmp:
        conf = Path(tmp) / "mosquitto.conf"
        conf.write_text(f"listener {port} 127.0.0.1\nallow_anonymous true\npersistence false\n")
        broker = subprocess.Popen([mosquitto, "-c", str(conf)], stderr=subprocess.DEVNULL)
        try:
            time.sleep(0.5)
            for lidar in (False, True):
                r = live_run(port, args.seconds, lidar)
                label = "with lidar" if lidar else "NMEA + MQTT"
                print(
                    f"live {label}: {r['heard']}/{r['commands']} commands heard, "
                    f"p50 {r['heard_p50_ms']:.2f} ms, p99 {r['heard_p99_ms']:.2f} ms; applied "
                    f"p50 {r['applied_p50_ms']:.1f} ms, max {r['applied_max_ms']:.1f} ms; "
                    f"{r['epochs']} NMEA epochs, interval {r['gap_mean_ms']:.1f} ms mean, "
                    f"p99 |dev| {r['gap_dev_p99_ms']:.1f} ms; CPU {100 * r['cpu_fraction']:.0f} %"
                )
        finally:
            broker.terminate()
            broker.wait(5.0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
