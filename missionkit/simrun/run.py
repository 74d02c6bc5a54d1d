"""Closed-loop simulated missions: engine + guidance + simulator on one simulated clock.

    from missionkit.simrun.run import run_simulation

    run = run_simulation("missions/task1_path.yaml", world="worlds/calm.yaml", seed=0)
    assert run.completed and run.scores.mean_cross_track_m < 0.3

Control runs at 10 Hz and physics at 20 Hz (the simulator's RK4 step). Each tick the
simulator supplies the sources of the :class:`~missionkit.control.ControlStep` - the
INS solution ``sim.nav()`` and the tracks of the world's perception model
(:mod:`missionkit.sim.perception.models`: perfect tracks within 25 m by default,
track-level noise, or the synthetic sensors through the real pipelines) for the run's
balls (:func:`missionkit.sim.layout.resolve_objects`) - and is its sink: the step's
command goes to the simulated low-level controller (``/Ctrl`` or ``/Diff``) and the
simulator advances 0.1 s. The mission's
``start`` event is sent at t = 0. The run stops when the mission reaches a final state
(or halts), at its time limit, or after ``duration_s``. Only the real-time factor reads
the wall clock.

A ``recorder`` (:class:`RunRecorder`, e.g. the MCAP writer) sees every tick's inputs
and decisions as a :class:`TickRecord`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from missionkit.control import CONTROL_DT_S, ControlSetupError, ControlStep
from missionkit.control.guard import GuardEvent
from missionkit.engine.engine import Engine
from missionkit.engine.registry import Registry
from missionkit.engine.trace import StateChange
from missionkit.engine.tree import EngineError
from missionkit.engine.world import TrackedObject
from missionkit.guidance.autopilot import AutopilotOutput
from missionkit.guidance.errors import GuidanceError
from missionkit.guidance.mixing import CtrlCommand
from missionkit.guidance.requests import FollowLegs
from missionkit.guidance.state import NavState
from missionkit.mission.declarations import SweepsArea
from missionkit.mission.model import Mission
from missionkit.sim.layout import resolve_objects
from missionkit.sim.lowlevel import ctrl_to_thrusters
from missionkit.sim.params import VesselParams
from missionkit.sim.perception.models import SimPerception, SimPerceptionError, make_perception
from missionkit.sim.simulator import SimulationError, Simulator
from missionkit.sim.vessel import VesselState
from missionkit.sim.world import World, WorldError, WorldObject
from missionkit.simrun.metrics import TrackScores, score_track, true_cross_track
from missionkit.simrun.setup import (
    SimRunError,
    default_duration,
    load_mission,
    load_vessel_file,
    load_world_file,
    shipped_or_given,
)
from missionkit.simrun.timeseries import INDEX, SimLog

__all__ = [
    "CONTROL_DT_S",
    "DETECTION_RANGE_M",
    "RunRecorder",
    "SimRun",
    "TickRecord",
    "run_simulation",
]

#: World objects closer than this to the true position are reported as perfect tracks.
DETECTION_RANGE_M = 25.0
#: Guard events listed in ``summary.json`` (all are counted).
GUARD_EVENTS_LISTED = 200
#: A run the operator sent home ends once the boat has held home this long.
HOME_SETTLE_S = 5.0
_NAN = math.nan
#: What a run's timeline does at its time: an event for the mission, or a function of
#: the control step.
TimelineAction = str | Callable[[ControlStep], None]
_PATH_MODES = ("follow", "corner_turn")


@dataclass(frozen=True, slots=True)
class TickRecord:
    """One control tick as a recorder sees it (inputs first, then decisions).

    Attributes:
        t_s: Simulated time.
        nav: The INS solution the engine got (None before the first one).
        tracks: The tracks the engine's world model got.
        truth: True vessel state.
        state: Active state after the tick.
        request: Guidance request of the state's tree (None without a solution).
        output: The autopilot's output, its ``command`` the one that went to the
            thrusters (the command guard's when it changed it).
        transitions: State changes made in this tick.
        frames: Sensor outputs of the tick (``camera`` image, ``lidar`` points), if any.
    """

    t_s: float
    nav: NavState | None
    tracks: Sequence[TrackedObject]
    truth: VesselState
    state: str
    request: object
    output: AutopilotOutput | None
    transitions: tuple[StateChange, ...]
    frames: Mapping[str, Any]


class RunRecorder:
    """Base of run recorders: override what you need (each default does nothing)."""

    def begin(self, run: SimRun, mission: Mission) -> None:
        """Called once before the first tick (``run`` holds the names and the balls)."""

    def tick(self, record: TickRecord) -> None:
        """Called after every control tick."""

    def end(self, run: SimRun) -> None:
        """Called once after the run is scored."""


@dataclass
class SimRun:
    """What a simulated run did.

    Attributes:
        mission: Mission name.
        world: World name.
        vessel: Vessel name.
        seed: Seed of the run.
        log: The time series (:class:`~missionkit.simrun.timeseries.SimLog`).
        paths: Planned paths followed (``path`` column indexes them).
        victory_radii_m: Victory radius of each path.
        transitions: State changes in order.
        scores: Path-following scores on the true position.
        duration_s: Simulated time run.
        wall_s: Wall-clock time of the loop.
        finished: The mission reached a final state or halted.
        final_state: Active state at the end.
        completed: Reached a final state without halt, abort, time or geofence limit.
        halted_reason: Why the engine halted, if it did.
        objects: The balls of the run (hand-placed plus the layout's for this seed).
        perception: The world's perception mode.
        hull_length_m: Vessel length (scorers use the hull's footprint).
        hull_beam_m: Vessel beam.
        files: Mission, world and vessel files the run was started from (empty for
            objects given in memory), so it can be re-run or replayed.
        guard: What the command guard did: ``events`` (:class:`GuardEvent`: it
            limited, went round, escaped, could not keep clear) and ``ticks`` by mode.
        coverage: For each sweep the mission declares (its states, joined by ``+``), the
            share of its area that came within footprint/2 of the true track.
        returned_home: The operator's ``return`` (with no transition for it) took the
            boat home and the run ended there.
    """

    mission: str
    world: str
    vessel: str
    seed: int
    log: SimLog
    paths: list[tuple[tuple[float, float], ...]] = field(default_factory=list)
    victory_radii_m: list[float] = field(default_factory=list)
    transitions: list[StateChange] = field(default_factory=list)
    scores: TrackScores | None = None
    duration_s: float = 0.0
    wall_s: float = 0.0
    finished: bool = False
    final_state: str = ""
    completed: bool = False
    halted_reason: str = ""
    objects: tuple[WorldObject, ...] = ()
    perception: str = "perfect"
    hull_length_m: float = 0.0
    hull_beam_m: float = 0.0
    files: dict[str, str] = field(default_factory=dict)
    guard_events: list[GuardEvent] = field(default_factory=list)
    guard_ticks: dict[str, int] = field(default_factory=dict)
    coverage: dict[str, float] = field(default_factory=dict)
    returned_home: bool = False

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.duration_s / self.wall_s if self.wall_s > 0.0 else math.inf

    def summary(self) -> dict[str, Any]:
        """The run's ``summary.json`` content."""
        s = self.scores
        return {
            "mission": self.mission,
            "world": self.world,
            "vessel": self.vessel,
            "seed": self.seed,
            "completed": self.completed,
            "final_state": self.final_state,
            "halted_reason": self.halted_reason,
            "returned_home": self.returned_home,
            "duration_s": round(self.duration_s, 3),
            "mean_cross_track_m": _json_float(s.mean_cross_track_m if s else _NAN),
            "straight_p95_m": _json_float(s.straight_p95_m if s else _NAN),
            "max_cross_track_m": _json_float(s.max_cross_track_m if s else _NAN),
            "corner_overshoot_m": _json_float(s.corner_overshoot_m if s else _NAN),
            "corner_overshoots_m": [_json_float(v) for v in (s.corner_overshoots_m if s else ())],
            "scored_samples": s.samples if s else 0,
            "transitions": [t.to_dict() for t in self.transitions],
            "keep_clear_guard": {
                "ticks": dict(self.guard_ticks),
                "events": [{"t_s": round(e.t_s, 3), "mode": e.mode, "object": e.object_id,
                            "colour": e.colour, "distance_m": _json_float(e.distance_m),
                            "text": e.text} for e in self.guard_events[:GUARD_EVENTS_LISTED]],
                "events_total": len(self.guard_events),
            },
            "coverage": {k: round(v, 4) for k, v in self.coverage.items()},
            "realtime_factor": round(self.realtime_factor, 1),
        }


def _json_float(v: float) -> float | None:
    return None if v != v or math.isinf(v) else round(v, 4)


def run_simulation(
    mission: str | Path | Mission,
    world: str | Path | World = "worlds/calm.yaml",
    vessel: str | Path | VesselParams = "vessels/iivc_catamaran.yaml",
    seed: int = 0,
    duration_s: float | None = None,
    *,
    registry: Registry | None = None,
    on_transition: Callable[[StateChange], None] | None = None,
    on_progress: Callable[[float, float], None] | None = None,
    progress_every_s: float = 10.0,
    autopilot_overrides: Mapping[str, Any] | None = None,
    recorder: RunRecorder | None = None,
    timeline: Sequence[tuple[float, TimelineAction]] = (),
) -> SimRun:
    """Run a mission closed loop in the simulator (see the module docstring).

    Args:
        mission: A mission file or a validated mission.
        world: A world file or a loaded world.
        vessel: A vessel file or loaded parameters.
        seed: Seed of the sea and the INS.
        duration_s: Longest simulated time; default :func:`default_duration` (the
            time limit plus 10 s, and time to come home after the limit or a
            ``return``; one hour without a limit).
        registry: Plugin registry (discovered if None).
        on_transition: Called at each state change.
        on_progress: Called with ``(t_s, max_duration_s)`` every ``progress_every_s``.
        progress_every_s: Simulated time between progress calls.
        autopilot_overrides: :class:`AutopilotConfig` fields set on top of the
            mission's guidance (for tuning experiments).
        recorder: Sees every tick (:class:`TickRecord`), e.g. the MCAP log writer.
        timeline: ``(t_s, action)`` pairs done just before the control step at ``t_s``,
            besides the world's own ``timeline`` (an operator event of
            :data:`~missionkit.mission.timeline.OPERATOR_EVENTS`, or another event
            name for the mission) or a function of the
            :class:`~missionkit.control.ControlStep` (a live retune, an override).

    Returns:
        The :class:`SimRun`.

    Raises:
        SimRunError: The mission, world or vessel cannot be loaded, a bad argument, or
            guidance or the simulator rejected a value during the run (with the time).
    """
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise SimRunError(f"run_simulation: seed must be an int, got {seed!r}")
    if duration_s is not None and not (duration_s > 0.0 and math.isfinite(duration_s)):
        raise SimRunError(f"run_simulation: duration_s must be finite and > 0, got {duration_s}")
    registry = registry or Registry.discover()
    m = mission if isinstance(mission, Mission) else load_mission(mission, registry)
    # each file once, where it is read from (a shipped one's path): loaded, and kept in
    # run.files for a re-run or replay
    files = {key: shipped_or_given(given, key, flag) for key, given, flag in (
        ("mission", mission, None), ("world", world, "--world"), ("vessel", vessel, "--vessel"))
        if isinstance(given, (str, Path))}
    w = load_world_file(world if isinstance(world, World) else files["world"])
    v = load_vessel_file(vessel if isinstance(vessel, VesselParams) else files["vessel"])
    # the world's operator events with the caller's, in time order (the start at 0 s is
    # the run's own)
    events = sorted([*(e.pair() for e in w.timeline), *timeline], key=lambda e: e[0])
    if duration_s is None:
        duration_s = default_duration(m, [(t, a) for t, a in events if isinstance(a, str)])
    try:
        objects = resolve_objects(w, m, seed)
    except WorldError as exc:
        raise SimRunError(str(exc)) from None
    vessel_path = str(files["vessel"]) if "vessel" in files else None
    try:
        perception = make_perception(w, objects, v, vessel_path, seed)
    except SimPerceptionError as exc:
        raise SimRunError(str(exc)) from None
    try:
        control = ControlStep.for_mission(m, registry, v, overrides=autopilot_overrides)
    except EngineError as exc:
        raise SimRunError(f"mission {m.name}: the engine cannot run it: {exc}") from None
    except ControlSetupError as exc:
        raise SimRunError(str(exc)) from None
    engine = control.engine
    sim = Simulator(v, w, seed)
    n_ticks = round(duration_s / CONTROL_DT_S)
    log = SimLog(n_ticks + 1)
    run = SimRun(m.name, w.name, v.name, seed, log, objects=objects,
                 perception=w.perception.mode, hull_length_m=v.length_m,
                 hull_beam_m=v.beam_m)
    run.files.update({key: str(path) for key, path in files.items()})
    if recorder is not None:
        recorder.begin(run, m)
    try:
        _loop(control, sim, perception, run, n_ticks, on_transition, on_progress,
              progress_every_s, duration_s, recorder, events)
    except (GuidanceError, SimulationError) as exc:
        t = log.column("t_s")[-1] if log.n else 0.0
        raise SimRunError(
            f"mission {m.name}: the run stopped at t={t:.1f} s in state "
            f"{engine.state}: {type(exc).__name__}: {exc}"
        ) from None
    _finish(run, engine)
    if recorder is not None:
        recorder.end(run)
    return run


def _loop(
    control: ControlStep,
    sim: Simulator,
    perception: SimPerception,
    run: SimRun,
    n_ticks: int,
    on_transition: Callable[[StateChange], None] | None,
    on_progress: Callable[[float, float], None] | None,
    progress_every_s: float,
    duration_s: float,
    recorder: RunRecorder | None,
    timeline: list[tuple[float, TimelineAction]],
) -> None:
    log = run.log
    engine = control.engine
    vessel = sim.vessel
    env = sim.environment
    code = log.code
    path_ids: dict[tuple[tuple[float, float], ...], int] = {}
    last_request: object = None
    path_id = -1
    progress_every = max(1, round(progress_every_s / CONTROL_DT_S))
    home_s: float | None = None  # since when the boat has been home after a `return`
    control.send("start")
    wall0 = time.perf_counter()
    t = 0.0
    for k in range(n_ticks + 1):
        t = k * CONTROL_DT_S
        while timeline and timeline[0][0] <= t + 1e-9:
            action = timeline.pop(0)[1]
            if isinstance(action, str):
                control.send(action)
            else:
                action(control)
        nav = sim.nav()  # None before the INS's first solution (its latency)
        st = vessel.state
        x, y, psi, u, vv, r = st.x_m, st.y_m, st.psi_rad, st.u_mps, st.v_mps, st.r_rps
        tracks = perception.tracks(t, st, nav)
        res = control.step(t, nav, tracks, CONTROL_DT_S)
        out = res.output
        if res.guard:
            run.guard_events.extend(res.guard)
        for tr in res.changes:
            run.transitions.append(tr)
            if on_transition is not None:
                on_transition(tr)
        if res.request is not None and res.request is not last_request:
            last_request = res.request
            if isinstance(last_request, FollowLegs):
                wps = last_request.waypoints
                pid = path_ids.get(wps)
                if pid is None:
                    pid = path_ids[wps] = len(run.paths)
                    run.paths.append(wps)
                    run.victory_radii_m.append(last_request.victory_radius_m)
                path_id = pid
            else:
                path_id = -1
        c, s = math.cos(psi), math.sin(psi)
        vn, ve = u * c - vv * s, u * s + vv * c
        cur_n, cur_e = env.current_ne
        if out is None:
            cmd_speed = cmd_turn = cmd_left = cmd_right = 0.0
            mode_code = code("none")
            leg = -1
            cross = to_go = desired = _NAN
            desired_speed = 0.0
            sim.set_command(0.0, 0.0)
        else:
            cmd = res.command
            if isinstance(cmd, CtrlCommand):
                cmd_speed, cmd_turn = cmd.speed, cmd.turn
                cmd_left, cmd_right = ctrl_to_thrusters(cmd_speed, cmd_turn)
                sim.set_ctrl(cmd_speed, cmd_turn)
            else:
                cmd_speed = cmd_turn = _NAN
                cmd_left, cmd_right = cmd.left, cmd.right
                sim.set_command(cmd_left, cmd_right)
            mode_code = code(out.mode)
            leg = out.leg_index if out.leg_index is not None else -1
            cross = out.cross_track_m if out.cross_track_m is not None else _NAN
            to_go = out.to_go_m if out.to_go_m is not None else _NAN
            desired = out.desired_rad if out.desired_rad is not None else _NAN
            desired_speed = out.desired_speed_mps
        if nav is None:
            nav_row: tuple[float, ...] = (_NAN,) * 9
        else:
            nav_row = (nav.x_m, nav.y_m, nav.heading_rad, nav.course_rad, nav.sog_mps,
                       nav.yaw_rate_rps, nav.roll_rad, nav.pitch_rad, nav.t_s)
        log.append((
            t, *nav_row,
            x, y, math.remainder(psi, math.tau), math.atan2(ve, vn), math.hypot(vn, ve),
            u, vv, r,
            cross, _NAN, to_go, leg, path_id if leg >= 0 else -1,
            code(res.state), mode_code, desired, desired_speed,
            cmd_speed, cmd_turn, cmd_left, cmd_right,
            st.n_left_radps, st.n_right_radps, cur_n, cur_e,
        ))  # fmt: skip
        if recorder is not None:
            recorder.tick(TickRecord(t, nav, tracks, st, res.state, res.request,
                                     res.sent_output(), res.changes, perception.frames))
        if on_progress is not None and k % progress_every == 0:
            on_progress(t, duration_s)
        if engine.finished and (engine.halted_reason or engine.mission.states[engine.state].final):
            break
        if engine.home_reached and not timeline:  # the operator's return is done
            home_s = home_s if home_s is not None else t
            if t - home_s >= HOME_SETTLE_S:
                run.returned_home = True
                break
        else:
            home_s = None
        if k < n_ticks:
            sim.advance(CONTROL_DT_S)
    run.wall_s = time.perf_counter() - wall0
    run.duration_s = t
    run.guard_ticks = dict(control.safety.guard.ticks)


def _coverage(run: SimRun, mission: Mission) -> dict[str, float]:
    """Each declared sweep's covered share (states sharing one area counted once)."""
    import numpy as np

    from missionkit.mission.coverage import sweep_coverage

    states: dict[tuple[Any, ...], list[str]] = {}
    found: dict[tuple[Any, ...], SweepsArea] = {}
    for state, sweep in mission.declared(SweepsArea):
        key = tuple(p.as_tuple() for p in sweep.area)
        states.setdefault(key, []).append(state)
        found.setdefault(key, sweep)
    if not found:
        return {}
    log = run.log
    track = np.column_stack((log.column("true_x_m"), log.column("true_y_m")))
    out = {}
    for key, sweep in found.items():
        footprint = sweep.footprint_m or sweep.lane_spacing_m
        if footprint:
            area = [p.as_tuple() for p in sweep.area]
            out["+".join(states[key])] = sweep_coverage(track, area, footprint)
    return out


def _finish(run: SimRun, engine: Engine) -> None:
    log = run.log
    x, y = log.column("true_x_m"), log.column("true_y_m")
    leg, path_id = log.column("leg"), log.column("path")
    cross = true_cross_track(x, y, leg, path_id, run.paths)
    log.data[: log.n, INDEX["true_cross_track_m"]] = cross
    mode = log.column("mode")
    codes = [log.names.index(m) for m in _PATH_MODES if m in log.names]
    scored = (path_id >= 0) & (leg >= 0)
    mode_ok = mode == -1.0
    for c in codes:
        mode_ok |= mode == c
    run.scores = score_track(x, y, cross, leg, path_id, scored & mode_ok, run.paths)
    run.finished = engine.finished
    run.final_state = engine.state
    run.halted_reason = engine.halted_reason
    limit_events = {"time_limit", "geofence", "abort"}
    hit_limit = any(t.trigger in limit_events for t in run.transitions)
    final = engine.mission.states[engine.state].final
    run.completed = bool(engine.finished and final and not engine.halted_reason and not hit_limit)
    run.coverage = _coverage(run, engine.mission)
