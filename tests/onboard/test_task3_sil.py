"""Task 3 end to end on the software-in-the-loop rig, with every sensor on the wire.

`missionkit lowlevel-sim` plays the boat: the physics of worlds/task3_iivc.yaml, the INS
as NMEA over TCP, the radar's target lists over TCP, VLP-16 lidar packets over UDP and
the synthetic camera over RTSP (GStreamer's RTSP server). `missionkit run` is the
autonomy computer as a user starts it: the shipped mission and vessel files, this
computer's addresses on the command line, a real mosquitto between the two, and a
pymavlink ground station that arms and starts. Both run their clocks ``SCALE`` times
faster than the wall so that a whole rescue fits in CI. The run must sweep, find the
yellow balls by their colour, go to them (S3) and circle them all (S4), with one
confirmed track per ball at a time.
"""

from __future__ import annotations

import importlib.util
import json
import math
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

from pymavlink import mavutil

from missionkit.sim import load_world
from missionkit.sim.layout import resolve_objects
from missionkit.simrun.run import load_mission

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location(
    "_links_conftest_task3", ROOT / "tests" / "links" / "conftest.py"
)
assert _spec is not None and _spec.loader is not None
_links = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_links)

SCALE = 2.0
SEED = 0  # 2 yellow, 3 black, 14.5 m apart at least (seed 3's 9.8 m gap: see the note)
WORLD = ROOT / "worlds" / "task3_iivc.yaml"
MISSION = ROOT / "missions" / "task3_rescue.yaml"
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
WALL_LIMIT_S = 240.0  # both orbits take ~150 s of sea time: ~80 s at SCALE 2

def free_port(kind: int) -> int:
    with socket.socket(socket.AF_INET, kind) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def records(folder: Path) -> list[dict]:
    path = folder / "log.jsonl"
    if not path.exists():
        return []
    out = []
    for line in path.read_text().splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:  # the line being written
            break
    return out


def test_task3_runs_onboard_with_camera_lidar_and_radar(tmp_path: Path) -> None:
    broker = _links.Broker(tmp_path)
    broker.start()
    lidar_port = free_port(socket.SOCK_DGRAM)
    gcs_port = free_port(socket.SOCK_DGRAM)
    balls = resolve_objects(load_world(WORLD), load_mission(str(MISSION)), SEED)
    yellow = [b for b in balls if b.colour == "yellow"]
    sim = run = None
    try:
        sim = subprocess.Popen(
            [sys.executable, "-m", "missionkit", "lowlevel-sim", "--world", str(WORLD),
             "--vessel", str(VESSEL), "--mission", str(MISSION),
             "--broker", f"127.0.0.1:{broker.port}", "--nmea-port", "0",
             "--radar-port", "0", "--lidar-port", str(lidar_port), "--camera-port", "0",
             "--time-scale", str(SCALE), "--seed", str(SEED), "-q"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
        assert sim.stdout is not None
        started = sim.stdout.readline()
        ports = dict(re.findall(r"(tcp|rtsp)://127\.0\.0\.1:(\d+)", started))
        nmea = re.search(r"NMEA \S+ at \S+ Hz on tcp://127\.0\.0\.1:(\d+)", started)
        radar = re.search(r"radar on tcp://127\.0\.0\.1:(\d+)", started)
        camera = re.search(r"(rtsp://127\.0\.0\.1:\d+/camera)", started)
        assert nmea and radar and camera and ports, started + (sim.stderr.read() if
                                                               sim.poll() is not None else "")
        run = subprocess.Popen(
            [sys.executable, "-m", "missionkit", "run", str(MISSION), "--vessel", str(VESSEL),
             "--ins", f"127.0.0.1:{nmea.group(1)}", "--broker", f"127.0.0.1:{broker.port}",
             "--gcs", f"udpin:127.0.0.1:{gcs_port}", "--camera", camera.group(1),
             "--lidar", f"127.0.0.1:{lidar_port}", "--radar", f"127.0.0.1:{radar.group(1)}",
             "--log-dir", str(tmp_path / "runs"), "--time-scale", str(SCALE)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
        assert run.stdout is not None
        line = run.stdout.readline()
        assert "running" in line, line + (run.stderr.read() if run.poll() is not None else "")
        folder = Path(line.split("log in ", 1)[1].strip())
        if not folder.is_absolute():
            folder = tmp_path / folder

        gcs = mavutil.mavlink_connection(f"udpout:127.0.0.1:{gcs_port}", source_system=255)
        texts: list[str] = []
        last_beat = last_look = 0.0
        armed = started_mission = finished = False
        deadline = time.monotonic() + WALL_LIMIT_S
        while time.monotonic() < deadline and not finished:
            now = time.monotonic()
            if now - last_beat > 0.2:
                gcs.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS,
                                       mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
                last_beat = now
            if now - last_look > 2.0:  # every yellow ball circled: enough seen
                last_look = now
                finished = orbits(records(folder)) >= len(yellow)
            msg = gcs.recv_match(blocking=True, timeout=0.05)
            if msg is None:
                continue
            kind = msg.get_type()
            if kind == "STATUSTEXT":
                texts.append(msg.text)
                finished = finished or "mission complete" in msg.text
            elif kind == "HEARTBEAT" and msg.type == mavutil.mavlink.MAV_TYPE_SURFACE_BOAT:
                if not msg.base_mode & mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED:
                    gcs.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_COMPONENT_ARM_DISARM,
                                              0, 1, 0, 0, 0, 0, 0, 0)
                elif not started_mission:
                    armed = started_mission = True
                    gcs.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_MISSION_START,
                                              0, 0, 0, 0, 0, 0, 0, 0)
        gcs.close()
        log = records(folder)
        assert armed, texts[-10:]
    finally:
        for proc in (run, sim):
            if proc is not None and proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(10)
                except subprocess.TimeoutExpired:
                    proc.kill()
        broker.stop()

    states = [r["state"] for r in log if r["kind"] == "transition"]
    assert "S3" in states and "S4" in states, (states, texts[-10:])
    assert orbits(log) >= len(yellow), (states, texts[-10:])  # every yellow ball circled
    # One track per ball: no ball ever has two confirmed tracks of its colour at once,
    # and each ball's confirmed tracks are few (a new id only when it was out of sight).
    steps = doubled = 0
    ids_by_ball: dict[int, set[int]] = {}
    for rec in log:
        if rec["kind"] != "tracks":
            continue
        steps += 1
        for ball in balls:
            mine = [t["id"] for t in rec["tracks"] if t["confirmed"]
                    and t["colour"] == ball.colour
                    and math.hypot(ball.x_m - t["x_m"], ball.y_m - t["y_m"]) < 3.0]
            ids_by_ball.setdefault(int(ball.id or 0), set()).update(mine)
            doubled += len(mine) > 1
    print(f"{steps} steps, {doubled} ball-steps with two tracks; confirmed ids per ball",
          {k: len(v) for k, v in ids_by_ball.items()})
    # measured alone on 2 cores: 0-61 of ~1450 (0-4 %); before frames were placed at
    # their own time, 26-62 ids per ball
    assert doubled <= 0.08 * steps, doubled
    assert all(len(v) <= 6 for v in ids_by_ball.values()), ids_by_ball


def orbits(log: list[dict]) -> int:
    """Orbits finished: S4 left on its fifth waypoint."""
    return sum(1 for r in log if r["kind"] == "transition" and r["source"] == "S4"
               and r["trigger"] == "arrived(5)")
