"""The logic of the emulated embedded computer, on simulated time and without sockets.

:class:`EmbeddedController` is what the boat's main program does with each MQTT message
and each physics step: decode ``/Ctrl`` and ``/Diff`` with the links' codec, apply the
priority rule and the remote-control mode, stop the thrusters after
``command_timeout_s`` without an obeyed command, keep the battery account, and produce
the NMEA epochs, radar lines, lidar packets and camera frames that fall due. The socket side
(:class:`~missionkit.lowlevel.emulator.LowLevelEmulator`) overrides the ``_emit_*``
and ``_publish`` hooks, which do nothing here, so tests can drive the same code with
:meth:`EmbeddedController.receive` and :meth:`EmbeddedController.advance_to`.
"""

from __future__ import annotations

import logging
import math
import struct
import threading
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.state import NavState
from missionkit.links.mqtt_frames import (
    PRIORITY_REMOTE,
    ControlMode,
    CtrlFrame,
    DiffFrame,
    FrameCodec,
    MqttFrameError,
    decode_mode,
)
from missionkit.links.nmea_out import NmeaOutFix, NmeaWriter, encode_lines, fix_from_nav_state
from missionkit.lowlevel.config import LowLevelSimConfig
from missionkit.lowlevel.sensors import SensorFeeds
from missionkit.sim.lowlevel import LowLevelController, ctrl_to_thrusters
from missionkit.sim.simulator import PHYSICS_DT_S, Simulator

__all__ = ["CommandArbiter", "EmbeddedController", "EmulatorStatus"]

_log = logging.getLogger("missionkit.lowlevel.emulator")

#: Lidar revolutions per second (the sensor's rotation rate).
LIDAR_RATE_HZ = 10.0


class CommandArbiter:
    """The controller's rule between command sources, on time passed in.

    A command is obeyed unless a command of higher priority was obeyed within
    ``hold_s``; under remote control only priority 255 (the radio remote) is obeyed.

    Args:
        hold_s: How long a source keeps its precedence after its last command.
    """

    def __init__(self, hold_s: float) -> None:
        self.hold_s = hold_s
        self._heard: dict[int, float] = {}

    def accept(self, priority: int, mode: ControlMode, t_s: float) -> str | None:
        """None if the command is obeyed (and remembered), else why it is not."""
        if mode is ControlMode.REMOTE and priority < PRIORITY_REMOTE:
            return "refused_remote"
        for other, heard_s in self._heard.items():
            if other > priority and t_s - heard_s <= self.hold_s:
                return "refused_priority"
        self._heard[priority] = t_s
        return None


@dataclass(frozen=True, slots=True)
class EmulatorStatus:
    """Snapshot of the emulator.

    Attributes:
        t_s: Simulated time.
        mode: Remote-control mode.
        thrusters: Applied ``(left, right)``, +1 full forward.
        timed_out: No accepted command for ``command_timeout_s`` (thrusters stopped).
        battery_v: Battery voltage.
        mqtt_connected: Connected to the broker.
        nmea_port: Port of the NMEA server (0 when not serving).
        nmea_clients: NMEA clients connected now.
        counts: ``ctrl``, ``diff`` (obeyed), ``refused_remote``, ``refused_priority``,
            ``malformed``, ``mode_changes``, ``timeouts``, ``nmea_epochs``,
            ``nmea_stale`` (no fresh INS sample: nothing sent), ``overruns``,
            ``radar_frames``, ``lidar_scans``, ``lidar_lost`` (datagrams not sent),
            ``camera_frames`` (frames asked of the camera).
    """

    t_s: float
    mode: ControlMode
    thrusters: tuple[float, float]
    timed_out: bool
    battery_v: float
    mqtt_connected: bool
    nmea_port: int
    nmea_clients: int
    counts: dict[str, int]


_COUNTERS = (
    "ctrl", "diff", "refused_remote", "refused_priority", "malformed", "mode_changes",
    "timeouts", "nmea_epochs", "nmea_stale", "overruns", "radar_frames", "lidar_scans",
    "lidar_lost", "camera_frames",
)  # fmt: skip


class EmbeddedController:
    """The embedded computer's logic around one :class:`Simulator`.

    Args:
        simulator: The simulated boat (its own command timeout is bypassed: the
            thrusters are applied every physics step).
        config: Topics, rates, failsafe, origin and sensor feeds.
        balls: Balls in the local frame for the radar, lidar and camera feeds
            (:func:`~missionkit.lowlevel.sensors.balls_from_objects`).
        rng: Seeded generator of the radar, lidar and camera noise (default seed 0);
            the boat and its INS draw from the simulator's own generator.
        perception_path: The vessel file whose perception settings mount the lidar and
            the camera (None: the defaults).
    """

    def __init__(
        self,
        simulator: Simulator,
        config: LowLevelSimConfig | None = None,
        balls: Sequence[Any] = (),
        rng: np.random.Generator | None = None,
        perception_path: Path | None = None,
    ) -> None:
        self.config = config or LowLevelSimConfig()
        c = self.config
        self.sim = simulator
        self.frame = LocalFrame(c.origin_lat_deg, c.origin_lon_deg, c.origin_alt_m)
        self.codec = FrameCodec(c.frames)
        order = "<" if c.frames.byte_order == "little" else ">"
        width = "f" if c.frames.float_type == "float32" else "d"
        self.thrusters_layout = struct.Struct(f"{order}{width}{width}")
        self.writer = NmeaWriter(c.nmea)
        self.controller = LowLevelController(c.command_timeout_s)
        self.arbiter = CommandArbiter(c.command_timeout_s)
        self._lock = threading.RLock()
        self._mode = ControlMode.AUTONOMOUS
        self._counts = dict.fromkeys(_COUNTERS, 0)
        self._applied = (0.0, 0.0)
        self._was_timed_out = True
        self._energy_wh = c.battery_capacity_wh
        t0 = simulator.t_s
        self._next_nmea_s = t0 + 1.0 / c.nmea_rate_hz  # on the rate grid from t0
        self._next_status_s = t0
        self._next_battery_s = t0
        self._next_radar_s = t0 + 1.0 / c.radar_rate_hz
        self._next_lidar_s = t0 + 1.0 / LIDAR_RATE_HZ
        self._next_camera_s = t0 + 1.0 / c.camera_fps
        radar_on, lidar_on = c.radar_port is not None, c.lidar_port is not None
        camera = (c.camera_width_px, c.camera_height_px) if c.camera_port is not None else None
        self.sensors = (
            SensorFeeds(balls, rng or np.random.default_rng(0), radar_on, lidar_on, camera,
                        perception_path)
            if radar_on or lidar_on or camera
            else None
        )
        self._last_sent_nav_t_s = -math.inf
        self.last_nmea_nav: NavState | None = None
        self.last_nmea_fix: NmeaOutFix | None = None
        self.last_nmea_bytes = b""
        self.last_radar_line = b""
        #: The last 100 epochs sent, ``(nav, fix)``, to check what went on the wire.
        self.recent_nmea: deque[tuple[NavState, NmeaOutFix]] = deque(maxlen=100)

    # state ------------------------------------------------------------------------

    @property
    def mode(self) -> ControlMode:
        """Who commands the thrusters."""
        return self._mode

    @property
    def thrusters(self) -> tuple[float, float]:
        """The ``(left, right)`` commands applied in the last physics step (+1 forward)."""
        return self._applied

    @property
    def battery_v(self) -> float:
        """Battery voltage, linear in the remaining energy."""
        c = self.config
        fraction = max(0.0, self._energy_wh / c.battery_capacity_wh)
        return c.battery_empty_v + (c.battery_full_v - c.battery_empty_v) * fraction

    def _connection_info(self) -> tuple[bool, int, int]:
        """``(mqtt_connected, nmea_port, nmea_clients)``; no sockets here."""
        return False, 0, 0

    @property
    def status(self) -> EmulatorStatus:
        """Snapshot of mode, thrusters, battery, connections and counters."""
        connected, port, clients = self._connection_info()
        with self._lock:
            t_s = self.sim.t_s
            return EmulatorStatus(
                t_s=t_s,
                mode=self._mode,
                thrusters=self._applied,
                timed_out=self.controller.timed_out(t_s),
                battery_v=self.battery_v,
                mqtt_connected=connected,
                nmea_port=port,
                nmea_clients=clients,
                counts=dict(self._counts),
            )

    # commands ---------------------------------------------------------------------

    def receive(self, topic: str, payload: bytes) -> str:
        """Handle one MQTT message as the embedded computer would, now (simulated time).

        Returns:
            What became of it: ``ctrl``, ``diff``, ``mode``, ``refused_remote``,
            ``refused_priority``, ``malformed`` or ``ignored`` (another topic).
        """
        c = self.config
        try:
            if topic == c.ctrl_topic:
                return self.command(self.codec.decode_ctrl(payload))
            if topic == c.diff_topic:
                return self.command(self.codec.decode_diff(payload))
            if topic == c.mode_command_topic:
                self.set_mode(decode_mode(payload))
                return "mode"
        except MqttFrameError as err:
            with self._lock:
                self._counts["malformed"] += 1
            _log.warning("lowlevel-sim: %s: %s", topic, err)
            return "malformed"
        return "ignored"

    def command(self, frame: CtrlFrame | DiffFrame) -> str:
        """Offer a decoded command (``DiffFrame`` in missionkit's sign, +1 forward)."""
        with self._lock:
            t_s = self.sim.t_s
            refused = self.arbiter.accept(frame.priority, self._mode, t_s)
            if refused is not None:
                self._counts[refused] += 1
                return refused
            if isinstance(frame, CtrlFrame):
                self.controller.command_diff(*ctrl_to_thrusters(frame.speed, frame.turn), t_s)
                self._counts["ctrl"] += 1
                return "ctrl"
            self.controller.command_diff(frame.left, frame.right, t_s)
            self._counts["diff"] += 1
            return "diff"

    def remote_command(self, left: float, right: float) -> str:
        """The operator's sticks (priority 255), in thruster terms, +1 forward."""
        return self.command(DiffFrame(left, right, PRIORITY_REMOTE))

    def set_mode(self, mode: ControlMode) -> None:
        """Switch between autonomous and remote control; publishes the mode.

        Taking over stops the thrusters until the operator commands them.
        """
        mode = ControlMode(mode)
        with self._lock:
            if mode is self._mode:
                return
            self._mode = mode
            self._counts["mode_changes"] += 1
            if mode is ControlMode.REMOTE:
                self.controller.command_diff(0.0, 0.0, -math.inf)
                self._was_timed_out = True  # stopped by the take-over, not a timeout
        _log.warning("lowlevel-sim: mode %s", mode.name.lower())
        self._publish_mode()

    def stop_thrusters(self) -> None:
        """Zero the thrusters now (as at shutdown); a new command starts them again."""
        with self._lock:
            self.controller.command_diff(0.0, 0.0, -math.inf)
            self._applied = (0.0, 0.0)
            self._was_timed_out = True

    # simulated time ---------------------------------------------------------------

    def advance_to(self, t_s: float) -> None:
        """Step the physics up to ``t_s`` (whole 0.05 s steps), sending what falls due."""
        while True:
            with self._lock:
                if self.sim.t_s + PHYSICS_DT_S > t_s + 1e-9:
                    return
                self._step_locked()
                outputs = self._due_outputs_locked()
            self._send(outputs)

    def _step_locked(self) -> None:
        sim = self.sim
        t_s = sim.t_s
        left, right = self.controller.thrusters(t_s)
        timed_out = self.controller.timed_out(t_s)
        if timed_out and not self._was_timed_out:
            self._counts["timeouts"] += 1
            _log.info("lowlevel-sim: no command for %.2f s: thrusters stopped", self.arbiter.hold_s)
        self._was_timed_out = timed_out
        self._applied = (left, right)
        sim.set_command(left, right)
        sim.step()
        c = self.config
        power_w = c.battery_hotel_w + c.thruster_power_w * (abs(left) ** 1.5 + abs(right) ** 1.5)
        self._energy_wh -= power_w * PHYSICS_DT_S / 3600.0

    def _due_outputs_locked(self) -> list[tuple[str, Any]]:
        """What falls due after this step, as ``(kind, payload)``: ``nmea`` bytes,
        ``radar``/``lidar`` with the true NavState (rendered outside the lock), or an
        MQTT topic with its payload."""
        c = self.config
        t_s = self.sim.t_s
        outputs: list[tuple[str, Any]] = []
        eps = 1e-9
        if t_s + eps >= self._next_nmea_s:
            self._next_nmea_s = _next_due(self._next_nmea_s, 1.0 / c.nmea_rate_hz, t_s)
            data = self._nmea_epoch_locked()
            if data:
                outputs.append(("nmea", data))
        if t_s + eps >= self._next_status_s:
            self._next_status_s = _next_due(self._next_status_s, 1.0 / c.status_rate_hz, t_s)
            outputs.append((c.thrusters_topic, self.thrusters_layout.pack(*self._applied)))
        if c.battery_topic is not None and t_s + eps >= self._next_battery_s:
            self._next_battery_s = _next_due(self._next_battery_s, 1.0 / c.battery_rate_hz, t_s)
            outputs.append((c.battery_topic, f"{self.battery_v:.2f}".encode("ascii")))
        if self.sensors is not None:
            if self.sensors.radar is not None and t_s + eps >= self._next_radar_s:
                self._next_radar_s = _next_due(self._next_radar_s, 1.0 / c.radar_rate_hz, t_s)
                outputs.append(("radar", self.sim.truth_nav()))
            if self.sensors.lidar is not None and t_s + eps >= self._next_lidar_s:
                self._next_lidar_s = _next_due(self._next_lidar_s, 1.0 / LIDAR_RATE_HZ, t_s)
                outputs.append(("lidar", self.sim.truth_nav()))
            if self.sensors.camera is not None and t_s + eps >= self._next_camera_s:
                self._next_camera_s = _next_due(self._next_camera_s, 1.0 / c.camera_fps, t_s)
                outputs.append(("camera", self.sim.truth_nav()))
        return outputs

    def _nmea_epoch_locked(self) -> bytes:
        nav = self.sim.nav()
        if nav is None or nav.t_s <= self._last_sent_nav_t_s:
            self._counts["nmea_stale"] += 1  # INS dropout: the serial server stays silent
            return b""
        self._last_sent_nav_t_s = nav.t_s
        fix = fix_from_nav_state(nav, self.frame)
        data = encode_lines(self.writer.sentences(fix, self.config.nmea_sentences))
        self.last_nmea_nav = nav
        self.last_nmea_fix = fix
        self.last_nmea_bytes = data
        self.recent_nmea.append((nav, fix))
        self._counts["nmea_epochs"] += 1
        return data

    def _send(self, outputs: list[tuple[str, Any]]) -> None:
        for kind, payload in outputs:
            if kind == "nmea":
                self._emit_nmea(payload)
            elif kind == "radar":
                assert self.sensors is not None
                line = self.sensors.radar_line(payload)
                with self._lock:
                    self._counts["radar_frames"] += 1
                    self.last_radar_line = line
                if line:
                    self._emit_radar(line)
            elif kind == "lidar":
                assert self.sensors is not None
                packets = self.sensors.lidar_packets(payload)
                with self._lock:
                    self._counts["lidar_scans"] += 1
                self._emit_lidar(packets)
            elif kind == "camera":
                with self._lock:
                    self._counts["camera_frames"] += 1
                self._emit_camera(payload)
            else:
                self._publish(kind, payload)

    # hooks of the socket side -----------------------------------------------------

    def _emit_nmea(self, data: bytes) -> None:
        """Send one NMEA epoch (nothing in-process)."""

    def _emit_radar(self, line: bytes) -> None:
        """Send one radar line (nothing in-process)."""

    def _emit_lidar(self, packets: list[bytes]) -> None:
        """Send one lidar revolution (nothing in-process)."""

    def _emit_camera(self, truth: NavState) -> None:
        """Ask for one camera frame at the true pose (nothing in-process)."""

    def _publish(self, topic: str, payload: bytes, retain: bool = False) -> None:
        """Publish on the broker (nothing in-process)."""

    def _publish_mode(self) -> None:
        """Publish the mode, retained (nothing in-process)."""


def _next_due(previous_s: float, period_s: float, now_s: float) -> float:
    """Next deadline on the ``previous + k period`` grid after ``now``."""
    due = previous_s + period_s
    if due <= now_s + 1e-9:
        due = previous_s + period_s * (math.floor((now_s - previous_s) / period_s + 1e-9) + 1)
    return due
