"""The runtime's perception activities on real links: lidar packets over UDP and radar
target lists over TCP become tracks at the ball's position in the local frame, through
the boat's perception chain."""

from __future__ import annotations

import math
import socket
import threading
import time
from pathlib import Path

import numpy as np

from missionkit.guidance.state import NavState
from missionkit.links.lidar_udp import LidarUdpReader
from missionkit.links.radar_driver import encode_frame
from missionkit.links.radar_tcp import RadarTcpClient
from missionkit.onboard.perception import PerceptionService
from missionkit.perception.config import load_perception
from missionkit.perception.radar import RadarFrame, RadarTarget
from missionkit.perception.types import Detection
from missionkit.sim.render_lidar import BallTarget, LidarPose, SyntheticLidar, render_vlp16_packets

ROOT = Path(__file__).resolve().parents[2]
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
# The boat at (100, 50) heading east; a ball 10 m ahead and 2 m to starboard.
NAV = NavState(t_s=0.0, x_m=100.0, y_m=50.0, heading_rad=math.pi / 2, sog_mps=0.0)
BALL_LOCAL = (100.0 - 2.0, 50.0 + 10.0)


def wait_until(cond, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.02)
    return cond()


def test_lidar_scans_over_udp_become_a_track() -> None:
    lidar = LidarUdpReader("127.0.0.1", 0, time.monotonic)
    service = PerceptionService(VESSEL, lidar=lidar, nav=lambda: NAV)
    service.start()
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        pose = LidarPose()
        packets = render_vlp16_packets(
            SyntheticLidar(),
            pose,
            [BallTarget(x_m=10.0, y_m=2.0, diameter_m=1.0)],
            np.random.default_rng(3),
            revolutions=4.0,
        )
        for i, data in enumerate(packets):
            sender.sendto(data, ("127.0.0.1", lidar.port))
            if i % 50 == 49:
                time.sleep(0.005)
        tracks: list = []

        def confirmed() -> bool:
            nav = NavState(
                t_s=time.monotonic(), x_m=NAV.x_m, y_m=NAV.y_m, heading_rad=NAV.heading_rad
            )
            tracks[:] = [t for t in service.tracks(nav) if t.confirmed]
            if not tracks:  # more scans: the tracker confirms after 3 hits
                for data in packets[: 75 * 2]:
                    sender.sendto(data, ("127.0.0.1", lidar.port))
            return bool(tracks)

        assert wait_until(confirmed, 10.0), (service.frames, service.errors)
        (track,) = tracks
        # the reader stamps scans on this clock; the ball is where the boat sees it
        assert math.hypot(track.x_m - BALL_LOCAL[0], track.y_m - BALL_LOCAL[1]) < 0.6
        assert track.colour is None  # the lidar cannot tell colours
        assert service.errors["lidar"] == 0
    finally:
        sender.close()
        service.stop()


def test_radar_target_lists_over_tcp_are_detections_ahead() -> None:
    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]
    stop = threading.Event()

    def serve() -> None:
        server.settimeout(5.0)
        conn, _ = server.accept()
        with conn:
            seq = 0
            while not stop.is_set():
                frame = RadarFrame(
                    t_s=time.monotonic(),
                    seq=seq,
                    targets=(RadarTarget(math.hypot(10.0, 2.0), math.atan2(2.0, 10.0), 0.0, 30.0),),
                )
                conn.sendall(encode_frame(frame) + b"garbage\r\n")
                seq += 1
                time.sleep(0.1)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    radar = RadarTcpClient("127.0.0.1", port, time.monotonic)
    service = PerceptionService(VESSEL, radar=radar, nav=lambda: NAV)
    service.start()
    try:
        assert wait_until(lambda: service.frames["radar"] >= 5, 10.0), service.errors
        assert service.errors["radar"] == 0
        dets = service._slots["radar"].detections  # the newest frame's, in the body frame
        assert dets and all(d.colour is None for d in dets)
        nearest = min(dets, key=lambda d: math.hypot(d.x_body_m - 10.0, d.y_body_m - 2.0))
        assert math.hypot(nearest.x_body_m - 10.0, nearest.y_body_m - 2.0) < 1.0
    finally:
        stop.set()
        service.stop()
        server.close()


def test_the_service_runs_the_boats_chain_and_a_stale_fix_places_nothing() -> None:
    service = PerceptionService(VESSEL)  # no links: nothing started, nothing to stop
    config, source = load_perception(VESSEL)
    assert service.tracker.config == config.tracker_config() and service.source == source
    assert service.base_dir == ROOT / "vessels"  # the calibration's folder, not the file
    ahead = Detection(1.0, "lidar", None, math.atan2(2.0, 10.0), math.hypot(10.0, 2.0),
                      10.0, 2.0, 0.5, 0.05)
    service._slots["lidar"].detections, service._slots["lidar"].fresh = [ahead], True
    stale = NavState(t_s=0.0, x_m=NAV.x_m, y_m=NAV.y_m, heading_rad=NAV.heading_rad)
    assert service.tracks(stale) == []  # 1 s between the scan and the fix: too old
    assert service.chain.placement_failures == 1 and not service._slots["lidar"].fresh
    service._slots["lidar"].detections, service._slots["lidar"].fresh = [ahead], True
    (track,) = service.tracks(NavState(t_s=1.05, x_m=NAV.x_m, y_m=NAV.y_m,
                                       heading_rad=NAV.heading_rad))
    assert math.hypot(track.x_m - BALL_LOCAL[0], track.y_m - BALL_LOCAL[1]) < 0.01
    # nothing fresh: the tracker still ticks (its M-of-N and holds count control steps)
    later = NavState(t_s=1.1, x_m=NAV.x_m, y_m=NAV.y_m, heading_rad=NAV.heading_rad)
    assert [t.id for t in service.tracks(later)] == [track.id] and service.tracker.t_s == 1.1
