"""MAVProxy, a real ground station, talks to MavlinkGcsLink without plugins.

MAVProxy runs non-interactively in a subprocess (``--cmd`` with ``repeat`` so its commands
run again once the link is up), its output is read until the expected lines appear or a
20 s deadline passes, and the process is killed. scripts/setup.sh installs MAVProxy.
"""

from __future__ import annotations

import queue
import shutil
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import pytest

from missionkit.links.mavlink_gcs import MavlinkGcsLink
from missionkit.links.mavlink_types import GcsCommand, MavlinkGcsConfig, ParamSpec, VehicleStatus

MAVPROXY = Path(sys.executable).parent / "mavproxy.py"
if not MAVPROXY.exists():
    MAVPROXY = Path(shutil.which("mavproxy.py") or "/nonexistent/mavproxy.py")

PARAMS = {
    "LOS_LOOKAHEAD": ParamSpec(3.8, "float", 1.0, 20.0),
    "PID_KP": ParamSpec(1.2, "float", 0.0, 10.0),
    "WP_RADIUS": ParamSpec(2.0, "float", 0.5, 20.0),
}


def mavproxy_installed() -> bool:
    return MAVPROXY.exists()


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def run_mavproxy(tmp_path: Path, port: int, commands: str,
                 checks: dict[str, Callable[[str, list[str]], bool]],
                 link: MavlinkGcsLink, timeout_s: float = 20.0
                 ) -> tuple[list[str], dict[str, bool]]:
    """Run MAVProxy on ``port`` with ``commands`` until every check has seen its line (or
    ``timeout_s``); kill it and stop ``link``. Returns its output and what was seen."""
    process = subprocess.Popen(
        [
            sys.executable, str(MAVPROXY), f"--master=udpout:127.0.0.1:{port}",
            "--non-interactive", "--no-state", "--default-modules=", f"--cmd={commands}",
        ],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
        text=True, cwd=tmp_path,
    )  # fmt: skip
    lines: queue.Queue[str] = queue.Queue()
    reader = threading.Thread(
        target=lambda: [lines.put(line) for line in process.stdout or []], daemon=True
    )
    reader.start()
    seen: list[str] = []
    wanted = dict.fromkeys(checks, False)
    deadline = time.monotonic() + timeout_s
    try:
        while not all(wanted.values()) and time.monotonic() < deadline:
            try:
                line = lines.get(timeout=0.2)
            except queue.Empty:
                continue
            seen.append(line.rstrip())
            words = line.split()
            for name, check in checks.items():
                if not wanted[name] and check(line, words):
                    wanted[name] = True
    finally:
        process.kill()
        process.wait(5.0)
        link.stop()
    return seen, wanted


def test_mavproxy_reads_and_sets_params_and_arms(tmp_path: Path) -> None:
    assert mavproxy_installed(), "MAVProxy is installed by scripts/setup.sh (mavproxy.py)"
    port = free_udp_port()
    events: list[str] = []
    link: MavlinkGcsLink

    def on_command(cmd: GcsCommand) -> bool:
        events.append(cmd.name)
        link.set_status(replace(link.status, armed=cmd.name == "arm"))
        return True

    link = MavlinkGcsLink(
        MavlinkGcsConfig(endpoint=f"udpin:127.0.0.1:{port}", params=PARAMS),
        on_command=on_command,
    )
    link.start()
    link.set_status(VehicleStatus(lat_deg=30.51, lon_deg=114.39, heading_rad=0.5))
    commands = (
        "module load param; module load misc; module load arm; "
        "repeat add 1 param show PID_KP; repeat add 1 param show WP_RADIUS; "
        "repeat add 2 param set PID_KP 2.5; "
        "repeat add 2 arm throttle"
    )
    seen, wanted = run_mavproxy(tmp_path, port, commands, {
        "received": lambda line, w: line.startswith(f"Received {len(PARAMS)} parameters"),
        "read": lambda line, w: w[:1] == ["WP_RADIUS"] and float(w[1]) == pytest.approx(2.0),
        "set": lambda line, w: w[:1] == ["PID_KP"] and float(w[1]) == pytest.approx(2.5),
        "armed": lambda line, w: "COMPONENT_ARM_DISARM: ACCEPTED" in line,
    }, link)
    assert all(wanted.values()), f"{wanted}; MAVProxy said:\n" + "\n".join(seen[-30:])
    assert link.params.get("PID_KP") == pytest.approx(2.5)
    assert "arm" in events


def test_mavproxy_mode_command_changes_the_mode_it_shows(tmp_path: Path) -> None:
    """`mode HOLD`, `mode AUTO`, `mode RTL`, `mode MANUAL` reach the runtime as events,
    and the mode the boat then reports is the name MAVProxy shows."""
    from missionkit.links.mavlink_types import ROVER_MODES

    assert mavproxy_installed(), "MAVProxy is installed by scripts/setup.sh (mavproxy.py)"
    port = free_udp_port()
    events: list[str] = []
    link: MavlinkGcsLink
    mode_of = {"hold": "HOLD", "auto": "AUTO", "rtl": "RTL", "manual": "MANUAL"}

    def on_command(cmd: GcsCommand) -> bool:
        events.append(cmd.name)
        link.set_status(replace(link.status, mode=mode_of.get(cmd.name, link.status.mode)))
        return True

    link = MavlinkGcsLink(MavlinkGcsConfig(endpoint=f"udpin:127.0.0.1:{port}", params=PARAMS),
                          on_command=on_command)
    link.start()
    link.set_status(VehicleStatus(lat_deg=30.51, lon_deg=114.39, heading_rad=0.5, armed=True,
                                  mode="HOLD"))
    commands = ("module load misc; module load mode; "
                "repeat add 3 mode AUTO; repeat add 4 mode RTL; repeat add 5 mode MANUAL; "
                "repeat add 6 mode HOLD")
    acks: list[str] = []

    def four_acks(line: str, _words: list[str]) -> bool:
        if "DO_SET_MODE: ACCEPTED" in line:
            acks.append(line)
        return len(acks) >= 4

    checks: dict[str, Callable[[str, list[str]], bool]] = {
        name: (lambda line, w, n=name: f"Mode {n}" in line or line.startswith(f"{n}>"))
        for name in ROVER_MODES
    }
    checks["acks"] = four_acks
    seen, wanted = run_mavproxy(tmp_path, port, commands, checks, link, timeout_s=25.0)
    assert {"auto", "rtl", "manual", "hold"} <= set(events), "\n".join(seen[-30:])
    assert all(wanted.values()), f"{wanted}; MAVProxy said:\n" + "\n".join(seen[-30:])
