"""The autopilot: guidance request + navigation state -> actuator command, each tick.

``Autopilot.step(nav, request, dt_s)`` dispatches on the request type and owns the LOS
law, the heading PID, the surge controller and (for :class:`FollowLegs`) the path
manager. Straight-line work gives a /Ctrl command (speed, turn); turning in place gives
a /Diff pivot command. With ``output="diff"`` every command is mixed to /Diff.

The hot path allocates no dict or numpy object: plain floats and a few frozen
dataclasses per step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import StrEnum
from typing import Any

from missionkit.guidance.angles import TWO_PI, wrap_pi
from missionkit.guidance.config import AutopilotConfig
from missionkit.guidance.errors import ControlError, RequestError, require_positive
from missionkit.guidance.los import CourseLaw, CourseSmoother, make_course_law
from missionkit.guidance.mixing import (
    CtrlCommand,
    DiffCommand,
    mix,
    thrust_balanced_speed,
    turn_in_place,
)
from missionkit.guidance.path import LegProgress, PathManager
from missionkit.guidance.pid import HeadingPID, PIDGains
from missionkit.guidance.requests import (
    ApproachPoint,
    FollowLegs,
    GuidanceRequest,
    HoldHeading,
    HoldPosition,
    Stop,
    TurnInPlace,
)
from missionkit.guidance.speed import SpeedController, SpeedTable
from missionkit.guidance.state import NavState
from missionkit.guidance.station import StationGains, StationKeeper, along_axis_push

_NO_EVENTS: tuple[GuidanceEvent, ...] = ()
#: A pivot keeps its direction while the error is beyond this (150 deg) the other way.
_PIVOT_KEEP_RAD = math.radians(150.0)


class EventKind(StrEnum):
    """Kinds of events the autopilot reports."""

    WAYPOINT_REACHED = "waypoint_reached"
    TURN_STARTED = "turn_started"
    TURN_DONE = "turn_done"
    PATH_DONE = "path_done"
    ARRIVED = "arrived"


@dataclass(frozen=True, slots=True)
class GuidanceEvent:
    """Something that happened on one step.

    Attributes:
        kind: The :class:`EventKind`.
        t_s: Time of the navigation state of that step.
        waypoint_index: For waypoint events, the waypoint's index; else None.
    """

    kind: EventKind
    t_s: float
    waypoint_index: int | None = None


@dataclass(frozen=True, slots=True)
class AutopilotOutput:
    """Result of one :meth:`Autopilot.step`.

    Attributes:
        command: The actuator command (/Ctrl or /Diff form).
        mode: ``"follow"``, ``"corner_turn"``, ``"path_done"``, ``"hold_heading"``,
            ``"turn_in_place"``, ``"approach"``, ``"hold"`` or ``"stop"``.
        desired_rad: Desired course/heading (None when there is none).
        desired_speed_mps: Desired speed over ground.
        cross_track_m: y_e of the current leg (FollowLegs only), positive to starboard.
        to_go_m: Distance to go: along the leg (paper's x_e) or to the point.
        leg_index: Current leg (FollowLegs only).
        events: Events of this step, usually empty.
    """

    command: CtrlCommand | DiffCommand
    mode: str
    desired_rad: float | None
    desired_speed_mps: float
    cross_track_m: float | None = None
    to_go_m: float | None = None
    leg_index: int | None = None
    events: tuple[GuidanceEvent, ...] = _NO_EVENTS


class Autopilot:
    """Dispatches guidance requests to the guidance laws and controllers.

    Args:
        config: The :class:`AutopilotConfig` (paper defaults if None).
    """

    def __init__(self, config: AutopilotConfig | None = None) -> None:
        self.config = config if config is not None else AutopilotConfig()
        c = self.config
        self.law: CourseLaw = make_course_law(c.los_law, c.lookahead_m, c.ilos_kappa, c.alos_gamma)
        self.pid = HeadingPID(PIDGains(c.kp, c.ki, c.kd, c.turn_integral_limit, 1.0))
        self.speed = SpeedController(SpeedTable(c.speed_table), c.speed_kp, c.speed_ki)
        self.smoother = (
            CourseSmoother(c.course_rate_limit_rps) if c.course_rate_limit_rps is not None else None
        )
        self.station = StationKeeper(StationGains(max_command=c.hold_max_command))
        self.path: PathManager | None = None
        self._request: GuidanceRequest | None = None
        self._progress: LegProgress | None = None
        self._finished = False
        self._pivot_dir = 0.0

    def reset(self) -> None:
        """Forget the current request and all controller states."""
        self._request = None
        self._progress = None
        self.path = None
        self._reset_controllers()

    def retune(self, **changes: Any) -> None:
        """Change :class:`AutopilotConfig` fields in place, from the next step on.

        The request, the path's progress and every controller's state are kept: a gain
        changed mid-leg acts on the same leg, with the integral it had. The lookahead
        and the PID gains apply at once; other fields apply to what is built from them
        next (a new path manager, say).

        Raises:
            ControlError: A field name that does not exist, or a bad value.
        """
        try:
            config = replace(self.config, **changes)
        except TypeError as exc:
            raise ControlError(f"Autopilot.retune: {exc}") from None
        if config.los_law != self.config.los_law:
            raise ControlError("Autopilot.retune: the LOS law cannot change mid-run")
        self.config = config
        require_positive(config.lookahead_m, "Autopilot.retune lookahead_m", ControlError)
        own = self._request.lookahead_m if isinstance(self._request, FollowLegs) else None
        self.law.lookahead_m = own if own is not None else config.lookahead_m
        self.pid.gains = replace(self.pid.gains, kp=config.kp, ki=config.ki, kd=config.kd)

    def _reset_controllers(self) -> None:
        self.law.reset()
        self.pid.reset()
        self.speed.reset()
        if self.smoother is not None:
            self.smoother.reset()
        self._finished = False
        self.station.reset()
        self._pivot_dir = 0.0

    def _start(self, request: GuidanceRequest, progress: LegProgress | None = None) -> None:
        if not isinstance(
            request, FollowLegs | HoldHeading | TurnInPlace | ApproachPoint | HoldPosition | Stop
        ):
            raise RequestError(f"Autopilot.step: unsupported request type {type(request).__name__}")
        self._reset_controllers()
        self._request = request
        self._progress = progress
        self.path = None
        own = request.lookahead_m if isinstance(request, FollowLegs) else None
        self.law.lookahead_m = own if own is not None else self.config.lookahead_m
        if isinstance(request, FollowLegs):
            c = self.config
            self.path = PathManager.from_request(
                request,
                max_lateral_accel_mps2=c.max_lateral_accel_mps2,
                slowdown_distance_m=c.corner_slowdown_m,
                min_corner_speed_mps=c.min_corner_speed_mps,
                progress=progress,
            )

    def step(self, nav: NavState, request: GuidanceRequest, dt_s: float,
             progress: LegProgress | None = None) -> AutopilotOutput:
        """Compute the command for one tick.

        Args:
            nav: Navigation state at this tick.
            request: The request to carry out; an equal request continues, a different
                one starts over.
            dt_s: Time since the previous step, seconds (>= 0).
            progress: For :class:`FollowLegs`, the progress along its legs to take up
                and advance (a plan's); the leg it is on wins over ``start_leg``. A
                request handed with another progress than the last step's starts over.

        Returns:
            The :class:`AutopilotOutput`.

        Raises:
            ControlError: ``nav`` is not a NavState, or it or ``dt_s`` is not finite.
            RequestError: The request type is unknown.
        """
        if not (dt_s >= 0.0 and math.isfinite(dt_s)):
            raise ControlError(f"Autopilot.step: dt_s must be finite and >= 0, got {dt_s!r}")
        if not isinstance(nav, NavState):
            raise ControlError(
                f"Autopilot.step: nav must be a NavState, got {type(nav).__name__} "
                "(no INS solution yet?)"
            )
        if not (
            math.isfinite(nav.x_m)
            and math.isfinite(nav.y_m)
            and math.isfinite(nav.heading_rad)
            and math.isfinite(nav.yaw_rate_rps)
            and math.isfinite(nav.sog_mps)
            and math.isfinite(nav.course_rad)
        ):
            raise ControlError(f"Autopilot.step: navigation state has a non-finite field: {nav}")
        if progress is not self._progress or (
            request is not self._request and request != self._request
        ):
            self._start(request, progress)
        if isinstance(request, FollowLegs):
            return self._follow(nav, dt_s)
        if isinstance(request, HoldHeading):
            return self._hold_heading(nav, request, dt_s)
        if isinstance(request, TurnInPlace):
            return self._turn_in_place(nav, request)
        if isinstance(request, ApproachPoint):
            return self._approach(nav, request, dt_s)
        if isinstance(request, HoldPosition):
            return self._hold_position(nav, request, dt_s)
        return AutopilotOutput(self._zero(), "stop", None, 0.0)

    def stop_command(self) -> CtrlCommand | DiffCommand:
        """Zero thrust in this autopilot's output form (/Ctrl, or /Diff with ``"diff"``)."""
        if self.config.output == "diff":
            return DiffCommand(0.0, 0.0, self.config.priority)
        return CtrlCommand(0.0, 0.0, self.config.priority)

    # -- building blocks --------------------------------------------------------------

    def _zero(self) -> CtrlCommand | DiffCommand:
        self._pivot_dir = 0.0
        if self.config.output == "diff":
            return DiffCommand(0.0, 0.0, self.config.priority)
        return CtrlCommand(0.0, 0.0, self.config.priority)

    def _ctrl(self, speed: float, turn: float) -> CtrlCommand | DiffCommand:
        self._pivot_dir = 0.0
        if self.config.reverse_thrust_ratio < 1.0:
            speed = thrust_balanced_speed(speed, turn, self.config.reverse_thrust_ratio)
        if self.config.output == "diff":
            left, right = mix(speed, turn)
            return DiffCommand(left, right, self.config.priority)
        return CtrlCommand(speed, turn, self.config.priority)

    def _pivot(self, target_rad: float, nav: NavState, hold_surge: bool = False,
               hold_at: tuple[float, float] | None = None,
               surge_push: float | None = None, max_effort: float | None = None) -> DiffCommand:
        c = self.config
        error = wrap_pi(target_rad - nav.heading_rad)
        # Near a half turn the shortest way flips sign with every bit of heading noise:
        # once a direction is chosen, keep it until the error is clearly on one side.
        if self._pivot_dir * error < 0.0 and abs(error) > _PIVOT_KEEP_RAD:
            error += math.copysign(TWO_PI, self._pivot_dir)
        self._pivot_dir = 1.0 if error >= 0.0 else -1.0
        top = c.pivot_max_effort if max_effort is None else max_effort
        effort = min(top, max(c.pivot_min_effort, c.pivot_gain_per_rad * abs(error)))
        # Propellers push less astern than ahead, so a bare pivot creeps forward (about
        # 0.35 m/s on the IIVC catamaran): beside an object, hold the surge near zero
        # with a common mode.
        surge = 0.0
        if surge_push is not None:
            surge = surge_push
        elif hold_surge:
            limit = c.pivot_max_surge
            push = -c.pivot_surge_gain_per_mps * nav.u_mps
            if hold_at is not None:
                # Hold the point along the axis (the boat cannot push sideways): the
                # station keeper's along-axis hold.
                push = along_axis_push(nav, hold_at, self.station.gains)
            surge = max(-limit, min(limit, push))
        return turn_in_place(self._pivot_dir * effort, c.priority, surge)

    def _measured_angle(self, nav: NavState) -> float:
        c = self.config
        if c.feedback == "course" and nav.sog_mps >= c.course_feedback_min_sog_mps:
            return nav.course_rad
        return nav.heading_rad

    def _steer(self, desired_rad: float, nav: NavState, dt_s: float) -> float:
        error = wrap_pi(desired_rad - self._measured_angle(nav))
        return self.pid.step(error, nav.yaw_rate_rps, dt_s)

    # -- request handlers -------------------------------------------------------------

    def _follow(self, nav: NavState, dt_s: float) -> AutopilotOutput:
        path = self.path
        assert path is not None
        st = path.update(nav.x_m, nav.y_m, nav.heading_rad)
        events = _NO_EVENTS
        if st.waypoint_reached is not None or st.turn_done:
            ev = []
            if st.waypoint_reached is not None:
                ev.append(GuidanceEvent(EventKind.WAYPOINT_REACHED, nav.t_s, st.waypoint_reached))
            if st.turn_started:
                ev.append(GuidanceEvent(EventKind.TURN_STARTED, nav.t_s, st.waypoint_reached))
            if st.turn_done:
                ev.append(GuidanceEvent(EventKind.TURN_DONE, nav.t_s, st.leg_index))
            if st.done:
                ev.append(GuidanceEvent(EventKind.PATH_DONE, nav.t_s, st.waypoint_reached))
            events = tuple(ev)
            # Integral states describe the drift across the old leg: start afresh.
            self.law.reset()
            self.pid.reset()
            if st.turn_done and self.smoother is not None:
                self.smoother.reset()  # the pivot already aligned the boat: no ramp
        if st.phase == "turn":
            assert st.target_heading_rad is not None
            return AutopilotOutput(
                self._pivot(st.target_heading_rad, nav),
                "corner_turn",
                st.target_heading_rad,
                0.0,
                st.cross_m,
                st.to_go_m,
                st.leg_index,
                events,
            )
        if st.phase == "done":
            return AutopilotOutput(
                self._zero(), "path_done", None, 0.0, st.cross_m, st.to_go_m, st.leg_index, events
            )
        desired = self.law.desired_course(st.cross_m, st.path_rad, dt_s)
        if self.smoother is not None:
            desired = self.smoother.step(desired, dt_s)
        turn = self._steer(desired, nav, dt_s)
        speed = self.speed.step(st.speed_mps, nav.sog_mps, dt_s)
        return AutopilotOutput(
            self._ctrl(speed, turn),
            "follow",
            desired,
            st.speed_mps,
            st.cross_m,
            st.to_go_m,
            st.leg_index,
            events,
        )

    def _hold_heading(self, nav: NavState, req: HoldHeading, dt_s: float) -> AutopilotOutput:
        error = wrap_pi(req.heading_rad - nav.heading_rad)
        turn = self.pid.step(error, nav.yaw_rate_rps, dt_s)
        speed = self.speed.step(req.speed_mps, nav.sog_mps, dt_s)
        return AutopilotOutput(
            self._ctrl(speed, turn), "hold_heading", wrap_pi(req.heading_rad), req.speed_mps
        )

    def _turn_in_place(self, nav: NavState, req: TurnInPlace) -> AutopilotOutput:
        target = wrap_pi(req.heading_rad)
        events = _NO_EVENTS
        if not self._finished and abs(wrap_pi(target - nav.heading_rad)) < req.tolerance_rad:
            self._finished = True
            events = (GuidanceEvent(EventKind.TURN_DONE, nav.t_s),)
        command = self._zero() if self._finished else self._pivot(target, nav, req.hold_surge,
                                                                  req.hold_at)
        return AutopilotOutput(command, "turn_in_place", target, 0.0, events=events)

    def _go_to(
        self, nav: NavState, dx: float, dy: float, speed_mps: float, dt_s: float
    ) -> tuple[CtrlCommand | DiffCommand, float]:
        bearing = math.atan2(dy, dx)
        if abs(wrap_pi(bearing - nav.heading_rad)) > self.config.pivot_angle_rad:
            self.pid.reset()
            self.speed.reset()
            return self._pivot(bearing, nav), bearing
        turn = self._steer(bearing, nav, dt_s)
        speed = self.speed.step(speed_mps, nav.sog_mps, dt_s)
        return self._ctrl(speed, turn), bearing

    def _approach(self, nav: NavState, req: ApproachPoint, dt_s: float) -> AutopilotOutput:
        c = self.config
        dx = req.x_m - nav.x_m
        dy = req.y_m - nav.y_m
        dist = math.hypot(dx, dy)
        events = _NO_EVENTS
        if not self._finished and dist < req.arrive_radius_m:
            self._finished = True
            events = (GuidanceEvent(EventKind.ARRIVED, nav.t_s),)
        if self._finished:
            return AutopilotOutput(self._zero(), "approach", None, 0.0, to_go_m=dist, events=events)
        speed = min(
            req.speed_mps,
            max(c.min_approach_speed_mps, req.speed_mps * dist / c.approach_slowdown_m),
        )
        command, bearing = self._go_to(nav, dx, dy, speed, dt_s)
        return AutopilotOutput(command, "approach", bearing, speed, to_go_m=dist)

    def _hold_position(self, nav: NavState, req: HoldPosition, dt_s: float) -> AutopilotOutput:
        """Station keeping (:mod:`missionkit.guidance.station`): the axis at the point,
        the distance along it held by a PID that learns the push of wind and current."""
        st = self.station.step(nav, (req.x_m, req.y_m), req.radius_m, req.heading_rad, dt_s)
        if st.pivot:
            self.pid.reset()
            # Station keeping turns as fast as it can: the sea carries a boat that is
            # turning on the spot.
            command: CtrlCommand | DiffCommand = self._pivot(st.heading_rad, nav,
                                                             surge_push=st.surge,
                                                             max_effort=1.0)
        else:
            turn = self.pid.step(wrap_pi(st.heading_rad - nav.heading_rad),
                                 nav.yaw_rate_rps, dt_s)
            command = self._ctrl(st.surge, turn)
        return AutopilotOutput(command, "hold", st.heading_rad, 0.0, to_go_m=st.distance_m)
