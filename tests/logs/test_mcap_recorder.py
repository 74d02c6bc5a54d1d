"""The MCAP log of a simulated run: every channel read back with the mcap reader and
checked against the run, and against its schema (JSON Schema, or the protobuf runtime
for the hand-packed messages); sensor frames; format-1 logs still read; clear errors
for files that are not logs."""

from __future__ import annotations

import itertools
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
from missionkit.logs.encode import encode_output, encode_request
from missionkit.logs.read import McapReadError, read_run
from missionkit.logs.recorder import CHANNELS, McapLogError, McapRecorder
from missionkit.perception.types import TrackedObject
from missionkit.sim.vessel import VesselState
from missionkit.simrun.run import SimRun, TickRecord, run_simulation
from missionkit.simrun.setup import load_mission
from missionkit.simrun.timeseries import SimLog

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "missions" / "task3_rescue.yaml"
WORLD = ROOT / "worlds" / "task3_demo.yaml"


class _Tee(McapRecorder):
    """The MCAP recorder, keeping each tick's record as well."""

    def __init__(self, path: Path) -> None:
        super().__init__(path)
        self.records: list[TickRecord] = []

    def tick(self, record: TickRecord) -> None:
        self.records.append(TickRecord(record.t_s, record.nav, tuple(record.tracks),
                                       record.truth, record.state, record.request,
                                       record.output, record.transitions, {}))
        super().tick(record)


@pytest.fixture(scope="module")
def teed(tmp_path_factory: pytest.TempPathFactory) -> tuple[SimRun, Path, Any, list[TickRecord]]:
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    tee = _Tee(path)
    run = run_simulation(MISSION, WORLD, seed=0, recorder=tee)
    return run, path, read_run(path, decode_protobuf=True), tee.records


@pytest.fixture(scope="module")
def recorded(teed: tuple[SimRun, Path, Any, list[TickRecord]]) -> tuple[SimRun, Path, Any]:
    return teed[:3]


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
        if topic != "/run":  # every per-tick channel: protobuf, no float as text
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
    for topic in ("/command", "/tracks", "/truth", "/tf"):
        assert counts[topic] == n, topic
    assert counts["/state"] == len(run.transitions) + 1  # the first tick, then on a change
    assert counts["/nav"] == counts["/gnss"] == with_nav
    assert counts["/log"] == len(run.transitions) >= 10
    assert counts["/run"] == 1
    assert 5 <= counts["/scene"] < n // 10  # on changes, not every tick
    assert "/camera" not in counts and "/lidar" not in counts  # nothing rendered


def test_decoded_content_matches_the_run(
        teed: tuple[SimRun, Path, Any, list[TickRecord]]) -> None:
    run, _path, log, records = teed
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
    assert [t.state for t in log.ticks()] == names
    assert [m.data["state"] for m in log.messages["/state"]] == [
        s for i, s in enumerate(names) if i == 0 or s != names[i - 1]]
    ts = run.log.column("t_s")
    assert [m.log_time_ns for m in log.messages["/command"]] == [round(t * 1e9) for t in ts]
    assert [m.data["t_s"] for m in log.messages["/command"]] == list(ts)
    def turn(command: dict[str, Any] | None) -> float:
        if command is None:
            return 0.0
        return command["turn"] if command["type"] == "CtrlCommand" else math.nan

    # /command is the autopilot's output (what a replay compares); the time series holds
    # what went to the thrusters, after the safety layer's command guard
    outputs = [r.output for r in records]
    turns = [turn(m.data["command"]) for m in log.messages["/command"]]
    assert np.array_equal(turns, [0.0 if o is None else getattr(o.command, "turn", math.nan)
                                  for o in outputs], equal_nan=True)
    guarded = run.log.column("cmd_turn")
    assert np.count_nonzero(np.asarray(turns) == guarded) > len(turns) // 2
    diff = [(m.data["tick"], m.data["command"]["left"]) for m in log.messages["/command"]
            if m.data["command"] and m.data["command"]["type"] == "DiffCommand"]
    assert diff and all(outputs[k].command.left == v for k, v in diff)  # type: ignore[union-attr]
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
    assert log.counts()["/log"] == 1 and log.counts()["/command"] == 3
    assert log.counts()["/state"] == 1  # S1 throughout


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
    assert log.counts()["/command"] == sum(1 for _ in (out / "timeseries.csv").open()) - 1
    assert main([*args, "--no-mcap"]) == 0
    assert not (out / "run.mcap").exists()  # no stale log of the earlier run


def test_messages_follow_their_schemas(recorded: tuple[SimRun, Path, Any]) -> None:
    import jsonschema
    from google.protobuf.json_format import MessageToDict

    from missionkit.logs.recorder import JSON_SCHEMAS

    _run, path, log = recorded
    for topic, schema in CHANNELS.items():
        if schema in JSON_SCHEMAS:
            for m in log.messages[topic]:
                jsonschema.Draft202012Validator(JSON_SCHEMAS[schema]).validate(m.data)
    # the hand-packed missionkit.* messages, decoded by the protobuf runtime from the
    # schema in the file, hold what read_run decodes itself
    own = ("/nav", "/truth", "/tracks", "/command", "/state")
    runtime = read_run(path, decode_protobuf=True, topics=own)
    with path.open("rb") as fh:
        reader = make_reader(fh)
        for written, channel, _message in reader.iter_messages(topics=own):
            assert written is not None and written.encoding == "protobuf", channel.topic
    checked = 0
    for topic in own:
        assert runtime.schemas[topic] == CHANNELS[topic]
        mine = log.messages[topic]
        for m in mine[:: max(1, len(mine) // 100)]:
            decoded = _decoded_by_runtime(path, topic, m.log_time_ns)
            _check_same(topic, m.data, decoded)
            checked += 1
    assert checked > 400
    # Foxglove's messages decode with the SDK's schemas (read_run decoded them)
    for topic in ("/tf", "/gnss", "/scene", "/log"):
        assert all(not isinstance(m.data, bytes) for m in log.messages[topic]), topic
        assert MessageToDict(log.messages[topic][-1].data)


_RUNTIME: dict[tuple[Path, str], dict[int, Any]] = {}


def _decoded_by_runtime(path: Path, topic: str, log_time_ns: int) -> dict[str, Any]:
    """``topic``'s message at a log time, decoded by the protobuf runtime, as a dict."""
    from google.protobuf.json_format import MessageToDict
    from mcap_protobuf.decoder import DecoderFactory

    key = (path, topic)
    if key not in _RUNTIME:
        factory = DecoderFactory()
        out: dict[int, Any] = {}
        with path.open("rb") as fh:
            for schema, channel, message in make_reader(fh).iter_messages(topics=[topic]):
                decode = factory.decoder_for(channel.message_encoding, schema)
                assert decode is not None
                out[message.log_time] = MessageToDict(
                    decode(message.data), preserving_proto_field_name=True,
                    always_print_fields_with_no_presence=True)
        _RUNTIME[key] = out
    return dict(_RUNTIME[key][log_time_ns])


def _same_number(a: Any, b: Any) -> bool:
    if a is None:  # read_run: None for a value the output does not have (NaN in the file)
        return b in ("NaN", "Infinity", "-Infinity")
    return float(a) == float(b) or (math.isnan(float(a)) and b == "NaN")


def _check_same(topic: str, mine: dict[str, Any], runtime: dict[str, Any]) -> None:
    assert int(runtime["tick"]) == mine["tick"], topic
    if topic in ("/nav", "/truth", "/state"):
        for name, value in mine.items():
            if isinstance(value, float):
                assert _same_number(value, runtime[name]), (topic, name)
            else:
                assert str(value) == str(runtime[name]) or int(value) == int(runtime[name])
    elif topic == "/tracks":
        assert len(mine["tracks"]) == len(runtime["tracks"])
        for a, b in zip(mine["tracks"], runtime["tracks"], strict=True):
            assert (a["id"], a["colour"] or "", a["confirmed"]) == (
                int(b["id"]), b["colour"], b["confirmed"])
            for name in ("x_m", "y_m", "sigma_m", "last_detection_t_s", "size_m"):
                assert _same_number(a[name], b[name]), name
    else:
        assert mine["mode"] == runtime["mode"]
        assert mine["request"] == json.loads(runtime["request"])
        for name in ("desired_rad", "desired_speed_mps", "cross_track_m", "to_go_m"):
            assert _same_number(mine[name], runtime[name]), name
        assert (mine["leg"] if mine["leg"] is not None else -1) == int(runtime["leg"])
        if mine["command"] is None:
            assert runtime.get("command") is None
        else:
            assert mine["command"]["type"] == runtime["command"]["type"]
            for name, value in mine["command"].items():
                if name != "type":
                    assert _same_number(value, runtime["command"][name]), name
        assert len(mine["events"]) == len(runtime["events"])


def _same_track(a: TrackedObject, b: TrackedObject) -> bool:
    def same(x: float, y: float) -> bool:
        return x == y or (math.isnan(x) and math.isnan(y))

    return (a.id, a.colour, a.confirmed) == (b.id, b.colour, b.confirmed) and all(
        same(getattr(a, n), getattr(b, n))
        for n in ("x_m", "y_m", "sigma_m", "last_detection_t_s", "size_m"))


def test_every_tick_reads_back_as_recorded(
        teed: tuple[SimRun, Path, Any, list[TickRecord]]) -> None:
    _run, _path, log, records = teed
    ticks = list(log.ticks())
    assert len(ticks) == len(records)
    kinds = set()
    for k, (tick, rec) in enumerate(zip(ticks, records, strict=True)):
        assert (tick.index, tick.t_s, tick.state) == (k, rec.t_s, rec.state)
        assert tick.nav == rec.nav
        assert len(tick.tracks) == len(rec.tracks)
        assert all(_same_track(a, b) for a, b in zip(tick.tracks, rec.tracks, strict=True))
        # what a replay compares its own decisions with: the format-1 JSON of the tick
        expected = json.loads(encode_output(k, rec.output, encode_request(rec.request)))
        assert tick.command == expected, k
        kinds.add(None if tick.command["command"] is None else tick.command["command"]["type"])
        if tick.command["events"]:
            kinds.add("events")
    assert kinds == {None, "CtrlCommand", "DiffCommand", "events"}  # every shape was read


def test_tracks_without_colour_and_non_finite_values(tmp_path: Path) -> None:
    mission = load_mission(MISSION)
    run = SimRun("task3_rescue", "w", "v", 0, SimLog(4))
    path = tmp_path / "tracks.mcap"
    rec = McapRecorder(path)
    rec.begin(run, mission)
    tracks = [TrackedObject(7, None, 1.5, -2.0, math.nan, 0.0, False, math.inf),
              TrackedObject(2**40, "yellow", -0.0, 3.0)]
    rec.tick(TickRecord(0.0, None, tracks, VesselState(), "S0", None, None, (), {}))
    rec.end(run)
    (tick,) = read_run(path).ticks()
    assert all(_same_track(a, b) for a, b in zip(tick.tracks, tracks, strict=True))
    assert math.copysign(1.0, tick.tracks[1].x_m) == -1.0  # bit for bit
    assert tick.command == json.loads(encode_output(0, None, "null"))


def test_scene_is_what_the_sdk_builds(recorded: tuple[SimRun, Path, Any]) -> None:
    from foxglove.messages import (
        Color,
        LinePrimitive,
        Point3,
        Pose,
        SceneEntity,
        SceneEntityDeletion,
        SceneEntityDeletionType,
        SceneUpdate,
        SpherePrimitive,
        TextPrimitive,
        Timestamp,
        Vector3,
    )
    from google.protobuf.json_format import MessageToDict
    from mcap_protobuf.decoder import DecoderFactory

    from missionkit.links.liveview import colour_rgba
    from missionkit.logs.scene import SceneUpdates

    run, path, _log = recorded
    ns = 12_300_000_000
    stamp = Timestamp(sec=12, nsec=300_000_000)
    tracks = [TrackedObject(3, "yellow", 10.5, -4.25, size_m=0.6),
              TrackedObject(11, None, -1.0, 2.0, size_m=math.nan)]
    legs = ((0.0, 0.0), (30.0, -15.0), (90.0, -15.0))

    def color(rgba: Any) -> Any:
        return Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])

    def sphere(x: float, y: float, size: float, rgba: Any) -> Any:
        return SpherePrimitive(pose=Pose(position=Vector3(x=x, y=y, z=0.0)),
                               size=Vector3(x=size, y=size, z=size), color=color(rgba))

    entities = [SceneEntity(timestamp=stamp, frame_id="local", id=f"world/{o.id}",
                            spheres=[sphere(o.x_m, o.y_m, o.size_m, colour_rgba(o.colour))])
                for o in run.objects]
    for o in tracks:
        size = o.size_m if math.isfinite(o.size_m) else 0.5
        r, g, b, _a = colour_rgba(o.colour)
        entities.append(SceneEntity(
            timestamp=stamp, frame_id="local", id=f"track/{o.id}",
            spheres=[sphere(o.x_m, o.y_m, size * 1.6, (r, g, b, 0.35))],
            texts=[TextPrimitive(pose=Pose(position=Vector3(x=o.x_m, y=o.y_m, z=-size - 0.3)),
                                 billboard=True, font_size=14.0, scale_invariant=True,
                                 color=color((1.0, 1.0, 1.0, 1.0)),
                                 text=f"#{o.id} {o.colour or '?'}")]))
    entities.append(SceneEntity(
        timestamp=stamp, frame_id="local", id="path",
        lines=[LinePrimitive(thickness=0.15, points=[Point3(x=x, y=y, z=0.0) for x, y in legs],
                             color=color((0.9, 0.9, 0.9, 0.8)))],
        spheres=[sphere(x, y, 0.4, (0.95, 0.85, 0.1, 0.9)) for x, y in legs]))
    sdk = SceneUpdate(deletions=[SceneEntityDeletion(timestamp=stamp,
                                                     type=SceneEntityDeletionType.All)],
                      entities=entities)
    packed = SceneUpdates(run.objects).update(12.3, ns, legs, tracks)
    assert packed is not None
    with path.open("rb") as fh:
        (schema,) = [s for s in make_reader(fh).get_summary().schemas.values()  # type: ignore[union-attr]
                     if s.name == "foxglove.SceneUpdate"]
    decode = DecoderFactory().decoder_for("protobuf", schema)
    assert decode is not None
    assert MessageToDict(decode(packed)) == MessageToDict(decode(sdk.encode()))


def test_scene_updates_at_most_every_period(recorded: tuple[SimRun, Path, Any]) -> None:
    from missionkit.logs.scene import SCENE_PERIOD_S, SceneUpdates

    run, _path, log = recorded
    times = [m.log_time_ns for m in log.messages["/scene"]]
    assert min(b - a for a, b in itertools.pairwise(times)) >= SCENE_PERIOD_S * 1e9 - 1
    scene = SceneUpdates(run.objects)
    moving = [TrackedObject(1, "red", 0.0, 0.0)]
    assert scene.update(0.0, 0, None, moving) is not None
    assert scene.update(0.1, 10**8, None, [TrackedObject(1, "red", 1.0, 0.0)]) is None
    assert scene.update(0.5, 5 * 10**8, None, moving) is None  # shows what the last one did
    assert scene.update(0.6, 6 * 10**8, ((0.0, 0.0), (1.0, 1.0)), moving) is not None


def test_format_1_logs_still_read(tmp_path: Path) -> None:
    """A log of format 1 (JSON /tracks, /command, /state) reads into the same dicts."""
    from mcap.writer import Writer

    path = tmp_path / "v1.mcap"
    command = encode_output(0, None, '{"type":"Stop"}')
    with path.open("wb") as fh:
        w = Writer(fh)
        w.start()
        ids = {}
        for topic, name in (("/tracks", "missionkit.Tracks"), ("/command", "missionkit.Command"),
                            ("/state", "missionkit.State")):
            schema = w.register_schema(name, "jsonschema", b"{}")
            ids[topic] = w.register_channel(topic, "json", schema)
        w.add_message(ids["/tracks"], 0, b'{"tick":0,"tracks":[{"id":4,"colour":null,'
                      b'"x_m":1.5,"y_m":null,"sigma_m":0.3,"confirmed":true,"size_m":0.5,'
                      b'"last_detection_t_s":0.0}]}', 0)
        w.add_message(ids["/command"], 0, command.encode(), 0)
        w.add_message(ids["/state"], 0, b'{"state":"S0","tick":0,"t_s":0.0}', 0)
        w.finish()
    (tick,) = read_run(path).ticks()
    assert (tick.index, tick.t_s, tick.state, tick.nav) == (0, 0.0, "S0", None)
    assert tick.command == json.loads(command) and tick.command["request"] == {"type": "Stop"}
    (track,) = tick.tracks
    assert (track.id, track.colour, track.x_m, math.isnan(track.y_m)) == (4, None, 1.5, True)
