"""Scenarios as YAML files with expectations, so mission authors test missions without Python.

```yaml
mission: ../missions/task3_rescue.yaml    # relative to this file
description: One ball west of lane 1 is found, approached and circled.
duration: 15 min
start: {x: 0, y: 0, heading: 0 deg}
events: [{at: 0 s, send: start}]
objects:
  - {id: 1, colour: yellow, x: 60, y: -19}
expect:
  sequence: [S0, S1, S2, S3, S4, S1, S2, S0]
  rescued: 1
  finished: true
```

Files are read with the mission language's own loader, so a mistake in a
scenario is reported as ``path:line:col: error [code] message`` too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, field_validator

from missionkit.mission.diagnostics import Diagnostic, Report, closest, did_you_mean
from missionkit.mission.loader import SourceMap, parse_yaml, read_text
from missionkit.mission.model import Mission, plugin_leaves
from missionkit.mission.structure import validate_model
from missionkit.mission.timeline import OperatorEvent
from missionkit.mission.types import Angle, Colour, Duration, Length

from .runner import Trace
from .scenario import Scenario, ScriptedObject


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class StartSpec(_Spec):
    x: float = 0.0
    y: float = 0.0
    heading: Angle = 0.0


#: A scenario's ``events:`` are the operator's timeline, as a world's ``timeline:``.
EventSpec = OperatorEvent


class ObjectSpec(_Spec):
    id: int
    colour: Colour | None = None
    x: float
    y: float
    appear_at: Duration = 0.0
    visible_within: Length | None = 25.0
    dropouts: list[list[float]] = Field(default_factory=list)
    velocity: list[float] = Field(default_factory=lambda: [0.0, 0.0])
    noise: Length = 0.0
    hold: Duration = 3.0

    @field_validator("dropouts")
    @classmethod
    def _windows(cls, value: list[list[float]]) -> list[list[float]]:
        for w in value:
            if len(w) != 2 or not w[0] < w[1]:
                raise ValueError(f"a dropout is [start_s, end_s] with start < end, got {w}")
        return value

    @field_validator("velocity")
    @classmethod
    def _pair(cls, value: list[float]) -> list[float]:
        if len(value) != 2:
            raise ValueError(f"velocity is [north_mps, east_mps], got {value}")
        return value


class FaultSpec(_Spec):
    at: Duration = Field(ge=0)
    plugin: str


class ClearanceSpec(_Spec):
    object: int
    at_least: Length


class ExpectSpec(_Spec):
    sequence: list[str] | None = None
    visits: list[str] = Field(default_factory=list)
    not_visited: list[str] = Field(default_factory=list)
    final_state: str | None = None
    finished: bool | None = None
    rescued: int | None = None
    faults: int | None = None
    within: Duration | None = None
    clearance: list[ClearanceSpec] = Field(default_factory=list)


class ScenarioSpec(_Spec):
    mission: str
    description: str = ""
    duration: Duration = Field(600.0, gt=0)
    seed: int = 0
    start: StartSpec = Field(default_factory=StartSpec)
    events: list[EventSpec] = Field(default_factory=lambda: [EventSpec(at=0.0, send="start")])
    objects: list[ObjectSpec] = Field(default_factory=list)
    faults: list[FaultSpec] = Field(default_factory=list)
    expect: ExpectSpec = Field(default_factory=ExpectSpec)


@dataclass
class ScenarioFile:
    """A scenario read from a file, with what it expects."""

    path: Path
    mission: Path
    scenario: Scenario
    expect: ExpectSpec
    description: str = ""
    positions: SourceMap = field(default_factory=SourceMap)


@dataclass
class Outcome:
    """The result of running one scenario file."""

    path: Path
    passed: bool
    failures: list[str] = field(default_factory=list)
    trace: Trace | None = None


def read_scenario(path: Path) -> tuple[ScenarioFile | None, list[Diagnostic], list[str]]:
    """Read a scenario file; the diagnostics say what is wrong with it, with positions."""
    report = Report(str(path))
    smap = SourceMap()
    text = read_text(path, str(path), report)
    data = parse_yaml(text, report, smap) if text is not None else None
    spec = validate_model(ScenarioSpec, data, (), smap, report, what="the scenario") if (
        data is not None
    ) else None
    if spec is None:
        return None, report.sorted(), smap.lines
    mission = (path.parent / spec.mission).resolve()
    if not mission.is_file():
        report.error(smap.value(("mission",)), "io-error", f"no mission file at {mission}")
        return None, report.sorted(), smap.lines
    scenario = Scenario(
        start=(spec.start.x, spec.start.y, spec.start.heading),
        objects=tuple(
            ScriptedObject(
                o.id, o.colour, o.x, o.y, o.appear_at, o.visible_within,
                tuple((w[0], w[1]) for w in o.dropouts), (o.velocity[0], o.velocity[1]),
                o.noise, o.hold,
            )
            for o in spec.objects
        ),
        events=tuple((e.at, e.send) for e in spec.events),
        duration_s=spec.duration,
        seed=spec.seed,
        faults=tuple((f.at, f.plugin) for f in spec.faults),
    )
    return ScenarioFile(path, mission, scenario, spec.expect, spec.description, smap), [], (
        smap.lines
    )


def check_names(sf: ScenarioFile, mission: Mission) -> list[Diagnostic]:
    """What the scenario names that its mission (or itself) does not have.

    A state in ``expect`` must be one of the mission's leaf states (a run enters
    leaves; a parent state is never in the trace), a fault's plugin one the
    mission uses, a clearance's object one of the scenario's. Each finding has the
    position of the name in the scenario file.
    """
    report = Report(str(sf.path))
    smap = sf.positions
    states = mission.states
    leaves = [n for n, st in states.items() if not st.children]
    named: list[tuple[tuple[str | int, ...], str]] = []
    e = sf.expect
    named += [(("expect", "sequence", i), n) for i, n in enumerate(e.sequence or [])]
    named += [(("expect", "visits", i), n) for i, n in enumerate(e.visits)]
    named += [(("expect", "not_visited", i), n) for i, n in enumerate(e.not_visited)]
    if e.final_state is not None:
        named.append((("expect", "final_state"), e.final_state))
    where = f"mission `{mission.name}` ({sf.mission.name})"
    for key, name in named:
        pos = smap.value(key)
        if name in states and states[name].children:
            report.error(pos, "unknown-state",
                         f"`{name}` in {key[1]} is a parent state of {where}; a run enters "
                         "its leaf states only",
                         "one of " + ", ".join(f"`{c}`" for c in states[name].children))
        elif name not in states:
            report.error(pos, "unknown-state", f"no state named `{name}` in {where}",
                         did_you_mean(name, leaves) or "states: " + ", ".join(leaves))
    used = sorted({leaf.plugin for st in states.values()
                   for a in (st.action, st.on_enter, st.on_exit) for leaf in plugin_leaves(a)})
    for i, (_, plugin) in enumerate(sf.scenario.faults):
        if plugin not in used:
            hint = did_you_mean(plugin, used) if closest(plugin, used) else (
                "plugins it uses: " + ", ".join(used))
            report.error(smap.value(("faults", i, "plugin")), "unknown-plugin",
                         f"{where} uses no plugin `{plugin}`; the fault would never happen", hint)
    ids = [o.id for o in sf.scenario.objects]
    for i, c in enumerate(e.clearance):
        if c.object not in ids:
            report.error(smap.value(("expect", "clearance", i, "object")), "bad-value",
                         f"clearance: the scenario has no object {c.object}",
                         "objects: " + (", ".join(map(str, ids)) or "none"))
    return report.sorted()


def judge(expect: ExpectSpec, trace: Trace, objects: tuple[ScriptedObject, ...]) -> list[str]:
    """What the trace did that the expectations did not allow (empty: it passed)."""
    fails = []
    seq = trace.state_sequence
    if expect.sequence is not None and not trace.visited(*expect.sequence):
        fails.append(f"states {expect.sequence} were not visited in order; got {seq}")
    for s in expect.visits:
        if s not in seq:
            fails.append(f"state {s} was never entered")
    for s in expect.not_visited:
        if s in seq:
            fails.append(f"state {s} was entered at {trace.entered_at(s)[0]:.1f} s")
    if expect.final_state is not None and seq[-1] != expect.final_state:
        fails.append(f"ended in {seq[-1]}, expected {expect.final_state}")
    if expect.finished is not None and trace.finished != expect.finished:
        fails.append(f"finished is {trace.finished}, expected {expect.finished}")
    if expect.rescued is not None and len(trace.rescued) != expect.rescued:
        fails.append(f"{len(trace.rescued)} ball(s) rescued, expected {expect.rescued}")
    if expect.faults is not None and len(trace.faults) != expect.faults:
        fails.append(f"{len(trace.faults)} fault(s), expected {expect.faults}")
    if expect.within is not None and (not trace.finished or trace.duration_s > expect.within):
        fails.append(f"not finished within {expect.within:g} s (ran {trace.duration_s:.1f} s)")
    for c in expect.clearance:
        obj = next((o for o in objects if o.id == c.object), None)
        if obj is None:
            fails.append(f"clearance: no object {c.object}")
            continue
        d = min(
            math.hypot(x - obj.position(t)[0], y - obj.position(t)[1])
            for t, x, y, _ in trace.positions
        )
        if d < c.at_least:
            fails.append(f"came within {d:.2f} m of object {c.object} (at least {c.at_least} m)")
    return fails


def run_scenario_file(path: Path) -> tuple[Outcome, list[Diagnostic], list[str]]:
    """Read, run and judge one scenario file."""
    from .runner import ScenarioError, load, run_mission

    sf, diags, lines = read_scenario(path)
    if sf is None:
        return Outcome(path, False, ["the scenario file has errors"]), diags, lines
    try:
        mission = load(sf.mission)
    except ScenarioError as exc:
        return Outcome(path, False, [f"the mission does not validate:\n{exc}"]), [], lines
    diags = check_names(sf, mission)
    if diags:
        return Outcome(path, False, ["the scenario names what its mission does not have"]), (
            diags), lines
    trace = run_mission(mission, sf.scenario)
    fails = judge(sf.expect, trace, sf.scenario.objects)
    return Outcome(path, not fails, fails, trace), [], lines

