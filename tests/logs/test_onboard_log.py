"""The onboard run log's MCAP file: RunLog records, INS solutions and raw link traffic
go to their channels, read back with the mcap reader; the links' traffic taps."""

from __future__ import annotations

import base64
import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.state import NavState
from missionkit.links.mqtt_config import MqttLinkConfig
from missionkit.links.mqtt_link import MqttLink
from missionkit.logs.onboard import ONBOARD_CHANNELS
from missionkit.logs.read import read_run
from missionkit.logs.recorder import CHANNELS
from missionkit.onboard.runtime import RunLog

FRAME = LocalFrame(22.0185, 113.7120)


def _drive(folder: Path) -> RunLog:
    log = RunLog(folder)
    log.start(FRAME, mission="sil")
    log.write(0.01, "nmea_raw", data="$GPFPD,2200,1.0*4A\r\n\xb0")
    for k in range(5):
        t = 0.1 * (k + 1)
        log.nav(t, NavState(t, 1.0 * k, -0.5 * k, 0.25, sog_mps=1.0))
        log.write(t, "command", type="CtrlCommand", values=[0.5, 0.1 * k], result="SENT")
        log.traffic(t, "mqtt", "out", "/Ctrl", bytes([0xAA, k, 0x55]))
    log.traffic(0.2, "mavlink", "in", "HEARTBEAT", b"\xfe\x09\x00\x01")
    log.traffic(0.3, "mqtt", "in", "/Battery", b"24.1")
    log.write(0.35, "tracks", tracks=[{"id": 1, "colour": "yellow", "x_m": 5.0, "y_m": 1.0}])
    log.write(0.4, "transition", state="S2", trigger="y_e < 3 m")
    log.write(0.45, "text", text="low battery 21.0 V: hold", severity="critical")
    log.write(0.5, "param", name="PID_KP", value=1.2)
    log.close()
    return log


def test_records_nav_and_traffic_reach_their_channels(tmp_path: Path) -> None:
    _drive(tmp_path / "run")
    assert (tmp_path / "run" / "log.jsonl").stat().st_size > 0  # the JSONL log as before
    log = read_run(tmp_path / "run" / "run.mcap", decode_protobuf=True)
    # a channel is in the file from its first message on: all but the control steps' here
    steps = {"/nav", "/tracks", "/command", "/state", "/control", "/mode"}
    assert log.schemas == {t: s for t, s in ONBOARD_CHANNELS.items() if t not in steps}
    counts = log.counts()
    assert counts["/ins"] == counts["/gnss"] == counts["/tf"] == 5
    assert counts["/sent"] == 5 and counts["/raw/mqtt"] == 6 and counts["/raw/mavlink"] == 1
    # (the control steps' channels: tests/logs/test_onboard_replay.py)
    assert counts["/raw/ins"] == 1 and counts["/log"] == 2
    assert counts["/events"] == 3  # transition, text and param
    nav = [m.data for m in log.messages["/ins"]]
    assert [n["x_m"] for n in nav] == [0.0, 1.0, 2.0, 3.0, 4.0]
    for m, n in zip(log.messages["/gnss"], nav, strict=True):
        x, y = FRAME.to_local(m.data.latitude, m.data.longitude)
        assert math.hypot(x - n["x_m"], y - n["y_m"]) < 1e-6
        assert m.data.heading == 0.25
    tf = log.messages["/tf"][2].data.transforms
    assert [(t.child_frame_id, t.translation.x) for t in tf] == [("local", 0.0),
                                                                  ("base_link", 2.0)]
    sent = [m.data for m in log.messages["/raw/mqtt"] if m.data["direction"] == "out"]
    assert [base64.b64decode(d["bytes_b64"]) for d in sent] == [
        bytes([0xAA, k, 0x55]) for k in range(5)]
    assert {d["name"] for d in sent} == {"/Ctrl"}
    ins = log.messages["/raw/ins"][0].data
    assert base64.b64decode(ins["bytes_b64"]) == "$GPFPD,2200,1.0*4A\r\n\xb0".encode("latin-1")
    texts = [m.data.message for m in log.messages["/log"]]
    assert texts == ["state S2 (y_e < 3 m)", "low battery 21.0 V: hold"]
    assert [m.data.level for m in log.messages["/log"]] == [2, 5]  # Info, Fatal (critical)
    run = log.run_info()
    assert run["mission"] == "sil" and run["origin"]["lat"] == 22.0185
    # log time: the wall clock at the log's opening plus the run clock
    first = log.messages["/ins"][0].log_time_ns
    assert abs(first / 1e9 - (run["epoch_s"] + 0.1)) < 1e-3
    assert log.messages["/ins"][-1].log_time_ns - first == round(0.4e9)


def test_without_mcap_only_the_jsonl_log(tmp_path: Path) -> None:
    log = RunLog(tmp_path / "run", mcap=False)
    log.nav(0.1, NavState(0.1, 0.0, 0.0, 0.0))
    log.traffic(0.1, "mqtt", "out", "/Ctrl", b"x")
    log.write(0.1, "text", text="hello", severity="info")
    log.close()
    # no run.mcap; the JSONL log and the run folder's files
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == [
        "log.jsonl", "scene.json", "summary.json", "timeseries.csv"]


def test_mqtt_link_taps_what_it_receives(tmp_path: Path) -> None:
    seen: list[tuple[str, str, bytes]] = []
    link = MqttLink(MqttLinkConfig(battery_topic="/Battery"),
                    on_traffic=lambda *a: seen.append(a))
    message: Any = SimpleNamespace(topic="/Battery", payload=b"\x00\x01")
    link._on_message(link._client, None, message)
    assert seen == [("in", "/Battery", b"\x00\x01")]

    def broken(*_a: Any) -> None:
        raise RuntimeError("tap failed")

    quiet = MqttLink(MqttLinkConfig(), on_traffic=broken)
    quiet._on_message(quiet._client, None, message)  # a failing tap is counted, not raised
    assert quiet.status.counts["callback_errors"] == 1


def test_every_channel_is_documented() -> None:
    doc = (Path(__file__).resolve().parents[2] / "docs" / "logs.md").read_text(encoding="utf-8")
    for topic, schema in (*CHANNELS.items(), *ONBOARD_CHANNELS.items()):
        assert f"| `{topic}` | `{schema}`" in doc, topic


def test_onboard_json_messages_follow_their_schemas(tmp_path: Path) -> None:
    import jsonschema

    from missionkit.logs.onboard import ONBOARD_JSON_SCHEMAS

    _drive(tmp_path / "run")
    log = read_run(tmp_path / "run" / "run.mcap")
    checked = 0
    for topic, schema in ONBOARD_CHANNELS.items():
        if schema in ONBOARD_JSON_SCHEMAS:
            for m in log.messages.get(topic, ()):
                jsonschema.validate(m.data, ONBOARD_JSON_SCHEMAS[schema])
                checked += 1
    assert checked == 17  # raw 1 + 6 + 1, commands sent 5, events 3, run 1


def test_a_transition_is_on_disk_at_once_and_the_rest_within_the_sync_period(
        tmp_path: Path) -> None:
    import json
    import shutil
    import time

    folder = tmp_path / "run"
    log = RunLog(folder, sync_s=0.2)
    try:
        log.start(FRAME, mission="sil")
        log.write(0.1, "command", type="CtrlCommand", values=[0.5, 0.0], result="SENT")
        log.write(0.2, "transition", state="S2", trigger="y_e < 3 m")  # fsynced at once
        kinds = [json.loads(x)["kind"] for x in (folder / "log.jsonl").read_text().splitlines()]
        assert kinds == ["start", "command", "transition"]
        log.write(0.3, "command", type="CtrlCommand", values=[0.5, 0.1], result="SENT")
        deadline = time.monotonic() + 2.0  # the sync thread writes it out
        while time.monotonic() < deadline and len(
                (folder / "log.jsonl").read_text().splitlines()) < 4:
            time.sleep(0.02)
        assert len((folder / "log.jsonl").read_text().splitlines()) == 4
        # the MCAP as a kill would leave it: no footer, every chunk written so far
        shutil.copy(folder / "run.mcap", tmp_path / "killed.mcap")
    finally:
        log.close()
    killed = read_run(tmp_path / "killed.mcap", truncated_ok=True)
    assert killed.truncated
    assert [m.data["t_s"] for m in killed.messages["/sent"]] == [0.1, 0.3]
    assert killed.run_info()["mission"] == "sil"
    whole = read_run(folder / "run.mcap")
    assert not whole.truncated and whole.counts()["/sent"] == 2
