"""The serial-server stand-in: broadcast to several clients, never blocking the sender."""

from __future__ import annotations

import socket
import time
from collections.abc import Callable, Iterator

import pytest

from missionkit.lowlevel.config import LowLevelSimError
from missionkit.lowlevel.tcp import BroadcastServer


def wait_until(condition: Callable[[], bool], timeout_s: float = 2.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.01)
    return condition()


@pytest.fixture
def server() -> Iterator[BroadcastServer]:
    instance = BroadcastServer("127.0.0.1", 0, max_clients=2, max_buffer_bytes=20000)
    instance.start()
    yield instance
    instance.close()


def test_every_client_gets_the_same_bytes(server: BroadcastServer) -> None:
    a = socket.create_connection(("127.0.0.1", server.port), timeout=1.0)
    b = socket.create_connection(("127.0.0.1", server.port), timeout=1.0)
    try:
        assert wait_until(lambda: server.stats.clients == 2)
        assert server.broadcast(b"$GPHDT,1.0,T*00\r\n") == 2
        assert a.recv(100) == b.recv(100) == b"$GPHDT,1.0,T*00\r\n"
        assert server.stats.bytes_sent == 34
    finally:
        a.close()
        b.close()


def test_clients_beyond_the_limit_are_refused(server: BroadcastServer) -> None:
    socks = [socket.create_connection(("127.0.0.1", server.port), timeout=1.0) for _ in range(3)]
    try:
        assert wait_until(lambda: server.stats.refused == 1)
        assert server.stats.clients == 2
        assert socks[2].recv(10) == b""  # closed at once
    finally:
        for sock in socks:
            sock.close()


def test_a_client_that_stops_reading_is_dropped_without_blocking(server: BroadcastServer) -> None:
    lazy = socket.socket()
    lazy.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    lazy.connect(("127.0.0.1", server.port))
    reader = socket.create_connection(("127.0.0.1", server.port), timeout=1.0)
    try:
        assert wait_until(lambda: server.stats.clients == 2)
        chunk = b"x" * 1000
        received = 0
        start = time.monotonic()
        for _ in range(2000):  # 2 MB, far more than the socket buffers and the 20 kB cap
            server.broadcast(chunk)
            reader.settimeout(0.0)
            try:
                while True:
                    data = reader.recv(65536)
                    if not data:
                        break
                    received += len(data)
            except BlockingIOError:
                pass
        assert time.monotonic() - start < 5.0
        stats = server.stats
        assert stats.dropped_slow == 1 and stats.clients == 1
        reader.settimeout(1.0)
        while received < 2_000_000:
            received += len(reader.recv(65536))
        assert received == 2_000_000  # the reading client lost nothing
    finally:
        lazy.close()
        reader.close()


def test_port_in_use_and_double_start() -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        with pytest.raises(LowLevelSimError, match=f"cannot listen on 127.0.0.1:{port}"):
            BroadcastServer("127.0.0.1", port).start()
    server = BroadcastServer("127.0.0.1", 0)
    server.start()
    try:
        with pytest.raises(LowLevelSimError, match="started twice"):
            server.start()
        assert server.broadcast(b"nobody") == 0
    finally:
        server.close()
