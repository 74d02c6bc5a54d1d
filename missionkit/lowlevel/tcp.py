"""A TCP broadcast server standing in for the serial server of the boat (paper Fig. 4).

The serial server maps the INS COM port to a TCP port: whoever connects gets the byte
stream, several clients at once. :class:`BroadcastServer` accepts clients on its own
thread and :meth:`BroadcastServer.broadcast` hands the same bytes to every client
without ever blocking the caller: each client has a bounded send buffer; a client that
closes, resets or stops reading long enough to fill it (and the kernel's send buffer,
set to the same size) is dropped and counted.
"""

from __future__ import annotations

import contextlib
import logging
import select
import socket
import threading
from dataclasses import dataclass

from missionkit.lowlevel.config import LowLevelSimError

__all__ = ["BroadcastServer", "BroadcastStats"]

_log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class BroadcastStats:
    """Counters of a :class:`BroadcastServer`.

    Attributes:
        clients: Clients connected now.
        accepted: Clients accepted since the start.
        refused: Clients refused because ``max_clients`` were connected.
        closed: Clients that went away (closed or reset their end).
        dropped_slow: Clients dropped because their send buffer overflowed.
        bytes_sent: Bytes written to sockets, all clients together.
    """

    clients: int
    accepted: int
    refused: int
    closed: int
    dropped_slow: int
    bytes_sent: int


class _Client:
    __slots__ = ("name", "pending", "sock")

    def __init__(self, sock: socket.socket, name: str) -> None:
        self.sock = sock
        self.name = name
        self.pending = bytearray()


class BroadcastServer:
    """Threaded TCP server that sends the same bytes to every connected client.

    Args:
        host: Address to listen on (``127.0.0.1`` for tests).
        port: Port; 0 picks a free one (see :attr:`port` after :meth:`start`).
        max_clients: Clients beyond this are accepted and closed at once.
        max_buffer_bytes: A client with more unsent bytes than this is dropped.
        name: Name used in log messages.
    """

    def __init__(
        self,
        host: str,
        port: int,
        max_clients: int = 8,
        max_buffer_bytes: int = 65536,
        name: str = "nmea",
    ) -> None:
        self.host = host
        self._requested_port = port
        self.max_clients = max_clients
        self.max_buffer_bytes = max_buffer_bytes
        self.name = name
        self._listener: socket.socket | None = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._clients: list[_Client] = []
        self._counts = {"accepted": 0, "refused": 0, "closed": 0, "dropped_slow": 0, "bytes": 0}

    @property
    def port(self) -> int:
        """The bound port (the requested one until :meth:`start`)."""
        if self._listener is None:
            return self._requested_port
        return int(self._listener.getsockname()[1])

    @property
    def stats(self) -> BroadcastStats:
        """Counters, as a snapshot."""
        with self._lock:
            c = self._counts
            return BroadcastStats(
                len(self._clients), c["accepted"], c["refused"], c["closed"],
                c["dropped_slow"], c["bytes"],
            )  # fmt: skip

    def start(self) -> None:
        """Bind, listen and start accepting clients.

        Raises:
            LowLevelSimError: The address cannot be bound (port in use, bad host) or the
                server was started already.
        """
        if self._listener is not None:
            raise LowLevelSimError(f"{self.name} server started twice")
        listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            listener.bind((self.host, self._requested_port))
            listener.listen(self.max_clients)
        except OSError as err:
            listener.close()
            raise LowLevelSimError(
                f"{self.name} server: cannot listen on {self.host}:{self._requested_port}: "
                f"{err.strerror or err}"
            ) from None
        listener.settimeout(0.1)  # how fast close() stops the accept loop
        self._listener = listener
        self._stop.clear()
        self._thread = threading.Thread(target=self._accept_loop, name=f"{self.name}-accept")
        self._thread.daemon = True
        self._thread.start()

    def _accept_loop(self) -> None:
        listener = self._listener
        assert listener is not None
        while not self._stop.is_set():
            try:
                sock, address = listener.accept()
            except TimeoutError:
                continue
            except OSError:
                break
            name = f"{address[0]}:{address[1]}"
            with self._lock:
                if len(self._clients) >= self.max_clients:
                    self._counts["refused"] += 1
                    sock.close()
                    _log.warning("%s server: refused %s (%d clients)", self.name, name,
                                 self.max_clients)  # fmt: skip
                    continue
                sock.setblocking(False)
                sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                # a bounded kernel buffer too, so a stalled reader is found in bounded time
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, self.max_buffer_bytes)
                self._clients.append(_Client(sock, name))
                self._counts["accepted"] += 1
            _log.info("%s server: client %s connected", self.name, name)

    def broadcast(self, data: bytes) -> int:
        """Queue ``data`` for every client and send what the sockets take now.

        Never blocks. Returns the number of clients the data was queued for.
        """
        with self._lock:
            if not self._clients:
                return 0
            self._reap_closed()
            for client in list(self._clients):
                client.pending += data
                if len(client.pending) > self.max_buffer_bytes:
                    self._drop(client, "dropped_slow", "does not read; dropped")
                    continue
                self._flush(client)
            return len(self._clients)

    def _reap_closed(self) -> None:
        socks = [c.sock for c in self._clients]
        try:
            readable, _, _ = select.select(socks, [], [], 0.0)
        except (OSError, ValueError):
            readable = socks  # one of them is dead; the recv below finds which
        for client in [c for c in self._clients if c.sock in readable]:
            try:
                chunk = client.sock.recv(4096)  # clients may talk; nothing is expected
            except (BlockingIOError, InterruptedError):
                continue
            except OSError:
                chunk = b""
            if not chunk:
                self._drop(client, "closed", "went away")

    def _flush(self, client: _Client) -> None:
        try:
            sent = client.sock.send(client.pending)
        except (BlockingIOError, InterruptedError):
            return
        except OSError:
            self._drop(client, "closed", "went away")
            return
        del client.pending[:sent]
        self._counts["bytes"] += sent

    def _drop(self, client: _Client, counter: str, why: str) -> None:
        self._counts[counter] += 1
        if client in self._clients:
            self._clients.remove(client)
        with contextlib.suppress(OSError):
            client.sock.close()
        _log.info("%s server: client %s %s", self.name, client.name, why)

    def close(self) -> None:
        """Stop accepting, close every client and the listening socket."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)
            self._thread = None
        with self._lock:
            for client in list(self._clients):
                with contextlib.suppress(OSError):
                    client.sock.close()
            self._clients.clear()
        if self._listener is not None:
            self._listener.close()
            self._listener = None
