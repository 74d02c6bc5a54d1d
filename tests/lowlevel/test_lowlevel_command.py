"""`missionkit lowlevel-sim` as a subprocess: starts, serves NMEA, stops on SIGTERM."""

from __future__ import annotations

import os
import re
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from missionkit.cli import build_parser
from missionkit.links import NmeaParser

ROOT = Path(__file__).resolve().parent.parent.parent


def run_cli(*args: str) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen(
        [sys.executable, "-m", "missionkit", "lowlevel-sim", *args],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def test_subcommand_is_registered() -> None:
    args = build_parser().parse_args(
        ["lowlevel-sim", "--broker", "10.0.0.2:1884", "--origin", "22.1,113.7", "--seed", "4"]
    )
    assert args.func.__name__ == "cmd_lowlevel_sim"
    assert (args.broker, args.origin, args.seed, args.nmea_port) == (
        "10.0.0.2:1884", "22.1,113.7", 4, None,
    )  # fmt: skip


def test_serves_nmea_and_stops_on_sigterm() -> None:
    # no broker on this port: the emulator keeps retrying in the background and still
    # serves the INS, as the serial server does without the MQTT side
    proc = run_cli(
        "--nmea-port", "0", "--broker", f"127.0.0.1:{free_port()}", "--world", "worlds/calm.yaml",
        "--origin", "30.5,114.4", "--nmea", "GGA,RMC,VTG,HDT", "-q",
    )  # fmt: skip
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        match = re.search(r"tcp://127\.0\.0\.1:(\d+)", line)
        assert match, (line, proc.stderr.read() if proc.poll() is not None else "")
        parser = NmeaParser()
        fixes = []
        with socket.create_connection(("127.0.0.1", int(match[1])), timeout=2.0) as sock:
            deadline = time.monotonic() + 5.0
            while len(fixes) < 3 and time.monotonic() < deadline:
                fixes += parser.feed(sock.recv(4096), time.monotonic())
        assert len(fixes) >= 3 and parser.stats.total_errors == 0
        assert fixes[-1].lat_deg == pytest.approx(30.5, abs=1e-6)
        assert fixes[-1].lon_deg == pytest.approx(114.4, abs=1e-6)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(5.0) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(5.0)


def test_bad_arguments_fail_cleanly() -> None:
    proc = run_cli("--broker", "nohostport", "--nmea-port", "0")
    _, err = proc.communicate(timeout=20.0)
    assert proc.returncode == 1 and "HOST:PORT" in err and "Traceback" not in err
    proc = run_cli("--nmea-port", "0", "--nmea", "GGA,GSV", "--broker", "127.0.0.1:1")
    _, err = proc.communicate(timeout=20.0)
    assert proc.returncode == 1 and "GSV" in err and "Traceback" not in err
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        proc = run_cli("--nmea-port", str(port), "--broker", "127.0.0.1:1")
        _, err = proc.communicate(timeout=20.0)
    assert proc.returncode == 1 and f"cannot listen on 127.0.0.1:{port}" in err


def _links_conftest() -> Any:
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "_links_conftest_cli", ROOT / "tests" / "links" / "conftest.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_with_a_broker_commands_move_the_boat_and_sigterm_stops_it(tmp_path: Path) -> None:
    links = _links_conftest()
    assert Path(links.MOSQUITTO).exists(), "the mosquitto broker is installed by scripts/setup.sh"
    broker = links.Broker(tmp_path)
    broker.start()
    proc = run_cli(
        "--nmea-port", "0", "--broker", f"127.0.0.1:{broker.port}", "--world", "worlds/calm.yaml",
        "-q",
    )  # fmt: skip
    try:
        assert proc.stdout is not None
        assert "tcp://127.0.0.1:" in proc.stdout.readline()
        watcher = links.Subscriber(broker, ["/Mode", "/Thrusters"])
        assert watcher.get(5.0) == ("/Mode", b"\x00")  # retained once connected
        for _ in range(10):
            watcher.client.publish("/Ctrl", struct.pack("<ffB", 0.5, 0.0, 100))
            time.sleep(0.05)
        seen = [struct.unpack("<ff", p) for t, p in watcher.drain(0.2) if t == "/Thrusters"]
        assert (0.5, 0.5) in seen
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(5.0) == 0
        last = [struct.unpack("<ff", p) for t, p in watcher.drain(0.3) if t == "/Thrusters"]
        assert last and last[-1] == (0.0, 0.0)  # stopped on the way out
        watcher.close()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(5.0)
        broker.stop()
