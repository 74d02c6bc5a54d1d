"""An optional Foxglove live view of a run for the operator (foxglove-sdk, WebSocket).

:class:`LiveView` starts a Foxglove WebSocket server (loopback by default) and, from
the control step, publishes with Foxglove's well-known schemas (see :data:`TOPICS`)
the GNSS fix, the pose, the active plan, the tracked balls, the mission state
changes, and the guidance request and command (JSON). Frames: ``local`` is the
mission's north-east-down frame as is, ``base_link`` the body frame (x forward,
y starboard, z down), and a fixed ``map`` -> ``local`` transform gives Foxglove's
z-up panels an east-north-up ``map`` (map x = east, map y = north, map z = up).
Publishing never raises into the caller and costs next to nothing while no client
subscribes; foxglove-sdk is imported only when the server starts. Operator's guide:
``docs/liveview.md``.
"""

from __future__ import annotations

import json
import logging
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, Field

from missionkit.guidance.state import NavState
from missionkit.plain import plain

if TYPE_CHECKING:
    from missionkit.engine.world import WorldModel
    from missionkit.guidance.frame import LocalFrame
    from missionkit.perception.types import TrackedObject

__all__ = [
    "CONTROL_SCHEMA", "MAP_TO_LOCAL_QUATERNION", "TOPICS", "LiveView", "LiveViewConfig",
    "LiveViewError", "LiveViewStats", "colour_rgba", "control_message", "pose_quaternion",
]

_LOG = logging.getLogger("missionkit.liveview")

#: Topic -> schema name of every channel the live view advertises.
TOPICS: dict[str, str] = {
    "/gnss/fix": "foxglove.LocationFix",
    "/tf": "foxglove.FrameTransform",
    "/mission/plan": "foxglove.SceneUpdate",
    "/perception/tracks": "foxglove.SceneUpdate",
    "/mission/log": "foxglove.Log",
    "/guidance/control": "missionkit.Control",
}

#: ``map`` (east-north-up) -> ``local`` (north-east-down) as (x, y, z, w).
MAP_TO_LOCAL_QUATERNION = (math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0)

_COLOURS: dict[str, tuple[float, float, float]] = {
    "red": (0.9, 0.1, 0.1), "green": (0.1, 0.75, 0.2), "blue": (0.15, 0.35, 0.95),
    "yellow": (0.95, 0.85, 0.1), "orange": (1.0, 0.5, 0.0), "black": (0.08, 0.08, 0.08),
    "white": (0.95, 0.95, 0.95),
}
_UNKNOWN_COLOUR = (0.6, 0.6, 0.6)

_OBJ: dict[str, Any] = {"type": ["object", "null"]}
#: JSON Schema of the ``/guidance/control`` messages.
CONTROL_SCHEMA: dict[str, Any] = {
    "title": "missionkit.Control",
    "type": "object",
    "properties": {
        "t_s": {"type": "number", "description": "run clock, s"},
        "state": {"type": "string", "description": "active mission state"},
        "nav": {"type": "object", "description": "NavState, local NED frame, SI units"},
        "request": {**_OBJ, "description": "guidance request; `type` is its class"},
        "command": {**_OBJ, "description": "actuator command; `type` is CtrlCommand/DiffCommand"},
        "guidance": {**_OBJ, "description": "autopilot output: mode, desired_rad, ..."},
        "target_id": {"type": ["integer", "null"]},
    },
    "required": ["t_s", "state", "nav", "request", "command"],
}


class LiveViewError(RuntimeError):
    """The live view cannot start (SDK missing, port taken) or got unusable input."""


class LiveViewConfig(BaseModel):
    """The vessel file's ``onboard.liveview`` section (off by default)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    enabled: bool = Field(False, description="start the Foxglove live view")
    host: str = Field("127.0.0.1", description="address to listen on (loopback by default)")
    port: int = Field(8765, ge=0, le=65535, description="WebSocket port (0: any free port)")
    rate_hz: float = Field(10.0, gt=0, le=100, description="publishing rate limit")


@dataclass(frozen=True, slots=True)
class LiveViewStats:
    """Counters of :meth:`LiveView.publish` calls.

    Attributes:
        published: Calls that sent messages.
        idle: Calls skipped because no client subscribed to anything.
        rate_limited: Calls skipped by the rate limit.
        errors: Calls that failed (counted and logged, never raised).
        last_error: Text of the last failure, empty if none.
    """

    published: int
    idle: int
    rate_limited: int
    errors: int
    last_error: str


Quat = tuple[float, float, float, float]


def pose_quaternion(heading_rad: float, pitch_rad: float = 0.0, roll_rad: float = 0.0) -> Quat:
    """Rotation ``local`` (NED) -> ``base_link`` (FRD) from Z-Y-X Euler angles.

    Args:
        heading_rad: Heading, clockwise from north.
        pitch_rad: Pitch, bow up positive.
        roll_rad: Roll, starboard down positive.

    Returns:
        ``(x, y, z, w)``, unit norm.
    """
    cy, sy = math.cos(heading_rad / 2), math.sin(heading_rad / 2)
    cp, sp = math.cos(pitch_rad / 2), math.sin(pitch_rad / 2)
    cr, sr = math.cos(roll_rad / 2), math.sin(roll_rad / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def colour_rgba(colour: str | None, confirmed: bool = True) -> tuple[float, float, float, float]:
    """Display colour of a track: its colour name, grey if unknown, faint if unconfirmed."""
    r, g, b = _COLOURS.get((colour or "").lower(), _UNKNOWN_COLOUR)
    return (r, g, b, 1.0 if confirmed else 0.4)


def control_message(t_s: float, nav: NavState, request: object, command: object, state: str,
                    output: object = None, target_id: int | None = None) -> dict[str, Any]:
    """The ``/guidance/control`` message (see :data:`CONTROL_SCHEMA`)."""
    nav_dict = plain(nav)
    nav_dict.pop("type", None)
    guidance = plain(output) if output is not None else None
    if isinstance(guidance, dict):
        guidance.pop("command", None)
    return {"t_s": t_s, "state": state, "nav": nav_dict, "request": plain(request),
            "command": plain(command), "guidance": guidance, "target_id": target_id}


def _check_nav(t_s: float, nav: NavState) -> None:
    if not math.isfinite(t_s):
        raise LiveViewError(f"publish: t_s is {t_s!r}")
    for name in ("x_m", "y_m", "heading_rad", "roll_rad", "pitch_rad"):
        value = getattr(nav, name)
        if not math.isfinite(value):
            raise LiveViewError(f"publish at t_s={t_s:.3f}: nav.{name} is {value!r}")


class LiveView:
    """A Foxglove WebSocket server fed from the control step; see the module docstring.

    Args:
        host: Address to listen on (loopback by default).
        port: WebSocket port; 0 picks a free one (see :attr:`port` after :meth:`start`).
        frame: The mission's local frame, for the GNSS fix (None: no ``/gnss/fix``).
        rate_hz: Publishing rate limit on the run's clock.
        name: Server name shown by Foxglove.
        wall_clock: Epoch seconds, read once to anchor message timestamps to ``t_s``.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 8765, frame: LocalFrame | None = None,
                 rate_hz: float = 10.0, name: str = "missionkit",
                 wall_clock: Callable[[], float] = time.time) -> None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise LiveViewError(f"LiveView rate_hz must be positive, got {rate_hz!r}")
        self.host = host
        self.requested_port = port
        self.frame = frame
        self.name = name
        self._min_gap_s = 0.75 / rate_hz  # a jittered 10 Hz tick still publishes each time
        self._wall_clock = wall_clock
        self._lock = threading.Lock()
        self._server: Any = None
        self._context: Any = None
        self._channels: dict[str, Any] = {}
        self._epoch_offset_s: float | None = None
        self._last_pub_t_s: float | None = None
        self._state: str | None = None
        self._published = self._idle = self._rate_limited = self._errors = 0
        self._last_error = ""

    @classmethod
    def from_config(cls, config: LiveViewConfig, frame: LocalFrame | None) -> LiveView:
        """A live view set up from the vessel file's ``onboard.liveview`` section."""
        return cls(config.host, config.port, frame, config.rate_hz)

    # -- life cycle --------------------------------------------------------------------

    def start(self) -> int:
        """Start the WebSocket server and advertise the channels.

        Returns:
            The port the server listens on.

        Raises:
            LiveViewError: foxglove-sdk is not installed or the server cannot listen.
        """
        try:
            import foxglove
            from foxglove import channels as fc
        except ImportError as exc:
            msg = "the live view needs foxglove-sdk: pip install 'missionkit[liveview]'"
            raise LiveViewError(msg) from exc
        with self._lock:
            if self._server is not None:
                return int(self._server.port)
            context = foxglove.Context()
            kinds: dict[str, Any] = {
                "foxglove.LocationFix": fc.LocationFixChannel, "foxglove.Log": fc.LogChannel,
                "foxglove.FrameTransform": fc.FrameTransformChannel,
                "foxglove.SceneUpdate": fc.SceneUpdateChannel,
            }
            chans: dict[str, Any] = {
                topic: kinds[schema](topic, context=context)
                for topic, schema in TOPICS.items()
                if schema in kinds and (self.frame is not None or topic != "/gnss/fix")
            }
            chans["/guidance/control"] = foxglove.Channel("/guidance/control",
                                                          schema=CONTROL_SCHEMA, context=context)
            try:
                server = foxglove.start_server(name=self.name, host=self.host,
                                               port=self.requested_port, context=context)
            except Exception as exc:
                for channel in chans.values():
                    channel.close()
                where = f"{self.host}:{self.requested_port}"
                raise LiveViewError(f"live view cannot listen on {where}: {exc}") from exc
            # the server holds the context weakly: keep it alive with the channels
            self._context, self._channels, self._server = context, chans, server
            port = int(server.port)
        _LOG.info("live view: Foxglove WebSocket on ws://%s:%d", self.host, port)
        return port

    def stop(self) -> None:
        """Stop the server and close the channels (safe to call twice)."""
        with self._lock:
            server, self._server = self._server, None
            channels, self._channels = self._channels, {}
            self._context = None
        for channel in channels.values():
            channel.close()
        if server is not None:
            server.stop()

    @property
    def port(self) -> int | None:
        """The listening port, None while stopped."""
        server = self._server
        return None if server is None else int(server.port)

    @property
    def has_subscribers(self) -> bool:
        """Whether a client subscribes to at least one channel."""
        return any(ch.has_sinks() for ch in list(self._channels.values()))

    @property
    def stats(self) -> LiveViewStats:
        """The publish counters so far."""
        return LiveViewStats(self._published, self._idle, self._rate_limited, self._errors,
                             self._last_error)

    # -- publishing --------------------------------------------------------------------

    def publish(self, t_s: float, nav: NavState, world: WorldModel, request: object,
                command: object, state: str, *, output: object = None) -> bool:
        """Publish one control step; never raises (failures are counted and logged).

        Args:
            t_s: The run's clock, seconds.
            nav: The navigation state used by this step.
            world: The engine's world (tracks, statuses, active plan).
            request: The guidance request handed to the autopilot.
            command: The command sent to the low-level controller.
            state: The active mission state.
            output: The autopilot's output (desired heading, cross-track), if known.

        Returns:
            Whether messages were sent (False: stopped, idle, rate-limited or failed).
        """
        try:
            with self._lock:
                return self._publish(t_s, nav, world, (request, command, state, output))
        except Exception as exc:
            self._errors += 1
            self._last_error = f"{type(exc).__name__}: {exc}"
            if self._errors == 1 or self._errors % 100 == 0:
                _LOG.warning("live view publish failed (%d so far): %s", self._errors,
                             self._last_error, exc_info=self._errors == 1)
            return False

    def _publish(self, t_s: float, nav: NavState, world: WorldModel, step: tuple[Any, ...]) -> bool:
        request, command, state, output = step
        chans = self._channels
        if self._server is None:
            return False
        if state != self._state:  # every change, even between rate-limited steps
            previous, self._state = self._state, state
            if chans["/mission/log"].has_sinks():
                self._log_state(t_s, previous, state)
        live = {topic: ch for topic, ch in chans.items() if ch.has_sinks()}
        if not live:
            self._idle += 1
            return False
        _check_nav(t_s, nav)
        last = self._last_pub_t_s
        if last is not None and 0.0 <= t_s - last < self._min_gap_s:
            self._rate_limited += 1
            return False
        self._last_pub_t_s = t_s
        stamp = self._stamp(t_s)
        if "/gnss/fix" in live:
            live["/gnss/fix"].log(self._fix(stamp, nav))
        if "/tf" in live:
            for transform in _transforms(stamp, nav):
                live["/tf"].log(transform)
        if "/mission/plan" in live:
            live["/mission/plan"].log(_plan_scene(stamp, world))
        if "/perception/tracks" in live:
            live["/perception/tracks"].log(_tracks_scene(stamp, world))
        if "/guidance/control" in live:
            message = control_message(t_s, nav, request, command, state, output, world.target_id)
            live["/guidance/control"].log(json.dumps(message, allow_nan=False).encode())
        self._published += 1
        return True

    def _stamp(self, t_s: float) -> Any:
        from foxglove.messages import Timestamp

        if self._epoch_offset_s is None:
            self._epoch_offset_s = self._wall_clock() - t_s
        return Timestamp.from_epoch_secs(max(0.0, t_s + self._epoch_offset_s))

    def _log_state(self, t_s: float, previous: str | None, state: str) -> None:
        from foxglove.messages import Log, LogLevel

        text = f"state {state}" if previous is None else f"state {previous} -> {state}"
        stamp = self._stamp(t_s) if math.isfinite(t_s) else None
        log = Log(timestamp=stamp, level=LogLevel.Info, message=text, name="missionkit.engine")
        self._channels["/mission/log"].log(log)

    def _fix(self, stamp: Any, nav: NavState) -> Any:
        from foxglove.messages import LocationFix

        assert self.frame is not None  # the channel exists only with a frame
        lat, lon = self.frame.to_geodetic(nav.x_m, nav.y_m)
        # Foxglove's heading is in radians clockwise from true north, as ours
        return LocationFix(timestamp=stamp, frame_id="base_link", latitude=lat, longitude=lon,
                           altitude=self.frame.alt0_m, heading=nav.heading_rad % (2 * math.pi))


# -- message builders (foxglove-sdk imported lazily: the server runs) -----------------


def _v3(x: float, y: float, z: float = 0.0) -> Any:
    from foxglove.messages import Vector3

    return Vector3(x=x, y=y, z=z)


def _pose(x: float, y: float, z: float = 0.0) -> Any:
    from foxglove.messages import Pose

    return Pose(position=_v3(x, y, z))


def _color(rgba: Quat) -> Any:
    from foxglove.messages import Color

    return Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def _transforms(stamp: Any, nav: NavState) -> list[Any]:
    from foxglove.messages import FrameTransform, Quaternion

    def tf(parent: str, child: str, x: float, y: float, q: Quat) -> Any:
        rotation = Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])
        return FrameTransform(timestamp=stamp, parent_frame_id=parent, child_frame_id=child,
                              translation=_v3(x, y), rotation=rotation)

    pose = pose_quaternion(nav.heading_rad, nav.pitch_rad, nav.roll_rad)
    return [tf("map", "local", 0.0, 0.0, MAP_TO_LOCAL_QUATERNION),
            tf("local", "base_link", nav.x_m, nav.y_m, pose)]


def _replace_all(stamp: Any, entities: list[Any]) -> Any:
    # Deletions apply before the entities of the same update: a full, flicker-free
    # replacement that also serves a client that joined late.
    from foxglove.messages import SceneEntityDeletion, SceneEntityDeletionType, SceneUpdate

    everything = SceneEntityDeletion(timestamp=stamp, type=SceneEntityDeletionType.All)
    return SceneUpdate(deletions=[everything], entities=entities)


def _plan_scene(stamp: Any, world: WorldModel) -> Any:
    from foxglove.messages import LinePrimitive, Point3, SceneEntity, SpherePrimitive

    plan = world.active_plan
    if plan is None or len(plan.waypoints) < 2:
        return _replace_all(stamp, [])
    path = [Point3(x=x, y=y, z=0.0) for x, y in plan.waypoints]
    leg = [Point3(x=x, y=y, z=0.0) for x, y in plan.leg()]
    reached, pending = _color((0.1, 0.8, 0.2, 1.0)), _color((0.95, 0.85, 0.1, 1.0))
    lines = [LinePrimitive(thickness=0.15, points=path, color=_color((0.9, 0.9, 0.9, 0.8))),
             LinePrimitive(thickness=0.35, points=leg, color=reached)]
    spheres = [
        SpherePrimitive(pose=_pose(x, y), size=_v3(0.6, 0.6, 0.6),
                        color=reached if i in plan.reached else pending)
        for i, (x, y) in enumerate(plan.waypoints)
    ]
    entity = SceneEntity(timestamp=stamp, frame_id="local", id="plan", lines=lines,
                         spheres=spheres)
    return _replace_all(stamp, [entity])


def _tracks_scene(stamp: Any, world: WorldModel) -> Any:
    from foxglove.messages import SceneEntity, SpherePrimitive, TextPrimitive

    entities = []
    white = _color((1.0, 1.0, 1.0, 1.0))
    for track in sorted(world.tracks.values(), key=lambda t: t.id):
        size = track.size_m if math.isfinite(track.size_m) and track.size_m > 0 else 0.5
        ball = SpherePrimitive(pose=_pose(track.x_m, track.y_m), size=_v3(size, size, size),
                               color=_color(colour_rgba(track.colour, track.confirmed)))
        label = TextPrimitive(pose=_pose(track.x_m, track.y_m, -size - 0.3), billboard=True,
                              font_size=14.0, scale_invariant=True, color=white,
                              text=_track_label(track, world))
        entities.append(SceneEntity(timestamp=stamp, frame_id="local", id=f"track/{track.id}",
                                    spheres=[ball], texts=[label]))
    return _replace_all(stamp, entities)


def _track_label(track: TrackedObject, world: WorldModel) -> str:
    parts = [f"#{track.id}", track.colour or "?"]
    status = world.status.get(track.id)
    if status:
        parts.append(status)
    if world.target_id == track.id:
        parts.append("target")
    return " ".join(parts)
