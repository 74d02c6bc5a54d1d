"""Replay: the mission logic re-run against a run's recorded sensor stream.

    result = replay_run("runs/task3_rescue-0", overrides=["engage=8 m"])
    result.first            # the first tick whose decisions differ, or None
    result.differing_ticks  # how many ticks differ

The control step (:class:`~missionkit.control.ControlStep`: engine, safety layer,
autopilot) is built from the log's attached mission and vessel files (or
``mission=``), exactly as :func:`~missionkit.simrun.run.run_simulation` builds it, and
fed each recorded tick's INS solution and tracks in order (``start`` at t = 0, a tick
without a solution decides nothing, each step ``control_dt_s`` long). Each tick's
decisions are compared with the recording: the active state, the guidance request
(type and every field) and the autopilot output (mode, command, desired course and
speed, leg, cross-track, distance to go, events), exactly or within ``tolerance``.

An onboard run's log (``/run``'s ``source`` is ``onboard``) is replayed on its own
terms: the control step is built with the `onboard:` section's tuning and output the
log records, each step is as long as the time since the recorded step before it (the
runtime's steps follow the INS fixes on the wall clock; a recorded ``dt`` input where it
was not), and before each step the replay does what the runtime did (``/control``:
events such as ``start``, overrides, retunes; :mod:`missionkit.logs.inputs`). Ticks
whose recorded mode is not AUTO (``/mode``: disarmed or the remote control, a hold, a
return, a failsafe) were not the mission's decisions: they are replayed, so the engine
keeps in step, but not compared unless ``compare_all``, and the result says how many
there were of each. A mission uploaded by the ground station ends the replay there.

``overrides`` (``NAME=VALUE``) edit the mission text before it is validated: a bare
``NAME`` is a ``params:`` entry (``engage=8 m``), a dotted one a path of mapping keys
(``guidance.kp=1.2``). Only the value's text changes (or one line is added for a key
the file does not have), so diagnostics point at the file's own lines.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from missionkit.logs.inputs import MISSION_MODE, InputError, apply_inputs, step_dt
from missionkit.logs.read import McapReadError, RecordedTick, RunLogFile, read_run
from missionkit.logs.recorder import (
    ATTACHMENT_MISSION,
    ATTACHMENT_VESSEL,
    encode_output,
    encode_request,
)
from missionkit.simrun.folder import MCAP_FILE

__all__ = [
    "MCAP_FILE",
    "Difference",
    "ReplayError",
    "ReplayResult",
    "apply_overrides",
    "parse_overrides",
    "replay_run",
]

#: Ticks listed with their differences in a result (the count covers all).
MAX_LISTED = 20
_NOT_COMPARED = ("tick", "request")


class ReplayError(Exception):
    """A replay cannot run: unreadable log, no mission, a bad override or mission."""


@dataclass(frozen=True, slots=True)
class Difference:
    """One decision that differs at one tick.

    Attributes:
        tick: Tick index.
        t_s: Run clock of the tick.
        field: What differs: ``state``, ``request``, ``mode``, ``command.turn``, ...
        recorded: The recorded value.
        replayed: The replayed value.
        mode: The onboard mode of the tick (None: a simulated run's).
    """

    tick: int
    t_s: float
    field: str
    recorded: Any
    replayed: Any
    mode: str | None = None


@dataclass(frozen=True)
class ReplayResult:
    """The outcome of a replay.

    Attributes:
        source: The log replayed.
        mission: Mission name.
        overrides: The overrides applied, as given.
        tolerance: Largest numeric difference counted as equal.
        ticks: Ticks replayed.
        differing_ticks: Ticks with at least one difference.
        first: The first difference (None: the replay matches the recording).
        differences: The differences of the first :data:`MAX_LISTED` differing ticks.
        truncated: The log had no footer (the run was killed): it was replayed to its
            last whole record.
        not_compared: Onboard ticks not under the mission's control and so not compared,
            each run of them with what had control: (``HOLD (broker lost: hold)``,
            count, first tick, last tick); replayed all the same.
        stopped: Why the replay stopped before the log's end (empty: it did not).
        stepping: How long each step was: ``control_dt_s`` or the recorded step times.
    """

    source: str
    mission: str
    overrides: tuple[str, ...]
    tolerance: float
    ticks: int
    differing_ticks: int
    first: Difference | None
    differences: tuple[Difference, ...] = field(default=())
    truncated: bool = False
    not_compared: tuple[tuple[str, int, int, int], ...] = ()
    stopped: str = ""
    stepping: str = ""

    @property
    def identical(self) -> bool:
        """The replay made every recorded decision (of the ticks compared)."""
        return self.differing_ticks == 0

    @property
    def compared(self) -> int:
        """Ticks whose decisions were compared."""
        return self.ticks - sum(n for _label, n, _a, _b in self.not_compared)

    def first_tick(self) -> tuple[Difference, ...]:
        """Every difference of the first differing tick."""
        if self.first is None:
            return ()
        return tuple(d for d in self.differences if d.tick == self.first.tick)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (``missionkit replay --format json``)."""

        def diff(d: Difference) -> dict[str, Any]:
            out = {"tick": d.tick, "t_s": d.t_s, "field": d.field, "recorded": d.recorded,
                   "replayed": d.replayed}
            return out if d.mode is None else {**out, "mode": d.mode}

        return {
            "source": self.source, "mission": self.mission, "overrides": list(self.overrides),
            "tolerance": self.tolerance, "ticks": self.ticks, "identical": self.identical,
            "truncated": self.truncated, "stepping": self.stepping,
            "compared": self.compared,
            "not_compared": [{"control": label, "ticks": n, "first": a, "last": b}
                             for label, n, a, b in self.not_compared],
            "stopped": self.stopped,
            "differing_ticks": self.differing_ticks,
            "first": None if self.first is None else {
                "tick": self.first.tick, "t_s": self.first.t_s,
                "differences": [diff(d) for d in self.first_tick()]},
            "differences": [diff(d) for d in self.differences],
        }

    def format_text(self) -> str:
        """A human-readable report."""
        given = f" with {', '.join(self.overrides)}" if self.overrides else ""
        head = f"{self.source}: mission {self.mission}{given}: {self.ticks} ticks replayed"
        if self.stepping and self.stepping != "control_dt_s":
            head += f" ({self.stepping})"
        if self.not_compared:
            head += f", {self.compared} compared"
        if self.truncated:
            head = (f"{self.source}: truncated log (the run was killed before it closed the "
                    f"file): replayed to its last whole record; `mcap recover` rewrites it "
                    f"whole\n") + head
        notes = []
        if self.not_compared:
            groups = ", ".join(f"{label} {n} (tick{f's {a}-{b}' if b > a else f' {a}'})"
                               for label, n, a, b in self.not_compared)
            notes.append("not compared, under operator or failsafe control (replayed to keep "
                         f"the engine in step): {groups}")
        if self.stopped:
            notes.append(f"stopped early: {self.stopped}")
        if self.first is None:
            return "\n".join([head + "; every decision matches the recording", *notes])
        first = self.first
        mode = f", mode {first.mode}" if first.mode is not None else ""
        lines = [head + f"; {self.differing_ticks} differ", *notes,
                 f"first difference at tick {first.tick} (t={first.t_s:.3f} s{mode}):"]
        for d in self.first_tick():
            lines.append(f"  {d.field}: recorded {_show(d.recorded)}, replayed {_show(d.replayed)}")
        return "\n".join(lines)


def _show(value: Any) -> str:
    text = json.dumps(value, separators=(", ", ": "))
    return text if len(text) <= 160 else text[:157] + "..."


# -- overrides ---------------------------------------------------------------------------


def parse_overrides(items: Iterable[str]) -> list[tuple[tuple[str, ...], str]]:
    """``NAME=VALUE`` items as (key path, value text); a bare name is under ``params``.

    Raises:
        ReplayError: An item without ``=`` or with an empty name.
    """
    out = []
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name or any(not part for part in name.split(".")):
            raise ReplayError(f"--set {item!r}: expected NAME=VALUE (e.g. engage=8 m or "
                              "guidance.kp=1.2)")
        path = tuple(name.split(".")) if "." in name else ("params", name)
        out.append((path, value.strip()))
    return out


def apply_overrides(text: str, overrides: Sequence[tuple[tuple[str, ...], str]]) -> str:
    """Mission text with each key path's value replaced (or a line added for it).

    Raises:
        ReplayError: The text is not YAML, or a path's parent mapping is missing.
    """
    import yaml

    for path, value in overrides:
        try:
            root = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError as exc:
            raise ReplayError(f"the mission is not YAML: {exc}") from None
        node = root
        for depth, key in enumerate(path):
            where = ".".join(path[: depth + 1])
            if not isinstance(node, yaml.MappingNode):
                parent = ".".join(path[:depth]) or "the mission"
                raise ReplayError(f"--set {'.'.join(path)}: `{parent}` is not a mapping")
            child = next((v for k, v in node.value
                          if isinstance(k, yaml.ScalarNode) and k.value == key), None)
            if child is None:
                if path[0] == "params" and len(path) == 2 and depth == 1:
                    names = ", ".join(str(k.value) for k, _v in node.value)
                    raise ReplayError(f"--set {key}: the mission has no param `{key}` "
                                      f"(params: {names or 'none'})")
                if depth < len(path) - 1:
                    raise ReplayError(f"--set {'.'.join(path)}: the mission has no `{where}`")
                text = _insert_key(text, node, key, value)
                break
            if depth == len(path) - 1:
                if not isinstance(child, yaml.ScalarNode):
                    raise ReplayError(f"--set {where}: its value is not a single value")
                text = text[: child.start_mark.index] + value + text[child.end_mark.index:]
            node = child
    return text


def _insert_key(text: str, mapping: Any, key: str, value: str) -> str:
    if mapping.flow_style:
        end = text.rindex("}", 0, mapping.end_mark.index)
        sep = ", " if mapping.value else ""
        return text[:end] + f"{sep}{key}: {value}" + text[end:]
    if not mapping.value:
        raise ReplayError(f"--set {key}: cannot add a key to an empty mapping")
    first_key = mapping.value[0][0]
    indent = " " * first_key.start_mark.column
    last_value = mapping.value[-1][1]
    line_end = text.find("\n", last_value.end_mark.index - 1)
    if last_value.end_mark.index > 0 and text[last_value.end_mark.index - 1] == "\n":
        line_end = last_value.end_mark.index - 1
    if line_end < 0:
        return text + f"\n{indent}{key}: {value}\n"
    return text[: line_end + 1] + f"{indent}{key}: {value}\n" + text[line_end + 1:]


# -- the replay --------------------------------------------------------------------------


def _log_path(source: str | Path) -> Path:
    p = Path(source)
    return p / MCAP_FILE if p.is_dir() else p


def _load(log: RunLogFile, mission_file: str | Path | None,
          overrides: Sequence[tuple[tuple[str, ...], str]], registry: Any) -> tuple[Any, Any]:
    import yaml

    from missionkit.mission.load import MissionFileError, load_mission_text
    from missionkit.sim.params import VesselError, vessel_params_from_mapping

    info = log.run_info()
    if mission_file is not None:
        try:
            text = Path(mission_file).read_text(encoding="utf-8")
        except OSError as exc:
            raise ReplayError(f"{mission_file}: cannot read: {exc.strerror or exc}") from None
        display = str(mission_file)
    elif ATTACHMENT_MISSION in log.attachments:
        text = log.attachments[ATTACHMENT_MISSION].decode("utf-8")
        display = str(info.get("files", {}).get("mission") or ATTACHMENT_MISSION)
    else:
        raise ReplayError(f"{log.path}: the log holds no mission file; give --mission FILE")
    if overrides:
        text = apply_overrides(text, overrides)
        display += " (with --set)"
    try:
        mission = load_mission_text(text, registry, display, refused="not replayed")
    except MissionFileError as exc:
        raise ReplayError(str(exc)) from None
    if (info.get("control") or {}).get("vessel_model") is False:
        return mission, None  # an onboard run without a vessel model: none in replay too
    vessel_text = log.attachments.get(ATTACHMENT_VESSEL)
    vessel_where = str(info.get("files", {}).get("vessel") or ATTACHMENT_VESSEL)
    if vessel_text is None:
        path = info.get("files", {}).get("vessel")
        if not path or not Path(path).is_file():
            raise ReplayError(f"{log.path}: the log holds no vessel file and {path!r} is "
                              "not there")
        vessel_text = Path(path).read_bytes()
    try:
        vessel = vessel_params_from_mapping(yaml.safe_load(vessel_text), vessel_where)
    except (VesselError, yaml.YAMLError) as exc:
        raise ReplayError(f"{vessel_where}: {exc}") from None
    return mission, vessel


def _equal(a: Any, b: Any, tol: float) -> bool:
    if isinstance(a, float | int) and isinstance(b, float | int) and not isinstance(a, bool):
        if tol > 0.0:
            return abs(a - b) <= tol or (math.isnan(a) and math.isnan(b))
        return a == b
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k], tol) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_equal(x, y, tol) for x, y in zip(a, b, strict=True))
    return bool(a == b)


def _compare(tick: RecordedTick, state: str, request: Any, output: dict[str, Any],
             tol: float) -> list[Difference]:
    k, t, mode = tick.index, tick.t_s, tick.mode
    out = []
    if state != tick.state:
        out.append(Difference(k, t, "state", tick.state, state, mode))
    recorded_request = tick.command.get("request")
    if recorded_request != request:  # requests compare exactly: they are the plan
        out.append(Difference(k, t, "request", recorded_request, request, mode))
    rec = tick.command
    for key in sorted(set(rec) | set(output)):
        if key in _NOT_COMPARED:
            continue
        a, b = rec.get(key), output.get(key)
        if isinstance(a, dict) and isinstance(b, dict) and a.keys() == b.keys():
            out.extend(Difference(k, t, f"{key}.{sub}", a[sub], b[sub], mode)
                       for sub in a if not _equal(a[sub], b[sub], tol))
        elif not _equal(a, b, tol):
            out.append(Difference(k, t, key, a, b, mode))
    return out


def replay_run(source: str | Path, *, mission: str | Path | None = None,
               overrides: Iterable[str] = (), tolerance: float = 0.0,
               registry: Any = None, compare_all: bool = False) -> ReplayResult:
    """Re-run the mission logic on a recorded run and compare its decisions.

    Args:
        source: A run folder (its ``run.mcap``) or an ``.mcap`` file.
        mission: Mission file to use instead of the log's attached one.
        overrides: ``NAME=VALUE`` edits of the mission (see the module docstring).
        tolerance: Largest numeric difference of the autopilot output counted as equal
            (0: exact; the state and the request always compare exactly).
        registry: Plugin registry (discovered if None).
        compare_all: Compare an onboard run's ticks under operator or failsafe control
            too (by default they are replayed but not compared).

    Raises:
        ReplayError: The log cannot be read or is not a run log replay reads, the
            mission cannot be loaded, or the engine or autopilot failed during the
            replay.
    """
    from missionkit.control import ControlSetupError, ControlStep, Tuning
    from missionkit.engine.registry import Registry
    from missionkit.engine.tree import EngineError
    from missionkit.guidance.errors import GuidanceError

    if not (tolerance >= 0.0 and math.isfinite(tolerance)):
        raise ReplayError(f"tolerance must be finite and >= 0, got {tolerance!r}")
    given = tuple(overrides)
    parsed = parse_overrides(given)
    path = _log_path(source)
    try:
        log = read_run(path, topics=("/run", "/nav", "/tracks", "/command", "/state",
                                     "/control", "/mode"), truncated_ok=True)
        info = log.run_info()
        ticks = list(log.ticks())
    except McapReadError as exc:
        raise ReplayError(str(exc)) from None
    registry = registry or Registry.discover()
    m, vessel = _load(log, mission, parsed, registry)
    onboard = info.get("source") == "onboard"
    setup = info.get("control") or {}
    try:
        tuning = Tuning.of_mission(m, **(setup.get("tuning") or {}))
        control = ControlStep.for_mission(m, registry, vessel, tuning=tuning,
                                          overrides=info.get("autopilot_overrides") or None,
                                          output=setup.get("output", "ctrl"))
    except (EngineError, ControlSetupError) as exc:
        raise ReplayError(f"mission {m.name}: cannot be replayed: {exc}") from None
    fixed_dt_s = float(info.get("control_dt_s") or 0.1)  # onboard: the recorded times
    engine = control.engine
    if not onboard:
        control.send("start")  # onboard, the ground station's start is a recorded input
    differing = 0
    last_request: object = object()
    request_json = "null"
    first: Difference | None = None
    listed: list[Difference] = []
    skipped: list[list[Any]] = []
    last_t: float | None = None
    stopped = ""
    replayed = 0
    for tick in ticks:
        dt_s = fixed_dt_s
        if onboard:
            try:
                recorded_dt, swapped = apply_inputs(control, tick.inputs)
            except (InputError, ControlSetupError, KeyError, TypeError) as exc:
                raise ReplayError(f"tick {tick.index} (t={tick.t_s:.3f} s): a recorded input "
                                  f"cannot be applied: {exc}") from None
            if swapped:
                stopped = (f"at tick {tick.index} (t={tick.t_s:.3f} s) the ground station's "
                           "uploaded mission replaced the mission; the log does not hold it")
                break
            dt_s = step_dt(tick.t_s, last_t) if recorded_dt is None else recorded_dt
            last_t = tick.t_s
        try:
            res = control.step(tick.t_s, tick.nav, tick.tracks, dt_s)
        except (GuidanceError, EngineError) as exc:
            raise ReplayError(f"tick {tick.index} (t={tick.t_s:.3f} s): the replay failed in "
                              f"state {engine.state}: {type(exc).__name__}: {exc}") from None
        replayed += 1
        request, out = res.request, res.sent_output()
        if request is not last_request:  # the engine hands the same request on
            last_request, request_json = request, encode_request(request)
        if tick.mode is not None and tick.mode != MISSION_MODE and not compare_all:
            label = tick.mode + (f" ({tick.override})" if tick.override else "")
            if skipped and skipped[-1][0] == label and skipped[-1][3] == tick.index - 1:
                skipped[-1][1:] = [skipped[-1][1] + 1, skipped[-1][2], tick.index]
            else:  # one entry for each run of ticks under the same control
                skipped.append([label, 1, tick.index, tick.index])
            continue
        output = json.loads(encode_output(tick.index, out, request_json))
        diffs = _compare(tick, engine.state, output.get("request"), output, tolerance)
        if diffs:
            differing += 1
            if first is None:
                first = diffs[0]
            if differing <= MAX_LISTED:
                listed.extend(diffs)
    not_compared = tuple((str(label), int(n), int(a), int(b)) for label, n, a, b in skipped)
    return ReplayResult(str(path), m.name, given, tolerance, replayed, differing, first,
                        tuple(listed), log.truncated, not_compared, stopped,
                        "recorded step times" if onboard else "control_dt_s")
