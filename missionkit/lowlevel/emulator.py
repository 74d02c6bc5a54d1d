"""An emulator of the boat's embedded ARM computer (paper section 2.2.1, Fig. 4-5).

On the boat, the embedded computer takes ``/Ctrl`` and ``/Diff`` frames from an MQTT
broker, drives the thrusters, obeys the radio remote control when the operator takes
over, and a serial server maps the INS COM port to TCP. :class:`LowLevelEmulator` plays
that part around the built-in :class:`~missionkit.sim.Simulator`, so that the real
onboard software (``MqttLink`` + ``InsTcpClient``) can be run against it unchanged:

- subscribes ``/Ctrl`` and ``/Diff`` (decoded with the links' :class:`FrameCodec`, same
  sign conventions) and applies the priority rule: the highest priority heard within
  ``command_timeout_s`` wins; under remote control only the operator's commands
  (priority 255) are obeyed;
- steps the physics at 20 Hz on the clock passed in (``time_scale`` > 1 runs faster),
  and stops the thrusters itself when no accepted command came for
  ``command_timeout_s`` (0.5 s by default);
- serves the simulated INS as NMEA on a TCP port (``$GPFPD`` or GGA/RMC/VTG/HDT, 10 Hz),
  positions converted to latitude/longitude through the mission's ``LocalFrame``;
- publishes the remote-control mode (retained), the applied thrusters and a battery
  voltage; the mode is switched on ``mode_command_topic`` or with :meth:`set_mode`;
- optionally serves radar target lists on a second TCP port, sends lidar
  revolutions as VLP-16 UDP packets and serves the camera over RTSP
  (:class:`~missionkit.lowlevel.camera.CameraServer`).

The logic lives in :class:`~missionkit.lowlevel.core.EmbeddedController`; this
class adds the sockets and the clock. Without :meth:`start` nothing opens a socket.
"""

from __future__ import annotations

import contextlib
import logging
import math
import socket
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from missionkit.guidance.state import NavState
from missionkit.links.mqtt_frames import encode_mode
from missionkit.lowlevel.camera import CameraServer
from missionkit.lowlevel.config import LowLevelSimConfig, LowLevelSimError
from missionkit.lowlevel.core import CommandArbiter, EmbeddedController, EmulatorStatus
from missionkit.lowlevel.tcp import BroadcastServer
from missionkit.sim.simulator import PHYSICS_DT_S, Simulator

__all__ = ["CommandArbiter", "EmulatorStatus", "LowLevelEmulator"]

_log = logging.getLogger(__name__)


class LowLevelEmulator(EmbeddedController):
    """The embedded computer around one :class:`Simulator`, on sockets and a clock.

    Args:
        simulator: The simulated boat.
        config: Broker, topics, ports, rates and failsafe.
        clock: Wall-like clock in seconds (default ``time.monotonic``), read only by
            the thread :meth:`start` launches.
        time_scale: Simulated seconds per clock second (1 = real time).
        balls: Balls for the radar, lidar and camera feeds.
        rng: Seeded generator of the sensors' noise (default seed 0).
        perception_path: The vessel file whose perception settings mount the lidar and
            the camera (None: the defaults).

    Raises:
        LowLevelSimError: A non-positive ``time_scale``.
    """

    def __init__(
        self,
        simulator: Simulator,
        config: LowLevelSimConfig | None = None,
        clock: Callable[[], float] = time.monotonic,
        time_scale: float = 1.0,
        balls: Sequence[Any] = (),
        rng: np.random.Generator | None = None,
        perception_path: Path | None = None,
    ) -> None:
        if not (time_scale > 0.0 and math.isfinite(time_scale)):
            raise LowLevelSimError(f"LowLevelEmulator: time_scale must be > 0, got {time_scale}")
        super().__init__(simulator, config, balls, rng, perception_path)
        self.clock = clock
        self.time_scale = time_scale
        self._server: BroadcastServer | None = None
        self._radar_server: BroadcastServer | None = None
        self._lidar_socket: socket.socket | None = None
        self._camera: CameraServer | None = None
        self._client: Any = None  # paho.mqtt.client.Client, imported lazily
        self._connected = threading.Event()
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()

    @property
    def nmea_port(self) -> int:
        """Port of the NMEA server (0 when not serving)."""
        return self._server.port if self._server is not None else 0

    @property
    def radar_port(self) -> int:
        """Port of the radar server (0 when not serving)."""
        return self._radar_server.port if self._radar_server is not None else 0

    @property
    def camera(self) -> CameraServer | None:
        """The camera's RTSP server (its ``url``, frame counts), None when not serving."""
        return self._camera

    def _connection_info(self) -> tuple[bool, int, int]:
        clients = self._server.stats.clients if self._server is not None else 0
        return self._connected.is_set(), self.nmea_port, clients

    # hooks --------------------------------------------------------------------------

    def _emit_nmea(self, data: bytes) -> None:
        if self._server is not None:
            self._server.broadcast(data)

    def _emit_radar(self, line: bytes) -> None:
        if self._radar_server is not None:
            self._radar_server.broadcast(line)

    def _emit_lidar(self, packets: list[bytes]) -> None:
        sock, c = self._lidar_socket, self.config
        if sock is None or c.lidar_port is None:
            return
        lost = 0
        for packet in packets:
            try:
                sock.sendto(packet, (c.lidar_host, c.lidar_port))
            except OSError:  # full buffer or nobody listening: a lost datagram
                lost += 1
        if lost:
            with self._lock:
                self._counts["lidar_lost"] += lost

    def _emit_camera(self, truth: NavState) -> None:
        if self._camera is not None:
            self._camera.offer(truth)

    def _publish(self, topic: str, payload: bytes, retain: bool = False) -> None:
        client = self._client
        if client is not None and self._connected.is_set():
            client.publish(topic, payload, qos=0, retain=retain)

    def _publish_mode(self) -> None:
        self._publish(self.config.mode_topic, bytes(encode_mode(self._mode)), retain=True)

    # life cycle ---------------------------------------------------------------------

    def start(self) -> None:
        """Open the servers, connect to the broker (retrying in the background) and
        start the clock thread.

        Raises:
            LowLevelSimError: Started twice, or a TCP port cannot be bound.
        """
        if self._thread is not None:
            raise LowLevelSimError("LowLevelEmulator started twice")
        c = self.config
        try:
            self._server = BroadcastServer(
                c.nmea_host, c.nmea_port, c.nmea_max_clients, name="nmea"
            )
            self._server.start()
            if c.radar_port is not None:
                self._radar_server = BroadcastServer(
                    c.radar_host, c.radar_port, c.nmea_max_clients, name="radar"
                )
                self._radar_server.start()
            if c.lidar_port is not None:
                self._lidar_socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                self._lidar_socket.setblocking(False)
            if c.camera_port is not None and self.sensors is not None:
                self._camera = CameraServer(
                    self.sensors.camera_frame, (c.camera_width_px, c.camera_height_px),
                    c.camera_host, c.camera_port, fps=c.camera_fps, quality=c.camera_quality,
                    python=c.camera_python,
                )
                self._camera.start()
        except LowLevelSimError:
            self._close_servers()
            raise
        self._client = self._make_mqtt_client()
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="lowlevel-sim", daemon=True)
        self._thread.start()

    def _make_mqtt_client(self) -> Any:
        import paho.mqtt.client as mqtt

        c = self.config
        client = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id=c.client_id)
        client.reconnect_delay_set(1, 4)
        client.on_connect = self._on_connect
        client.on_disconnect = self._on_disconnect
        client.on_message = self._on_message
        client.connect_async(c.broker_host, c.broker_port, keepalive=5)
        client.loop_start()
        return client

    def _on_connect(
        self, client: Any, userdata: object, flags: object, reason: object, properties: object
    ) -> None:
        if getattr(reason, "is_failure", False):
            _log.warning("lowlevel-sim: broker refused the connection: %s", reason)
            return
        c = self.config
        client.subscribe([(c.ctrl_topic, 0), (c.diff_topic, 0), (c.mode_command_topic, 0)])
        self._connected.set()
        self._publish_mode()
        _log.info("lowlevel-sim: connected to %s:%d", c.broker_host, c.broker_port)

    def _on_disconnect(self, *args: object) -> None:
        self._connected.clear()

    def _on_message(self, client: Any, userdata: object, message: Any) -> None:
        try:
            self.receive(str(message.topic), bytes(message.payload))
        except Exception:  # a bug here must not kill paho's network thread
            _log.exception("lowlevel-sim: message handling failed")

    def wait_connected(self, timeout_s: float) -> bool:
        """Block until connected to the broker (and subscribed), at most ``timeout_s``."""
        return self._connected.wait(timeout_s)

    def _run(self) -> None:
        wall0 = self.clock()
        sim0 = self.sim.t_s
        while not self._stop.is_set():
            target = sim0 + (self.clock() - wall0) * self.time_scale
            if target - self.sim.t_s > self.config.max_lag_s:
                with self._lock:
                    self._counts["overruns"] += 1
                sim0 -= target - self.sim.t_s - PHYSICS_DT_S  # skip ahead, keep stepping
                target = self.sim.t_s + PHYSICS_DT_S
            try:
                self.advance_to(target)
            except Exception:
                _log.exception("lowlevel-sim: simulation step failed; stopping the clock")
                return
            wait_s = (self.sim.t_s + PHYSICS_DT_S - target) / self.time_scale
            self._stop.wait(max(0.0, min(wait_s, 0.1)))

    def stop(self) -> None:
        """Stop the clock, zero and publish the thrusters, disconnect, close the servers."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(3.0)
            self._thread = None
        self.stop_thrusters()
        client = self._client
        if client is not None:
            if self._connected.is_set():
                info = client.publish(
                    self.config.thrusters_topic, self.thrusters_layout.pack(0.0, 0.0), qos=1
                )
                with contextlib.suppress(RuntimeError, ValueError):
                    info.wait_for_publish(1.0)
            client.disconnect()
            client.loop_stop()
            self._client = None
            self._connected.clear()
        self._close_servers()

    def _close_servers(self) -> None:
        for server in (self._server, self._radar_server):
            if server is not None:
                server.close()
        self._server = self._radar_server = None
        if self._lidar_socket is not None:
            self._lidar_socket.close()
            self._lidar_socket = None
        if self._camera is not None:
            self._camera.stop()
            self._camera = None

    def __enter__(self) -> LowLevelEmulator:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
