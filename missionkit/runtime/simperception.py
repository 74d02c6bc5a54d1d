"""What the simulated boat perceives: the world's balls turned into tracks each tick.

:func:`make_perception` builds the model a world's ``perception:`` section asks for
(:mod:`missionkit.sim.perception_config`). The closed loop
(:func:`~missionkit.runtime.simrun.run_simulation`) calls
:meth:`SimPerception.tracks` once per control tick with the true vessel state and the
INS solution; the model returns the tracks the engine's world model gets.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any, Protocol

from missionkit.guidance.state import NavState
from missionkit.perception.types import TrackedObject
from missionkit.sim.params import VesselParams
from missionkit.sim.vessel import VesselState
from missionkit.sim.world import World, WorldObject

__all__ = ["PerfectPerception", "SimPerception", "make_perception"]


class SimPerception(Protocol):
    """A perception model of the closed loop.

    Attributes:
        frames: Sensor outputs produced in the last :meth:`tracks` call, by name
            (``camera``: BGR image, ``lidar``: N x 3 points), for the run log; empty
            when the model renders nothing.
    """

    frames: dict[str, Any]

    def tracks(self, t_s: float, truth: VesselState, nav: NavState | None
               ) -> Sequence[TrackedObject]:
        """The tracks at ``t_s`` (the engine's world model gets exactly these)."""
        ...


class PerfectPerception:
    """Every ball within ``range_m`` of the true position as a perfect, confirmed track."""

    def __init__(self, objects: Sequence[WorldObject], range_m: float) -> None:
        self._tracks = [
            TrackedObject(int(o.id if o.id is not None else i + 1), o.colour, o.x_m, o.y_m,
                          sigma_m=0.05, size_m=o.size_m)
            for i, o in enumerate(objects)
        ]
        self.range_m = range_m
        self.frames: dict[str, Any] = {}

    def tracks(self, t_s: float, truth: VesselState, nav: NavState | None
               ) -> list[TrackedObject]:
        x, y, r = truth.x_m, truth.y_m, self.range_m
        return [replace(o, last_detection_t_s=t_s) for o in self._tracks
                if math.hypot(o.x_m - x, o.y_m - y) < r]


def make_perception(world: World, objects: Sequence[WorldObject], vessel: VesselParams,
                    vessel_path: str | None, seed: int) -> SimPerception:
    """The perception model of ``world.perception`` for one run.

    Args:
        world: The world (its ``perception`` section).
        objects: The run's balls (:func:`missionkit.sim.layout.resolve_objects`).
        vessel: The vessel (its sensor mounting, for ``sensors``).
        vessel_path: The vessel file, whose perception settings ``sensors`` reads.
        seed: The run's seed (the model derives its own random streams from it).
    """
    cfg = world.perception
    if cfg.mode == "perfect":
        return PerfectPerception(objects, cfg.range_m)
    raise NotImplementedError(f"perception mode {cfg.mode!r} is not available yet")
