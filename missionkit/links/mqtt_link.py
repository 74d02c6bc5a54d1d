"""MQTT link to the boat's low-level controller (paho-mqtt 2.x, callback API v2).

Publishes /Ctrl and /Diff frames, listens to the remote-control mode topic and the
battery voltage topic, and registers a last will that stops the thrusters if the
computer's connection dies without a clean disconnect. While the operator has taken
over (mode REMOTE), every ``publish_*`` is refused and says so. paho's network thread
(``loop_start``) reconnects with exponential back-off and re-subscribes on connect.
"""

from __future__ import annotations

import contextlib
import json
import logging
import socket
import threading
import time
from collections import Counter
from collections.abc import Callable
from typing import Any

import paho.mqtt.client as mqtt

from missionkit.guidance.mixing import CtrlCommand, DiffCommand
from missionkit.links.mqtt_config import (
    CommandResult,
    MqttLinkConfig,
    MqttLinkError,
    MqttLinkStatus,
)
from missionkit.links.mqtt_frames import (
    ControlMode,
    CtrlFrame,
    DiffFrame,
    FrameCodec,
    MqttFrameError,
    decode_battery_voltage,
    decode_mode,
)

__all__ = ["CommandResult", "MqttLink", "MqttLinkConfig", "MqttLinkError", "MqttLinkStatus"]

_LOG = logging.getLogger(__name__)
#: Longest wait of a publishing thread for paho's network thread to write a QoS 0 frame
#: (it is written within about 0.1 ms; the bound is for a thread that never gets the CPU).
SEND_WAIT_S = 0.002


class MqttLink:
    """Client of the low-level controller's MQTT broker.

    Args:
        config: Broker, topics, QoS, credentials.
        clock: Run clock in seconds, stamps incoming mode and battery messages.
        on_mode_change: Called on paho's thread with the new mode; exceptions are
            logged and counted.
        logger: Where connection events and refusals are reported.
        on_traffic: Gets ("in" or "out", topic, payload) for every message received or
            published (the run log's raw traffic); exceptions are logged and counted.
    """

    def __init__(
        self,
        config: MqttLinkConfig,
        clock: Callable[[], float] = time.monotonic,
        on_mode_change: Callable[[ControlMode], None] | None = None,
        logger: logging.Logger | None = None,
        on_traffic: Callable[[str, str, bytes], None] | None = None,
    ) -> None:
        self.config = config
        self._on_traffic = on_traffic
        self.codec = FrameCodec(config.frames)
        self._clock = clock
        self._on_mode_change = on_mode_change
        self._log = logger or _LOG
        self._lock = threading.Lock()
        self._connected = threading.Event()
        self._mode = ControlMode.AUTONOMOUS
        self._mode_t: float | None = None
        self._battery: float | None = None
        self._battery_t: float | None = None
        self._connects = 0
        self._disconnects = 0
        self._counts: Counter[str] = Counter()
        self._started = False
        self._stopping = False
        self._client = self._make_client()

    def _make_client(self) -> mqtt.Client:
        cfg = self.config
        client = mqtt.Client(
            mqtt.CallbackAPIVersion.VERSION2,
            client_id=cfg.client_id,
            protocol=mqtt.MQTTv311,
            reconnect_on_failure=True,
        )
        if cfg.username is not None:
            client.username_pw_set(cfg.username, cfg.password)
        if cfg.tls_ca_file is not None:
            try:
                client.tls_set(
                    ca_certs=cfg.tls_ca_file, certfile=cfg.tls_cert_file, keyfile=cfg.tls_key_file
                )
            except (OSError, ValueError) as err:
                raise MqttLinkError(f"TLS set-up failed ({cfg.tls_ca_file}): {err}") from err
        client.will_set(self._will_topic, self._stop_payload(), qos=max(cfg.qos, 1))
        client.reconnect_delay_set(cfg.reconnect_min_delay_s, cfg.reconnect_max_delay_s)
        client.on_connect = self._on_connect
        client.on_disconnect = self._on_disconnect
        client.on_socket_open = _no_delay
        client.on_message = self._on_message
        return client

    @property
    def _will_topic(self) -> str:
        return (
            self.config.ctrl_topic if self.config.will_topic == "ctrl" else self.config.diff_topic
        )

    def _stop_payload(self) -> bytes:
        if self.config.will_topic == "ctrl":
            return self.codec.encode_ctrl(CtrlFrame(0.0, 0.0, self.config.priority))
        return self.codec.encode_diff(DiffFrame(0.0, 0.0, self.config.priority))

    # --- lifecycle -----------------------------------------------------------------

    def start(self) -> None:
        """Connect in the background (paho's loop thread) and keep reconnecting.

        Raises:
            MqttLinkError: When already started.
        """
        if self._started:
            raise MqttLinkError("MqttLink.start() called twice")
        self._started = True
        self._client.connect_async(self.config.host, self.config.port, self.config.keepalive_s)
        self._client.loop_start()

    def wait_connected(self, timeout_s: float) -> bool:
        """Block until connected or ``timeout_s`` passes; True if connected."""
        return self._connected.wait(timeout_s)

    def stop(self, send_stop: bool = True) -> None:
        """Send a stop frame (unless the operator has control), disconnect, end the thread.

        A clean DISCONNECT discards the last will at the broker, which is why the stop
        frame is sent explicitly first.

        Args:
            send_stop: Publish a zero command before disconnecting.
        """
        if not self._started:
            return
        if send_stop and self._connected.is_set() and self.mode is ControlMode.AUTONOMOUS:
            info = self._client.publish(self._will_topic, self._stop_payload(), qos=self.config.qos)
            if self.config.qos > 0:
                info.wait_for_publish(1.0)
        self._stopping = True
        self._client.disconnect()
        self._client.loop_stop()
        self._started = self._stopping = False
        self._connected.clear()

    def __enter__(self) -> MqttLink:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # --- commands ------------------------------------------------------------------

    def publish_ctrl(self, speed: float, turn: float) -> CommandResult:
        """Publish a /Ctrl frame with this computer's priority.

        Args:
            speed: -1 full astern .. +1 full ahead.
            turn: -1 hard to port .. +1 hard to starboard.

        Returns:
            SENT, or why not (operator has control, not connected).

        Raises:
            MqttFrameError: Values not finite or outside [-1, 1].
        """
        frame = CtrlFrame(speed, turn, self.config.priority)
        return self._publish(self.config.ctrl_topic, self.codec.encode_ctrl(frame))

    def publish_diff(self, left: float, right: float) -> CommandResult:
        """Publish a /Diff frame (+1 = full forward; the wire sign is the codec's).

        Args:
            left: Left thruster, -1 full reverse .. +1 full forward.
            right: Right thruster, -1 full reverse .. +1 full forward.

        Returns:
            SENT, or why not (operator has control, not connected).

        Raises:
            MqttFrameError: Values not finite or outside [-1, 1].
        """
        frame = DiffFrame(left, right, self.config.priority)
        return self._publish(self.config.diff_topic, self.codec.encode_diff(frame))

    def publish_command(self, command: CtrlCommand | DiffCommand) -> CommandResult:
        """Publish guidance's actuator command on /Ctrl or /Diff according to its type.

        The priority byte is this link's ``config.priority``, not the command's: which
        computer speaks is the link's business, not the guidance law's.

        Args:
            command: A :class:`~missionkit.guidance.mixing.CtrlCommand` or
                :class:`~missionkit.guidance.mixing.DiffCommand` (+1 = forward).

        Returns:
            SENT, or why not.

        Raises:
            TypeError: Any other object.
        """
        if isinstance(command, CtrlCommand):
            return self.publish_ctrl(command.speed, command.turn)
        if isinstance(command, DiffCommand):
            return self.publish_diff(command.left, command.right)
        raise TypeError(f"publish_command: expected CtrlCommand or DiffCommand, got {command!r}")

    def _publish(self, topic: str, payload: bytes) -> CommandResult:
        if self.mode is ControlMode.REMOTE:
            self._count("refused")
            return CommandResult.REFUSED_REMOTE
        if not self._connected.is_set():
            self._count("not_connected")
            return CommandResult.NOT_CONNECTED
        info = self._client.publish(topic, payload, qos=self.config.qos)
        if info.rc != mqtt.MQTT_ERR_SUCCESS:
            self._count("not_connected")
            return CommandResult.NOT_CONNECTED
        if self.config.qos == 0:
            # paho's network thread writes the frame: wait (releasing the GIL) until it
            # has, so it leaves now rather than after the rest of the caller's step
            with contextlib.suppress(RuntimeError, ValueError):
                info.wait_for_publish(SEND_WAIT_S)
        self._count("sent")
        self._tap("out", topic, payload)
        return CommandResult.SENT

    # --- state ---------------------------------------------------------------------

    @property
    def mode(self) -> ControlMode:
        """Who has control, per the last mode message."""
        with self._lock:
            return self._mode

    @property
    def operator_has_control(self) -> bool:
        """True while the remote control has taken over; commands are then refused."""
        return self.mode is ControlMode.REMOTE

    @property
    def connected(self) -> bool:
        """Connected to the broker."""
        return self._connected.is_set()

    @property
    def status(self) -> MqttLinkStatus:
        """A snapshot of the link's state."""
        with self._lock:
            mode, counts = self._mode, dict(self._counts)
            return MqttLinkStatus(
                connected=self._connected.is_set(),
                mode=mode,
                mode_t_s=self._mode_t,
                battery_voltage_v=self._battery,
                battery_t_s=self._battery_t,
                connects=self._connects,
                disconnects=self._disconnects,
                counts=counts,
                message=self._message(mode),
            )

    def _message(self, mode: ControlMode) -> str:
        if mode is ControlMode.REMOTE:
            return "operator has control (remote mode): autonomy commands refused"
        if not self._connected.is_set():
            return f"not connected to {self.config.host}:{self.config.port}"
        return "autonomous: commanding the low-level controller"

    def _count(self, name: str) -> None:
        with self._lock:
            self._counts[name] += 1

    # --- paho callbacks (network thread: never raise) -------------------------------

    def _on_connect(
        self, client: mqtt.Client, userdata: Any, flags: Any, reason: Any, properties: Any
    ) -> None:
        if reason.is_failure:
            self._log.warning("MQTT connect refused by broker: %s", reason)
            return
        topics = [t for t in (self.config.mode_topic, self.config.battery_topic) if t]
        for topic in topics:
            client.subscribe(topic, qos=self.config.qos)
        with self._lock:
            self._connects += 1
        self._connected.set()
        self._log.info("MQTT connected to %s:%d", self.config.host, self.config.port)

    def _on_disconnect(
        self, client: mqtt.Client, userdata: Any, flags: Any, reason: Any, properties: Any
    ) -> None:
        was = self._connected.is_set()
        self._connected.clear()
        if was:
            with self._lock:
                self._disconnects += 1
            if self._stopping:
                self._log.info("MQTT disconnected (link stopped)")
            else:
                self._log.warning("MQTT disconnected (%s); paho reconnects with back-off", reason)

    def _tap(self, direction: str, topic: str, payload: bytes) -> None:
        if self._on_traffic is None:
            return
        try:
            self._on_traffic(direction, topic, payload)
        except Exception:
            self._count("callback_errors")
            self._log.exception("MQTT traffic callback failed on %s", topic)

    def _on_message(self, client: mqtt.Client, userdata: Any, message: mqtt.MQTTMessage) -> None:
        self._tap("in", message.topic, bytes(message.payload))
        try:
            if message.topic == self.config.mode_topic:
                self._handle_mode(bytes(message.payload))
            elif message.topic == self.config.battery_topic:
                self._handle_battery(bytes(message.payload))
        except Exception:
            self._count("callback_errors")
            self._log.exception("MQTT message handler failed on %s", message.topic)

    def _handle_mode(self, payload: bytes) -> None:
        try:
            mode = decode_mode(payload)
        except MqttFrameError as err:
            self._count("mode_malformed")
            self._log.warning("ignored malformed mode message: %s", err)
            return
        with self._lock:
            changed = mode is not self._mode
            self._mode, self._mode_t = mode, self._clock()
        if not changed:
            return
        if mode is ControlMode.REMOTE:
            self._log.warning("operator took over (remote mode): autonomy commands refused")
        else:
            self._log.warning("remote control released: autonomy commands resume")
        if self.config.status_topic:
            status = {"mode": mode.name.lower(), "commands": "refused" if mode else "accepted"}
            self._client.publish(self.config.status_topic, json.dumps(status), retain=True)
        if self._on_mode_change is not None:
            self._on_mode_change(mode)

    def _handle_battery(self, payload: bytes) -> None:
        try:
            volts = decode_battery_voltage(payload, self.config.frames)
        except MqttFrameError as err:
            self._count("battery_malformed")
            self._log.warning("ignored malformed battery message: %s", err)
            return
        with self._lock:
            self._battery, self._battery_t = volts, self._clock()


def _no_delay(_client: Any, _userdata: Any, sock: Any) -> None:
    """TCP_NODELAY on the broker connection: a command is a few bytes and must leave at
    once. With Nagle's algorithm on (paho leaves it on) the /Ctrl stream stalled 35-45 ms
    after every keep-alive ping (each ``keepalive_s``), small frames held back until the
    broker acknowledged the bytes before them (benchmarks/bench_latency.py)."""
    with contextlib.suppress(OSError, AttributeError):  # a socket without TCP options
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
