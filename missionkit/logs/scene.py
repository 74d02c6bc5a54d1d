"""The ``/scene`` channel of a simulated run: the balls, the tracks and the followed path.

Each update is a whole ``foxglove.SceneUpdate`` in the ``local`` frame (it deletes
everything, then draws): the world's balls as opaque spheres of their size
(``world/<id>``), the tracks as translucent spheres with ``#id colour`` text
(``track/<id>``), and the followed path as a line with its waypoints (``path``).
:class:`SceneUpdates` decides when one is due: at once when the path or the set of
tracks changes, at most every :data:`SCENE_PERIOD_S` when tracks only move.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from missionkit.links.liveview import colour_rgba

if TYPE_CHECKING:
    from missionkit.perception.types import TrackedObject

__all__ = ["SCENE_PERIOD_S", "SceneUpdates"]

#: Least time between two ``/scene`` updates while tracks only move.
SCENE_PERIOD_S = 0.5

Path = tuple[tuple[float, float], ...]


class SceneUpdates:
    """When the scene is due, and its message.

    Args:
        objects: The run's balls (``x_m``, ``y_m``, ``size_m``, ``colour``, ``id``).
    """

    def __init__(self, objects: Sequence[Any]) -> None:
        self.objects = tuple(objects)
        self._key: object = None
        self._t_s = -math.inf
        self._moved: tuple[Any, ...] = ()

    def update(self, t_s: float, ns: int, path: Path | None,
               tracks: Sequence[TrackedObject]) -> Any:
        """The ``SceneUpdate`` of a tick, or None when the last one still shows it.

        Args:
            t_s: Run clock of the tick.
            ns: Its log time.
            path: Waypoints of the followed path, None when no path is followed.
            tracks: The tick's tracks.
        """
        ids = (path, tuple((o.id, o.colour, o.confirmed) for o in tracks))
        if ids == self._key:
            if t_s - self._t_s < SCENE_PERIOD_S:
                return None
            moved = tuple((o.x_m, o.y_m, o.size_m) for o in tracks)
            if moved == self._moved:
                return None
        self._key = ids
        self._t_s = t_s
        self._moved = tuple((o.x_m, o.y_m, o.size_m) for o in tracks)
        return self._message(ns, path, tracks)

    def _message(self, ns: int, path: Path | None, tracks: Sequence[TrackedObject]) -> Any:
        from foxglove.messages import (
            Color,
            LinePrimitive,
            Point3,
            Pose,
            SceneEntity,
            SceneEntityDeletion,
            SceneEntityDeletionType,
            SceneUpdate,
            SpherePrimitive,
            TextPrimitive,
            Timestamp,
            Vector3,
        )

        stamp = Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)

        def color(rgba: tuple[float, float, float, float]) -> Any:
            return Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])

        def sphere(x: float, y: float, size: float, rgba: Any) -> Any:
            return SpherePrimitive(pose=Pose(position=Vector3(x=x, y=y, z=0.0)),
                                   size=Vector3(x=size, y=size, z=size), color=color(rgba))

        entities = []
        for i, o in enumerate(self.objects):
            oid = o.id if o.id is not None else i + 1
            entities.append(SceneEntity(timestamp=stamp, frame_id="local", id=f"world/{oid}",
                                        spheres=[sphere(o.x_m, o.y_m, o.size_m,
                                                        colour_rgba(o.colour))]))
        white = color((1.0, 1.0, 1.0, 1.0))
        for o in tracks:
            size = o.size_m if math.isfinite(o.size_m) and o.size_m > 0 else 0.5
            r, g, b, _a = colour_rgba(o.colour)
            label = TextPrimitive(pose=Pose(position=Vector3(x=o.x_m, y=o.y_m, z=-size - 0.3)),
                                  billboard=True, font_size=14.0, scale_invariant=True,
                                  color=white, text=f"#{o.id} {o.colour or '?'}")
            entities.append(SceneEntity(
                timestamp=stamp, frame_id="local", id=f"track/{o.id}",
                spheres=[sphere(o.x_m, o.y_m, size * 1.6, (r, g, b, 0.35))], texts=[label]))
        if path is not None:
            points = [Point3(x=x, y=y, z=0.0) for x, y in path]
            entities.append(SceneEntity(
                timestamp=stamp, frame_id="local", id="path",
                lines=[LinePrimitive(thickness=0.15, points=points,
                                     color=color((0.9, 0.9, 0.9, 0.8)))],
                spheres=[sphere(x, y, 0.4, (0.95, 0.85, 0.1, 0.9)) for x, y in path]))
        everything = SceneEntityDeletion(timestamp=stamp, type=SceneEntityDeletionType.All)
        return SceneUpdate(deletions=[everything], entities=entities)
