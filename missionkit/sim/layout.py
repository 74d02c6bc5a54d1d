"""Seeded random layouts of balls for a world's ``layout:`` section.

:func:`resolve_objects` gives the balls of one run: the world's hand-placed
``objects`` plus, when the world has a ``layout`` section, the generator's balls for
the run's seed. The same world, mission and seed always give the same balls.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from missionkit.sim.world import World, WorldError, WorldObject

if TYPE_CHECKING:
    from missionkit.mission.model import Mission

__all__ = ["resolve_objects"]


def resolve_objects(world: World, mission: Mission | None, seed: int) -> tuple[WorldObject, ...]:
    """The balls of one run: hand-placed ones, then the layout's for ``seed``.

    Raises:
        WorldError: The layout section is invalid for this mission.
    """
    if world.layout is None:
        return world.numbered_objects()
    raise WorldError(f"world {world.name}: layout generators are not available yet")
