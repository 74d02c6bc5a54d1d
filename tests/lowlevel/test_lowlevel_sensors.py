"""Radar lines over TCP and VLP-16 lidar packets over UDP from the emulator."""

from __future__ import annotations

import math
import socket
import time

import numpy as np
import pytest

from missionkit.links.lidar_drivers import Vlp16Driver
from missionkit.links.radar_driver import MkRadarAsciiDriver
from missionkit.lowlevel.config import LowLevelSimError, make_config
from missionkit.lowlevel.core import EmbeddedController
from missionkit.lowlevel.emulator import LowLevelEmulator
from missionkit.lowlevel.sensors import balls_from_objects
from missionkit.sim import Simulator, load_vessel, load_world

# a ball 20 m dead ahead of the boat at the origin (heading north), one 15 m to starboard
OBJECTS = ({"x_m": 20.0, "y_m": 0.0, "size_m": 1.0}, {"x": 0.0, "y": 15.0})


def make_sim() -> Simulator:
    return Simulator(load_vessel("vessels/iivc_catamaran.yaml"), load_world("worlds/calm.yaml"), 2)


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def test_balls_from_world_objects() -> None:
    balls = balls_from_objects(OBJECTS)
    assert [(b.x_m, b.y_m, b.diameter_m) for b in balls] == [(20.0, 0.0, 1.0), (0.0, 15.0, 0.5)]
    with pytest.raises(LowLevelSimError, match=r"objects\[0\]"):
        balls_from_objects([{"x_m": "north"}], "worlds/w.yaml")
    with pytest.raises(LowLevelSimError, match="bad position or size"):
        balls_from_objects([{"x_m": 1.0, "y_m": 2.0, "size_m": -1.0}])


def test_radar_sees_the_ball_ahead_in_process() -> None:
    config = make_config(radar_port=0)
    ctl = EmbeddedController(
        make_sim(), config, balls_from_objects(OBJECTS), np.random.default_rng(4)
    )
    driver = MkRadarAsciiDriver()
    frames = []
    for k in range(1, 11):
        ctl.advance_to(0.1 * k)
        frames += driver.feed(ctl.last_radar_line)
    assert ctl.status.counts["radar_frames"] == 10 and len(frames) == 10
    near_ahead = [
        t
        for f in frames
        for t in f.targets
        if abs(t.range_m - 20.0) < 1.0 and abs(t.bearing_rad) < 0.05
    ]
    assert len(near_ahead) >= 8  # detection probability is high at 20 m


def test_radar_and_lidar_on_sockets() -> None:
    udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    udp.bind(("127.0.0.1", 0))
    udp.settimeout(2.0)
    lidar_port = udp.getsockname()[1]
    config = make_config(broker_port=free_port(), nmea_port=0, radar_port=0, lidar_port=lidar_port)
    emu = LowLevelEmulator(make_sim(), config, balls=balls_from_objects(OBJECTS))
    emu.start()
    try:
        with socket.create_connection(("127.0.0.1", emu.radar_port), timeout=2.0) as radar:
            driver = MkRadarAsciiDriver()
            frames = []
            deadline = time.monotonic() + 3.0
            while len(frames) < 3 and time.monotonic() < deadline:
                frames += driver.feed(radar.recv(4096))
        assert len(frames) >= 3 and driver.stats.lines_refused == 0
        assert any(abs(t.range_m - 20.0) < 1.0 for f in frames for t in f.targets)
        lidar = Vlp16Driver()
        scans = []
        deadline = time.monotonic() + 3.0
        while len(scans) < 1 and time.monotonic() < deadline:
            scans += lidar.feed(udp.recv(2048))
        assert scans, lidar.stats
        points = scans[0].points_xyz
        # returns off the ball 20 m ahead: sensor x forward, z down, 1.2 m above the water
        ahead = points[(np.abs(points[:, 1]) < 1.0) & (points[:, 0] > 18.0) & (points[:, 0] < 21.0)]
        assert len(ahead) >= 3
        assert np.all(np.hypot(ahead[:, 0], ahead[:, 1]) > 19.0)
        assert emu.status.counts["lidar_scans"] >= 1 and not math.isnan(points[0, 0])
    finally:
        emu.stop()
        udp.close()
