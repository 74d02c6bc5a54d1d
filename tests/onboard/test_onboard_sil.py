"""Software in the loop: the onboard runtime against the low-level emulator.

Real components only: a mosquitto broker on a free loopback port, the emulator of
the boat's embedded computer (MQTT /Ctrl in, NMEA over TCP out, the vessel
simulator on the wall clock), the onboard runtime as `missionkit run` builds it,
and a pymavlink ground station over UDP. The NMEA stream passes a TCP relay the
tests can cut or fill with garbage. Missions are short (two legs of 12-15 m).
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from pymavlink import mavutil

from missionkit.engine.registry import Registry
from missionkit.links import MqttLinkConfig
from missionkit.links.ins_tcp import InsTcpConfig
from missionkit.lowlevel.config import make_config
from missionkit.lowlevel.emulator import LowLevelEmulator
from missionkit.mission.validate import validate_text
from missionkit.onboard.config import FailsafeSection, GcsSection, OnboardConfig
from missionkit.onboard.runtime import OnboardRuntime, RunLog
from missionkit.sim import Simulator, load_vessel, load_world

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location(
    "_links_conftest_sil", ROOT / "tests" / "links" / "conftest.py"
)
assert _spec is not None and _spec.loader is not None
_links = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_links)

MISSION = """\
version: 1
mission: sil_short
description: two short legs for software-in-the-loop tests
origin: {lat: 22.0185, lon: 113.7120}
guidance: {speed: 1.5 m/s, victory_radius: 3 m}
initial: ready
states:
  ready: {description: wait for start, action: stop}
  legs:
    description: two legs
    action: {follow_path: {waypoints: [{x: 0, y: 0}, {x: 15, y: 0}, {x: 15, y: 12}]}}
  done: {description: finished, action: stop, final: true}
transitions:
  - {from: ready, to: legs, on: start}
  - {from: legs, to: done, when: path_done}
  - {from: legs, to: ready, on: abort}
"""


def free_port(kind: int = socket.SOCK_STREAM) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_until(cond: Callable[[], bool], timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.05)
    return cond()


class Relay:
    """A TCP relay of the NMEA stream that can be cut, or fed garbage."""

    def __init__(self, upstream_port: int) -> None:
        self.upstream = upstream_port
        self.server = socket.create_server(("127.0.0.1", 0))
        self.port = self.server.getsockname()[1]
        self.passing = threading.Event()
        self.passing.set()
        self.garbage = b""
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        self.server.settimeout(0.2)
        while not self._stop.is_set():
            try:
                down, _ = self.server.accept()
            except TimeoutError:
                continue
            try:
                up = socket.create_connection(("127.0.0.1", self.upstream), timeout=2.0)
            except OSError:
                down.close()
                continue
            up.settimeout(0.2)
            with up, down:
                while not self._stop.is_set():
                    try:
                        data = up.recv(4096)
                    except TimeoutError:
                        continue
                    if not data:
                        break
                    if self.garbage:
                        data, self.garbage = self.garbage + data, b""
                    if self.passing.is_set():
                        try:
                            down.sendall(data)
                        except OSError:
                            break

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        self.server.close()


class GroundStation:
    """A pymavlink client that keeps sending its heartbeat."""

    def __init__(self, port: int) -> None:
        self.conn = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=255)
        self.beating = True
        self._last = 0.0
        self.texts: list[str] = []

    def beat(self) -> None:
        if self.beating and time.monotonic() - self._last > 0.5:
            self.conn.mav.heartbeat_send(
                mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0
            )
            self._last = time.monotonic()

    def wait(
        self, kind: str, cond: Callable[[Any], bool] = lambda m: True, timeout_s: float = 5.0
    ) -> Any:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.beat()
            msg = self.conn.recv_match(blocking=True, timeout=0.05)
            if msg is None:
                continue
            if msg.get_type() == "STATUSTEXT":
                self.texts.append(msg.text)
            if msg.get_type() == kind and cond(msg):
                return msg
        raise AssertionError(f"no {kind} within {timeout_s} s (texts: {self.texts[-5:]})")

    def command(self, cmd: int, p1: float = 0.0) -> Any:
        self.conn.mav.command_long_send(1, 1, cmd, 0, p1, 0, 0, 0, 0, 0, 0)
        return self.wait("COMMAND_ACK", lambda m: m.command == cmd)

    def close(self) -> None:
        self.conn.close()


@pytest.fixture
def rig(tmp_path: Path) -> Iterator[dict[str, Any]]:
    broker = _links.Broker(tmp_path)
    broker.start()
    sim = Simulator(
        load_vessel(ROOT / "vessels/iivc_catamaran.yaml"),
        load_world(ROOT / "worlds/calm.yaml"),
        seed=2,
    )
    emu = LowLevelEmulator(sim, make_config(broker_port=broker.port, nmea_port=0))
    emu.start()
    assert emu.wait_connected(5.0)
    relay = Relay(emu.nmea_port)
    gcs_port = free_port(socket.SOCK_DGRAM)
    config = OnboardConfig(
        ins=InsTcpConfig(port=relay.port, backoff_initial_s=0.1, backoff_max_s=0.5),
        mqtt=MqttLinkConfig(
            port=broker.port, client_id="missionkit-sil", battery_topic="/Battery", keepalive_s=2
        ),
        gcs=GcsSection(endpoint=f"udpin:127.0.0.1:{gcs_port}", timeout_s=2.0),
        failsafe=FailsafeSection(nav_timeout_s=0.5, gcs_lost="hold"),
        log_dir=str(tmp_path / "runs"),
    )
    registry = Registry.discover()
    mission = validate_text(MISSION, registry, "sil.yaml").mission
    assert mission is not None
    runtime = OnboardRuntime(mission, config, registry, log=RunLog(tmp_path / "run"))
    runtime.start()
    gcs = GroundStation(gcs_port)
    parts = {
        "broker": broker,
        "emu": emu,
        "relay": relay,
        "runtime": runtime,
        "gcs": gcs,
        "tmp": tmp_path,
    }
    try:
        yield parts
    finally:
        gcs.close()
        runtime.stop()
        relay.stop()
        emu.stop()
        broker.stop()


def log_records(folder: Path) -> list[dict[str, Any]]:
    """The whole records of a run folder's JSON-lines log so far."""
    import json

    out = []
    for line in (folder / "log.jsonl").read_text().splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:  # the line being written
            break
    return out


def test_the_ground_station_sees_the_battery_charge_from_the_vessels_range(
        tmp_path: Path) -> None:
    """The shipped vessel file gives the 6S packs' range (21.0-25.2 V): SYS_STATUS says
    the voltage the embedded computer publishes and the charge read from it."""
    with cli_run(tmp_path) as (_proc, gcs):
        msg = gcs.wait("SYS_STATUS", lambda m: m.voltage_battery != 65535, timeout_s=10.0)
    volts = msg.voltage_battery / 1000.0
    assert 21.0 < volts <= 25.3
    expected = 100.0 * (volts - 21.0) / (25.2 - 21.0)
    assert abs(msg.battery_remaining - min(100.0, expected)) <= 1.0, (volts, msg)


def arm_and_start(gcs: GroundStation) -> None:
    gcs.wait("HEARTBEAT", lambda m: m.type == mavutil.mavlink.MAV_TYPE_SURFACE_BOAT)
    ack = gcs.command(mavutil.mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    assert ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED
    gcs.wait("HEARTBEAT", lambda m: m.base_mode & mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
    ack = gcs.command(mavutil.mavlink.MAV_CMD_MISSION_START)
    assert ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED


def test_ground_station_tunes_starts_and_sees_the_mission_finish(rig: dict[str, Any]) -> None:
    gcs, runtime, emu = rig["gcs"], rig["runtime"], rig["emu"]
    gcs.wait("HEARTBEAT")
    # thrusters at zero while disarmed, and start refused
    ack = gcs.command(mavutil.mavlink.MAV_CMD_MISSION_START)
    assert ack.result != mavutil.mavlink.MAV_RESULT_ACCEPTED
    assert emu.thrusters == (0.0, 0.0)
    wanted = {"LOS_LOOKAHEAD", "PID_KP", "PID_KI", "PID_KD", "CRUISE_SPEED", "WP_RADIUS"}
    names: set[str] = set()
    gcs.conn.mav.param_request_list_send(1, 1)
    deadline = time.monotonic() + 10
    while not wanted <= names and time.monotonic() < deadline:
        try:
            names.add(gcs.wait("PARAM_VALUE", timeout_s=2.0).param_id)
        except AssertionError:  # UDP: ask again for what is missing, as a GCS does
            for name in wanted - names:
                gcs.conn.mav.param_request_read_send(1, 1, name.encode(), -1)
    assert wanted <= names
    gcs.conn.mav.param_set_send(1, 1, b"PID_KP", 1.2, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
    gcs.wait("PARAM_VALUE", lambda m: m.param_id == "PID_KP" and abs(m.param_value - 1.2) < 1e-6)
    assert wait_until(lambda: runtime.tuning["kp"] == pytest.approx(1.2), 2.0)
    arm_and_start(gcs)
    gcs.wait("MISSION_ITEM_REACHED", timeout_s=30.0)
    gcs.wait("STATUSTEXT", lambda m: "-> done" in m.text, timeout_s=40.0)
    assert runtime.engine.finished
    # the end is reported: a text, MISSION_CURRENT COMPLETE, HOLD (the final state stops)
    if not any("mission complete in done" in t for t in gcs.texts):  # (said already?)
        gcs.wait("STATUSTEXT", lambda m: "mission complete in done" in m.text, timeout_s=2.0)
    assert runtime.gcs.status.mission_done  # MISSION_CURRENT COMPLETE (MAVLink 2 field)
    gcs.wait("HEARTBEAT", lambda m: m.type == mavutil.mavlink.MAV_TYPE_SURFACE_BOAT
             and m.custom_mode == 4, timeout_s=3.0)
    x, y = emu.sim.truth().x_m, emu.sim.truth().y_m
    assert math.hypot(x - 15.0, y - 12.0) < 6.0  # done 3 m before the end, plus the corner
    assert wait_until(lambda: emu.thrusters == (0.0, 0.0), 2.0)  # final state: stopped
    # every input and output is in the run log, with times
    import json

    runtime.log.flush()
    records = [json.loads(line) for line in (rig["tmp"] / "run" / "log.jsonl").open()]
    kinds = {r["kind"] for r in records}
    assert {"nmea_raw", "command", "gcs_command", "param", "transition", "text"} <= kinds
    raw = "".join(r["data"] for r in records if r["kind"] == "nmea_raw")
    assert "$GPFPD," in raw
    assert all(r["t_s"] >= 0 for r in records)
    # and in run.mcap: fixes, the raw MQTT and MAVLink traffic both ways
    from missionkit.logs.read import read_run

    runtime.log.mcap.close()  # finish the file; the runtime's later records are dropped
    mcap = read_run(rig["tmp"] / "run" / "run.mcap")
    counts = mcap.counts()
    assert counts["/gnss"] > 50 and counts["/ins"] == counts["/gnss"] and counts["/raw/ins"] > 0
    for link in ("/raw/mqtt", "/raw/mavlink"):
        assert {m.data["direction"] for m in mcap.messages[link]} == {"in", "out"}, link


def test_a_mid_leg_param_set_keeps_the_current_waypoint(rig: dict[str, Any]) -> None:
    """Issue 11: PARAM_SET of PID_KP mid-leg sent MISSION_CURRENT from the active item
    back to 1 (the autopilot was rebuilt and its path restarted at the first leg)."""
    gcs, runtime = rig["gcs"], rig["runtime"]
    arm_and_start(gcs)
    gcs.wait("MISSION_CURRENT", lambda m: m.seq == 2, timeout_s=30.0)  # on the second leg
    for name, value in ((b"PID_KP", 1.2), (b"LOS_LOOKAHEAD", 5.0), (b"CRUISE_SPEED", 1.2)):
        gcs.conn.mav.param_set_send(1, 1, name, value, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
    assert wait_until(lambda: runtime.tuning["cruise_mps"] == pytest.approx(1.2), 3.0)
    seqs = []
    deadline = time.monotonic() + 3.0
    while time.monotonic() < deadline and not runtime.engine.finished:
        msg = gcs.wait("MISSION_CURRENT", timeout_s=2.0)
        seqs.append(msg.seq)
    assert seqs and min(seqs) >= 2, seqs  # never back to an earlier item
    assert runtime.autopilot.config.kp == pytest.approx(1.2)
    assert runtime.autopilot.config.lookahead_m == pytest.approx(5.0)
    gcs.wait("STATUSTEXT", lambda m: "-> done" in m.text, timeout_s=40.0)


def test_cut_nmea_stops_the_thrusters_within_the_timeout(rig: dict[str, Any]) -> None:
    gcs, relay, emu, runtime = rig["gcs"], rig["relay"], rig["emu"], rig["runtime"]
    arm_and_start(gcs)
    assert wait_until(lambda: max(map(abs, emu.thrusters)) > 0.05, 10.0)
    relay.passing.clear()
    t_cut = time.monotonic()
    # the runtime's own failsafe (nav 0.5 s + one control period), not only the emulator's
    assert wait_until(lambda: runtime._failsafe.startswith("navigation stale"), 1.5)
    assert time.monotonic() - t_cut < 0.5 + 0.1 + 0.5
    assert wait_until(lambda: emu.thrusters == (0.0, 0.0), 1.5)
    gcs.wait("STATUSTEXT", lambda m: "navigation stale" in m.text)
    # the INS link itself: stale after its 1 s without a byte, said within a second
    gcs.wait("STATUSTEXT", lambda m: "INS link LOST" in m.text, timeout_s=2.5)
    assert time.monotonic() - t_cut < 1.0 + 1.0 + 0.5
    gps = mavutil.mavlink.MAV_SYS_STATUS_SENSOR_GPS
    gcs.wait("SYS_STATUS", lambda m: not m.onboard_control_sensors_health & gps, timeout_s=1.5)
    relay.passing.set()
    assert wait_until(lambda: max(map(abs, emu.thrusters)) > 0.05, 5.0)  # resumes
    assert runtime._failsafe == ""
    gcs.wait("STATUSTEXT", lambda m: "INS link up" in m.text, timeout_s=2.0)
    gcs.wait("SYS_STATUS", lambda m: m.onboard_control_sensors_health & gps, timeout_s=1.5)


def test_garbage_nmea_and_random_mavlink_bytes_crash_nothing(rig: dict[str, Any]) -> None:
    gcs, relay, emu, runtime = rig["gcs"], rig["relay"], rig["emu"], rig["runtime"]
    arm_and_start(gcs)
    relay.garbage = os.urandom(3000) + b"$GPGGA,bad*00\r\n$GPFPD,,,,*7F\r\n"
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    port = int(runtime.config.gcs.endpoint.rsplit(":", 1)[1])
    for _ in range(300):
        sock.sendto(os.urandom(64), ("127.0.0.1", port))
    sock.close()
    gcs.wait("STATUSTEXT", lambda m: "-> done" in m.text, timeout_s=40.0)
    assert runtime.ins.status.connected
    truth = emu.sim.truth()
    assert math.hypot(truth.x_m, truth.y_m) > 12.0  # the mission went on to its end


def test_broker_restart_mid_mission(rig: dict[str, Any]) -> None:
    """A lost broker is said within a second (STATUSTEXT, SYS_STATUS, the log), runs
    the `broker_lost` failsafe (hold), and commanding resumes ramping from zero after a
    fix newer than the broker's return."""
    import json

    from missionkit.links.mavlink_telemetry import LINK_SENSORS

    gcs, broker, emu, runtime = rig["gcs"], rig["broker"], rig["emu"], rig["runtime"]
    arm_and_start(gcs)
    assert wait_until(lambda: max(map(abs, emu.thrusters)) > 0.05, 10.0)
    motors = LINK_SENSORS["broker"]
    status = gcs.wait("SYS_STATUS")
    assert status.onboard_control_sensors_present & motors
    assert status.onboard_control_sensors_health & motors
    broker.kill()
    killed = time.monotonic()
    gcs.wait("STATUSTEXT", lambda m: "MQTT broker link LOST" in m.text, timeout_s=3.0)
    said = time.monotonic() - killed
    assert said < 1.5  # within a second of the link's own notice (paho's, at once here)
    gcs.wait("SYS_STATUS", lambda m: not m.onboard_control_sensors_health & motors,
             timeout_s=1.5)
    assert wait_until(lambda: emu.thrusters == (0.0, 0.0), 2.0)  # no commands reach it
    assert type(runtime._override).__name__ == "HoldPosition"  # broker_lost: hold
    broker.start()
    assert wait_until(lambda: runtime.mqtt.connected, 15.0)
    gcs.wait("STATUSTEXT", lambda m: "MQTT broker link up" in m.text, timeout_s=3.0)
    gcs.wait("STATUSTEXT", lambda m: "ramping from zero" in m.text, timeout_s=3.0)
    gcs.wait("SYS_STATUS", lambda m: m.onboard_control_sensors_health & motors, timeout_s=2.0)
    end = time.monotonic() + 4.0
    while time.monotonic() < end:
        gcs.beat()
        time.sleep(0.05)
    runtime.log.sync()
    records = [json.loads(x) for x in (rig["tmp"] / "run" / "log.jsonl").read_text().splitlines()]
    links = [(r["link"], r["up"]) for r in records if r["kind"] == "link"]
    lost = links.index(("broker", False))
    assert ("broker", True) in links[lost:]
    lost_t = next(r["t_s"] for r in records if r["kind"] == "link" and r["link"] == "broker"
                  and not r["up"])
    back = next(r["t_s"] for r in records if r["kind"] == "link" and r["link"] == "broker"
                and r["up"] and r["t_s"] > lost_t)
    after = [r for r in records if r["kind"] == "command" and r["t_s"] > back]
    moving = [r for r in after if max(map(abs, r["values"])) > 0.0]
    assert moving, after[:5]
    first = max(map(abs, moving[0]["values"]))
    assert first < 0.2  # from zero, not the last command before the loss
    peak = max(max(map(abs, r["values"])) for r in moving[:40])
    assert peak > first
    # the operator resumes the mission from the hold; it finishes
    ack = gcs.command(mavutil.mavlink.MAV_CMD_DO_PAUSE_CONTINUE, 1)
    assert ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED
    gcs.wait("STATUSTEXT", lambda m: "-> done" in m.text, timeout_s=45.0)


def test_ground_station_lost_holds_position(rig: dict[str, Any]) -> None:
    gcs, runtime = rig["gcs"], rig["runtime"]
    arm_and_start(gcs)
    time.sleep(1.0)
    gcs.beating = False
    assert wait_until(lambda: runtime._override is not None, 6.0)
    assert type(runtime._override).__name__ == "HoldPosition"


def test_run_command_starts_and_stops_on_sigterm(tmp_path: Path) -> None:
    mission = tmp_path / "m.yaml"
    mission.write_text(MISSION)
    # the shipped vessel file (its `onboard:` is the boat's LAN), the addresses of this
    # computer from the command line, as against `missionkit lowlevel-sim`
    proc = subprocess.Popen(
        [sys.executable, "-m", "missionkit", "run", str(mission),
         "--vessel", str(ROOT / "vessels/iivc_catamaran.yaml"),
         "--ins", f"127.0.0.1:{free_port()}", "--broker", f"127.0.0.1:{free_port()}",
         "--gcs", f"udpin:127.0.0.1:{free_port(socket.SOCK_DGRAM)}",
         "--log-dir", str(tmp_path / "runs")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline() if proc.stdout else ""
        assert "running" in line, line + (proc.stderr.read() if proc.stderr else "")
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=15)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "stopped (thrusters at zero)" in out
    assert "Traceback" not in err


def test_run_command_refuses_a_broken_vessel_file(tmp_path: Path) -> None:
    mission = tmp_path / "m.yaml"
    mission.write_text(MISSION)
    vessel = tmp_path / "vessel.yaml"
    vessel.write_text("onboard:\n  failsafe: {nav_timeot_s: 1}\n")
    out = subprocess.run(
        [sys.executable, "-m", "missionkit", "run", str(mission), "--vessel", str(vessel)],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert out.returncode == 1
    assert "vessel.yaml:2:" in out.stderr and "[unknown-key]" in out.stderr
    assert "Traceback" not in out.stderr


def test_an_uploaded_waypoint_list_runs_as_the_mission(rig: dict[str, Any]) -> None:
    from missionkit.guidance.frame import LocalFrame

    gcs, runtime, emu = rig["gcs"], rig["runtime"], rig["emu"]
    frame = LocalFrame(22.0185, 113.7120)
    points = [frame.to_geodetic(x, y) for x, y in ((0.0, 0.0), (12.0, 3.0), (20.0, 10.0))]
    gcs.wait("HEARTBEAT")
    gcs.conn.mav.mission_count_send(1, 1, len(points), mavutil.mavlink.MAV_MISSION_TYPE_MISSION)
    for _ in points:
        req = gcs.wait("MISSION_REQUEST_INT", timeout_s=3.0)
        lat, lon = points[req.seq]
        gcs.conn.mav.mission_item_int_send(
            1, 1, req.seq, mavutil.mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            mavutil.mavlink.MAV_CMD_NAV_WAYPOINT, 0, 1, 0, 0, 0, 0,
            int(lat * 1e7), int(lon * 1e7), 0.0, mavutil.mavlink.MAV_MISSION_TYPE_MISSION,
        )
    ack = gcs.wait("MISSION_ACK", timeout_s=3.0)
    assert ack.type == mavutil.mavlink.MAV_MISSION_ACCEPTED
    assert wait_until(lambda: runtime.engine.mission.name == "uploaded_waypoints", 5.0)
    # the operator is told what the upload replaced (the log has the STATUSTEXT whole)
    said = [r["text"] for r in log_records(rig["tmp"] / "run") if r["kind"] == "text"]
    assert any("upload of 3 waypoints replaces mission `sil_short`" in t for t in said), said
    arm_and_start(gcs)
    gcs.wait("STATUSTEXT", lambda m: "-> finished" in m.text, timeout_s=45.0)
    truth = emu.sim.truth()
    assert math.hypot(truth.x_m - 20.0, truth.y_m - 10.0) < 7.0


def test_low_battery_runs_the_configured_action(rig: dict[str, Any]) -> None:
    gcs, runtime = rig["gcs"], rig["runtime"]
    # the emulator's battery reads ~25 V: a 30 V threshold makes it low at once
    runtime.config = runtime.config.model_copy(
        update={"failsafe": replace_failsafe(runtime.config.failsafe, low_battery_v=30.0)}
    )
    arm_and_start(gcs)
    assert wait_until(lambda: runtime._failsafe.startswith("low battery"), 5.0)
    assert type(runtime._override).__name__ == "ApproachPoint"  # `return` to the start
    if not any("low battery" in text for text in gcs.texts):
        gcs.wait("STATUSTEXT", lambda m: "low battery" in m.text)


def replace_failsafe(section: FailsafeSection, **changes: Any) -> FailsafeSection:
    return section.model_copy(update=changes)


def test_an_exception_in_the_control_step_zeroes_the_thrusters(rig: dict[str, Any]) -> None:
    gcs, runtime, emu = rig["gcs"], rig["runtime"], rig["emu"]
    arm_and_start(gcs)
    assert wait_until(lambda: max(map(abs, emu.thrusters)) > 0.05, 10.0)

    def broken(*_args: Any) -> Any:
        raise RuntimeError("autopilot exploded")

    runtime.autopilot.step = broken  # type: ignore[method-assign]
    gcs.wait("STATUSTEXT", lambda m: "control fault" in m.text and "exploded" in m.text)
    assert wait_until(lambda: emu.thrusters == (0.0, 0.0), 1.0)


@contextlib.contextmanager
def cli_run(tmp_path: Path) -> Iterator[tuple[subprocess.Popen[str], GroundStation]]:
    """`missionkit run` of MISSION as a user starts it (the shipped vessel file, this
    computer's addresses on the command line) against a real mosquitto and the
    low-level emulator, with a pymavlink ground station; everything stopped after."""
    broker = _links.Broker(tmp_path)
    broker.start()
    sim = Simulator(load_vessel(ROOT / "vessels/iivc_catamaran.yaml"),
                    load_world(ROOT / "worlds/calm.yaml"), seed=2)
    emu = LowLevelEmulator(sim, make_config(broker_port=broker.port, nmea_port=0))
    emu.start()
    proc: subprocess.Popen[str] | None = None
    gcs: GroundStation | None = None
    try:
        assert emu.wait_connected(5.0)
        gcs_port = free_port(socket.SOCK_DGRAM)
        mission = tmp_path / "m.yaml"
        mission.write_text(MISSION)
        proc = subprocess.Popen(
            [sys.executable, "-m", "missionkit", "run", str(mission),
             "--vessel", str(ROOT / "vessels/iivc_catamaran.yaml"),
             "--ins", f"127.0.0.1:{emu.nmea_port}", "--broker", f"127.0.0.1:{broker.port}",
             "--gcs", f"udpin:127.0.0.1:{gcs_port}", "--log-dir", str(tmp_path / "runs")],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = proc.stdout.readline() if proc.stdout else ""
        assert "running" in line, line
        gcs = GroundStation(gcs_port)
        yield proc, gcs
    finally:
        if proc is not None and proc.poll() is None:
            proc.kill()
        if gcs is not None:
            gcs.close()
        emu.stop()
        broker.stop()


def test_a_sigkilled_run_leaves_its_log_complete_to_the_last_second(tmp_path: Path) -> None:
    """Power loss is the usual way a boat's run ends badly: `missionkit run`, armed and
    under way on the SIL, is SIGKILLed; its JSONL log holds records up to less than a
    second before the kill, and its MCAP (no footer) reads back to its last chunk."""
    import json

    from missionkit.logs.read import read_run

    with cli_run(tmp_path) as (proc, gcs):
        arm_and_start(gcs)
        # under way for a few seconds (the boat moves: GLOBAL_POSITION_INT speed > 0.3 m/s)
        gcs.wait("GLOBAL_POSITION_INT", lambda m: math.hypot(m.vx, m.vy) > 30, timeout_s=10.0)
        # and at least 3.5 s into the run (it can be under way 0.4 s after the start)
        logs = list((tmp_path / "runs").glob("*/log.jsonl"))
        started = json.loads(logs[0].read_text().splitlines()[0])["wall_clock_s"]
        end = max(time.time() + 2.5, started + 3.5)
        while time.time() < end:
            gcs.beat()
            time.sleep(0.05)
        killed_at = time.time()
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    (folder,) = (tmp_path / "runs").iterdir()
    lines = (folder / "log.jsonl").read_text().splitlines()
    records = [json.loads(x) for x in lines if x.strip()]
    start = records[0]
    assert start["kind"] == "start" and start["mission"] == "sil_short"
    run_t_at_kill = killed_at - start["wall_clock_s"]
    assert run_t_at_kill > 3.0
    last = max(r["t_s"] for r in records)
    assert run_t_at_kill - last < 1.0, (run_t_at_kill, last)
    assert any(r["kind"] == "command" for r in records[-40:])  # it was commanding
    assert any(r["kind"] == "transition" and r["state"] == "legs" for r in records)
    log = read_run(folder / "run.mcap", truncated_ok=True)
    assert log.truncated
    commands = log.messages.get("/command", [])
    assert commands
    newest = max(m.data["t_s"] for m in commands)
    assert run_t_at_kill - newest < 1.5, (run_t_at_kill, newest)
    # and the killed run is still a run folder the scorer reads (not completed)
    score = subprocess.run([sys.executable, "-m", "missionkit", "score", str(folder)],
                           capture_output=True, text=True, timeout=60)
    assert score.returncode == 1 and "not completed" in score.stdout, score.stdout + score.stderr


def test_run_takes_this_computers_addresses_from_the_command_line(tmp_path: Path) -> None:
    import argparse

    from missionkit.cli.run import overridden
    from missionkit.onboard.config import load_onboard

    config, _, _ = load_onboard(ROOT / "vessels/iivc_catamaran.yaml")
    assert config is not None and config.ins.host == "192.168.1.20"  # the boat's LAN
    args = argparse.Namespace(ins="127.0.0.1:4101", broker=":1884",
                              gcs="udpin:127.0.0.1:14551", log_dir=str(tmp_path),
                              camera="rtsp://127.0.0.1:8554/camera", lidar="2369",
                              radar="127.0.0.1:4002")
    local = overridden(config, args)
    assert local.sensors.camera_url == "rtsp://127.0.0.1:8554/camera"
    assert (local.sensors.lidar_host, local.sensors.lidar_port) == ("0.0.0.0", 2369)
    assert (local.sensors.radar_host, local.sensors.radar_port) == ("127.0.0.1", 4002)
    assert (local.ins.host, local.ins.port) == ("127.0.0.1", 4101)
    assert (local.mqtt.host, local.mqtt.port) == ("127.0.0.1", 1884)
    assert local.mqtt.battery_topic == config.mqtt.battery_topic  # the rest is the file's
    assert local.gcs.endpoint == "udpin:127.0.0.1:14551" and local.log_dir == str(tmp_path)
    out = subprocess.run(
        [sys.executable, "-m", "missionkit", "run", str(ROOT / "missions/task1_path.yaml"),
         "--vessel", str(ROOT / "vessels/iivc_catamaran.yaml"), "--ins", "localhost"],
        capture_output=True, text=True, timeout=60)
    assert out.returncode == 1
    assert "--ins 'localhost': give HOST:PORT" in out.stderr and "Traceback" not in out.stderr


def test_ground_station_modes_hold_auto_rtl_manual(rig: dict[str, Any]) -> None:
    """The modes a ground station sets (DO_SET_MODE, and the SET_MODE message) change
    what the boat does, and HEARTBEAT's custom_mode (Rover numbers) says which it is in."""
    from missionkit.links.mavlink_types import ROVER_MODES

    gcs, emu, runtime = rig["gcs"], rig["emu"], rig["runtime"]
    custom = mavutil.mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED

    def mode(name: str, message: bool = False) -> None:
        if message:  # the SET_MODE message, as older ground stations send it
            gcs.conn.mav.set_mode_send(1, custom, ROVER_MODES[name])
            ack = gcs.wait("COMMAND_ACK", lambda m: m.command == 11)
        else:
            gcs.conn.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_DO_SET_MODE, 0,
                                           custom, ROVER_MODES[name], 0, 0, 0, 0, 0)
            ack = gcs.wait("COMMAND_ACK",
                           lambda m: m.command == mavutil.mavlink.MAV_CMD_DO_SET_MODE)
        assert ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED
        gcs.wait("HEARTBEAT", lambda m: m.type == mavutil.mavlink.MAV_TYPE_SURFACE_BOAT
                 and m.custom_mode == ROVER_MODES[name], timeout_s=3.0)

    gcs.wait("HEARTBEAT", lambda m: m.type == mavutil.mavlink.MAV_TYPE_SURFACE_BOAT
             and m.custom_mode == ROVER_MODES["MANUAL"])  # disarmed
    ack = gcs.command(mavutil.mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    assert ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED
    gcs.wait("HEARTBEAT", lambda m: m.custom_mode == ROVER_MODES["HOLD"])  # armed, not started
    mode("AUTO")  # starts the mission
    assert wait_until(lambda: max(map(abs, emu.thrusters)) > 0.05, 10.0)
    assert runtime.engine.state == "legs"
    mode("HOLD", message=True)
    assert runtime.engine.paused
    mode("AUTO")
    assert not runtime.engine.paused
    mode("RTL")  # the mission has no `on: return`: the engine goes home
    assert runtime.engine.returning and runtime.control.overriding == ""
    mode("MANUAL", message=True)
    assert wait_until(lambda: emu.thrusters == (0.0, 0.0), 2.0)  # missionkit let go
    sent = runtime.commands_sent
    time.sleep(0.5)
    assert runtime.commands_sent == sent
    mode("AUTO")
    assert wait_until(lambda: runtime.commands_sent > sent, 2.0)
    # a mode the boat does not have is refused
    gcs.conn.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_DO_SET_MODE, 0, custom, 15,
                                   0, 0, 0, 0, 0)
    ack = gcs.wait("COMMAND_ACK", lambda m: m.command == mavutil.mavlink.MAV_CMD_DO_SET_MODE)
    assert ack.result == mavutil.mavlink.MAV_RESULT_DENIED


def test_mission_end_disarm(rig: dict[str, Any]) -> None:
    gcs, runtime = rig["gcs"], rig["runtime"]
    runtime.config = runtime.config.model_copy(update={"mission_end": "disarm"})
    arm_and_start(gcs)
    gcs.wait("STATUSTEXT", lambda m: "mission complete in done: disarm" in m.text,
             timeout_s=45.0)
    gcs.wait("HEARTBEAT", lambda m: m.type == mavutil.mavlink.MAV_TYPE_SURFACE_BOAT
             and not m.base_mode & mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED, timeout_s=3.0)
    assert not runtime.armed


def test_home_position_asked_and_set(rig: dict[str, Any]) -> None:
    gcs, runtime = rig["gcs"], rig["runtime"]
    arm_and_start(gcs)
    ack = gcs.command(mavutil.mavlink.MAV_CMD_GET_HOME_POSITION)
    assert ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED
    home = gcs.wait("HOME_POSITION")
    x, y = runtime.frame.to_local(home.latitude / 1e7, home.longitude / 1e7)
    assert math.hypot(x, y) < 1.0  # where the boat was at its first fix: the origin
    lat, lon = runtime.frame.to_geodetic(5.0, -4.0)
    gcs.conn.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_DO_SET_HOME, 0,
                                   0, 0, 0, 0, lat, lon, 0)
    ack = gcs.wait("COMMAND_ACK", lambda m: m.command == mavutil.mavlink.MAV_CMD_DO_SET_HOME)
    assert ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED
    moved = gcs.wait("HOME_POSITION", lambda m: abs(m.latitude / 1e7 - lat) < 1e-5,
                     timeout_s=3.0)  # sent at once when home changes
    assert abs(moved.longitude / 1e7 - lon) < 1e-5  # COMMAND_LONG params are float32
    ack = gcs.command(mavutil.mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH)
    assert ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED
    # the mission has no `on: return`: the engine goes to the home the operator set
    assert wait_until(lambda: runtime.engine.returning, 2.0)
    target = runtime.engine._way_home()
    assert type(target).__name__ == "ApproachPoint"
    assert math.hypot(target.x_m - 5.0, target.y_m + 4.0) < 1.0  # float32 lat/lon


def test_the_running_plan_downloads_as_the_mission(rig: dict[str, Any]) -> None:
    gcs, runtime = rig["gcs"], rig["runtime"]
    arm_and_start(gcs)
    assert wait_until(lambda: runtime.engine.state == "legs", 5.0)
    assert wait_until(lambda: len(runtime.gcs.mission.items) == 3, 3.0)
    gcs.conn.mav.mission_request_list_send(1, 1)
    count = gcs.wait("MISSION_COUNT")
    assert count.count == 3  # the YAML mission's follow_path: (0, 0), (15, 0), (15, 12)
    points = []
    for seq in range(count.count):
        gcs.conn.mav.mission_request_int_send(1, 1, seq)
        item = gcs.wait("MISSION_ITEM_INT", lambda m, s=seq: m.seq == s)
        points.append(runtime.frame.to_local(item.x / 1e7, item.y / 1e7))
    gcs.conn.mav.mission_ack_send(1, 1, mavutil.mavlink.MAV_MISSION_ACCEPTED)
    for (x, y), (ex, ey) in zip(points, [(0.0, 0.0), (15.0, 0.0), (15.0, 12.0)], strict=True):
        assert math.hypot(x - ex, y - ey) < 0.05


def test_an_onboard_run_is_a_run_folder_score_and_report_read(tmp_path: Path) -> None:
    """`missionkit run` writes timeseries.csv, summary.json and scene.json beside its log:
    `missionkit score` and `missionkit report` work on it as on a simulated run."""
    import json

    with cli_run(tmp_path) as (proc, gcs):
        arm_and_start(gcs)
        gcs.wait("STATUSTEXT", lambda m: "mission complete" in m.text, timeout_s=60.0)
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=15)
    mission = tmp_path / "m.yaml"
    (folder,) = (tmp_path / "runs").iterdir()
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["completed"] and summary["final_state"] == "done"
    assert summary["truth"] == "ins"
    assert [t["to"] for t in summary["transitions"]] == ["legs", "done"]
    scene = json.loads((folder / "scene.json").read_text())
    assert scene["files"]["mission"] == str(mission.resolve())
    assert scene["hull"]["length_m"] == 2.5 and scene["paths"]
    rows = (folder / "timeseries.csv").read_text().splitlines()
    assert rows[0].startswith("t_s,x_m,y_m") and len(rows) > 100
    score = subprocess.run([sys.executable, "-m", "missionkit", "score", str(folder)],
                           capture_output=True, text=True, timeout=60)
    assert score.returncode == 0, score.stdout + score.stderr
    assert "completed" in score.stdout
    report = subprocess.run([sys.executable, "-m", "missionkit", "report", str(folder)],
                            capture_output=True, text=True, timeout=120)
    assert report.returncode == 0, report.stdout + report.stderr
    assert (folder / "report" / "trajectory.png").stat().st_size > 10_000
