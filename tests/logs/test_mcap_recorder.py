"""The MCAP log of a simulated run: every channel read back with the mcap reader and
checked against the run; sensor frames; clear errors for files that are not logs."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from mcap.reader import make_reader

from missionkit.engine.trace import StateChange
from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.state import NavState
from missionkit.logs.read import McapReadError, read_run
from missionkit.logs.recorder import CHANNELS, McapLogError, McapRecorder
from missionkit.sim.vessel import VesselState
from missionkit.simrun.run import SimRun, TickRecord, run_simulation
from missionkit.simrun.setup import load_mission
from missionkit.simrun.timeseries import SimLog

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "missions" / "task3_rescue.yaml"
WORLD = ROOT / "worlds" / "task3_demo.yaml"


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[SimRun, Path, Any]:
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    run = run_simulation(MISSION, WORLD, seed=0, recorder=McapRecorder(path))
    return run, path, read_run(path, decode_protobuf=True)


def test_every_channel_has_its_schema_and_encoding(recorded: tuple[SimRun, Path, Any]) -> None:
    _run, path, _log = recorded
    with path.open("rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None
    found = {ch.topic: (summary.schemas[ch.schema_id], ch.message_encoding)
             for ch in summary.channels.values()}
    # a channel appears with its first message: no sensor frames in perfect perception
    assert set(found) == set(CHANNELS) - {"/camera", "/lidar"}
    for topic, (schema, encoding) in found.items():
        assert schema.name == CHANNELS[topic], topic
        if schema.name.startswith("foxglove.") or topic in ("/nav", "/truth"):
            assert (schema.encoding, encoding) == ("protobuf", "protobuf"), topic
        else:
            assert (schema.encoding, encoding) == ("jsonschema", "json"), topic
            assert json.loads(schema.data)["title"] == schema.name


def test_message_counts_follow_the_ticks(recorded: tuple[SimRun, Path, Any]) -> None:
    run, _path, log = recorded
    counts = log.counts()
    n = run.log.n
    with_nav = int(np.count_nonzero(~np.isnan(run.log.column("x_m"))))
    assert n > 2500 and 0 < n - with_nav <= 2  # the INS latency: no solution at t = 0
    for topic in ("/state", "/command", "/tracks", "/truth", "/tf"):
        assert counts[topic] == n, topic
    assert counts["/nav"] == counts["/gnss"] == with_nav
    assert counts["/log"] == len(run.transitions) == 10
    assert counts["/run"] == 1
    assert 5 <= counts["/scene"] < n // 10  # on changes, not every tick
    assert "/camera" not in counts and "/lidar" not in counts  # nothing rendered


def test_decoded_content_matches_the_run(recorded: tuple[SimRun, Path, Any]) -> None:
    run, _path, log = recorded
    has_nav = ~np.isnan(run.log.column("x_m"))
    nav = log.messages["/nav"]
    # exact floats: the INS solution as the engine got it, bit for bit
    assert np.array_equal([m.data["x_m"] for m in nav], run.log.column("x_m")[has_nav])
    assert np.array_equal([m.data["heading_rad"] for m in nav],
                          run.log.column("heading_rad")[has_nav])
    assert [m.data["tick"] for m in nav] == list(np.flatnonzero(has_nav))
    assert np.array_equal([m.data["x_m"] for m in log.messages["/truth"]],
                          run.log.column("true_x_m"))
    names = [run.log.names[int(c)] for c in run.log.column("state")]
    assert [m.data["state"] for m in log.messages["/state"]] == names
    ts = run.log.column("t_s")
    assert [m.log_time_ns for m in log.messages["/state"]] == [round(t * 1e9) for t in ts]
    def turn(command: dict[str, Any] | None) -> float:
        if command is None:
            return 0.0
        return command["turn"] if command["type"] == "CtrlCommand" else math.nan

    turns = [turn(m.data["command"]) for m in log.messages["/command"]]
    assert np.array_equal(turns, run.log.column("cmd_turn"), equal_nan=True)
    diff = [(m.data["tick"], m.data["command"]["left"]) for m in log.messages["/command"]
            if m.data["command"] and m.data["command"]["type"] == "DiffCommand"]
    left = run.log.column("cmd_left")
    assert all(left[k] == v for k, v in diff)  # pivots command the thrusters directly
    modes = [m.data["mode"] for m in log.messages["/command"]]
    assert modes == [run.log.names[int(c)] for c in run.log.column("mode")]
    texts = [m.data.message for m in log.messages["/log"]]
    assert texts == [f"{t.source} -> {t.dest} ({t.trigger})" for t in run.transitions]
    # the map panel's fix is the INS position through the mission's origin
    frame = LocalFrame(22.0185, 113.7120)
    for m, x, y in list(zip(log.messages["/gnss"], run.log.column("x_m")[has_nav],
                            run.log.column("y_m")[has_nav], strict=True))[::250]:
        lx, ly = frame.to_local(m.data.latitude, m.data.longitude)
        assert math.hypot(lx - x, ly - y) < 1e-6
        stamp = m.data.timestamp
        assert stamp.seconds * 10**9 + stamp.nanos == m.log_time_ns
        assert m.data.frame_id == "base_link" and m.data.altitude == 0.0
    tf = log.messages["/tf"][100].data.transforms
    assert [(t.parent_frame_id, t.child_frame_id) for t in tf] == [
        ("map", "local"), ("local", "base_link"), ("local", "truth")]
    k = log.messages["/tf"][100].log_time_ns
    (n100,) = [m.data for m in nav if m.log_time_ns == k]
    assert (tf[1].translation.x, tf[1].translation.y) == (n100["x_m"], n100["y_m"])
    assert tf[1].timestamp.seconds * 10**9 + tf[1].timestamp.nanos == k
    (fix,) = [m.data for m in log.messages["/gnss"] if m.log_time_ns == k]
    assert fix.heading == n100["heading_rad"] % math.tau
    q = tf[1].rotation
    assert math.isclose(q.x**2 + q.y**2 + q.z**2 + q.w**2, 1.0)
    entities = {e.id: e for e in log.messages["/scene"][-1].data.entities}
    for o in run.objects:
        ball = entities[f"world/{o.id}"].spheres[0]
        assert (ball.pose.position.x, ball.pose.position.y, ball.size.x) == (
            o.x_m, o.y_m, o.size_m)
    assert any(name.startswith("track/") for name in entities) or "path" in entities


def test_run_description_and_attachments(recorded: tuple[SimRun, Path, Any]) -> None:
    run, _path, log = recorded
    info = log.run_info()
    assert (info["mission"], info["world"], info["seed"]) == ("task3_rescue", "task3_demo", 0)
    assert [o["id"] for o in info["objects"]] == [o.id for o in run.objects]
    assert log.attachments["mission.yaml"] == MISSION.read_bytes()
    assert log.attachments["world.yaml"] == WORLD.read_bytes()
    assert "vessel.yaml" in log.attachments
    assert json.loads(log.metadata["missionkit.summary"]["completed"]) is True
    assert log.metadata["missionkit.run"]["mission"] == "task3_rescue"
    ticks = list(log.ticks())
    assert len(ticks) == run.log.n and ticks[0].nav is None
    assert isinstance(ticks[5].nav, NavState) and ticks[5].state == "S1"


def test_camera_and_lidar_frames(tmp_path: Path) -> None:
    mission = load_mission(MISSION)
    run = SimRun("task3_rescue", "w", "v", 0, SimLog(4))
    image = np.zeros((24, 32, 3), np.uint8)
    image[:, 16:] = (0, 200, 255)
    points = np.array([[1.0, 2.0, 0.5], [3.25, -1.5, 0.0], [10.0, 0.125, -0.25]])
    path = tmp_path / "frames.mcap"
    rec = McapRecorder(path, batch_ticks=2, camera_period_s=0.0, lidar_period_s=0.0)
    rec.begin(run, mission)
    nav = NavState(0.1, 1.0, 2.0, 0.5)
    frames: dict[str, Any] = {"camera": image, "lidar": points}
    for k in range(3):
        if k == 2:
            frames = {"camera": image.copy(), "lidar": points}  # a new image, the same cloud
        rec.tick(TickRecord(0.1 * k, nav, (), VesselState(), "S1", None, None,
                            (StateChange(0.1, "S0", "S1", "start"),) if k == 1 else (), frames))
    rec.end(run)
    log = read_run(path, decode_protobuf=True)
    assert log.counts()["/camera"] == 2 and log.counts()["/lidar"] == 1
    assert log.schemas["/camera"] == "foxglove.CompressedImage"
    assert log.schemas["/lidar"] == "foxglove.PointCloud"
    msg = log.messages["/camera"][0].data
    assert msg.format == "jpeg"
    decoded = cv2.imdecode(np.frombuffer(msg.data, np.uint8), cv2.IMREAD_COLOR)
    assert decoded.shape == image.shape
    assert np.abs(decoded.astype(int) - image.astype(int)).mean() < 8
    cloud = log.messages["/lidar"][0].data
    assert cloud.point_stride == 12 and [f.name for f in cloud.fields] == ["x", "y", "z"]
    got = np.frombuffer(cloud.data, np.float32).reshape(-1, 3)
    assert np.array_equal(got, points.astype(np.float32))
    assert log.counts()["/log"] == 1 and log.counts()["/state"] == 3


def test_sensor_frames_are_rate_limited(tmp_path: Path) -> None:
    mission = load_mission(MISSION)
    run = SimRun("task3_rescue", "w", "v", 0, SimLog(4))
    rec = McapRecorder(tmp_path / "rate.mcap", camera_period_s=0.5, lidar_period_s=1.0)
    rec.begin(run, mission)
    for k in range(25):  # a new frame each 0.1 s tick for 2.4 s
        frames = {"camera": np.zeros((8, 8, 3), np.uint8), "lidar": np.ones((4, 3))}
        rec.tick(TickRecord(0.1 * k, None, (), VesselState(), "S0", None, None, (), frames))
    rec.end(run)
    log = read_run(tmp_path / "rate.mcap")
    assert [m.log_time_ns for m in log.messages["/camera"]] == [0, 5 * 10**8, 10**9,
                                                                 15 * 10**8, 2 * 10**9]
    assert [m.log_time_ns for m in log.messages["/lidar"]] == [0, 10**9, 2 * 10**9]
    with pytest.raises(McapLogError, match="camera_period_s"):
        McapRecorder(tmp_path / "x.mcap", camera_period_s=-1.0)


def test_not_a_log_is_a_clear_error(tmp_path: Path, recorded: tuple[SimRun, Path, Any]) -> None:
    _run, path, _log = recorded
    with pytest.raises(McapReadError, match="no such file"):
        read_run(tmp_path / "missing.mcap")
    with pytest.raises(McapReadError, match="is a folder"):
        read_run(tmp_path)
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    with pytest.raises(McapReadError, match="empty file"):
        read_run(empty)
    text = tmp_path / "text.mcap"
    text.write_text("t_s,x_m\n0,0\n")
    with pytest.raises(McapReadError, match="not an MCAP file"):
        read_run(text)
    cut = tmp_path / "cut.mcap"
    data = path.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(McapReadError, match="truncated"):
        read_run(cut)


def test_sim_command_writes_the_log_into_the_run_folder(tmp_path: Path) -> None:
    from missionkit.cli import main

    out = tmp_path / "run"
    args = ["sim", str(MISSION), "--world", str(WORLD), "--out", str(out), "--duration", "20",
            "--no-plots", "-q"]
    assert main(args) == 0
    log = read_run(out / "run.mcap")
    assert log.counts()["/state"] == sum(1 for _ in (out / "timeseries.csv").open()) - 1
    assert main([*args, "--no-mcap"]) == 0
    assert not (out / "run.mcap").exists()  # no stale log of the earlier run


def test_json_messages_follow_their_schemas(recorded: tuple[SimRun, Path, Any]) -> None:
    import jsonschema

    from missionkit.logs.recorder import JSON_SCHEMAS

    _run, _path, log = recorded
    checked = 0
    for topic, schema in CHANNELS.items():
        if schema not in JSON_SCHEMAS:
            continue
        validator = jsonschema.Draft202012Validator(JSON_SCHEMAS[schema])
        msgs = log.messages[topic]
        for m in msgs[:: max(1, len(msgs) // 200)]:
            validator.validate(m.data)
            checked += 1
    assert checked > 500
