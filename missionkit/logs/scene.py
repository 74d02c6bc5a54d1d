"""The ``/scene`` channel of a simulated run: the balls, the tracks and the followed path.

Each update is a whole ``foxglove.SceneUpdate`` in the ``local`` frame (it deletes
everything, then draws): the world's balls as opaque spheres of their size
(``world/<id>``), the tracks as translucent spheres with ``#id colour`` text
(``track/<id>``), and the followed path as a line with its waypoints (``path``).
:class:`SceneUpdates` decides when one is due: when what it shows differs from the
last update (the path, the set of tracks, a track's position or size), at most every
:data:`SCENE_PERIOD_S` of simulated time, so a change shows within that period.

The messages are packed by hand against the field numbers of Foxglove's schemas (the
SDK's schema goes in the file): building one as SDK objects cost some 100 us, more than
the rest of a tick's log. What does not move (the balls, the path) is packed once.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from missionkit.links.liveview import colour_rgba
from missionkit.logs.wire import pb_bytes, pb_timestamp, varint

if TYPE_CHECKING:
    from missionkit.perception.types import TrackedObject

__all__ = ["SCENE_PERIOD_S", "SceneUpdates"]

#: Least simulated time between two ``/scene`` updates.
SCENE_PERIOD_S = 0.5

Path = tuple[tuple[float, float], ...]


class SceneUpdates:
    """When the scene is due, and its message.

    Args:
        objects: The run's balls (``x_m``, ``y_m``, ``size_m``, ``colour``, ``id``).
    """

    def __init__(self, objects: Sequence[Any]) -> None:
        self.objects = tuple(objects)
        # everything of an entity but its timestamp, for what does not move
        self._world = tuple(
            _world_tail(f"world/{o.id if o.id is not None else i + 1}", o.x_m, o.y_m, o.size_m,
                        o.colour) for i, o in enumerate(self.objects))
        self._track_looks: dict[tuple[int, str | None], tuple[bytes, Any, bytes, bytes]] = {}
        self._path: Path | None = None
        self._path_tail = b""
        self._shown: object = None
        self._t_s = -math.inf

    def update(self, t_s: float, ns: int, path: Path | None,
               tracks: Sequence[TrackedObject]) -> bytes | None:
        """The ``SceneUpdate`` of a tick (protobuf), or None when none is due.

        Args:
            t_s: Run clock of the tick.
            ns: Its log time.
            path: Waypoints of the followed path, None when no path is followed.
            tracks: The tick's tracks.
        """
        if t_s - self._t_s < SCENE_PERIOD_S:
            return None
        shown = (path, tuple((o.id, o.colour, o.x_m, o.y_m, o.size_m) for o in tracks))
        if shown == self._shown:
            return None
        self._shown = shown
        self._t_s = t_s
        return self._message(ns, path, tracks)

    def _message(self, ns: int, path: Path | None, tracks: Sequence[TrackedObject]) -> bytes:
        stamp = pb_timestamp(ns)
        stamp_field = b"\x0a" + varint(len(stamp)) + stamp
        parts = [pb_bytes(1, stamp_field + _DELETE_ALL)]  # deletions
        parts += [_entity(stamp_field, tail) for tail in self._world]
        for o in tracks:
            key = (o.id, o.colour)
            look = self._track_looks.get(key)
            if look is None:
                if len(self._track_looks) > 1024:
                    self._track_looks.clear()
                look = self._track_looks[key] = _track_look(o.id, o.colour)
            head, rgba, label_head, text = look
            size = o.size_m if math.isfinite(o.size_m) and o.size_m > 0 else 0.5
            parts.append(_entity(stamp_field, b"".join((
                head, _sphere(o.x_m, o.y_m, size * 1.6, rgba), label_head,
                _LABEL_POSE.pack(_LABEL_POSE_HEAD, o.x_m, 0x11, o.y_m, 0x19, -size - 0.3),
                text))))
        if path is not None:
            if path != self._path:
                self._path, self._path_tail = path, _path_tail(path)
            parts.append(_entity(stamp_field, self._path_tail))
        return b"".join(parts)


_V3 = struct.Struct("<BdBdBd")
_RGBA = struct.Struct("<BdBdBdBd")
_LOCAL = pb_bytes(2, b"local")  # SceneEntity.frame_id
_DELETE_ALL = b"\x10\x01"  # SceneEntityDeletion.type = ALL
# TextPrimitive: billboard 2, font_size 3, scale_invariant 4, colour 5 (white)
_TEXT_HEAD = (b"\x10\x01" + b"\x19" + struct.pack("<d", 14.0) + b"\x20\x01"
              + pb_bytes(5, _RGBA.pack(0x09, 1.0, 0x11, 1.0, 0x19, 1.0, 0x21, 1.0)))
_PATH_COLOUR = (0.9, 0.9, 0.9, 0.8)
_WAYPOINT_COLOUR = (0.95, 0.85, 0.1, 0.9)


# a TextPrimitive's pose (field 1: position 1)
_LABEL_POSE = struct.Struct("<5sdBdBd")
_LABEL_POSE_HEAD = b"\x0a\x1d\x0a\x1b\x09"


def _track_look(track_id: int, colour: str | None) -> tuple[bytes, Any, bytes, bytes]:
    """What a track's entity keeps while its colour does: frame and id, sphere colour,
    the label's framing and fields up to its pose, and its text field."""
    r, g, b, _a = colour_rgba(colour)
    text = pb_bytes(6, f"#{track_id} {colour or '?'}".encode())
    label_head = (b"\x6a" + varint(len(_TEXT_HEAD) + _LABEL_POSE.size + len(text))
                  + _TEXT_HEAD)
    return (_LOCAL + pb_bytes(3, f"track/{track_id}".encode()), (r, g, b, 0.35), label_head,
            text)


# SpherePrimitive (field 9 of SceneEntity, 98 bytes): pose 1 (position 1), size 2, colour 3
_SPHERE = struct.Struct("<7sdBdBd3sdBdBd3sdBdBdBd")
_SPHERE_HEAD = b"\x4a\x62" + b"\x0a\x1d" + b"\x0a\x1b" + b"\x09"
_SIZE_HEAD = b"\x12\x1b\x09"
_COLOUR_HEAD = b"\x1a\x24\x09"


def _sphere(x: float, y: float, size: float, rgba: tuple[float, float, float, float]) -> bytes:
    """A ``SpherePrimitive`` field (9) of a ``SceneEntity``."""
    r, g, b, a = rgba
    return _SPHERE.pack(_SPHERE_HEAD, x, 0x11, y, 0x19, 0.0, _SIZE_HEAD, size, 0x11, size,
                        0x19, size, _COLOUR_HEAD, r, 0x11, g, 0x19, b, 0x21, a)


def _entity(stamp_field: bytes, tail: bytes) -> bytes:
    """A ``SceneEntity`` field (2) of a ``SceneUpdate``: its timestamp, then the rest."""
    return pb_bytes(2, stamp_field + tail)


def _world_tail(entity_id: str, x: float, y: float, size: float, colour: str | None) -> bytes:
    return _LOCAL + pb_bytes(3, entity_id.encode()) + _sphere(x, y, size, colour_rgba(colour))


def _path_tail(path: Path) -> bytes:
    r, g, b, a = _PATH_COLOUR
    points = b"".join(pb_bytes(5, _V3.pack(0x09, x, 0x11, y, 0x19, 0.0)) for x, y in path)
    line = pb_bytes(11, b"\x19" + struct.pack("<d", 0.15) + points  # thickness 3, points 5
                    + b"\x32\x24" + _RGBA.pack(0x09, r, 0x11, g, 0x19, b, 0x21, a))
    return (_LOCAL + pb_bytes(3, b"path") + line
            + b"".join(_sphere(x, y, 0.4, _WAYPOINT_COLOUR) for x, y in path))
