"""Setting up a simulated run: mission, world and vessel files.

Every loader turns the module's own error (diagnostics of the mission validator,
``WorldError``, ``VesselError``) into :class:`SimRunError` with the file named, so the
command line can print it without a traceback.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence
from pathlib import Path

from missionkit.builtin import BuiltinFileError, resolve
from missionkit.engine.registry import Registry
from missionkit.mission.load import MissionFileError
from missionkit.mission.load import load_mission as _load_mission
from missionkit.mission.model import Mission
from missionkit.sim.params import VesselError, VesselParams, load_vessel
from missionkit.sim.world import World, WorldError, load_world

__all__ = [
    "DEFAULT_MAX_DURATION_S",
    "SimRunError",
    "default_duration",
    "load_mission",
    "load_vessel_file",
    "load_world_file",
    "shipped_or_given",
]


#: Longest run of a mission without a time limit.
DEFAULT_MAX_DURATION_S = 3600.0


class SimRunError(Exception):
    """A simulated run cannot start: bad mission, world, vessel or argument."""


def shipped_or_given(path: str | Path, kind: str, flag: str | None = None) -> Path:
    """The file as given, else the shipped one of that name
    (:func:`missionkit.builtin.resolve`), or :class:`SimRunError` naming ``flag``."""
    try:
        return resolve(path, kind, flag)
    except BuiltinFileError as exc:
        raise SimRunError(str(exc)) from None


def load_mission(path: str | Path, registry: Registry | None = None) -> Mission:
    """A validated mission from a file (a shipped one by its name: ``missions/task1_path.yaml``
    from any folder), or :class:`SimRunError` with the diagnostics."""
    try:
        given = Path(path)
        if not given.is_file():
            with contextlib.suppress(BuiltinFileError):
                path = resolve(given, "mission")
        return _load_mission(path, registry or Registry.discover())
    except MissionFileError as exc:
        raise SimRunError(str(exc)) from None


def load_world_file(world: str | Path | World, flag: str | None = "--world") -> World:
    """A world from a file (a shipped one by its name), or as given, or
    :class:`SimRunError` with the problems."""
    if isinstance(world, World):
        return world
    world = shipped_or_given(world, "world", flag)
    try:
        return load_world(world)
    except WorldError as exc:
        raise SimRunError(str(exc)) from None


def load_vessel_file(vessel: str | Path | VesselParams,
                     flag: str | None = "--vessel") -> VesselParams:
    """Vessel parameters from a file (a shipped one by its name), or as given, or
    :class:`SimRunError`."""
    if isinstance(vessel, VesselParams):
        return vessel
    vessel = shipped_or_given(vessel, "vessel", flag)
    try:
        return load_vessel(vessel)
    except VesselError as exc:
        raise SimRunError(str(exc)) from None


def _way_home_s(mission: Mission) -> float:
    """Time to allow for coming home: 1.5 times the farthest point of the course (or
    its geofence) from the start at the mission's speed, and 60 s to settle."""
    from missionkit.mission.declarations import FollowsCourse, SweepsArea

    points = [(p.x, p.y) for p in mission.limits.geofence or ()]
    for _, course in mission.declared(FollowsCourse):
        points += [(p.x, p.y) for p in course.waypoints]
    for _, sweep in mission.declared(SweepsArea):
        points += [(p.x, p.y) for p in sweep.area]
    farthest = max((math.hypot(x, y) for x, y in points), default=100.0)
    return 1.5 * farthest / max(mission.guidance.speed, 0.3) + 60.0


def default_duration(mission: Mission, events: Sequence[tuple[float, str]] = ()) -> float:
    """How long a run goes on by default: the mission's time limit and 10 s (or
    :data:`DEFAULT_MAX_DURATION_S` without one), and time to come home when the mission
    turns to a state that is not final on ``time_limit`` (its own way home) or the
    operator sends ``return``; never shorter than the last event and 10 s."""
    limit = mission.limits.time
    duration = limit + 10.0 if limit is not None else DEFAULT_MAX_DURATION_S
    home_after_limit = limit is not None and any(
        t.event == "time_limit" and not mission.states[t.dest].final
        for t in mission.transitions)
    if home_after_limit and limit is not None:
        duration = limit + _way_home_s(mission)
    for t_s, event in events:
        duration = max(duration, t_s + 10.0)
        if event == "return":
            duration = max(duration, t_s + _way_home_s(mission))
    return duration
