"""The emulator against a real mosquitto on 127.0.0.1 and real TCP clients.

The broker and subscriber helpers are the links tests' (tests/links/conftest.py),
loaded by path so that both test folders start mosquitto the same way.
"""

from __future__ import annotations

import importlib.util
import itertools
import math
import socket
import struct
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from missionkit.links import (
    CommandResult,
    ControlMode,
    InsTcpClient,
    InsTcpConfig,
    MqttLink,
    MqttLinkConfig,
    NmeaParser,
)
from missionkit.lowlevel.config import make_config
from missionkit.lowlevel.emulator import LowLevelEmulator
from missionkit.sim import Simulator, load_vessel, load_world

_spec = importlib.util.spec_from_file_location(
    "_links_conftest", Path(__file__).resolve().parent.parent / "links" / "conftest.py"
)
assert _spec is not None and _spec.loader is not None
_links = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_links)
Broker: Any = _links.Broker
Subscriber: Any = _links.Subscriber


@pytest.fixture
def broker(tmp_path: Path) -> Iterator[Any]:
    assert Path(_links.MOSQUITTO).exists(), "the mosquitto broker is installed by scripts/setup.sh"
    instance = Broker(tmp_path)
    instance.start()
    try:
        yield instance
    finally:
        instance.stop()


@pytest.fixture
def emulator(broker: Any) -> Iterator[Callable[..., LowLevelEmulator]]:
    made: list[LowLevelEmulator] = []

    def make(world: str = "worlds/calm.yaml", **fields: Any) -> LowLevelEmulator:
        sim = Simulator(load_vessel("vessels/iivc_catamaran.yaml"), load_world(world), seed=5)
        config = make_config(broker_port=broker.port, nmea_port=0, **fields)
        emu = LowLevelEmulator(sim, config)
        emu.start()
        made.append(emu)
        assert emu.wait_connected(5.0)
        return emu

    yield make
    for emu in made:
        emu.stop()


def wait_until(condition: Callable[[], bool], timeout_s: float = 3.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.02)
    return condition()


def read_fixes(port: int, count: int, timeout_s: float = 3.0) -> list[Any]:
    parser = NmeaParser()
    fixes: list[Any] = []
    with socket.create_connection(("127.0.0.1", port), timeout=1.0) as sock:
        deadline = time.monotonic() + timeout_s
        while len(fixes) < count and time.monotonic() < deadline:
            fixes += parser.feed(sock.recv(4096), time.monotonic())
    return fixes


def test_nmea_over_tcp_matches_the_simulator(emulator: Callable[..., LowLevelEmulator]) -> None:
    emu = emulator(world="worlds/iivc.yaml")
    fixes = read_fixes(emu.nmea_port, 5)
    assert len(fixes) >= 5
    sent = {round(nav.t_s, 3): nav for nav, _ in list(emu.recent_nmea)}
    start = emu.config.nmea.gps_tow_start_s
    for fix in fixes:
        assert fix.sentences == ("FPD",) and fix.is_valid
        nav = sent[round(fix.gps_tow_s - start, 3)]
        lat, lon = emu.frame.to_geodetic(nav.x_m, nav.y_m)
        assert fix.lat_deg == pytest.approx(lat, abs=1e-6)
        assert fix.lon_deg == pytest.approx(lon, abs=1e-6)
    tows = [f.gps_tow_s for f in fixes]
    assert all(b - a == pytest.approx(0.1, abs=1e-6) for a, b in itertools.pairwise(tows))


def test_gga_set_through_the_ins_client(emulator: Callable[..., LowLevelEmulator]) -> None:
    emu = emulator(nmea_sentences=("GGA", "RMC", "VTG", "HDT"))
    client = InsTcpClient(InsTcpConfig(host="127.0.0.1", port=emu.nmea_port), clock=time.monotonic)
    client.start()
    try:
        assert client.wait_for_fix(5, 5.0)
        fix = client.latest
        assert fix is not None and fix.is_valid and fix.heading_source == "HDT/THS"
        assert set(fix.sentences) == {"GGA", "RMC"}
        assert fix.lat_deg == pytest.approx(emu.config.origin_lat_deg, abs=1e-6)
        assert client.status.nmea.total_errors == 0
    finally:
        client.stop()


def test_ctrl_through_the_broker_moves_and_turns(
    emulator: Callable[..., LowLevelEmulator], broker: Any
) -> None:
    emu = emulator()
    watcher = Subscriber(broker, ["/Thrusters"])
    link = MqttLink(MqttLinkConfig(host="127.0.0.1", port=broker.port, client_id="test-ipc"))
    link.start()
    try:
        assert link.wait_connected(5.0)
        for _ in range(30):  # 3 s at 10 Hz
            assert link.publish_ctrl(speed=0.6, turn=0.3) is CommandResult.SENT
            time.sleep(0.1)
        truth = emu.sim.truth()
        assert emu.thrusters == pytest.approx((0.9, 0.3), abs=1e-6)
        assert truth.u_mps > 0.5 and truth.r_rps > 0.0 and truth.x_m > 0.5
        # the status topic carries the applied thrusters, +1 forward
        payloads = [p for _, p in watcher.drain(0.3)]
        left, right = struct.unpack("<ff", payloads[-1])
        assert (left, right) == pytest.approx((0.9, 0.3), abs=1e-6)
        # the sender falls silent (no stop frame): the emulator stops by itself
        quiet_s = time.monotonic()
        assert wait_until(lambda: emu.thrusters == (0.0, 0.0), 2.0)
        assert time.monotonic() - quiet_s < emu.config.command_timeout_s + 0.3
        assert emu.status.timed_out
        assert wait_until(
            lambda: any(struct.unpack("<ff", p) == (0.0, 0.0) for _, p in watcher.drain(0.1)), 2.0
        )
    finally:
        link.stop()
        watcher.close()


def test_diff_with_the_paper_sign(emulator: Callable[..., LowLevelEmulator], broker: Any) -> None:
    emu = emulator()
    sender = Subscriber(broker, [])
    try:
        for _ in range(20):
            sender.client.publish("/Diff", struct.pack("<ffB", -1.0, -1.0, 100))
            time.sleep(0.1)
        assert emu.thrusters == (1.0, 1.0)
        assert emu.sim.truth().u_mps > 1.0
        assert emu.status.counts["diff"] >= 15
    finally:
        sender.close()


def test_operator_takeover(emulator: Callable[..., LowLevelEmulator], broker: Any) -> None:
    emu = emulator()
    watcher = Subscriber(broker, ["/Mode"])
    assert watcher.get(3.0) == ("/Mode", b"\x00")  # retained, autonomous
    link = MqttLink(MqttLinkConfig(host="127.0.0.1", port=broker.port, client_id="test-ipc"))
    link.start()
    try:
        assert link.wait_connected(5.0)
        link.publish_ctrl(speed=0.5, turn=0.0)
        assert wait_until(lambda: emu.thrusters != (0.0, 0.0), 1.0)
        watcher.publish("/Mode/Set", b"1")
        assert watcher.get(3.0) == ("/Mode", b"\x01")
        assert wait_until(lambda: link.operator_has_control, 2.0)
        assert link.publish_ctrl(speed=0.5, turn=0.0) is CommandResult.REFUSED_REMOTE
        # a sender that ignores the mode is refused by the emulator itself
        raw = Subscriber(broker, [])
        for _ in range(5):
            raw.client.publish("/Ctrl", struct.pack("<ffB", 0.8, 0.0, 100))
            time.sleep(0.05)
        raw.close()
        assert wait_until(lambda: emu.status.counts["refused_remote"] >= 5, 2.0)
        assert emu.thrusters == (0.0, 0.0) and emu.mode is ControlMode.REMOTE
        # a (re)connecting computer learns the mode at once from the retained message
        late = Subscriber(broker, ["/Mode"])
        assert late.get(3.0) == ("/Mode", b"\x01")
        late.close()
        emu.set_mode(ControlMode.AUTONOMOUS)
        assert wait_until(lambda: not link.operator_has_control, 2.0)
    finally:
        link.stop()
        watcher.close()


def test_battery_is_published(emulator: Callable[..., LowLevelEmulator], broker: Any) -> None:
    emulator()
    link = MqttLink(
        MqttLinkConfig(
            host="127.0.0.1", port=broker.port, client_id="bat", battery_topic="/Battery"
        )
    )
    link.start()
    try:
        assert wait_until(lambda: link.status.battery_voltage_v is not None, 3.0)
        volts = link.status.battery_voltage_v
        assert volts is not None and 21.0 < volts <= 25.2
    finally:
        link.stop()


def test_several_clients_and_one_goes_away(emulator: Callable[..., LowLevelEmulator]) -> None:
    emu = emulator(nmea_rate_hz=20.0)
    port = emu.nmea_port
    stay = socket.create_connection(("127.0.0.1", port), timeout=1.0)
    leave = socket.create_connection(("127.0.0.1", port), timeout=1.0)
    third = socket.create_connection(("127.0.0.1", port), timeout=1.0)
    try:
        assert wait_until(lambda: emu.status.nmea_clients == 3, 2.0)
        assert leave.recv(1024).startswith(b"$GPFPD")
        leave.close()
        third.shutdown(socket.SHUT_RDWR)
        third.close()
        assert wait_until(lambda: emu.status.nmea_clients == 1, 2.0)
        parser = NmeaParser()
        fixes: list[Any] = []
        deadline = time.monotonic() + 2.0
        while len(fixes) < 10 and time.monotonic() < deadline:
            fixes += parser.feed(stay.recv(4096), 0.0)
        assert len(fixes) >= 10 and parser.stats.total_errors == 0
        assert emu._server is not None and emu._server.stats.closed == 2
    finally:
        stay.close()


def test_stop_zeroes_and_closes(emulator: Callable[..., LowLevelEmulator], broker: Any) -> None:
    emu = emulator()
    watcher = Subscriber(broker, ["/Thrusters"])
    emu.remote_command(0.5, 0.5)
    assert wait_until(lambda: emu.thrusters == (0.5, 0.5), 1.0)
    port = emu.nmea_port
    emu.stop()
    assert emu.thrusters == (0.0, 0.0)
    assert ("/Thrusters", struct.pack("<ff", 0.0, 0.0)) in watcher.drain(0.3)
    with pytest.raises(OSError):
        socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
    watcher.close()
    assert not math.isnan(emu.battery_v)


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def test_injected_clock_paces_the_physics() -> None:
    now = [100.0]
    sim = Simulator(load_vessel("vessels/iivc_catamaran.yaml"), load_world("worlds/calm.yaml"), 1)
    config = make_config(broker_port=_free_port(), nmea_port=0)  # no broker there: fine
    with LowLevelEmulator(sim, config, clock=lambda: now[0]) as emu:
        time.sleep(0.3)
        assert emu.sim.t_s == 0.0  # the clock stands still: so does the boat
        for k in range(1, 5):  # steps under max_lag_s (1 s) are all simulated
            now[0] += 0.5
            assert wait_until(lambda k=k: emu.sim.t_s >= 0.5 * k - 1e-9, 2.0)
        time.sleep(0.3)
        assert emu.sim.t_s == pytest.approx(2.0)  # not beyond what the clock says
        assert emu.status.counts["nmea_epochs"] == 20
        now[0] += 30.0  # a jump beyond max_lag_s: skipped, not replayed as a burst
        assert wait_until(lambda: emu.status.counts["overruns"] == 1, 2.0)
        assert emu.sim.t_s < 4.0


def test_time_scale_runs_faster_than_real_time() -> None:
    sim = Simulator(load_vessel("vessels/iivc_catamaran.yaml"), load_world("worlds/calm.yaml"), 1)
    config = make_config(broker_port=_free_port(), nmea_port=0)
    emu = LowLevelEmulator(sim, config, time_scale=8.0)
    emu.start()
    start = time.monotonic()
    try:
        time.sleep(0.5)
        sim_s, elapsed = emu.sim.t_s, time.monotonic() - start
    finally:
        emu.stop()
    assert sim_s == pytest.approx(8.0 * elapsed, rel=0.25)
    assert emu.status.counts["overruns"] == 0
