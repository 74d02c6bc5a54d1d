"""`missionkit run`: a mission on the boat, as the paper's high-level computer ran it.

Concurrent activities (paper section 2.2.2), each handing its newest value over a
one-slot mailbox, never a growing queue:

- navigation: the INS client's thread parses NMEA from the serial server and
  wakes the control step on each fresh fix (so a sentence becomes a /Ctrl frame
  at once);
- ground station: the MAVLink link's thread answers the operator and queues
  commands (arm, start, pause, resume, abort, return) for the control step;
  parameter changes are staged on the control step and apply at its next tick;
- control: the :class:`~missionkit.control.ControlStep` (engine, override, safety
  layer, autopilot) on the wall clock, and its command to the low-level controller
  over MQTT; a watchdog runs it at the control period when fixes stop.

Link health (:mod:`missionkit.onboard.health`): broker, INS, ground station and
the sensor streams are judged every tick; a change goes to the log, a STATUSTEXT
and SYS_STATUS's health bits.

Failsafes: navigation older than ``nav_timeout_s`` -> zero thrust and a
STATUSTEXT until it is fresh again; broker lost -> the configured action
(``broker_lost``, hold by default) for when it is back, the link reconnects, and
commands resume only after a fix newer than its return, ramping from zero over
``resume_ramp_s``; ground station lost -> the
configured action; low battery -> the configured action; the operator takes
over with the remote control -> no command is sent and the runtime says so;
any exception -> zero thrust, logged, reported; shutdown sends a stop first.
Failsafe actions (hold, return, stop) are overrides of the control step, so they
obey the same keep-clear zones and geofence as the mission's own plans. Thrusters
stay at zero while the boat is disarmed.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import threading
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

from missionkit.control import StepResult
from missionkit.engine.registry import Registry
from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.mixing import CtrlCommand, DiffCommand
from missionkit.guidance.requests import ApproachPoint, HoldPosition, Stop
from missionkit.guidance.state import NavState
from missionkit.links.ins_nav import fix_to_nav_state
from missionkit.links.ins_tcp import InsTcpClient
from missionkit.links.liveview import LiveView
from missionkit.links.mavlink_gcs import MavlinkGcsLink
from missionkit.links.mavlink_types import GcsCommand, VehicleStatus
from missionkit.links.mqtt_link import MqttLink
from missionkit.mission.model import Mission
from missionkit.sim.params import VesselParams

from .config import OnboardConfig
from .health import LinkHealth, ResumeRamp, judge_links
from .log import RunLog, track_record
from .operator import handle_command
from .recorded import recorded_control
from .status import gcs_config, mode_of, publish_plan, vehicle_status

__all__ = ["OnboardRuntime", "RunLog"]

_LOG = logging.getLogger("missionkit.run")
#: STATUSTEXT severity of each command-guard mode.
_GUARD_SEVERITY = {"pass": "info", "limit": "info", "round": "info", "escape": "warning",
                   "breach": "critical"}


class OnboardRuntime:
    """Runs one mission against the real (or emulated) boat; see the module docstring.

    Args:
        mission: A validated mission.
        config: The vessel file's `onboard` section.
        registry: Installed plugins.
        clock: Wall clock in seconds (injected for tests).
        log: Where inputs and outputs go (None: not logged).
        vessel_path: The vessel file (its perception settings, for the sensors).
        vessel: The vessel's model, whose speed table and thrust balance the autopilot
            uses as in simulation (None: the autopilot's defaults).
    """

    def __init__(
        self,
        mission: Mission,
        config: OnboardConfig,
        registry: Registry,
        clock: Callable[[], float] = time.monotonic,
        log: RunLog | None = None,
        vessel_path: Path | None = None,
        vessel: VesselParams | None = None,
    ) -> None:
        self.config = config
        self.clock = clock
        self.log = log
        self.frame = LocalFrame(mission.origin.lat, mission.origin.lon, mission.origin.alt)
        self.control = recorded_control(mission, registry, vessel, config, log)
        self.engine = self.control.engine
        self.armed = not config.require_arming
        self.t0 = clock()
        self._nav: NavState | None = None
        self._nav_rx_s = -math.inf
        self._fix = None
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._commands: deque[GcsCommand] = deque(maxlen=32)
        self._lock = threading.Lock()
        self._last_t: float | None = None
        self._failsafe = ""
        self._operator = False
        self._reached_sent: set[int] = set()
        self.commands_sent = 0
        self._gcs_up = False
        self._ended = False
        self._published: tuple[tuple[float, float], ...] | None = None  # the GCS's mission
        #: The ground station asked for MANUAL: no command is sent until HOLD, AUTO, RTL.
        self._gcs_manual = False
        self._ramp = ResumeRamp(config.failsafe.resume_ramp_s)
        self._status = VehicleStatus()
        if log is not None:
            log.start(self.frame, mission=mission.name)
        self.ins = InsTcpClient(config.ins, clock, on_fix=self._on_fix, on_bytes=self._on_raw)
        self.mqtt = MqttLink(config.mqtt, clock, on_mode_change=self._on_mode,
                             on_traffic=self._traffic("mqtt"))
        self.gcs = MavlinkGcsLink(
            gcs_config(self.config.gcs, self.control.tuning.as_dict(), mission),
            clock,
            on_command=self._on_command,
            on_param_change=self._on_param,
            on_mission=self._on_mission,
            on_gcs_link=self._on_gcs_link,
            on_traffic=self._traffic("mavlink"),
        )
        self._thread: threading.Thread | None = None
        self.perception = self._perception(vessel_path)
        streams = [n for n in ("camera", "lidar", "radar")
                   if self.perception is not None and getattr(self.perception, n) is not None]
        self.health = LinkHealth(("broker", "ins", "gcs", *streams))
        self.liveview = (
            LiveView.from_config(config.liveview, self.frame) if config.liveview.enabled else None
        )

    # -- set-up ------------------------------------------------------------------------

    @property
    def autopilot(self) -> Any:
        """The control step's autopilot."""
        return self.control.autopilot

    @property
    def tuning(self) -> dict[str, float]:
        """The live-tunable values in force (after the last control step)."""
        return self.control.tuning.as_dict()

    @property
    def _override(self) -> Any:
        return self.control._override

    def _perception(self, vessel_path: Path | None) -> Any:
        s = self.config.sensors
        if s.camera_url is None and s.lidar_port is None and s.radar_port is None:
            return None
        from .perception import PerceptionService

        camera = lidar = radar = None
        if s.camera_url is not None:
            from missionkit.links.rtsp_camera import RtspCamera

            camera = RtspCamera(s.camera_url, self.clock)
        if s.lidar_port is not None:
            from missionkit.links.lidar_udp import LidarUdpReader

            lidar = LidarUdpReader(s.lidar_host, s.lidar_port, self.clock, s.lidar_driver)
        if s.radar_port is not None:
            from missionkit.links.radar_tcp import RadarTcpClient

            radar = RadarTcpClient(s.radar_host or self.config.ins.host, s.radar_port, self.clock)
        return PerceptionService(
            vessel_path or Path("vessel.yaml"), camera, lidar, radar, lambda: self._nav, self.clock
        )

    def start(self) -> None:
        """Start the links and the control thread."""
        if self.liveview is not None:
            self.liveview.start()
        self.mqtt.start()
        self.gcs.start()
        self.ins.start()
        if self.perception is not None:
            self.perception.start()
        self._thread = threading.Thread(target=self._control_loop, name="control", daemon=True)
        self._thread.start()
        self._say("missionkit run: waiting for the start command", "info")

    def stop(self) -> None:
        """Stop: a zero-thrust command first, then the threads and links."""
        self._stop.set()
        self._wake.set()
        self._send(self.control.zero)
        if self._thread is not None:
            self._thread.join(2.0)
        self.ins.stop()
        if self.perception is not None:
            self.perception.stop()
        self.gcs.stop()
        self.mqtt.stop(send_stop=True)
        if self.liveview is not None:
            self.liveview.stop()
        if self.log is not None:
            self.log.close(self.engine, self.control.tuning.victory_radius_m)

    # -- callbacks from the links' threads ---------------------------------------------

    def _on_fix(self, fix: Any) -> None:
        nav = fix_to_nav_state(fix, self.frame)
        if nav is None:
            return
        with self._lock:
            self._nav, self._fix, self._nav_rx_s = nav, fix, self.clock()
            rx = self._nav_rx_s
        self._wake.set()
        if self.log is not None:
            self.log.defer("nav", rx - self.t0, nav)

    def _traffic(self, link: str) -> Callable[[str, str, bytes], None] | None:
        log = self.log
        if log is None or log.mcap is None:
            return None

        def tap(direction: str, name: str, payload: bytes) -> None:
            # written after the step, as the INS's bytes: not between a command's
            # publish and its return
            log.defer("traffic", self.clock() - self.t0, (link, direction, name, payload))

        return tap

    def _on_raw(self, t_s: float, chunk: bytes) -> None:
        if self.log is not None:  # the raw INS stream, enough to replay the run
            self.log.defer("nmea_raw", t_s - self.t0, chunk)

    def _on_command(self, cmd: GcsCommand) -> bool:
        if cmd.name == "start" and not self.armed:
            self._say("start refused: the boat is not armed", "warning")
            return False
        self._commands.append(cmd)
        self._wake.set()
        return True

    def _on_param(self, name: str, value: float) -> None:
        # Staged on the control step: applied in place at its next tick (same leg,
        # same reached waypoints, same state).
        self.control.retune(name, value)
        self._record("param", name=name, value=value)

    def _on_mission(self, points: list[tuple[float, float]]) -> None:
        from .uploaded import mission_with_waypoints, upload_text

        local = [self.frame.to_local(lat, lon) for lat, lon in points]
        running, plan = self.engine.mission, self.engine.world.active_plan
        answer = self.engine.request_swap(mission_with_waypoints(running, local))
        self._say(upload_text(running, plan, len(points), answer.message), "info")

    def _on_gcs_link(self, up: bool) -> None:
        self._record("gcs_link", up=up)
        self._gcs_up = up
        if up:
            return
        action = self.config.failsafe.gcs_lost
        self._say(f"ground station lost: {action}", "warning")
        self._failsafe_action(action, "ground station lost")

    def _on_mode(self, mode: Any) -> None:
        self._operator = bool(self.mqtt.operator_has_control)
        self._say(
            "operator has control (remote mode): missionkit stops commanding"
            if self._operator
            else "autonomous mode: missionkit commands again",
            "warning",
        )

    # -- the control loop: sources in, the control step, sinks out ---------------------

    def _control_loop(self) -> None:
        period = self.config.failsafe.control_period_s
        while not self._stop.is_set():
            self._wake.wait(period)
            self._wake.clear()
            if self._stop.is_set():
                break
            try:
                self.step()
                self.check_links()
            except Exception as exc:  # any fault: zero thrust, logged, reported
                _LOG.exception("control step failed")
                self._send(self.control.zero)
                self._say(f"control fault: {type(exc).__name__}: {exc}", "critical")
            if self.log is not None:
                self.log.write_deferred()

    # -- link health ------------------------------------------------------------------

    def check_links(self) -> None:
        """Judge every link (:mod:`missionkit.onboard.health`); a change goes to the log,
        the ground station (STATUSTEXT, SYS_STATUS) and, for the broker, the failsafe."""
        now = self.clock()
        changed = False
        for link, up, detail in judge_links(now, self.mqtt, self.ins, self._gcs_up,
                                            self.config.gcs.timeout_s, self.perception):
            change = self.health.update(link, up, now - self.t0, detail)
            if change is None:
                continue
            changed = True
            self._record("link", link=link, up=up, detail=change.detail)
            if link != "gcs":  # the ground station's own loss is said by its failsafe
                self._say(change.text, "info" if up else "critical")
            if link == "broker" and up:
                self._ramp.back(now)
            elif link == "broker":
                action = self.config.failsafe.broker_lost
                self._say(f"no way to the thrusters; once back: {action}", "critical")
                self._failsafe_action(action, "broker lost")
                self._ramp.lost()
        if changed:
            self._status = dataclasses.replace(self._status, links=self.health.links,
                                               links_down=self.health.down)
            self.gcs.set_status(self._status)

    def step(self) -> None:
        """One control step on the wall clock (also callable directly by tests)."""
        now = self.clock()
        with self._lock:
            nav, rx, fix = self._nav, self._nav_rx_s, self._fix
        while self._commands:
            self._handle(self._commands.popleft())
        if nav is None or now - rx > self.config.failsafe.nav_timeout_s:
            self._set_failsafe("navigation stale: thrusters at zero")
            self._send(self.control.zero)
            return
        self._set_failsafe("")
        world = self.engine.world  # home: the first fix's place, one owner for all
        if world.home is None:
            world.home = (nav.x_m, nav.y_m)
        t = now - self.t0
        dt = 0.0 if self._last_t is None else max(0.0, t - self._last_t)
        self._last_t = t
        tracks = self.perception.tracks(nav) if self.perception is not None else None
        if tracks and self.log is not None:
            self.log.write(t, "tracks", tracks=[track_record(k, self.t0) for k in tracks])
        result = self.control.step(t, nav, tracks, dt)
        for event in result.guard:  # the command guard's doing, to the log and the GCS
            self._record("keep_clear", mode=event.mode, object=event.object_id,
                         colour=event.colour, distance_m=event.distance_m)
            self._say(event.text, _GUARD_SEVERITY[event.mode])
        self._battery_check()
        self._mission_end(nav)
        command = result.command if self.armed else self.control.zero
        self._send(command, fix)
        if self.log is not None:
            self.log.record_step(t, nav, result, command, self.mode)
        self._report(nav, result)
        if self.liveview is not None:
            self.liveview.publish(t, nav, self.engine.world, result.request, command,
                                  result.state, output=result.output)

    @property
    def mode(self) -> str:
        """The mode the ground station is shown (:func:`~missionkit.onboard.status.mode_of`)."""
        return mode_of(self.armed, self._operator or self._gcs_manual, self.control.overriding,
                       self.engine)

    def _handle(self, cmd: GcsCommand) -> None:
        self._record(
            "gcs_command", name=cmd.name, command_id=cmd.command_id, source=cmd.source_system
        )
        handle_command(self, cmd)

    def _failsafe_action(self, action: str, reason: str) -> None:
        nav = self._nav
        if action == "hold" and nav is not None:
            self.control.override(HoldPosition(nav.x_m, nav.y_m, 3.0), f"{reason}: hold")
        elif action == "return":
            home = ((0.0, 0.0) if self.config.failsafe.return_to == "origin"
                    else self.engine.world.home)
            if home is not None:
                cruise = self.control.tuning.cruise_mps
                self.control.override(ApproachPoint(home[0], home[1], cruise, 3.0),
                                      f"{reason}: return")
        elif action == "stop":
            self.control.override(Stop(), f"{reason}: stop")

    def _mission_end(self, nav: NavState) -> None:
        """Once the mission is done: say so (MISSION_CURRENT goes COMPLETE with the
        status), and carry out ``mission_end``."""
        done = self.engine.finished and self.engine.world.mission_started_t_s is not None
        if done == self._ended:
            return
        self._ended = done
        if not done:  # a new start after the end (Task 3's S0 left again)
            return
        end = self.config.mission_end
        self._say(f"mission complete in {self.engine.state}: {end}", "info")
        if end == "disarm":
            self.armed = False
        elif end == "hold":
            self.control.override(HoldPosition(nav.x_m, nav.y_m, 3.0), "mission complete: hold")

    def _battery_check(self) -> None:
        threshold = self.config.failsafe.low_battery_v
        volts = self.mqtt.status.battery_voltage_v
        low = threshold is not None and volts is not None and volts < threshold
        if low and volts is not None and not self._failsafe.startswith("low battery"):
            self._failsafe = f"low battery {volts:.1f} V"
            self._say(f"low battery {volts:.1f} V: {self.config.failsafe.low_battery}", "critical")
            self._failsafe_action(self.config.failsafe.low_battery, "low battery")

    def _send(self, command: CtrlCommand | DiffCommand, fix: Any = None) -> None:
        if self._operator or self._gcs_manual or not self.mqtt.connected:
            return
        command, began = self._ramp.apply(command, self.control.zero, self._nav_rx_s,
                                          self.clock())
        if began:
            self._say("fresh fix: commanding, ramping from zero", "info")
        result = self.mqtt.publish_command(command)
        self.commands_sent += 1
        if self.log is not None:
            self.log.write(
                self.clock() - self.t0,
                "command",
                type=type(command).__name__,
                values=[round(v, 4) for v in _values(command)],
                result=getattr(result, "name", str(result)),
                seq=self.commands_sent,  # and the fix it came from: latency per command
                **({} if fix is None else {"fix_rx_s": round(fix.t_s - self.t0, 6),
                                           "fix_tow_s": fix.gps_tow_s,
                                           "fix_utc_s": fix.utc_time_s}),
            )

    def _set_failsafe(self, text: str) -> None:
        if text != self._failsafe and not self._failsafe.startswith("low battery"):
            if text:
                self._say(text, "critical")
            elif self._failsafe:
                self._say(f"cleared: {self._failsafe}", "info")
            self._failsafe = text

    def _report(self, nav: NavState, result: StepResult) -> None:
        plan = self.engine.world.active_plan
        if plan is None and self.engine.finished:  # done: the last plan, complete
            plan = self.engine.world.last_plan
        for idx in sorted(plan.reached - self._reached_sent) if plan is not None else ():
            self.gcs.report_waypoint_reached(idx)
            self._reached_sent.add(idx)
        self._published = publish_plan(self.gcs, self.frame, plan, self._published)
        self._status = vehicle_status(self, nav, result, plan)
        self.gcs.set_status(self._status)
        for change in result.changes:
            self._record("transition", state=change.dest, trigger=change.trigger,
                         source=change.source)

    def _say(self, text: str, severity: str) -> None:
        _LOG.info(text)
        self._record("text", text=text, severity=severity)
        try:
            self.gcs.send_text(text, severity)  # type: ignore[arg-type]
        except Exception:  # the link may be down; the log has it
            _LOG.debug("statustext not sent", exc_info=True)

    def _record(self, kind: str, **data: Any) -> None:
        if self.log is not None:
            self.log.write(self.clock() - self.t0, kind, **data)


def _values(command: CtrlCommand | DiffCommand) -> tuple[float, float]:
    if isinstance(command, DiffCommand):
        return (command.left, command.right)
    return (command.speed, command.turn)
