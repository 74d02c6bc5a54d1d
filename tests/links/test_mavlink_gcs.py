"""MavlinkGcsLink against a pymavlink ground station on 127.0.0.1 (real UDP/TCP sockets).

Every wait is bounded by a deadline; the link's receive thread is stopped after each test.
"""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from pymavlink import mavutil
from pymavlink.dialects.v10 import common as mav1
from pymavlink.dialects.v20 import common as mav2

from missionkit.links.mavlink_gcs import MavlinkGcsLink
from missionkit.links.mavlink_types import (
    GcsCommand,
    MavlinkError,
    MavlinkGcsConfig,
    ParamSpec,
    VehicleStatus,
)

PARAMS = {
    "LOS_LOOKAHEAD": ParamSpec(3.8, "float", 1.0, 20.0, "LOS lookahead distance, m"),
    "PID_KP": ParamSpec(1.2, "float", 0.0, 10.0, "heading PID proportional gain"),
    "PID_KI": ParamSpec(0.05, "float", 0.0, 2.0, "heading PID integral gain"),
    "PID_KD": ParamSpec(0.4, "float", 0.0, 5.0, "heading PID derivative gain"),
    "CRUISE_SPEED": ParamSpec(1.5, "float", 0.2, 3.0, "cruise speed, m/s"),
    "WP_RADIUS": ParamSpec(2.0, "float", 0.5, 20.0, "waypoint acceptance radius, m"),
    "PIVOT_ANGLE": ParamSpec(60, "int", 10, 180, "turn-in-place above this angle, deg"),
}
STATES = ("idle", "path_following", "obstacle_avoidance", "rescue", "done")
KEY = bytes(range(32))


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def free_tcp_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


class Gcs:
    """A pymavlink ground station (MAVLink 2 or 1, optionally signing)."""

    def __init__(self, device: str, version: int = 2, key: bytes | None = None) -> None:
        self.conn = mavutil.mavlink_connection(device, source_system=255, source_component=190)
        module = mav2 if version == 2 else mav1
        codec = module.MAVLink(self.conn, 255, 190)
        codec.robust_parsing = True
        self.conn.mav = codec
        self.conn.WIRE_PROTOCOL_VERSION = "2.0" if version == 2 else "1.0"
        self.conn.first_byte = False
        if key is not None:
            self.conn.setup_signing(key, sign_outgoing=True, link_id=7)
        self.mav = codec
        self.inbox: list[Any] = []
        self._last_beat = 0.0

    def heartbeat(self) -> None:
        self.mav.heartbeat_send(mav2.MAV_TYPE_GCS, mav2.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        self._last_beat = time.monotonic()

    def wait(
        self,
        kind: str,
        cond: Callable[[Any], bool] = lambda m: True,
        timeout_s: float = 3.0,
        beat: bool = True,
    ) -> Any:
        """Next message of a type satisfying cond; heartbeats every 0.3 s meanwhile."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if beat and time.monotonic() - self._last_beat > 0.3:
                self.heartbeat()
            msg = self.conn.recv_match(blocking=True, timeout=0.05)
            if msg is None:
                continue
            self.inbox.append(msg)
            if msg.get_type() == kind and cond(msg):
                return msg
        raise AssertionError(f"no {kind} within {timeout_s} s")

    def collect(self, kind: str, duration_s: float) -> list[Any]:
        out = []
        deadline = time.monotonic() + duration_s
        while time.monotonic() < deadline:
            msg = self.conn.recv_match(blocking=True, timeout=0.05)
            if msg is not None and msg.get_type() == kind:
                out.append(msg)
        return out

    def command(self, command: int, param1: float = 0.0) -> Any:
        self.mav.command_long_send(1, 1, command, 0, param1, 0, 0, 0, 0, 0, 0)
        return self.wait("COMMAND_ACK", lambda m: m.command == command)

    def close(self) -> None:
        self.conn.close()


class Runtime:
    """Plays the runtime: records events and keeps the status the link reports."""

    def __init__(self) -> None:
        self.events: list[GcsCommand] = []
        self.param_changes: list[tuple[str, float]] = []
        self.missions: list[list[tuple[float, float]]] = []
        self.link_changes: list[bool] = []
        self.refuse: set[str] = set()
        self.link: MavlinkGcsLink | None = None

    def on_command(self, cmd: GcsCommand) -> bool:
        self.events.append(cmd)
        if cmd.name in self.refuse:
            return False
        assert self.link is not None
        if cmd.name in ("arm", "disarm"):
            self.link.set_status(replace(self.link.status, armed=cmd.name == "arm"))
        return True


@pytest.fixture
def make_link() -> Iterator[Callable[..., tuple[MavlinkGcsLink, Runtime, int]]]:
    links: list[MavlinkGcsLink] = []

    def make(**overrides: Any) -> tuple[MavlinkGcsLink, Runtime, int]:
        port = free_udp_port()
        clock = overrides.pop("clock", time.monotonic)
        fields: dict[str, Any] = {
            "endpoint": f"udpin:127.0.0.1:{port}",
            "params": PARAMS,
            "state_names": STATES,
        }
        fields.update(overrides)
        runtime = Runtime()
        link = MavlinkGcsLink(
            MavlinkGcsConfig(**fields),
            clock=clock,
            on_command=runtime.on_command,
            on_param_change=lambda n, v: runtime.param_changes.append((n, v)),
            on_mission=runtime.missions.append,
            on_gcs_link=runtime.link_changes.append,
        )
        runtime.link = link
        link.start()
        links.append(link)
        return link, runtime, port

    yield make
    for link in links:
        link.stop()


@pytest.fixture
def gcs_factory() -> Iterator[Callable[..., Gcs]]:
    made: list[Gcs] = []

    def make(port: int, version: int = 2, key: bytes | None = None) -> Gcs:
        gcs = Gcs(f"udpout:127.0.0.1:{port}", version, key)
        made.append(gcs)
        return gcs

    yield make
    for gcs in made:
        gcs.close()


def test_heartbeat_is_a_surface_boat_and_follows_arm_disarm(make_link, gcs_factory) -> None:
    link, runtime, port = make_link()
    link.set_status(VehicleStatus(state_name="path_following"))
    gcs = gcs_factory(port)
    hb = gcs.wait("HEARTBEAT")
    assert hb.type == mav2.MAV_TYPE_SURFACE_BOAT
    assert hb.autopilot == mav2.MAV_AUTOPILOT_GENERIC
    assert hb.base_mode & mav2.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert not hb.base_mode & mav2.MAV_MODE_FLAG_SAFETY_ARMED
    assert hb.custom_mode == STATES.index("path_following") + 1
    assert hb.system_status == mav2.MAV_STATE_STANDBY
    assert hb.get_msgbuf()[0] == 0xFD  # MAVLink 2 to a MAVLink 2 peer

    ack = gcs.command(mav2.MAV_CMD_COMPONENT_ARM_DISARM, 1.0)
    assert ack.result == mav2.MAV_RESULT_ACCEPTED
    hb = gcs.wait("HEARTBEAT", lambda m: m.base_mode & mav2.MAV_MODE_FLAG_SAFETY_ARMED)
    assert hb.system_status == mav2.MAV_STATE_ACTIVE
    ack = gcs.command(mav2.MAV_CMD_COMPONENT_ARM_DISARM, 0.0)
    assert ack.result == mav2.MAV_RESULT_ACCEPTED
    gcs.wait("HEARTBEAT", lambda m: not m.base_mode & mav2.MAV_MODE_FLAG_SAFETY_ARMED)
    assert [e.name for e in runtime.events] == ["arm", "disarm"]
    assert runtime.events[0].source_system == 255


def test_params_read_all_set_one_and_refuse_out_of_range(make_link, gcs_factory) -> None:
    link, runtime, port = make_link()
    gcs = gcs_factory(port)
    gcs.heartbeat()
    gcs.mav.param_request_list_send(1, 1)
    seen: dict[str, Any] = {}
    while len(seen) < len(PARAMS):
        msg = gcs.wait("PARAM_VALUE", lambda m: m.param_id not in seen)
        seen[msg.param_id] = msg
    assert list(seen) == list(PARAMS)
    for index, (name, spec) in enumerate(PARAMS.items()):
        assert seen[name].param_index == index
        assert seen[name].param_count == len(PARAMS)
        assert seen[name].param_value == pytest.approx(spec.value, rel=1e-6)
    assert seen["PIVOT_ANGLE"].param_type == mav2.MAV_PARAM_TYPE_INT32
    assert seen["PID_KP"].param_type == mav2.MAV_PARAM_TYPE_REAL32

    gcs.mav.param_set_send(1, 1, b"PID_KP", 2.5, mav2.MAV_PARAM_TYPE_REAL32)
    value = gcs.wait("PARAM_VALUE", lambda m: m.param_id == "PID_KP")
    assert value.param_value == pytest.approx(2.5)
    # the answer may go out before the link's thread hands the change on: wait (bounded)
    deadline = time.monotonic() + 2.0
    while not runtime.param_changes and time.monotonic() < deadline:
        time.sleep(0.01)
    assert runtime.param_changes == [("PID_KP", pytest.approx(2.5))]
    assert link.params.get("PID_KP") == pytest.approx(2.5)

    gcs.mav.param_set_send(1, 1, b"WP_RADIUS", 500.0, mav2.MAV_PARAM_TYPE_REAL32)
    value = gcs.wait("PARAM_VALUE", lambda m: m.param_id == "WP_RADIUS")
    assert value.param_value == pytest.approx(2.0)
    text = gcs.wait("STATUSTEXT", lambda m: "WP_RADIUS" in m.text)
    assert text.severity == mav2.MAV_SEVERITY_WARNING
    assert link.params.get("WP_RADIUS") == pytest.approx(2.0)
    assert len(runtime.param_changes) == 1

    gcs.mav.param_request_read_send(1, 1, b"", 2)
    assert gcs.wait("PARAM_VALUE").param_id == "PID_KI"
    gcs.mav.param_request_read_send(1, 1, b"CRUISE_SPEED", -1)
    assert gcs.wait("PARAM_VALUE").param_value == pytest.approx(1.5)
    assert link.stats().param_sets_refused == 1


WAYPOINTS = [
    (30.5123456, 114.3987654),
    (30.5130001, 114.3990002),
    (30.5135, 114.3999),
    (30.514, 114.4),
]


def upload(gcs: Gcs, points: list[tuple[float, float]]) -> Any:
    gcs.mav.mission_count_send(1, 1, len(points), 0)
    for _ in points:
        req = gcs.wait("MISSION_REQUEST_INT")
        lat, lon = points[req.seq]
        gcs.mav.mission_item_int_send(
            1, 1, req.seq, mav2.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, mav2.MAV_CMD_NAV_WAYPOINT,
            0, 1, 0.0, 2.5, 0.0, float("nan"), round(lat * 1e7), round(lon * 1e7), 0.0, 0,
        )  # fmt: skip
    return gcs.wait("MISSION_ACK")


def test_mission_upload_then_download_identical(make_link, gcs_factory) -> None:
    link, runtime, port = make_link()
    gcs = gcs_factory(port)
    gcs.heartbeat()
    ack = upload(gcs, WAYPOINTS)
    assert ack.type == mav2.MAV_MISSION_ACCEPTED
    assert len(runtime.missions) == 1
    for (lat, lon), (got_lat, got_lon) in zip(WAYPOINTS, runtime.missions[0], strict=True):
        assert got_lat == pytest.approx(lat, abs=1e-7)
        assert got_lon == pytest.approx(lon, abs=1e-7)

    gcs.mav.mission_request_list_send(1, 1, 0)
    count = gcs.wait("MISSION_COUNT")
    assert count.count == 4
    for seq, (lat, lon) in enumerate(WAYPOINTS):
        gcs.mav.mission_request_int_send(1, 1, seq, 0)
        item = gcs.wait("MISSION_ITEM_INT", lambda m, s=seq: m.seq == s)
        assert (item.x, item.y) == (round(lat * 1e7), round(lon * 1e7))
        assert item.command == mav2.MAV_CMD_NAV_WAYPOINT
        assert item.frame == mav2.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
        assert item.param2 == pytest.approx(2.5)
    gcs.mav.mission_ack_send(1, 1, mav2.MAV_MISSION_ACCEPTED, 0)
    deadline = time.monotonic() + 2.0
    while link.stats().missions_downloaded == 0 and time.monotonic() < deadline:
        time.sleep(0.02)
    stats = link.stats()
    assert (stats.missions_uploaded, stats.missions_downloaded) == (1, 1)


def test_mission_upload_rejects_non_waypoint_and_times_out(make_link, gcs_factory) -> None:
    link, _, port = make_link(mission_timeout_s=0.15, mission_retries=2)
    gcs = gcs_factory(port)
    gcs.heartbeat()
    gcs.mav.mission_count_send(1, 1, 1, 0)
    gcs.wait("MISSION_REQUEST_INT")
    gcs.mav.mission_item_int_send(
        1, 1, 0, mav2.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, mav2.MAV_CMD_NAV_LAND,
        0, 1, 0, 0, 0, 0, 305000000, 1143000000, 0.0, 0,
    )  # fmt: skip
    assert gcs.wait("MISSION_ACK").type == mav2.MAV_MISSION_UNSUPPORTED

    gcs.mav.mission_count_send(1, 1, 3, 0)
    requests = []
    ack = None
    deadline = time.monotonic() + 3.0
    while ack is None and time.monotonic() < deadline:
        msg = gcs.conn.recv_match(
            type=["MISSION_REQUEST_INT", "MISSION_ACK"], blocking=True, timeout=0.05
        )
        if msg is not None and msg.get_type() == "MISSION_ACK":
            ack = msg
        elif msg is not None:
            requests.append(msg.seq)
    assert ack is not None and ack.type == mav2.MAV_MISSION_OPERATION_CANCELLED
    assert requests == [0, 0, 0]  # first ask + 2 re-asks
    assert link.stats().mission_timeouts == 1


def test_commands_deliver_events_and_acks(make_link, gcs_factory) -> None:
    link, runtime, port = make_link()
    gcs = gcs_factory(port)
    gcs.heartbeat()
    assert gcs.command(mav2.MAV_CMD_MISSION_START).result == mav2.MAV_RESULT_ACCEPTED
    assert gcs.command(mav2.MAV_CMD_DO_PAUSE_CONTINUE, 0).result == mav2.MAV_RESULT_ACCEPTED
    assert gcs.command(mav2.MAV_CMD_DO_PAUSE_CONTINUE, 1).result == mav2.MAV_RESULT_ACCEPTED
    assert gcs.command(mav2.MAV_CMD_DO_PAUSE_CONTINUE, 7).result == mav2.MAV_RESULT_DENIED
    assert gcs.command(mav2.MAV_CMD_DO_FLIGHTTERMINATION, 1).result == mav2.MAV_RESULT_ACCEPTED
    assert gcs.command(mav2.MAV_CMD_NAV_RETURN_TO_LAUNCH).result == mav2.MAV_RESULT_ACCEPTED
    assert gcs.command(mav2.MAV_CMD_DO_SET_SERVO, 1).result == mav2.MAV_RESULT_UNSUPPORTED
    runtime.refuse.add("start")
    assert gcs.command(mav2.MAV_CMD_MISSION_START).result == mav2.MAV_RESULT_DENIED
    gcs.mav.command_int_send(
        1, 1, 0, mav2.MAV_CMD_DO_PAUSE_CONTINUE, 0, 0, 0, 0, 0, 0, 0, 0, 0
    )
    ack = gcs.wait("COMMAND_ACK", lambda m: m.command == mav2.MAV_CMD_DO_PAUSE_CONTINUE)
    assert ack.result == mav2.MAV_RESULT_ACCEPTED
    assert [e.name for e in runtime.events] == [
        "start", "pause", "resume", "abort", "rtl", "start", "pause",
    ]  # fmt: skip
    assert link.stats().commands == 9


def test_statustext_and_mission_item_reached(make_link, gcs_factory) -> None:
    link, _, port = make_link()
    gcs = gcs_factory(port)
    gcs.wait("HEARTBEAT")
    link.set_status(VehicleStatus(state_name="path_following"))
    text = gcs.wait("STATUSTEXT", lambda m: "path_following" in m.text)
    assert text.severity == mav2.MAV_SEVERITY_INFO
    assert text.id == 0
    link.set_status(VehicleStatus(state_name="path_following", fault="INS fix lost"))
    text = gcs.wait("STATUSTEXT", lambda m: "INS fix lost" in m.text)
    assert text.severity == mav2.MAV_SEVERITY_CRITICAL
    gcs.wait("HEARTBEAT", lambda m: m.system_status == mav2.MAV_STATE_CRITICAL)

    long_text = "".join(f"{i:03d}-" for i in range(30))  # 120 characters
    link.send_text(long_text, "warning")
    chunks = [gcs.wait("STATUSTEXT", lambda m: m.id != 0)]
    while len(chunks) < 3:
        chunks.append(gcs.wait("STATUSTEXT", lambda m, i=chunks[0].id: m.id == i))
    assert [c.chunk_seq for c in chunks] == [0, 1, 2]
    assert "".join(c.text for c in chunks) == long_text

    link.report_waypoint_reached(2)
    assert gcs.wait("MISSION_ITEM_REACHED").seq == 2
    link.report_mission_done()
    gcs.wait("STATUSTEXT", lambda m: m.text == "mission complete")


def test_navigation_telemetry_carries_xtrack_and_position(make_link, gcs_factory) -> None:
    link, _, port = make_link()
    link.set_status(
        VehicleStatus(
            lat_deg=30.5123456, lon_deg=114.3987654, heading_rad=-0.5, course_rad=0.3,
            sog_mps=1.4, xtrack_m=-1.25, wp_dist_m=12.6, nav_bearing_rad=1.0,
            target_bearing_rad=0.9, waypoint_index=2, waypoint_count=4, mission_active=True,
            battery_v=24.3, gps_fix_quality=4, num_sats=14, hdop=0.8,
        )
    )  # fmt: skip
    gcs = gcs_factory(port)
    nav = gcs.wait("NAV_CONTROLLER_OUTPUT")
    assert nav.xtrack_error == pytest.approx(-1.25)
    assert nav.wp_dist == 13
    assert nav.nav_bearing == 57
    pos = gcs.wait("GLOBAL_POSITION_INT")
    assert (pos.lat, pos.lon) == (305123456, 1143987654)
    assert pos.hdg == round((360 - 28.6479) * 100)
    assert pos.vx == round(140 * np.cos(0.3))
    cur = gcs.wait("MISSION_CURRENT")
    assert (cur.seq, cur.total, cur.mission_state) == (2, 4, mav2.MISSION_STATE_ACTIVE)
    assert gcs.wait("SYS_STATUS").voltage_battery == 24300
    gps = gcs.wait("GPS_RAW_INT")
    assert (gps.fix_type, gps.satellites_visible, gps.eph) == (mav2.GPS_FIX_TYPE_RTK_FIXED, 14, 80)
    assert gcs.wait("ATTITUDE").yaw == pytest.approx(-0.5)
    assert gcs.wait("VFR_HUD").heading == 331


def test_random_bytes_do_not_crash_the_link(make_link, gcs_factory) -> None:
    link, _, port = make_link()
    rng = np.random.default_rng(20260214)
    request = mav2.MAVLink_param_request_read_message(1, 1, b"PID_KP", -1)
    good = request.pack(mav2.MAVLink(None, 255, 190))
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as spray:
        for i in range(300):
            kind = i % 4
            if kind == 0:
                data = rng.integers(0, 256, int(rng.integers(1, 400)), dtype=np.uint8).tobytes()
            elif kind == 1:
                data = bytes([0xFD]) + rng.integers(0, 256, 40, dtype=np.uint8).tobytes()
            elif kind == 2:
                data = good[: int(rng.integers(1, len(good)))]
            else:
                corrupt = bytearray(good)
                corrupt[int(rng.integers(1, len(good)))] ^= 0xFF
                data = bytes(corrupt)
            spray.sendto(data, ("127.0.0.1", port))
    # Wait until the link has digested the spray (what the kernel did not drop), so the
    # one request below cannot be lost to a full socket buffer.
    last, deadline = -1, time.monotonic() + 3.0
    while link.stats().bad_data != last and time.monotonic() < deadline:
        last = link.stats().bad_data
        time.sleep(0.1)
    gcs = gcs_factory(port)
    gcs.heartbeat()
    gcs.mav.param_request_read_send(1, 1, b"PID_KP", -1)
    assert gcs.wait("PARAM_VALUE", timeout_s=5.0).param_value == pytest.approx(1.2)
    stats = link.stats()
    assert stats.bad_data > 50
    assert stats.handler_errors == 0


def test_signing_refuses_unsigned_and_accepts_signed(make_link, gcs_factory) -> None:
    link, runtime, port = make_link(signing_key=KEY)
    unsigned = gcs_factory(port)
    unsigned.heartbeat()
    unsigned.mav.command_long_send(1, 1, mav2.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
    assert unsigned.collect("COMMAND_ACK", 0.5) == []
    wrong = gcs_factory(port, key=bytes(32))
    wrong.mav.command_long_send(1, 1, mav2.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
    assert wrong.collect("COMMAND_ACK", 0.5) == []
    assert runtime.events == []
    stats = link.stats()
    assert stats.signing_rejected >= 3  # heartbeat + ARM unsigned, ARM badly signed
    assert stats.bad_signature >= 1

    signed = gcs_factory(port, key=KEY)
    ack = signed.command(mav2.MAV_CMD_COMPONENT_ARM_DISARM, 1.0)
    assert ack.result == mav2.MAV_RESULT_ACCEPTED
    assert ack.get_signed()
    assert [e.name for e in runtime.events] == ["arm"]


class FakeClock:
    def __init__(self) -> None:
        self.t_s = 1000.0
        self._lock = threading.Lock()

    def __call__(self) -> float:
        with self._lock:
            return self.t_s

    def advance(self, dt_s: float) -> None:
        with self._lock:
            self.t_s += dt_s


def wait_until(cond: Callable[[], bool], timeout_s: float = 2.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.01)
    return cond()


def test_gcs_liveness_lost_and_regained(make_link, gcs_factory) -> None:
    clock = FakeClock()
    link, runtime, port = make_link(clock=clock, gcs_timeout_s=5.0)
    assert link.gcs_age_s() is None and not link.gcs_connected
    gcs = gcs_factory(port)
    gcs.heartbeat()
    assert wait_until(lambda: runtime.link_changes == [True])
    clock.advance(3.0)
    assert link.gcs_age_s() == pytest.approx(3.0)
    time.sleep(0.1)
    assert link.gcs_connected and runtime.link_changes == [True]
    clock.advance(2.5)  # 5.5 s without a GCS heartbeat
    assert wait_until(lambda: runtime.link_changes == [True, False])
    assert not link.gcs_connected
    gcs.heartbeat()
    assert wait_until(lambda: runtime.link_changes == [True, False, True])
    assert link.gcs_age_s() == pytest.approx(0.0)


def test_mavlink1_ground_station_is_answered_in_mavlink1(make_link, gcs_factory) -> None:
    link, runtime, port = make_link()
    gcs = gcs_factory(port, version=1)
    gcs.heartbeat()
    hb = gcs.wait("HEARTBEAT", lambda m: m.get_msgbuf()[0] == 0xFE)
    assert hb.type == mav1.MAV_TYPE_SURFACE_BOAT
    ack = gcs.command(mav1.MAV_CMD_MISSION_START)
    assert ack.result == mav1.MAV_RESULT_ACCEPTED
    assert link.stats().peer_mavlink1
    assert [e.name for e in runtime.events] == ["start"]


def test_tcpin_and_udpout_endpoints() -> None:
    port = free_tcp_port()
    link = MavlinkGcsLink(MavlinkGcsConfig(endpoint=f"tcpin:127.0.0.1:{port}", params=PARAMS))
    link.start()
    gcs = None
    try:
        gcs = Gcs(f"tcp:127.0.0.1:{port}")
        assert gcs.wait("HEARTBEAT").type == mav2.MAV_TYPE_SURFACE_BOAT
        gcs.mav.param_request_read_send(1, 1, b"CRUISE_SPEED", -1)
        assert gcs.wait("PARAM_VALUE").param_value == pytest.approx(1.5)
    finally:
        if gcs is not None:
            gcs.close()
        link.stop()

    port = free_udp_port()
    listener = Gcs(f"udpin:127.0.0.1:{port}")
    link = MavlinkGcsLink(MavlinkGcsConfig(endpoint=f"udpout:127.0.0.1:{port}"))
    link.start()
    try:
        assert listener.wait("HEARTBEAT", beat=False).type == mav2.MAV_TYPE_SURFACE_BOAT
    finally:
        link.stop()
        listener.close()


def test_start_errors_are_clear() -> None:
    port = free_tcp_port()  # nothing listens there
    link = MavlinkGcsLink(MavlinkGcsConfig(endpoint=f"tcp:127.0.0.1:{port}"))
    with pytest.raises(MavlinkError, match="cannot open"):
        link.start()
    link.stop()
    link.stop()  # idempotent


def test_tcp_client_redials_after_the_ground_station_restarts() -> None:
    port = free_tcp_port()
    listener = Gcs(f"tcpin:127.0.0.1:{port}")
    link = MavlinkGcsLink(MavlinkGcsConfig(endpoint=f"tcp:127.0.0.1:{port}"))
    link.start()
    try:
        assert listener.wait("HEARTBEAT", beat=False).type == mav2.MAV_TYPE_SURFACE_BOAT
        listener.close()
        time.sleep(0.5)
        listener = Gcs(f"tcpin:127.0.0.1:{port}")
        assert listener.wait("HEARTBEAT", beat=False, timeout_s=5.0).autopilot == 0
    finally:
        link.stop()
        listener.close()


def test_random_bytes_on_a_tcp_stream_do_not_crash_the_link() -> None:
    port = free_tcp_port()
    link = MavlinkGcsLink(MavlinkGcsConfig(endpoint=f"tcpin:127.0.0.1:{port}", params=PARAMS))
    link.start()
    rng = np.random.default_rng(7)
    request = mav2.MAVLink_param_request_read_message(1, 1, b"PID_KD", -1)
    good = request.pack(mav2.MAVLink(None, 255, 190))
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=2.0) as stream:
            for _ in range(200):
                stream.sendall(rng.integers(0, 256, 64, dtype=np.uint8).tobytes())
            stream.settimeout(0.1)
            codec = mav2.MAVLink(None, 255, 190)
            codec.robust_parsing = True
            answer = None
            deadline = time.monotonic() + 5.0
            # In a byte stream garbage may swallow a frame: ask again, as a GCS would.
            while answer is None and time.monotonic() < deadline:
                stream.sendall(good)
                try:
                    data = stream.recv(65536)
                except TimeoutError:
                    continue
                for msg in codec.parse_buffer(data) or []:
                    if msg.get_type() == "PARAM_VALUE" and msg.param_id == "PID_KD":
                        answer = msg
        assert answer is not None and answer.param_value == pytest.approx(0.4)
        assert link.stats().bad_data > 0
        assert link.stats().handler_errors == 0
    finally:
        link.stop()
