"""Setting up a simulated run: mission, world and vessel files, the autopilot, world objects.

Every loader turns the module's own error (diagnostics of the mission validator,
``WorldError``, ``VesselError``) into :class:`SimRunError` with the file named, so the
command line can print it without a traceback.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from missionkit.engine.registry import Registry
from missionkit.guidance.autopilot import Autopilot
from missionkit.guidance.config import AutopilotConfig
from missionkit.guidance.errors import ControlError
from missionkit.guidance.speed import SpeedTable
from missionkit.mission.model import Mission
from missionkit.sim.params import VesselError, VesselParams, load_vessel
from missionkit.sim.world import World, WorldError, load_world

__all__ = [
    "SimRunError",
    "autopilot_for_vessel",
    "load_mission",
    "load_vessel_file",
    "load_world_file",
]


class SimRunError(Exception):
    """A simulated run cannot start: bad mission, world, vessel or argument."""


def load_mission(path: str | Path, registry: Registry | None = None) -> Mission:
    """A validated mission from a file, or :class:`SimRunError` with the diagnostics."""
    from missionkit.mission.diagnostics import format_text
    from missionkit.mission.validate import validate_file

    if not Path(path).is_file():
        raise SimRunError(f"{path}: no such mission file")
    result = validate_file(path, registry or Registry.discover())
    if result.mission is None:
        text = format_text(result.diagnostics, {result.path: result.lines})
        raise SimRunError(f"{text}\n{path}: not run: the mission has errors")
    return result.mission


def autopilot_for_vessel(
    mission: Mission, vessel: VesselParams, overrides: Mapping[str, Any] | None = None
) -> Autopilot:
    """The mission's autopilot (as ``testing.runner.autopilot_for``) with the vessel's
    speed table as the surge feed-forward and its astern/ahead thrust ratio.

    Args:
        mission: The validated mission (its ``guidance`` section).
        vessel: The vessel, for its speed table.
        overrides: :class:`AutopilotConfig` fields to set on top (tuning experiments).

    Raises:
        SimRunError: An override names no field or has a bad value.
    """
    g = mission.guidance
    config = AutopilotConfig(
        lookahead_m=g.lookahead, kp=g.kp, ki=g.ki, kd=g.kd, los_law=g.law, feedback=g.feedback
    )
    try:
        if vessel.speed_table:
            table = SpeedTable.from_command_speed(vessel.speed_table)
            config = replace(config, speed_table=table.pairs)
        ratio = vessel.thrust_coeff_reverse / vessel.thrust_coeff_forward
        config = replace(config, reverse_thrust_ratio=min(1.0, ratio))
        if overrides:
            config = replace(config, **overrides)
    except (TypeError, ControlError) as exc:
        raise SimRunError(f"autopilot settings: {exc}") from None
    return Autopilot(config)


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
