"""Setting up a simulated run: mission, world and vessel files.

Every loader turns the module's own error (diagnostics of the mission validator,
``WorldError``, ``VesselError``) into :class:`SimRunError` with the file named, so the
command line can print it without a traceback.
"""

from __future__ import annotations

from pathlib import Path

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
]


class SimRunError(Exception):
    """A simulated run cannot start: bad mission, world, vessel or argument."""


def load_mission(path: str | Path, registry: Registry | None = None) -> Mission:
    """A validated mission from a file, or :class:`SimRunError` with the diagnostics."""
    try:
        return _load_mission(path, registry or Registry.discover())
    except MissionFileError as exc:
        raise SimRunError(str(exc)) from None


def load_world_file(world: str | Path | World) -> World:
    """A world from a file (or as given), or :class:`SimRunError` with the problems."""
    if isinstance(world, World):
        return world
    if not Path(world).is_file():
        raise SimRunError(f"{world}: no such world file")
    try:
        return load_world(world)
    except WorldError as exc:
        raise SimRunError(str(exc)) from None


def load_vessel_file(vessel: str | Path | VesselParams) -> VesselParams:
    """Vessel parameters from a file (or as given), or :class:`SimRunError`."""
    if isinstance(vessel, VesselParams):
        return vessel
    if not Path(vessel).is_file():
        raise SimRunError(f"{vessel}: no such vessel file")
    try:
        return load_vessel(vessel)
    except VesselError as exc:
        raise SimRunError(str(exc)) from None
