"""The MQTT link sends each command at once: TCP_NODELAY on its broker connection.

Without it (paho leaves Nagle's algorithm on) `benchmarks/bench_latency.py` saw the
/Ctrl stream stall 35-45 ms every ``keepalive_s`` (5 s by default)."""

from __future__ import annotations

import socket

from missionkit.links.mqtt_config import MqttLinkConfig
from missionkit.links.mqtt_link import MqttLink


def test_the_broker_connection_has_nagle_off(broker) -> None:  # type: ignore[no-untyped-def]
    link = MqttLink(MqttLinkConfig(host=broker.host, port=broker.port, client_id="mk-nodelay"))
    link.start()
    try:
        assert link.wait_connected(10.0)
        sock = link._client.socket()
        assert sock.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY) != 0
    finally:
        link.stop()
