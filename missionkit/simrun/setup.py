"""Setting up a simulated run: mission, world and vessel files.

Every loader turns the module's own error (diagnostics of the mission validator,
``WorldError``, ``VesselError``) into :class:`SimRunError` with the file named, so the
command line can print it without a traceback.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

from missionkit.builtin import BuiltinFileError, resolve
from missionkit.engine.registry import Registry
from missionkit.mission.load import MissionFileError
from missionkit.mission.load import load_mission as _load_mission
from missionkit.mission.model import Mission
from missionkit.sim.params import VesselError, VesselParams, load_vessel
from missionkit.sim.world import World, WorldError, load_world

__all__ = [
    "SimRunError",
    "load_mission",
    "load_vessel_file",
    "load_world_file",
    "shipped_or_given",
]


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
