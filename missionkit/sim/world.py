"""World files: the sea state, sensor settings, perception and balls of a simulated run.

A world never holds the course (that is the mission's). Format::

    name: iivc                # optional, defaults to the file name
    sea_state: iivc           # optional base from missionkit.sim.seastate.SEA_STATES
    description: ...
    current: {speed_mps: 0.1, toward_deg: 60, ...}   # fields override the base's
    wind: {speed_mps: 3, from_deg: 210, ...}
    waves: {roll_rms_deg: 2, ...}
    ins: {heading_sigma_deg: 0.5, latency_s: 0.05, ...}
    perception: {mode: tracks, ...}  # how the boat perceives them (perception_config.py)
    objects:                  # balls in the local frame (north x_m, east y_m)
      - {id: 1, colour: yellow, x_m: 55, y_m: -18, size_m: 0.5, role: target}
    layout: {generator: task3, ...}  # seeded random objects (sim/layout.py), added to objects
    timeline:                 # the operator's events (missionkit.mission.timeline)
      - {at: 60 s, send: pause}
      - {at: 90 s, send: resume}

Each section is merged field by field over the base sea state (or over the defaults,
which are calm). Unknown keys, wrong types and out-of-range values are all reported,
each as ``path:line:col: error [code] field: message``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from missionkit.mission.timeline import OperatorEvent
from missionkit.sim.perception.config import PerceptionSim
from missionkit.sim.seastate import SEA_STATES, SeaState
from missionkit.sim.yamlpos import format_validation_error, read_yaml

__all__ = ["World", "WorldError", "WorldObject", "load_world", "world_from_mapping"]

_SECTIONS = ("current", "wind", "waves", "ins")


class WorldError(ValueError):
    """A world file that cannot be read or does not validate."""


class WorldObject(BaseModel):
    """One ball in the water, in the local frame of the mission's origin.

    Attributes:
        id: Identifier (unique in the world); numbered from 1 in file order when absent.
        colour: Colour name as the perception settings know it (``yellow``, ``black``...).
        x_m: North position.
        y_m: East position.
        size_m: Diameter.
        role: What the ball is for, read by the scorers: ``gate`` (start or end gate),
            ``obstacle``, ``target`` (a ball to circle), ``hazard`` (a ball to avoid),
            or None (scorers then go by colour).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: int | None = None
    colour: str
    x_m: float = Field(allow_inf_nan=False)
    y_m: float = Field(allow_inf_nan=False)
    size_m: float = Field(0.5, gt=0.0, le=10.0)
    role: str | None = None


class World(SeaState):
    """A resolved world: a sea state plus a name, its base, objects and perception.

    Attributes:
        name: World name.
        sea_state: Name of the base sea state, if any.
        objects: Balls in the water, placed by hand.
        perception: How the simulated boat perceives the objects.
        layout: Settings of a seeded random layout (``generator`` plus its fields),
            whose objects are added to ``objects`` for each seed; None for none.
        timeline: The operator's events at their times (a scripted ground station).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = "world"
    sea_state: str | None = None
    objects: tuple[WorldObject, ...] = ()
    perception: PerceptionSim = PerceptionSim()
    layout: dict[str, Any] | None = None
    timeline: tuple[OperatorEvent, ...] = ()

    def numbered_objects(self) -> tuple[WorldObject, ...]:
        """The objects with every missing ``id`` filled in (1, 2, ... in file order)."""
        return tuple(
            o if o.id is not None else o.model_copy(update={"id": i + 1})
            for i, o in enumerate(self.objects)
        )


def world_from_mapping(data: Any, where: str = "<world>", node: Any = None) -> World:
    """Validate a parsed world document, merging it over its base sea state.

    Args:
        data: The parsed YAML document.
        where: Name used in error messages (usually the file path).
        node: The composed YAML tree, for line and column numbers.

    Raises:
        WorldError: Listing every problem found.
    """
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise WorldError(
            f"{where}: error [not-a-mapping] a world file must be a mapping, "
            f"got {type(data).__name__}"
        )
    merged: dict[str, Any] = dict(data)
    base_name = data.get("sea_state")
    if base_name is not None:
        if not isinstance(base_name, str) or base_name not in SEA_STATES:
            known = ", ".join(sorted(SEA_STATES))
            line = ""
            if node is not None:
                for key, _ in node.value:
                    if key.value == "sea_state":
                        line = f":{key.start_mark.line + 1}:{key.start_mark.column + 1}"
            raise WorldError(
                f"{where}{line}: error [unknown-sea-state] sea_state: {base_name!r} is not "
                f"one of {known}"
            )
        base = SEA_STATES[base_name]
        if "description" not in merged:
            merged["description"] = base.description
        for section in _SECTIONS:
            given = data.get(section, {})
            if isinstance(given, dict):
                merged[section] = {**getattr(base, section).model_dump(), **given}
    if merged.get("objects") is None:
        merged.pop("objects", None)
    try:
        return World.model_validate(merged)
    except ValidationError as exc:
        raise WorldError(format_validation_error(where, exc, node)) from None


def load_world(path: str | Path) -> World:
    """Load and validate a world file.

    Args:
        path: The YAML file.

    Raises:
        WorldError: If it is unreadable, not YAML, or invalid (every problem listed).
    """
    path = Path(path)
    data, node = read_yaml(path, WorldError)
    if isinstance(data, dict) and "name" not in data:
        data = {"name": path.stem, **data}
    return world_from_mapping(data, str(path), node)
