"""Radar TCP client against a real TCP server on 127.0.0.1 streaming $MKRDR lines."""

from __future__ import annotations

import math
import socket
import struct
import threading
import time
from collections.abc import Iterator

import pytest

from missionkit.links.radar_driver import checksum, encode_frame
from missionkit.links.radar_tcp import RadarLinkError, RadarTcpClient, RadarTcpConfig
from missionkit.perception.radar import RadarFrame, RadarTarget
from tests.links.conftest import free_port

FAST = RadarTcpConfig(backoff_initial_s=0.05, backoff_max_s=0.2, recv_timeout_s=0.05)


def frame(seq: int, t_s: float | None = None) -> bytes:
    targets = (
        RadarTarget(range_m=12.5 + 0.1 * seq, bearing_rad=math.radians(-10.0),
                    radial_speed_mps=-0.4, strength_db=22.0),
        RadarTarget(range_m=30.0, bearing_rad=math.radians(25.5), radial_speed_mps=1.2,
                    strength_db=9.5),
    )  # fmt: skip
    return encode_frame(RadarFrame(t_s=1000.0 + 0.1 * seq if t_s is None else t_s, seq=seq,
                                   targets=targets))  # fmt: skip


class LineServer:
    """Accepts one client at a time; the test pushes bytes to it; can die and come back."""

    def __init__(self, port: int = 0) -> None:
        self.listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.listener.bind(("127.0.0.1", port))
        self.listener.listen(1)
        self.listener.settimeout(0.05)
        self.port = int(self.listener.getsockname()[1])
        self.conn: socket.socket | None = None
        self.accepted = threading.Event()
        self.stop_event = threading.Event()
        self.thread = threading.Thread(target=self._accept, daemon=True)
        self.thread.start()

    def _accept(self) -> None:
        deadline = time.monotonic() + 20.0
        while not self.stop_event.is_set() and time.monotonic() < deadline:
            try:
                conn, _ = self.listener.accept()
            except (TimeoutError, OSError):
                continue
            self.conn = conn
            self.accepted.set()

    def send(self, data: bytes, timeout_s: float = 3.0) -> None:
        assert self.accepted.wait(timeout_s), "the client did not connect"
        assert self.conn is not None
        self.conn.sendall(data)

    def kill(self) -> None:
        self.stop_event.set()
        self.thread.join(2.0)
        if self.conn is not None:
            self.conn.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
            self.conn.close()
        self.listener.close()


@pytest.fixture
def server() -> Iterator[LineServer]:
    srv = LineServer()
    yield srv
    srv.kill()


def wait_until(predicate: object, timeout_s: float = 3.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate() and time.monotonic() < deadline:  # type: ignore[operator]
        time.sleep(0.01)


def test_frames_decode_and_garbage_is_counted(server: LineServer) -> None:
    bad_checksum = bytearray(frame(5))
    bad_checksum[-4:-2] = b"00" if bad_checksum[-4:-2] != b"00" else b"11"
    wrong_talker = b"$GPXYZ,1,2*" + f"{checksum(b'GPXYZ,1,2'):02X}".encode() + b"\r\n"
    too_short = b"$MKRDR,1,2*" + f"{checksum(b'MKRDR,1,2'):02X}".encode() + b"\r\n"
    stream = b"".join(
        [frame(k) for k in range(5)]
        + [b"line noise \x00\xff\r\n", bytes(bad_checksum), wrong_talker, too_short]
        + [frame(k) for k in range(6, 20)]
    )
    with RadarTcpClient("127.0.0.1", server.port, time.monotonic, config=FAST) as client:
        for start in range(0, len(stream), 37):  # any chunking
            server.send(stream[start : start + 37])
        wait_until(lambda: client.status.frames == 19)
        item = client.latest()
        status = client.status
    assert status.frames == 19 and status.connects == 1
    assert status.driver.lines_refused == 3
    assert status.driver.refusals == {"checksum": 1, "talker": 1, "field-count": 1}
    assert status.driver.bytes_skipped > 0
    assert status.sensor_seq_gaps == 1  # frame 5 was refused
    assert item is not None and item.frame.seq == 19
    near = item.frame.targets[0]
    assert near.range_m == pytest.approx(12.5 + 1.9, abs=0.005)
    assert near.bearing_rad == pytest.approx(math.radians(-10.0), abs=1e-6)
    assert item.frame.targets[1].strength_db == pytest.approx(9.5)
    # Sensor time 1001.9 s mapped onto the run clock: never after the line arrived.
    assert item.frame.t_s <= item.t_s + 1e-9
    assert item.t_s - item.frame.t_s < 0.5


def test_slow_consumer_gets_the_newest_frame(server: LineServer) -> None:
    with RadarTcpClient("127.0.0.1", server.port, time.monotonic, config=FAST) as client:
        server.send(b"".join(frame(k) for k in range(30)))
        wait_until(lambda: client.status.frames == 30)
        item = client.latest()
        status = client.status
        started = time.monotonic()
    assert time.monotonic() - started < 0.5  # stop() is prompt
    assert client._thread is not None and not client._thread.is_alive()
    assert item is not None and item.seq == 29 and item.frame.seq == 29
    assert status.frames_unread == 29 and status.sensor_seq_gaps == 0


def test_reconnects_after_the_server_restarts() -> None:
    first = LineServer()
    port = first.port
    client = RadarTcpClient("127.0.0.1", port, time.monotonic, config=FAST)
    client.start()
    second: LineServer | None = None
    try:
        first.send(frame(0) + frame(1) + frame(2)[:20])  # dies in the middle of a line
        wait_until(lambda: client.status.frames == 2)
        first.kill()
        wait_until(lambda: not client.status.connected)
        down = client.status
        assert down.disconnects == 1 and down.driver.lines_refused == 1  # the cut line
        time.sleep(0.3)  # the client retries against a closed port meanwhile
        second = LineServer(port)
        second.send(frame(3) + frame(4))
        wait_until(lambda: client.status.frames == 4)
        status = client.status
        item = client.latest()
    finally:
        client.stop()
        if second is not None:
            second.kill()
    assert status.connects == 2 and status.connected and status.failed_attempts >= 1
    assert item is not None and item.frame.seq == 4 and status.driver.lines_accepted == 4


def test_sensor_time_is_mapped_to_the_run_clock(server: LineServer) -> None:
    now = [500.0]
    with RadarTcpClient("127.0.0.1", server.port, lambda: now[0], config=FAST) as client:
        server.send(frame(0, t_s=10.0))
        got = client.wait_for_frame(-1, 3.0)
        assert got is not None and got.frame.t_s == pytest.approx(500.0)
        now[0] = 500.25  # this line waited 0.05 s more in buffers than the first
        server.send(frame(1, t_s=10.2))
        got = client.wait_for_frame(0, 3.0)
        assert got is not None and got.frame.t_s == pytest.approx(500.2)
        now[0] = 503.0  # the sensor restarted: its clock jumped back
        server.send(frame(2, t_s=0.5))
        got = client.wait_for_frame(1, 3.0)
        assert got is not None and got.frame.t_s == pytest.approx(503.0)
        assert client.status.clock_offset_s == pytest.approx(502.5)
    receipt = RadarTcpConfig(time_mapping="receipt", recv_timeout_s=0.05)
    srv = LineServer()
    try:
        with RadarTcpClient("127.0.0.1", srv.port, lambda: 42.0, config=receipt) as client:
            srv.send(frame(0, t_s=10.0))
            got = client.wait_for_frame(-1, 3.0)
    finally:
        srv.kill()
    assert got is not None and got.frame.t_s == 42.0 and got.t_s == 42.0


def test_refused_port_is_retried_without_exception() -> None:
    with RadarTcpClient("127.0.0.1", free_port(), time.monotonic, config=FAST) as client:
        wait_until(lambda: client.status.failed_attempts >= 3)
        status = client.status
        assert client.latest() is None
    assert status.failed_attempts >= 3 and status.stale and not status.connected


def test_misuse_raises_the_module_error() -> None:
    with pytest.raises(RadarLinkError, match="port"):
        RadarTcpClient("127.0.0.1", 0, time.monotonic)
    with pytest.raises(RadarLinkError, match="unknown radar driver"):
        RadarTcpClient("127.0.0.1", 5000, time.monotonic, driver_name="acme")
    client = RadarTcpClient("127.0.0.1", free_port(), time.monotonic, config=FAST)
    client.start()
    try:
        with pytest.raises(RadarLinkError, match="twice"):
            client.start()
    finally:
        client.stop()


def test_radar_and_lidar_readers_against_the_lowlevel_emulator() -> None:
    """The readers take the emulator's feeds (lowlevel-sim --radar-port/--lidar-port)."""
    import numpy as np

    from missionkit.links.lidar_udp import LidarUdpReader
    from missionkit.lowlevel.config import make_config
    from missionkit.lowlevel.emulator import LowLevelEmulator
    from missionkit.lowlevel.sensors import balls_from_objects
    from missionkit.sim import Simulator, load_vessel, load_world

    sim = Simulator(load_vessel("vessels/iivc_catamaran.yaml"), load_world("worlds/calm.yaml"), 2)
    balls = balls_from_objects([{"x_m": 20.0, "y_m": 0.0, "size_m": 1.0}])
    with LidarUdpReader("127.0.0.1", 0, time.monotonic) as lidar:
        config = make_config(
            broker_port=free_port(), nmea_port=0, radar_port=0, lidar_port=lidar.port
        )
        emu = LowLevelEmulator(sim, config, balls=balls)
        emu.start()
        try:
            frames: list[RadarFrame] = []
            with RadarTcpClient(
                "127.0.0.1", emu.radar_port, time.monotonic, config=FAST,
                on_frame=lambda item: frames.append(item.frame),
            ) as radar:  # fmt: skip
                wait_until(lambda: radar.status.frames >= 5, 5.0)
                radar_status = radar.status
            scan = lidar.wait_for_scan(0, timeout_s=5.0)
            lidar_status = lidar.status
        finally:
            emu.stop()
    assert radar_status.frames >= 5 and radar_status.driver.lines_refused == 0
    assert radar_status.sensor_seq_gaps == 0
    seen = [f for f in frames if any(abs(t.range_m - 20.0) < 1.0 for t in f.targets)]
    assert len(seen) >= 2, frames  # detection probability ~0.9 per frame at 20 m
    assert scan is not None and lidar_status.driver.packets_refused == 0
    pts = scan.scan.points_xyz
    ahead = pts[(np.abs(pts[:, 1]) < 1.0) & (pts[:, 0] > 18.0) & (pts[:, 0] < 21.0)]
    assert len(ahead) >= 3  # the ball 20 m dead ahead
