"""The control step: the one place the order of a control tick is written.

Every way of running a mission drives a :class:`ControlStep` - the simulator loop
(:mod:`missionkit.simrun`), `missionkit run` (:mod:`missionkit.onboard`), the scenario
runner (:mod:`missionkit.testing`) and `missionkit replay` (:mod:`missionkit.logs`).
Each supplies only its clock, its sources (navigation, tracks, operator events) and
its sinks (where the command goes, what is logged). One :meth:`ControlStep.step`:

1. **navigation in**: the INS solution goes to the world model;
2. **tracks in**: the tracker's tracks go to the world model;
3. without a solution nothing is decided: thrusters at zero;
4. **live tuning** staged since the last step applies (in place: leg, reached
   waypoints and state stay);
5. **engine tick**: limits, events, triggers, the active state's behaviour tree ->
   the request the mission asks for;
6. **override**: an operator's or a failsafe's request (hold, return, stop), if one
   is in force, takes its place;
7. **safety layer** (:class:`~missionkit.control.safety.SafetyLayer`): geofence and
   keep-clear, for plans and overrides alike;
8. **autopilot**: the request (with its plan's progress along the legs, which
   guidance alone advances) -> actuator command;
9. **command guard** (the safety layer's second half): keep-clear as a hard limit
   on the thrusters, whatever the plan, the current or a turning hull do;
10. **feedback** to the engine (the desired heading its triggers read);
11. **command out**: returned in the :class:`StepResult` for the driver's sink.
"""

from __future__ import annotations

import dataclasses
import math
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from missionkit.engine.behaviour import Fault
from missionkit.engine.engine import Engine, StateChange
from missionkit.engine.registry import Registry
from missionkit.engine.world import TrackedObject
from missionkit.guidance.autopilot import Autopilot, AutopilotOutput
from missionkit.guidance.mixing import CtrlCommand, DiffCommand
from missionkit.guidance.requests import FollowLegs, GuidanceRequest
from missionkit.guidance.speed import SpeedTable
from missionkit.guidance.state import NavState
from missionkit.mission.model import Mission
from missionkit.sim.params import VesselParams

from .guard import GuardEvent, GuardLimits
from .safety import SafetyLayer
from .tuning import AUTOPILOT_KEYS, PARAMS, ControlSetupError, Output, Tuning, build_autopilot

__all__ = ["CONTROL_DT_S", "ControlStep", "StepResult"]

#: The control period of the simulator, the scenario runner and replays (10 Hz).
CONTROL_DT_S = 0.1


@dataclass(frozen=True, slots=True)
class StepResult:
    """What one control step decided.

    Attributes:
        t_s: Mission clock of the step.
        nav: The navigation solution it acted on (None: there was none).
        state: Active leaf state after the step.
        planned: The request the mission's state asked for (None without a solution).
        request: The request guidance carried out: ``planned``, or the override in
            force, after the safety layer (None without a solution).
        output: The autopilot's output (None without a solution).
        command: The command for the low-level controller (zero without a solution):
            the autopilot's, or the command guard's when it had to change it.
        changes: State changes made in this step.
        fired: The trigger or event that fired, if any.
        fault: A plugin's exception recorded in this step, if any.
        override: Why an override is in force (empty if none).
        guard: Events of the command guard in this step (it limited, escaped, let go).
    """

    t_s: float
    nav: NavState | None
    state: str
    planned: GuidanceRequest | None
    request: GuidanceRequest | None
    output: AutopilotOutput | None
    command: CtrlCommand | DiffCommand
    changes: tuple[StateChange, ...] = ()
    fired: str | None = None
    fault: Fault | None = None
    override: str = ""
    guard: tuple[GuardEvent, ...] = ()

    def sent_output(self) -> AutopilotOutput | None:
        """The autopilot's output with the command that was sent (the guard's when it
        changed it): what a log records and a replay compares."""
        out = self.output
        if out is None or out.command is self.command:
            return out
        return dataclasses.replace(out, command=self.command)


class ControlStep:
    """One mission's control tick (see the module docstring).

    Args:
        engine: The mission engine.
        autopilot: Its autopilot (:func:`~missionkit.control.tuning.build_autopilot`).
        tuning: The live-tunable values the autopilot was built with (the mission's
            guidance values if None).
    """

    def __init__(self, engine: Engine, autopilot: Autopilot, tuning: Tuning | None = None,
                 guard_limits: GuardLimits | None = None) -> None:
        self.engine = engine
        self.autopilot = autopilot
        self.tuning = tuning if tuning is not None else Tuning.of_mission(engine.mission)
        self.guard_limits = guard_limits or GuardLimits(
            speed_table=SpeedTable(autopilot.config.speed_table))
        self.safety = SafetyLayer(engine.mission, guard_limits=self.guard_limits)
        self._mission = engine.mission
        self._override: GuidanceRequest | None = None
        self._override_reason = ""
        self._pending: dict[str, float] = {}
        self._lock = threading.Lock()
        self._n_trace = 0
        #: The zero-thrust command in the autopilot's output form.
        self.zero: CtrlCommand | DiffCommand = autopilot.stop_command()
        self._apply_guidance_tuning()

    @classmethod
    def for_mission(
        cls,
        mission: Mission,
        registry: Registry,
        vessel: VesselParams | None = None,
        *,
        tuning: Tuning | None = None,
        overrides: Mapping[str, Any] | None = None,
        output: Output = "ctrl",
    ) -> ControlStep:
        """The engine and the autopilot of ``mission`` (on ``vessel``), as one step.

        Raises:
            EngineError: The engine cannot run the mission (a plugin is missing).
            ControlSetupError: A bad autopilot override.
        """
        engine = Engine(mission, registry)
        tuning = tuning if tuning is not None else Tuning.of_mission(mission)
        autopilot = build_autopilot(mission, vessel, tuning=tuning, overrides=overrides,
                                    output=output)
        limits = GuardLimits.of_vessel(vessel, SpeedTable(autopilot.config.speed_table))
        return cls(engine, autopilot, tuning, limits)

    # -- what drivers call between steps ------------------------------------------------

    def send(self, event: str) -> None:
        """An outside event for the mission (start, pause, resume, abort, ...)."""
        self.engine.send(event)

    def override(self, request: GuidanceRequest, reason: str) -> None:
        """Carry out ``request`` instead of the mission's until :meth:`clear_override`
        (it still goes through the safety layer)."""
        self._override = request
        self._override_reason = reason

    def clear_override(self) -> None:
        """Back to the mission's own requests."""
        self._override = None
        self._override_reason = ""

    @property
    def overriding(self) -> str:
        """Why an override is in force (empty: none)."""
        return self._override_reason

    def retune(self, name: str, value: float) -> None:
        """Stage a live change of a tunable parameter, applied at the next step.

        Args:
            name: A ground-station name of :data:`~missionkit.control.tuning.PARAMS`
                (``PID_KP``) or a :class:`Tuning` field (``kp``).
            value: The new value (in the parameter's range).

        Raises:
            ControlSetupError: An unknown name or a value out of range.
        """
        param = PARAMS.get(name) or next((p for p in PARAMS.values() if p.key == name), None)
        if param is None:
            raise ControlSetupError(f"retune: no parameter {name!r}; known: "
                                    f"{', '.join(PARAMS)}")
        if not (math.isfinite(value) and param.low <= value <= param.high):
            raise ControlSetupError(f"retune {name}: {value!r} is outside "
                                    f"[{param.low:g}, {param.high:g}]")
        with self._lock:
            self._pending[param.key] = float(value)

    # -- the step ----------------------------------------------------------------------

    def step(
        self,
        t_s: float,
        nav: NavState | None,
        tracks: Sequence[TrackedObject] | None = None,
        dt_s: float = CONTROL_DT_S,
    ) -> StepResult:
        """One control tick at mission time ``t_s`` (see the module docstring).

        Args:
            t_s: Mission clock.
            nav: The newest navigation solution, or None (none yet, or stale).
            tracks: The tracker's tracks, or None to keep the world model's.
            dt_s: Time since the previous step.

        Raises:
            GuidanceError: Guidance rejected a value (a non-finite solution, say).
        """
        engine = self.engine
        world = engine.world
        if nav is not None:
            world.update_nav(nav)
        if tracks is not None:
            world.update_tracks(tracks)
        if nav is None:
            return StepResult(t_s, None, engine.state, None, None, None, self.zero,
                              self._changes(), override=self._override_reason)
        if self._pending:
            self._apply_pending()
        tick = engine.tick(t_s)
        if engine.mission is not self._mission:  # a mission was swapped in
            self._mission = engine.mission
            self.safety = SafetyLayer(engine.mission, guard_limits=self.guard_limits)
            self._apply_guidance_tuning()
        request = self._override if self._override is not None else tick.request
        request = self.safety.apply(request, world)
        plan = world.active_plan
        progress = None
        if plan is not None:
            if isinstance(request, FollowLegs) and request.waypoints == plan.waypoints:
                progress = plan.progress
            else:
                plan.progress.forget_errors()  # guidance is not on the plan this tick
        out = self.autopilot.step(nav, request, dt_s, progress)
        guard = self.safety.guard
        n_events = len(guard.events)
        command = self.safety.filter_command(out.command, nav, world, t_s, out.desired_rad)
        engine.feedback(out)
        return StepResult(t_s, nav, engine.state, tick.request, request, out, command,
                          self._changes(), tick.fired, tick.fault, self._override_reason,
                          tuple(guard.events[n_events:]))

    # -- internals ---------------------------------------------------------------------

    def _changes(self) -> tuple[StateChange, ...]:
        trace = self.engine.trace
        if len(trace) == self._n_trace:
            return ()
        changes = self.engine.changes_since(self._n_trace)
        self._n_trace = len(trace)
        return changes

    def _apply_pending(self) -> None:
        with self._lock:
            pending, self._pending = self._pending, {}
        values = self.tuning.as_dict()
        values.update(pending)
        self.tuning = Tuning(**values)
        autopilot = {k: v for k, v in pending.items() if k in AUTOPILOT_KEYS}
        if autopilot:
            self.autopilot.retune(**autopilot)
        if "cruise_mps" in pending or "victory_radius_m" in pending:
            self._apply_guidance_tuning()

    def _apply_guidance_tuning(self) -> None:
        g = self.engine.ctx.guidance
        t = self.tuning
        if g.speed != t.cruise_mps or g.victory_radius != t.victory_radius_m:
            self.engine.set_guidance(speed=t.cruise_mps, victory_radius=t.victory_radius_m)

