"""The Foxglove live view: a real WebSocket client on loopback, frames, rate limit, errors."""

from __future__ import annotations

import base64
import contextlib
import hashlib
import json
import math
import re
import socket
import struct
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import foxglove  # noqa: F401  (scripts/setup.sh installs the liveview extra)
import numpy as np
import pytest
import yaml

from missionkit.engine.world import WorldModel
from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.mixing import CtrlCommand
from missionkit.guidance.requests import FollowLegs
from missionkit.guidance.state import NavState
from missionkit.links.liveview import (
    CONTROL_SCHEMA,
    MAP_TO_LOCAL_QUATERNION,
    TOPICS,
    LiveView,
    LiveViewConfig,
    LiveViewError,
    colour_rgba,
    control_message,
    pose_quaternion,
)
from missionkit.perception.types import TrackedObject

FRAME = LocalFrame(59.4, 10.5, 12.0)
WAYPOINTS = ((0.0, 0.0), (40.0, 0.0), (40.0, 30.0))
TIMEOUT_S = 5.0
_GUID = "258EAFA5-E914-47DA-95CA-C5AB0DC85B11"


# -- a minimal RFC 6455 client (the SDK ships none, `websockets` is not a dependency) --


class WsClient:
    """Just enough WebSocket to speak the Foxglove protocol in a test."""

    def __init__(self, port: int, protocol: str = "foxglove.sdk.v1") -> None:
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=TIMEOUT_S)
        key = base64.b64encode(bytes(range(16))).decode()
        self.sock.sendall(
            (
                f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                f"Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: {protocol}\r\n\r\n"
            ).encode()
        )
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(1)
            assert chunk, "server closed during the handshake"
            head += chunk
        lines = head.decode().split("\r\n")
        assert " 101 " in lines[0], lines[0]
        headers = {k.lower(): v.strip() for k, _, v in (ln.partition(":") for ln in lines[1:])}
        accept = base64.b64encode(hashlib.sha1((key + _GUID).encode()).digest()).decode()
        assert headers["sec-websocket-accept"] == accept
        self.protocol = headers.get("sec-websocket-protocol", "")

    def _read(self, n: int) -> bytes:
        data = b""
        while len(data) < n:
            chunk = self.sock.recv(n - len(data))
            if not chunk:
                raise ConnectionError("server closed the connection")
            data += chunk
        return data

    def _send(self, opcode: int, payload: bytes) -> None:
        mask = b"\x01\x02\x03\x04"
        n = len(payload)
        head = bytes([0x80 | opcode])
        if n < 126:
            head += bytes([0x80 | n])
        else:
            head += bytes([0x80 | 126]) + struct.pack(">H", n)
        body = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.sock.sendall(head + mask + body)

    def send_json(self, obj: dict[str, Any]) -> None:
        self._send(0x1, json.dumps(obj).encode())

    def recv(self) -> tuple[int, bytes]:
        """One whole message: (opcode, payload); answers pings on the way."""
        parts: list[bytes] = []
        opcode = 0
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._read(8))[0]
            mask = self._read(4) if b1 & 0x80 else b""
            data = self._read(n)
            if mask:
                data = bytes(b ^ mask[i % 4] for i, b in enumerate(data))
            op = b0 & 0x0F
            if op == 0x9:
                self._send(0xA, data)
                continue
            if op == 0x8:
                raise ConnectionError("server sent close")
            if op:
                opcode = op
            parts.append(data)
            if b0 & 0x80:
                return opcode, b"".join(parts)

    def recv_until(self, pred: Callable[[int, bytes], bool], limit: int = 50) -> bytes:
        for _ in range(limit):
            opcode, data = self.recv()
            if pred(opcode, data):
                return data
        raise AssertionError(f"no matching message in {limit}")

    def advertised(self) -> dict[str, dict[str, Any]]:
        data = self.recv_until(lambda op, d: op == 1 and json.loads(d).get("op") == "advertise")
        return {ch["topic"]: ch for ch in json.loads(data)["channels"]}

    def close(self) -> None:
        with contextlib.suppress(OSError):
            self._send(0x8, struct.pack(">H", 1000))  # normal closure
        self.sock.close()


# -- fixtures and helpers -----------------------------------------------------------------


@pytest.fixture
def live() -> Iterator[LiveView]:
    view = LiveView(port=0, frame=FRAME, wall_clock=lambda: 1.7e9)
    view.start()
    yield view
    view.stop()


@pytest.fixture
def client(live: LiveView) -> Iterator[WsClient]:
    assert live.port is not None
    ws = WsClient(live.port)
    yield ws
    ws.close()


def _world() -> WorldModel:
    world = WorldModel()
    world.active_plan = world.plan("legs", WAYPOINTS)
    world.update_tracks(
        [
            TrackedObject(3, "red", 12.5, -4.25, size_m=0.4),
            TrackedObject(7, "green", 20.0, 6.0, confirmed=False),
        ]
    )
    world.mark(3, "rescued")
    return world


def _nav(t_s: float = 1.0, **kw: float) -> NavState:
    values: dict[str, float] = {"x_m": 10.0, "y_m": 2.0, "heading_rad": 0.5, "sog_mps": 1.2}
    values.update(kw)
    return NavState(t_s=t_s, **values)


def _publish(view: LiveView, t_s: float, nav: NavState | None = None, state: str = "S1") -> bool:
    request = FollowLegs(WAYPOINTS, speed_mps=1.5)
    return view.publish(t_s, nav or _nav(t_s), _world(), request, CtrlCommand(0.6, -0.2), state)


def _subscribe(view: LiveView, ws: WsClient, topics: list[str]) -> dict[int, str]:
    channels = ws.advertised()
    subs = {i + 1: topic for i, topic in enumerate(topics)}
    ws.send_json(
        {
            "op": "subscribe",
            "subscriptions": [{"id": i, "channelId": channels[t]["id"]} for i, t in subs.items()],
        }
    )
    deadline = time.monotonic() + TIMEOUT_S
    while not view.has_subscribers:
        assert time.monotonic() < deadline, "subscription never reached the server"
        time.sleep(0.01)
    return subs


def _message_data(ws: WsClient, sub_id: int) -> tuple[int, bytes]:
    """(log time ns, payload) of the next message on a subscription."""
    head = b"\x01" + struct.pack("<I", sub_id)  # opcode MessageData, subscription id
    data = ws.recv_until(lambda op, d: op == 2 and d[:5] == head)
    return struct.unpack("<Q", data[5:13])[0], data[13:]


# -- the wire ----------------------------------------------------------------------------


def test_server_advertises_every_channel_with_its_schema(client: WsClient) -> None:
    assert client.protocol == "foxglove.sdk.v1"
    channels = client.advertised()
    assert {t: ch["schemaName"] for t, ch in channels.items()} == TOPICS
    assert channels["/guidance/control"]["encoding"] == "json"
    assert json.loads(channels["/guidance/control"]["schema"]) == CONTROL_SCHEMA
    assert channels["/gnss/fix"]["encoding"] == "protobuf"


def test_control_json_arrives_after_publish(live: LiveView, client: WsClient) -> None:
    _subscribe(live, client, ["/guidance/control"])
    assert _publish(live, 2.0)
    _log_time, payload = _message_data(client, 1)
    msg = json.loads(payload)
    assert msg["t_s"] == 2.0 and msg["state"] == "S1"
    assert msg["command"] == {"type": "CtrlCommand", "speed": 0.6, "turn": -0.2, "priority": 1}
    assert msg["request"]["type"] == "FollowLegs"
    assert msg["request"]["waypoints"] == [list(p) for p in WAYPOINTS]
    assert msg["nav"]["x_m"] == 10.0 and msg["nav"]["heading_rad"] == 0.5
    assert live.stats.published == 1 and live.stats.errors == 0


def test_fix_carries_the_geodetic_position(live: LiveView, client: WsClient) -> None:
    _subscribe(live, client, ["/gnss/fix"])
    assert _publish(live, 3.0)
    _log_time, payload = _message_data(client, 1)
    lat, lon = FRAME.to_geodetic(10.0, 2.0)
    # protobuf doubles are 8 little-endian bytes after their tag
    assert struct.pack("<d", lat) in payload and struct.pack("<d", lon) in payload
    assert struct.pack("<d", 0.5) in payload  # heading, rad clockwise from north


def test_tf_and_tracks_carry_pose_and_balls(live: LiveView, client: WsClient) -> None:
    _subscribe(live, client, ["/tf", "/perception/tracks"])
    assert _publish(live, 4.0)
    tf = [_message_data(client, 1)[1] for _ in range(2)]
    assert b"map" in tf[0] and b"local" in tf[0]
    assert struct.pack("<d", 10.0) in tf[1] and b"base_link" in tf[1]
    for value in pose_quaternion(0.5)[2:]:
        assert struct.pack("<d", value) in tf[1]
    _t, scene = _message_data(client, 2)
    assert b"track/3" in scene and b"#3 red rescued" in scene and b"#7 green" in scene
    assert struct.pack("<d", 12.5) in scene and struct.pack("<d", -4.25) in scene


def test_state_changes_go_to_the_log(live: LiveView, client: WsClient) -> None:
    _subscribe(live, client, ["/mission/log"])
    _publish(live, 1.0, state="S0")
    _publish(live, 1.5, state="S1")
    first = _message_data(client, 1)[1]
    second = _message_data(client, 1)[1]
    assert b"state S0" in first and b"state S0 -> S1" in second


def test_rate_limited_to_about_10_hz(live: LiveView, client: WsClient) -> None:
    _subscribe(live, client, ["/guidance/control"])
    sent = [_publish(live, 0.05 * k) for k in range(21)]  # 20 Hz for 1 s
    assert sum(sent) == 11 and sent[0] and not sent[1] and sent[2]
    assert live.stats.rate_limited == 10
    times = [json.loads(_message_data(client, 1)[1])["t_s"] for _ in range(11)]
    assert times == pytest.approx([0.1 * k for k in range(11)])


def test_nan_is_counted_not_raised(live: LiveView, client: WsClient) -> None:
    _subscribe(live, client, ["/gnss/fix"])
    assert not _publish(live, 1.0, nav=_nav(1.0, x_m=math.nan))
    stats = live.stats
    assert stats.errors == 1 and "nav.x_m is nan" in stats.last_error
    assert _publish(live, 2.0)  # and the next good step goes through
    assert live.stats.published == 1


def test_no_client_costs_little_and_never_fails(live: LiveView) -> None:
    n = 2000
    start = time.perf_counter()
    for k in range(n):
        assert not _publish(live, 0.1 * k, nav=_nav(0.1 * k, x_m=math.nan if k % 2 else 1.0))
    per_call_s = (time.perf_counter() - start) / n
    stats = live.stats
    assert stats.idle == n and stats.errors == 0 and stats.published == 0
    assert per_call_s < 1e-3  # mostly the test's own FollowLegs and WorldModel; see the docs


def test_back_to_idle_when_the_client_leaves(live: LiveView, client: WsClient) -> None:
    _subscribe(live, client, ["/tf"])
    assert _publish(live, 1.0)
    client.close()
    deadline = time.monotonic() + TIMEOUT_S
    while live.has_subscribers:
        assert time.monotonic() < deadline, "the server kept the subscription"
        time.sleep(0.01)
    assert not _publish(live, 2.0)
    assert live.stats.idle == 1 and live.stats.published == 1


def test_port_in_use_and_stopped_view(live: LiveView) -> None:
    other = LiveView(port=live.port or 0)
    with pytest.raises(LiveViewError, match="cannot listen"):
        other.start()
    live.stop()
    assert live.port is None and not _publish(live, 1.0)
    live.stop()
    assert live.stats.errors == 0


# -- the maths and the config ---------------------------------------------------------


def _rotation(q: tuple[float, float, float, float]) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_frames_map_north_east_down_onto_east_north_up() -> None:
    map_from_local = _rotation(MAP_TO_LOCAL_QUATERNION)
    np.testing.assert_allclose(map_from_local @ [1, 0, 0], [0, 1, 0], atol=1e-12)  # north
    np.testing.assert_allclose(map_from_local @ [0, 1, 0], [1, 0, 0], atol=1e-12)  # east
    np.testing.assert_allclose(map_from_local @ [0, 0, 1], [0, 0, -1], atol=1e-12)  # down
    # heading 90 deg: the bow points east; starboard points south
    local_from_body = _rotation(pose_quaternion(math.pi / 2))
    np.testing.assert_allclose(local_from_body @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(local_from_body @ [0, 1, 0], [-1, 0, 0], atol=1e-12)
    # bow up 10 deg: the bow's down component is negative; roll 10 deg: starboard goes down
    bow = _rotation(pose_quaternion(0.0, math.radians(10))) @ [1, 0, 0]
    assert bow[2] == pytest.approx(-math.sin(math.radians(10)))
    starboard = _rotation(pose_quaternion(0.0, 0.0, math.radians(10))) @ [0, 1, 0]
    assert starboard[2] == pytest.approx(math.sin(math.radians(10)))


def test_colours_and_control_message() -> None:
    assert colour_rgba("Red") == (0.9, 0.1, 0.1, 1.0)
    assert colour_rgba(None, confirmed=False) == (0.6, 0.6, 0.6, 0.4)
    msg = control_message(1.0, _nav(), None, None, "S0")
    assert msg["request"] is None and msg["command"] is None and msg["guidance"] is None
    # JSON has no NaN: a non-finite value is sent as null, so strict parsers read it.
    text = json.dumps(control_message(1.0, _nav(sog_mps=math.nan), None, None, "S0"),
                      allow_nan=False)
    assert json.loads(text)["nav"]["sog_mps"] is None


def test_config_is_off_by_default_and_checked() -> None:
    config = LiveViewConfig()
    assert not config.enabled and config.host == "127.0.0.1" and config.port == 8765
    with pytest.raises(ValueError):
        LiveViewConfig(port=70000)
    with pytest.raises(LiveViewError):
        LiveView(rate_hz=0.0)
    view = LiveView.from_config(LiveViewConfig(port=0, rate_hz=5.0), None)
    assert view.requested_port == 0 and view.frame is None


# -- the operator's guide ---------------------------------------------------------------

DOC = (Path(__file__).resolve().parents[2] / "docs" / "liveview.md").read_text(encoding="utf-8")


def test_doc_examples_run_and_name_every_channel() -> None:
    (snippet,) = re.findall(r"```python\n(.*?)```", DOC, flags=re.S)
    exec(compile(snippet, "docs/liveview.md", "exec"), {})
    (vessel,) = re.findall(r"```yaml\n(.*?)```", DOC, flags=re.S)
    config = LiveViewConfig(**yaml.safe_load(vessel)["onboard"]["liveview"])
    assert config.enabled and config.port == 8765 and config.rate_hz == 10.0
    for topic, schema in TOPICS.items():
        assert f"| `{topic}` | `{schema}`" in DOC, topic
