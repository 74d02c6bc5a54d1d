"""Fixtures for the link tests: a real mosquitto broker on 127.0.0.1 and a paho subscriber."""

from __future__ import annotations

import queue
import shutil
import socket
import subprocess
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import paho.mqtt.client as mqtt
import pytest

MOSQUITTO = shutil.which("mosquitto") or "/usr/sbin/mosquitto"


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


class Broker:
    """A mosquitto process on 127.0.0.1 that can be killed and restarted on the same port."""

    def __init__(self, workdir: Path) -> None:
        self.host = "127.0.0.1"
        self.port = free_port()
        self.config_file = workdir / "mosquitto.conf"
        self.config_file.write_text(
            f"listener {self.port} {self.host}\n"
            "allow_anonymous true\n"
            "persistence false\n"
            "set_tcp_nodelay true\n"
            "log_dest stderr\n"
            "log_type error\n"
            "log_type warning\n"
        )
        self.log_file = workdir / "mosquitto.log"
        self.process: subprocess.Popen[bytes] | None = None

    def start(self, timeout_s: float = 5.0) -> None:
        with self.log_file.open("ab") as log:
            self.process = subprocess.Popen(
                [MOSQUITTO, "-c", str(self.config_file)], stdout=log, stderr=log
            )
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(f"mosquitto exited: {self.log_file.read_text()[-500:]}")
            try:
                with socket.create_connection((self.host, self.port), timeout=0.2):
                    return
            except OSError:
                time.sleep(0.02)
        raise RuntimeError(f"mosquitto did not listen on {self.port} within {timeout_s} s")

    def kill(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.kill()
            self.process.wait(5.0)
        self.process = None

    def stop(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(3.0)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(3.0)
        self.process = None


class Subscriber:
    """A paho client collecting messages of some topics; re-subscribes after reconnects."""

    def __init__(self, broker: Broker, topics: list[str]) -> None:
        self.topics = topics or ["/missionkit-test/unused"]
        self.messages: queue.Queue[tuple[str, bytes]] = queue.Queue()
        self.subscribed = queue.Queue[int]()
        self.client = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id="")
        self.client.on_connect = self._on_connect
        self.client.on_message = self._on_message
        self.client.on_subscribe = lambda *args: self.subscribed.put(1)
        self.client.reconnect_delay_set(1, 1)
        self.client.connect(broker.host, broker.port, keepalive=5)
        self.client.loop_start()
        self.subscribed.get(timeout=5.0)

    def _on_connect(self, client: mqtt.Client, *args: object) -> None:
        client.subscribe([(topic, 0) for topic in self.topics])

    def _on_message(self, client: mqtt.Client, userdata: object, msg: mqtt.MQTTMessage) -> None:
        self.messages.put((msg.topic, bytes(msg.payload)))

    def publish(self, topic: str, payload: bytes, retain: bool = False) -> None:
        self.client.publish(topic, payload, qos=1, retain=retain).wait_for_publish(3.0)

    def get(self, timeout_s: float = 3.0) -> tuple[str, bytes]:
        return self.messages.get(timeout=timeout_s)

    def drain(self, wait_s: float = 0.2) -> list[tuple[str, bytes]]:
        time.sleep(wait_s)
        out = []
        while not self.messages.empty():
            out.append(self.messages.get_nowait())
        return out

    def close(self) -> None:
        self.client.disconnect()
        self.client.loop_stop()


@pytest.fixture
def broker(tmp_path: Path) -> Iterator[Broker]:
    assert Path(MOSQUITTO).exists(), "the mosquitto broker is installed by scripts/setup.sh"
    instance = Broker(tmp_path)
    instance.start()
    try:
        yield instance
    finally:
        instance.stop()


@pytest.fixture
def subscribe(broker: Broker) -> Iterator[Callable[[list[str]], Subscriber]]:
    """Make subscribers to the broker; all are closed after the test."""
    made: list[Subscriber] = []

    def make(topics: list[str]) -> Subscriber:
        sub = Subscriber(broker, topics)
        made.append(sub)
        return sub

    yield make
    for sub in made:
        sub.close()
