"""The mission engine: a validated mission run as a hierarchical state machine of behaviour trees.

One :meth:`Engine.tick` at the control rate does, in this order:

1. take the world as the caller updated it (navigation, tracks) at time ``t_s``;
2. mission limits (time limit, geofence) and outside events (start, abort, pause,
   resume) go through the machine as events;
3. if no event moved the machine, the triggers of the active state are tried -
   the state itself first, then its parents (innermost first), each state's
   transitions in declaration order - and the first that holds fires; at most
   one transition fires per tick;
4. the active state's behaviour tree is ticked and its leaves write a guidance
   request; a plugin that raises stops the boat and sends the mission to its
   fault state.

The engine decides what the mission asks for; it is one stage of the control step
(:class:`missionkit.control.ControlStep`), which puts the operator's and the
failsafes' overrides and the safety layer (keep-clear, geofence) between this
request and guidance, and gives the autopilot's output back with
:meth:`Engine.feedback`. Plans' progress along their legs is guidance's own record
(:class:`~missionkit.guidance.path.LegProgress`), which the engine only reads. No
wall clock is read: time comes in with each tick, so the same inputs give the same
trace.
"""

from __future__ import annotations

import itertools
import math
import weakref
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import py_trees
from py_trees.common import Access, Status
from transitions.extensions import HierarchicalMachine
from transitions.extensions.nesting import NestedState

from missionkit.guidance.requests import ApproachPoint, GuidanceRequest, HoldPosition, Stop
from missionkit.mission.actions import iter_plugins
from missionkit.mission.declarations import (
    ApproachesTargets,
    CirclesTargets,
    PassesGate,
    PassesObject,
)
from missionkit.mission.geometry import point_in_polygon
from missionkit.mission.model import Mission, Transition

from .behaviour import ActionBehaviour, ActionContext, Fault, describe_exception
from .trace import StateChange, TraceEntry
from .tree import EngineError, SpecSource, build_tree, with_entry
from .world import WorldModel

_STOP = Stop()
#: Home is reached within this of it (the `return` event), and held there.
HOME_RADIUS_M = 3.0
#: Declarations whose colour is the ball a state works on (``d_ball``'s target).
TARGET_KINDS = (ApproachesTargets, CirclesTargets, PassesObject, PassesGate)
_ids = itertools.count(1)


class _State(NestedState):
    separator = "."


class _Machine(HierarchicalMachine):
    state_cls = _State


@dataclass(frozen=True, slots=True)
class TickResult:
    """What one tick decided."""

    t_s: float
    state: str
    request: GuidanceRequest
    fired: str | None = None
    fault: Fault | None = None


@dataclass
class SwapResult:
    """The answer to a mission swap request."""

    accepted: bool
    diagnostics: list[Any] = field(default_factory=list)
    message: str = ""


class Engine:
    """Runs one mission; see the module docstring for the tick.

    Args:
        mission: A validated mission.
        registry: Where plugin specs come from (``Registry.discover()``).
        world: A world model to keep (a swap hands the old one on).
    """

    def __init__(self, mission: Mission, registry: SpecSource,
                 world: WorldModel | None = None) -> None:
        self.registry = registry
        self.world = world or WorldModel()
        self.namespace = f"/missionkit/engine{next(_ids)}"
        self._bb = py_trees.blackboard.Client(name="engine", namespace=self.namespace)
        for key in ("world", "request", "plans", "target"):
            self._bb.register_key(key, access=Access.WRITE)
        self._bb.world = self.world
        self._bb.plans = self.world.plans
        self._bb.target = None
        self._bb.request = None
        weakref.finalize(self, _forget_namespace, self.namespace)
        self.trace: list[TraceEntry] = []
        self.faults: list[Fault] = []
        self.events: deque[str] = deque()
        self.paused = False
        #: The operator's `return` with no transition for it: going home, then holding.
        self.returning = False
        self.finished = False
        self.halted_reason = ""
        self._pending_swap: Mission | None = None
        self._pause_point: HoldPosition | None = None
        self._limits_sent: set[str] = set()
        self._load(mission)

    # -- building -----------------------------------------------------------------------

    def _load(self, mission: Mission) -> None:
        self.mission = mission
        self.paths = {name: self._path(name) for name in mission.states}
        self.names = {path: name for name, path in self.paths.items()}
        self.ctx = ActionContext(self.namespace, mission.guidance, self._report_fault)
        self.trees: dict[str, py_trees.behaviour.Behaviour | None] = {}
        self.colours: dict[str, str | None] = {}
        for name, state in mission.states.items():
            if state.children:
                continue
            self.ctx.state = name
            main = build_tree(state.action, self.registry, self.ctx) if state.action else None
            entry = build_tree(state.on_enter, self.registry, self.ctx) if state.on_enter else None
            self.trees[name] = with_entry(entry, main, name)
            # `d_ball` measures to the target of the colour the state's action declares.
            colours = [d.colour for leaf in iter_plugins(state.action)
                       for d in leaf.declarations if isinstance(d, TARGET_KINDS)]
            self.colours[name] = colours[0] if colours else None
        self.exit_trees = {
            name: build_tree(state.on_exit, self.registry, self.ctx)
            for name, state in mission.states.items()
            if state.on_exit is not None
        }
        self.candidates = {
            name: self._candidates(name) for name, s in mission.states.items() if not s.children
        }
        self.world.zones = tuple((k.colour, float(k.clearance)) for k in mission.keep_clear)
        self._machine = self._build_machine(mission)
        self._fence = (
            [p.as_tuple() for p in mission.limits.geofence] if mission.limits.geofence else None
        )
        self._action_finished = False
        self._fence_checked_at: tuple[float, float] | None = None
        self._enter_leaf(self.state, self.world.t_s)

    def _path(self, name: str) -> str:
        parts = [name, *self.mission.ancestors(name)]
        return ".".join(reversed(parts))

    def _candidates(self, leaf: str) -> list[tuple[Transition, Callable[[Any], Any]]]:
        scope = [leaf, *self.mission.ancestors(leaf)]
        out = []
        for state in scope:
            for t in self.mission.transitions:
                if t.trigger is not None and state in t.sources:
                    out.append((t, t.trigger.evaluate))
        return out

    def _build_machine(self, mission: Mission) -> _Machine:
        def spec(name: str) -> dict[str, Any]:
            state = mission.states[name]
            d: dict[str, Any] = {
                "name": name,
                "on_enter": [lambda n=name: self._on_enter(n)],
                "on_exit": [lambda n=name: self._on_exit(n)],
            }
            if state.children:
                d["children"] = [spec(c) for c in state.children]
                d["initial"] = state.initial
            return d

        self._model = _Model()
        machine = _Machine(
            model=self._model,
            states=[spec(n) for n in mission.top_level],
            initial=self.paths[mission.initial],
            auto_transitions=False,
            ignore_invalid_triggers=True,
            queued=False,
        )
        for t in mission.transitions:
            name = f"t{t.index}" if t.event is None else f"on_{t.event}"
            for src in t.sources:
                machine.add_transition(name, self.paths[src], self.paths[t.dest])
        if mission.fault is not None:
            machine.add_transition("__fault", "*", self.paths[mission.fault])
        return machine

    # -- state --------------------------------------------------------------------------

    @property
    def state(self) -> str:
        """The active leaf state's name."""
        return self.names[self._model.state]

    def active_states(self) -> list[str]:
        """The active leaf and its parents, innermost first."""
        return [self.state, *self.mission.ancestors(self.state)]

    def _on_enter(self, name: str) -> None:
        self.trace.append(TraceEntry(self.world.t_s, "enter", name))
        if not self.mission.states[name].children:
            self._enter_leaf(name, self.world.t_s)
        if self.mission.states[name].final:
            self.finished = True

    def _on_exit(self, name: str) -> None:
        self.trace.append(TraceEntry(self.world.t_s, "exit", name))
        if self.mission.states[name].final:
            self.finished = False  # a final state left again (Task 3's S0 on a new start)
        tree = self.trees.get(name)
        if tree is not None and tree.status == Status.RUNNING:
            tree.stop(Status.INVALID)
        exit_tree = self.exit_trees.get(name)
        if exit_tree is not None:
            exit_tree.tick_once()
            exit_tree.stop(Status.INVALID)
        if self.world.active_plan is not None:
            self.world.last_plan = self.world.active_plan

    def _enter_leaf(self, name: str, t_s: float) -> None:
        w = self.world
        w.state_entered_t_s = t_s
        w.active_plan = None
        w.action_status = "running"
        w.state_colour = self.colours.get(name)
        w.desired_heading_rad = None
        self._bb.request = None
        self._action_finished = False

    # -- events, faults, swaps ----------------------------------------------------------

    def send(self, event: str) -> None:
        """Queue an outside event (start, abort, pause, resume, ...) for the next tick."""
        self.events.append(event)

    def _fire_event(self, event: str, t_s: float) -> str | None:
        before = self.state
        if self._model.trigger(f"on_{event}"):
            self.trace.append(TraceEntry(t_s, "event", before, event, self.state))
            return event
        if event == "pause" and not self.paused:
            self.paused = True
            nav = self.world.nav
            self._pause_point = HoldPosition(nav.x_m, nav.y_m, 3.0) if nav is not None else None
            self.trace.append(TraceEntry(t_s, "pause", before))
        elif event == "resume" and (self.paused or self.returning):
            self.paused = self.returning = False
            self.trace.append(TraceEntry(t_s, "resume", before))
        elif event == "return" and self.world.home is not None:
            self.returning, self.paused = True, False
            self.trace.append(TraceEntry(t_s, "return", before, "going home"))
        elif event in ("abort", "time_limit", "geofence"):
            self._halt(t_s, f"{event} with no transition declared for it: thrusters stopped")
        else:
            self.trace.append(TraceEntry(t_s, "ignored", before, event))
        return None

    def _halt(self, t_s: float, reason: str) -> None:
        self.finished = True
        self.halted_reason = reason
        self.trace.append(TraceEntry(t_s, "halt", self.state, reason))

    def _report_fault(self, behaviour: ActionBehaviour, exc: BaseException) -> None:
        fault = Fault(
            self.world.t_s, behaviour.plugin, behaviour.state, f"{type(exc).__name__}: {exc}",
            describe_exception(exc),
        )
        self.faults.append(fault)
        self.trace.append(TraceEntry(fault.t_s, "fault", fault.state,
                                     f"plugin `{fault.plugin}` raised {fault.error}"))

    def swap_from_file(self, path: str | Path) -> SwapResult:
        """Validate a mission file and, if it is clean, swap it in at the next safe point.

        A file with errors is refused with its diagnostics; the running mission goes on
        untouched.
        """
        from missionkit.mission.validate import validate_file

        result = validate_file(path, self.registry)  # type: ignore[arg-type]
        if result.mission is None:
            errors = [d for d in result.diagnostics if d.severity == "error"]
            self.trace.append(TraceEntry(self.world.t_s, "refused", self.state,
                                         f"{path}: {len(errors)} error(s)"))
            return SwapResult(False, result.diagnostics, f"{path} has {len(errors)} error(s)")
        return self.request_swap(result.mission)

    def set_guidance(self, **fields: Any) -> None:
        """Change the mission's guidance defaults live (``speed``, ``victory_radius``):
        new plans use them, and running actions rebuild their requests at their next
        tick (:meth:`ActionBehaviour.retuned`), on the legs their plans had reached."""
        self.ctx.guidance = self.ctx.guidance.model_copy(update=fields)
        self.ctx.revision += 1

    def changes_since(self, index: int) -> tuple[StateChange, ...]:
        """The state changes of ``self.trace[index:]``."""
        out = []
        for entry in self.trace[index:]:
            change = entry.as_change()
            if change is not None:
                out.append(change)
        return tuple(out)

    def request_swap(self, mission: Mission) -> SwapResult:
        """Replace the running mission at the next safe point (boat stopped, thrust zero).

        The world model (tracks, their statuses) is kept; plans start afresh.
        """
        try:
            Engine._check_buildable(mission, self.registry)
        except EngineError as exc:
            self.trace.append(TraceEntry(self.world.t_s, "refused", self.state, str(exc)))
            return SwapResult(False, [], str(exc))
        self._pending_swap = mission
        return SwapResult(True, [], f"mission `{mission.name}` will start at the next safe point")

    @staticmethod
    def _check_buildable(mission: Mission, registry: SpecSource) -> None:
        for state in mission.states.values():
            for action in (state.action, state.on_enter, state.on_exit):
                for leaf in iter_plugins(action):
                    spec = registry.get(leaf.plugin)
                    if spec is None:
                        raise EngineError(f"action plugin `{leaf.plugin}` is not installed")
                    spec.behaviour_class()  # type: ignore[attr-defined]

    def _try_swap(self, t_s: float) -> bool:
        nav = self.world.nav
        if self._pending_swap is None or (nav is not None and nav.sog_mps > 0.3):
            return False
        mission, self._pending_swap = self._pending_swap, None
        old = self.mission.name
        tree = self.trees.get(self.state)
        if tree is not None and tree.status == Status.RUNNING:
            tree.stop(Status.INVALID)
        self.world.plans.clear()
        self.world.active_plan = self.world.last_plan = None
        self.finished = self.paused = self.returning = False
        self._limits_sent.clear()
        self._load(mission)
        self.trace.append(TraceEntry(t_s, "swap", self.state, f"{old} -> {mission.name}"))
        return True

    # -- the tick ------------------------------------------------------------------------

    def tick(self, t_s: float) -> TickResult:
        """Run one control tick at time ``t_s`` (see the module docstring)."""
        w = self.world
        w.t_s = t_s
        if self._pending_swap is not None and not self._try_swap(t_s):
            return TickResult(t_s, self.state, _STOP, "swap pending")
        fired = self._limits(t_s)
        if fired is None and self.events:
            event = self.events.popleft()
            if event == "start" and w.mission_started_t_s is None:
                w.mission_started_t_s = t_s
            fired = self._fire_event(event, t_s)
        if self.finished and not self.mission.states[self.state].final:
            return TickResult(t_s, self.state, _STOP, fired)
        if self.paused:
            return TickResult(t_s, self.state, self._pause_point or _STOP, fired)
        if self.returning:
            return TickResult(t_s, self.state, self._way_home(), fired)
        if fired is None:
            for t, evaluate in self.candidates[self.state]:
                if evaluate(w):
                    before = self.state
                    self._model.trigger(f"t{t.index}")
                    label = t.trigger.display if t.trigger is not None else ""
                    self.trace.append(TraceEntry(t_s, "transition", before, label, self.state))
                    fired = label
                    break
        n_faults = len(self.faults)
        request = self._tick_tree()
        if len(self.faults) > n_faults:
            fault = self.faults[-1]
            if self.mission.fault is not None and self.state != self.mission.fault:
                self._model.trigger("__fault")
            elif self.mission.fault is None:
                self._halt(t_s, f"plugin `{fault.plugin}` raised in state `{fault.state}`")
            return TickResult(t_s, self.state, _STOP, fired, fault)
        return TickResult(t_s, self.state, request, fired)

    def _way_home(self) -> GuidanceRequest:
        """Approach home at the mission's speed, hold there once within 3 m."""
        home, nav = self.world.home, self.world.nav
        if home is None:
            return _STOP
        if nav is not None and math.hypot(nav.x_m - home[0], nav.y_m - home[1]) < HOME_RADIUS_M:
            return HoldPosition(home[0], home[1], HOME_RADIUS_M)
        return ApproachPoint(home[0], home[1], self.mission.guidance.speed, HOME_RADIUS_M)

    @property
    def home_reached(self) -> bool:
        """Returning, and within :data:`HOME_RADIUS_M` of home."""
        home, nav = self.world.home, self.world.nav
        return bool(self.returning and home is not None and nav is not None and math.hypot(
            nav.x_m - home[0], nav.y_m - home[1]) < HOME_RADIUS_M)

    def _tick_tree(self) -> GuidanceRequest:
        tree = self.trees.get(self.state)
        if tree is not None and not self._action_finished:
            tree.tick_once()
            if tree.status == Status.SUCCESS:
                self.world.action_status = "success"
                self._action_finished = True
            elif tree.status == Status.FAILURE:
                self.world.action_status = "failure"
                self._action_finished = True
        request: GuidanceRequest | None = self._bb.request
        return request if request is not None else _STOP

    def _limits(self, t_s: float) -> str | None:
        w = self.world
        limit = self.mission.limits.time
        if (
            limit is not None
            and "time_limit" not in self._limits_sent
            and w.mission_started_t_s is not None
            and t_s - w.mission_started_t_s >= limit
        ):
            self._limits_sent.add("time_limit")
            return self._fire_event("time_limit", t_s) or "time_limit"
        nav = w.nav
        if self._fence is not None and nav is not None and w.mission_started_t_s is not None:
            # Judged again only once the boat has moved 0.5 m: a polygon test per tick
            # was a quarter of the engine's time.
            last = self._fence_checked_at
            if last is not None and abs(nav.x_m - last[0]) + abs(nav.y_m - last[1]) < 0.5:
                return None
            self._fence_checked_at = (nav.x_m, nav.y_m)
            inside = point_in_polygon((nav.x_m, nav.y_m), self._fence)
            if not inside and "geofence" not in self._limits_sent:
                self._limits_sent.add("geofence")
                return self._fire_event("geofence", t_s) or "geofence"
            if inside:
                self._limits_sent.discard("geofence")
        return None

    def feedback(self, output: Any) -> None:
        """Take the autopilot's output of this tick (the desired heading the
        ``heading_error`` trigger reads)."""
        self.world.desired_heading_rad = getattr(output, "desired_rad", None)


class _Model:
    """The object `transitions` keeps the state on (it adds `state` and `trigger`)."""

    state: str
    trigger: Callable[[str], bool]


def _forget_namespace(namespace: str) -> None:
    storage = py_trees.blackboard.Blackboard.storage
    for key in [k for k in storage if k.startswith(namespace + "/")]:
        del storage[key]


__all__ = ["Engine", "EngineError", "StateChange", "SwapResult", "TickResult", "TraceEntry"]
