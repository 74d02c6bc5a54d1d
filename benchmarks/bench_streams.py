"""Sensor stream benchmarks: RTSP frame latency and lidar UDP packets per second.

Usage (from the repository root):

    .venv/bin/python benchmarks/bench_streams.py                       # both
    .venv/bin/python benchmarks/bench_streams.py --camera-only --width 1280 --height 720
    .venv/bin/python benchmarks/bench_streams.py --lidar-only --seconds 3

Camera: missionkit/lowlevel/rtsp_server.py (GStreamer, Motion-JPEG over RTP, run with Debian's
/usr/bin/python3) draws into each frame its counter and the CLOCK_MONOTONIC time in ms
at which it was drawn; ``RtspCamera`` (default low-latency settings) reads the stream
and a callback decodes the barcode. Latency = monotonic time when the reader put the
frame in its slot minus the drawn time: drawing, JPEG encoding, RTP over the RTSP TCP
connection, FFmpeg decoding and BGR conversion, all on this machine. CPU is the
benchmark process's CPU time (the reader thread) over the wall time.

Lidar: a sender process blasts pre-rendered VLP-16 packets (render_vlp16_packets) at a
set rate to a ``LidarUdpReader`` on 127.0.0.1; the figures are datagrams received,
datagrams the kernel dropped (SO_RXQ_OVFL) and scans completed. The real sensor sends
~754 packets/s. The driver's in-process decode rate is given for reference.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from missionkit.links.lidar_drivers import Vlp16Driver  # noqa: E402
from missionkit.links.lidar_udp import LidarUdpReader  # noqa: E402
from missionkit.links.rtsp_camera import CameraFrame, RtspCamera  # noqa: E402
from missionkit.sim.render_lidar import (  # noqa: E402
    BallTarget,
    LidarPose,
    SyntheticLidar,
    render_vlp16_packets,
)

SERVER = ROOT / "missionkit" / "lowlevel" / "rtsp_server.py"


def free_port(kind: int = socket.SOCK_STREAM) -> int:
    with socket.socket(socket.AF_INET, kind) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def decode_barcode(frame: np.ndarray) -> tuple[int, int]:
    """(seq, t_ms) drawn by rtsp_server.py into the top three block rows."""
    block = frame.shape[1] // 16
    centres = block // 2 + block * np.arange(16)
    weights = 1 << np.arange(15, -1, -1)
    words = [
        int(np.dot(frame[row * block + block // 2, centres].mean(axis=1) > 128, weights))
        for row in range(3)
    ]
    return words[0], words[1] | (words[2] << 16)


def bench_camera(width: int, height: int, fps: int, seconds: float) -> dict[str, float]:
    """Latency of frames through the RTSP reader."""
    port = free_port()
    server = subprocess.Popen(
        ["/usr/bin/python3", str(SERVER), "--port", str(port), "--width", str(width),
         "--height", str(height), "--fps", str(fps), "--lifetime-s", str(seconds + 30)],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
    )  # fmt: skip
    assert server.stdout is not None
    if not server.stdout.readline().startswith("READY"):
        server.kill()
        raise SystemExit("RTSP server did not start (GStreamer packages installed?)")
    latencies_ms: list[float] = []

    def on_frame(item: CameraFrame) -> None:
        _, sent_ms = decode_barcode(item.frame_bgr)
        latencies_ms.append(((round(item.t_s * 1000.0) & 0xFFFFFFFF) - sent_ms) & 0xFFFFFFFF)

    try:
        cam = RtspCamera(f"rtsp://127.0.0.1:{port}/test", time.monotonic, on_frame=on_frame)
        with cam:
            if cam.wait_for_frame(-1, 10.0) is None:
                raise SystemExit(f"no frame: {cam.status}")
            latencies_ms.clear()
            cpu0, wall0 = time.process_time(), time.monotonic()
            time.sleep(seconds)
            cpu1, wall1 = time.process_time(), time.monotonic()
            status = cam.status
    finally:
        server.terminate()
        server.wait(5.0)
    lat = np.asarray(latencies_ms, dtype=float)
    return {
        "frames": float(lat.size),
        "fps": lat.size / (wall1 - wall0),
        "median_ms": float(np.median(lat)),
        "p95_ms": float(np.percentile(lat, 95)),
        "max_ms": float(lat.max()),
        "cpu_percent": 100.0 * (cpu1 - cpu0) / (wall1 - wall0),
        "skipped": float(status.frames_skipped),
        "bad": float(status.frames_bad),
    }


def _blast(port: int, packets: list[bytes], rate_pps: float, seconds: float, took: Any) -> None:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    start = time.perf_counter()
    sent = 0
    total = int(rate_pps * seconds)
    while sent < total:
        due = min(total, int((time.perf_counter() - start) * rate_pps) + 1)
        while sent < due:
            sock.sendto(packets[sent % len(packets)], ("127.0.0.1", port))
            sent += 1
        time.sleep(0.0005)
    took.value = time.perf_counter() - start
    sock.close()


def bench_lidar(rate_pps: float, seconds: float, packets: list[bytes]) -> dict[str, float]:
    """Datagrams a reader takes at ``rate_pps``, and the kernel's drops."""
    ctx = mp.get_context("spawn")
    took = ctx.Value("d", 0.0)
    with LidarUdpReader("127.0.0.1", 0, time.monotonic) as reader:
        sender = ctx.Process(target=_blast, args=(reader.port, packets, rate_pps, seconds, took))
        sender.start()
        sender.join(seconds + 30.0)
        time.sleep(0.3)  # let the reader drain its buffer
        # The drop count reaches the reader with the next datagram that gets through.
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as poke:
            poke.sendto(b"x", ("127.0.0.1", reader.port))
        time.sleep(0.05)
        status = reader.status
    sent = int(rate_pps * seconds)
    received = status.datagrams - 1
    return {
        "sent": float(sent),
        "received": float(received),
        "dropped": float(status.kernel_drops or 0),
        "sent_pps": sent / took.value,
        "received_pps": received / took.value,
        "scans": float(status.scans),
    }


def bench_decode(packets: list[bytes], repeats: int = 3) -> float:
    """In-process VLP-16 decode rate, packets per second, best of ``repeats``."""
    best = float("inf")
    for _ in range(repeats):
        driver = Vlp16Driver()
        start = time.perf_counter()
        for packet in packets:
            driver.feed(packet)
        best = min(best, time.perf_counter() - start)
    return len(packets) / best


def main() -> None:
    """Run the selected benchmarks and print a table."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--camera-only", action="store_true")
    parser.add_argument("--lidar-only", action="store_true")
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=720)
    parser.add_argument("--fps", type=int, default=10)
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--rates", default="754,2000,5000,10000,20000")
    args = parser.parse_args()
    if not args.lidar_only:
        for width, height in sorted({(320, 240), (args.width, args.height)}):
            res = bench_camera(width, height, args.fps, args.seconds)
            print(
                f"camera {width}x{height}@{args.fps}: {res['frames']:.0f} frames "
                f"({res['fps']:.1f} fps), latency median {res['median_ms']:.1f} ms, "
                f"p95 {res['p95_ms']:.1f} ms, max {res['max_ms']:.1f} ms, reader CPU "
                f"{res['cpu_percent']:.0f} % of a core, skipped {res['skipped']:.0f}, "
                f"bad {res['bad']:.0f}"
            )
    if not args.camera_only:
        packets = render_vlp16_packets(
            SyntheticLidar(), LidarPose(), [BallTarget(10.0, 2.0)], np.random.default_rng(0),
            revolutions=10.0,
        )  # fmt: skip
        print(f"lidar decode in-process: {bench_decode(packets):,.0f} packets/s")
        for rate in (float(r) for r in args.rates.split(",")):
            res = bench_lidar(rate, args.seconds, packets)
            print(
                f"lidar at {rate:,.0f} packets/s: received {res['received']:,.0f} of "
                f"{res['sent']:,.0f} (sent {res['sent_pps']:,.0f}/s, received "
                f"{res['received_pps']:,.0f}/s), kernel drops "
                f"{res['dropped']:,.0f}, scans {res['scans']:.0f}"
            )


if __name__ == "__main__":
    main()
