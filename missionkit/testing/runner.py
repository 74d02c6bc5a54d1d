"""Run a mission against a scripted world and return its trace.

    from missionkit.testing import Scenario, ScriptedObject, run_mission

    trace = run_mission("missions/task3_rescue.yaml", Scenario(
        objects=(ScriptedObject(1, "yellow", 60.0, -5.0),), duration_s=900))
    assert trace.visited("S3", "S4", "S1")
    assert trace.rescued == [1]

The loop drives the same :class:`~missionkit.control.ControlStep` as the simulator and
`missionkit run`, with scripted perception and a kinematic boat in place of sensors
and sea: the boat's navigation and the scripted tracks are its sources, the boat is
its sink. Time is simulated, so it runs much faster than real time and gives the
same trace for the same scenario.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from missionkit.control import ControlStep, StepResult
from missionkit.engine.behaviour import Fault
from missionkit.engine.engine import Engine
from missionkit.engine.registry import Registry
from missionkit.engine.trace import StateChange, TraceEntry
from missionkit.guidance.mixing import CtrlCommand, DiffCommand
from missionkit.guidance.state import NavState
from missionkit.mission.load import MissionFileError, load_mission
from missionkit.mission.model import Mission

from .boat import KinematicBoat
from .scenario import Scenario, ScriptedPerception


class Boat(Protocol):
    """What stands in for the vessel: the kinematic boat, or a wrapper of the simulator."""

    def step(self, command: CtrlCommand | DiffCommand, dt_s: float) -> None: ...

    def nav(self) -> NavState: ...


class ScenarioError(Exception):
    """The mission of a scenario does not validate, or the scenario is malformed."""


@dataclass
class Trace:
    """What a scripted run did.

    Attributes:
        states: ``(t_s, state)`` each time a leaf state was entered.
        transitions: Every state change (:class:`StateChange`: a named tuple
            ``(t_s, source, dest, trigger)``).
        entries: The engine's full trace.
        requests: ``(t_s, request type)`` whenever the request type changed.
        positions: ``(t_s, x_m, y_m, heading_rad)`` at every tick.
        faults: Plugin faults recorded.
        statuses: Track id -> status at the end.
        finished: Whether the mission reached a final state (or halted).
        duration_s: Simulated time run.
    """

    states: list[tuple[float, str]] = field(default_factory=list)
    transitions: list[StateChange] = field(default_factory=list)
    entries: list[TraceEntry] = field(default_factory=list)
    requests: list[tuple[float, str]] = field(default_factory=list)
    positions: list[tuple[float, float, float, float]] = field(default_factory=list)
    faults: list[Fault] = field(default_factory=list)
    statuses: dict[int, str] = field(default_factory=dict)
    finished: bool = False
    halted_reason: str = ""
    duration_s: float = 0.0

    @property
    def state_sequence(self) -> list[str]:
        return [s for _, s in self.states]

    @property
    def rescued(self) -> list[int]:
        return sorted(i for i, s in self.statuses.items() if s == "rescued")

    def visited(self, *states: str) -> bool:
        """Whether the leaf states were entered in this order (not necessarily adjacent)."""
        it = iter(self.state_sequence)
        return all(s in it for s in states)

    def entered_at(self, state: str) -> list[float]:
        return [t for t, s in self.states if s == state]

    def min_distance(self, x_m: float, y_m: float) -> float:
        return min(math.hypot(x - x_m, y - y_m) for _, x, y, _ in self.positions)


def load(mission: str | Path | Mission, registry: Registry | None = None) -> Mission:
    """A validated mission from a path (raising ScenarioError with the diagnostics)."""
    if isinstance(mission, Mission):
        return mission
    try:
        return load_mission(mission, registry or Registry.discover())
    except MissionFileError as exc:
        raise ScenarioError(str(exc)) from None


def run_mission(
    mission: str | Path | Mission,
    scenario: Scenario,
    *,
    registry: Registry | None = None,
    boat: Boat | None = None,
    on_tick: Callable[[Engine, Any], None] | None = None,
    on_step: Callable[[ControlStep, StepResult], None] | None = None,
) -> Trace:
    """Run ``mission`` in ``scenario`` and return the :class:`Trace`.

    ``on_tick(engine, autopilot_output)`` and ``on_step(control_step, step_result)`` are
    called after every step (``on_step`` may retune, override or send events through
    the control step, as an operator would).
    """
    registry = registry or Registry.discover()
    m = load(mission, registry)
    control = ControlStep.for_mission(m, registry)
    engine = control.engine
    _install_faults(engine, scenario)
    x0, y0, h0 = scenario.start
    if boat is None:
        boat = KinematicBoat(x0, y0, h0)
    perception = ScriptedPerception(scenario.objects, scenario.seed)
    events = sorted(scenario.events)
    trace = Trace(states=[(0.0, engine.state)])
    last_state, last_req = engine.state, ""
    n = round(scenario.duration_s / scenario.dt_s)
    t = 0.0
    for k in range(n + 1):
        t = k * scenario.dt_s
        while events and events[0][0] <= t + 1e-9:
            control.send(events.pop(0)[1])
        nav = boat.nav()
        result = control.step(t, nav, perception.tracks(t, nav.x_m, nav.y_m), scenario.dt_s)
        trace.transitions.extend(result.changes)
        if result.state != last_state:
            trace.states.append((t, result.state))
            last_state = result.state
        kind = type(result.request).__name__
        if kind != last_req:
            trace.requests.append((t, kind))
            last_req = kind
        trace.positions.append((t, nav.x_m, nav.y_m, nav.heading_rad))
        if on_tick is not None:
            on_tick(engine, result.output)
        if on_step is not None:
            on_step(control, result)
        if engine.finished and not events:
            break
        boat.step(result.command, scenario.dt_s)
    trace.entries = engine.trace
    trace.faults = list(engine.faults)
    trace.statuses = dict(engine.world.status)
    trace.finished = engine.finished
    trace.halted_reason = engine.halted_reason
    trace.duration_s = t
    return trace


def _install_faults(engine: Engine, scenario: Scenario) -> None:
    """Make the named plugins raise from the given time on (to test fault handling)."""
    if not scenario.faults:
        return
    import py_trees

    for tree in engine.trees.values():
        if tree is None:
            continue
        for node in tree.iterate():
            for t_fault, plugin in scenario.faults:
                if getattr(node, "plugin", None) == plugin:
                    _arm(node, t_fault, engine)
    _ = py_trees


def _arm(node: Any, t_fault: float, engine: Engine) -> None:
    step = node.step

    def faulty() -> Any:
        if engine.world.t_s >= t_fault:
            raise RuntimeError(f"scripted fault in {node.plugin}")
        return step()

    node.step = faulty
