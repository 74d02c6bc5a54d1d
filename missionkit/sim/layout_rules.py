"""The settings of a world's ``layout:`` section: one pydantic model per generator.

A world's ``layout`` is kept as a plain mapping by :class:`missionkit.sim.world.World`;
:func:`parse_layout` validates it into :class:`Task2Layout`, :class:`Task3Layout` or
:class:`NoLayout` (``generator: none``) and reports every bad field as a
:class:`~missionkit.sim.world.WorldError` naming the world and the field, e.g.
``world task2_iivc: layout.gate_width_min_m: Input should be greater than 0``.

The generators themselves (and the rules that need the mission) are in
:mod:`missionkit.sim.layout`. Every distance is in metres, every angle in degrees
(``_deg``), as in the rest of the world file.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from missionkit.sim.world import World, WorldError

__all__ = ["GENERATORS", "LayoutSettings", "NoLayout", "Task2Layout", "Task3Layout",
           "parse_layout"]


class _Layout(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class NoLayout(_Layout):
    """``generator: none``: only the world's hand-placed objects (Task 1)."""

    generator: Literal["none"]


class Task2Layout(_Layout):
    """Task 2 (Fig. 15): a start gate, obstacle balls on line A-B, an end gate.

    The line is the first ``follow_line`` action of the mission; the obstacle colour
    and count come from its ``avoid`` actions, the gate colour and accepted widths
    from its ``gate_center`` action. Distances along the line are from A.

    Attributes:
        generator: ``task2``.
        gate_width_min_m: Narrowest gate (distance between the two balls' centres).
        gate_width_max_m: Widest gate.
        gate_margin_m: Room left between the boat on the gate's centre and the
            keep-clear circle of a gate ball: half of ``gate_width_min_m`` must be at
            least the mission's keep-clear clearance of the gate colour plus this.
        gate_offset_max_m: Largest distance of a gate's centre from the line.
        gate_skew_max_deg: Largest angle between a gate and the line's normal.
        start_gate_min_m: Nearest start gate, along the line from A.
        start_gate_max_m: Farthest start gate from A.
        end_gate_min_m: Nearest end gate to B, along the line before B.
        end_gate_max_m: Farthest end gate from B.
        obstacles: Number of obstacle balls; default: one per ``avoid`` action.
        obstacle_offset_max_m: Largest distance of an obstacle ball from the line.
        obstacle_spacing_min_m: Least distance along the line between consecutive
            obstacle balls (room for one action and the recovery onto the line).
        gate_clearance_m: Least distance along the line between a gate and the
            nearest obstacle ball.
        geofence_margin_m: Every ball at least this far inside the mission's geofence.
        ball_size_m: Diameter of every generated ball.
        max_tries: Layouts drawn before giving up (rejection sampling).
    """

    generator: Literal["task2"]
    gate_width_min_m: float = Field(6.0, gt=0.0, le=50.0)
    gate_width_max_m: float = Field(8.0, gt=0.0, le=50.0)
    gate_margin_m: float = Field(1.0, ge=0.0, le=20.0)
    gate_offset_max_m: float = Field(0.5, ge=0.0, le=20.0)
    gate_skew_max_deg: float = Field(10.0, ge=0.0, le=60.0)
    start_gate_min_m: float = Field(15.0, ge=0.0)
    start_gate_max_m: float = Field(25.0, ge=0.0)
    end_gate_min_m: float = Field(15.0, ge=0.0)
    end_gate_max_m: float = Field(25.0, ge=0.0)
    obstacles: int | None = Field(None, ge=0, le=50)
    obstacle_offset_max_m: float = Field(1.0, ge=0.0, le=20.0)
    obstacle_spacing_min_m: float = Field(25.0, ge=0.0)
    gate_clearance_m: float = Field(20.0, ge=0.0)
    geofence_margin_m: float = Field(5.0, ge=0.0)
    ball_size_m: float = Field(0.5, gt=0.0, le=10.0)
    max_tries: int = Field(5000, ge=1, le=1_000_000)


class Task3Layout(_Layout):
    """Task 3 (Fig. 16): yellow and black balls at random in the rescue area.

    The area is the ``area`` polygon of the mission's ``lawnmower`` action, the
    target colour and orbit radius come from its ``orbit`` action, the keep-clear
    clearances from its ``keep_clear`` section.

    Attributes:
        generator: ``task3``.
        targets_min: Fewest balls to rescue (role ``target``, the orbit's colour).
        targets_max: Most balls to rescue.
        hazards_min: Fewest balls to keep clear of (role ``hazard``).
        hazards_max: Most balls to keep clear of.
        hazard_colour: Colour of the hazard balls.
        area_margin_m: Every ball at least this far inside the area's edges.
        min_spacing_m: Least distance between any two balls (hand-placed ones too).
        orbit_margin_m: A ball of a keep-clear colour lies at least orbit radius +
            its clearance + this from every target, so circling the target never
            breaks a keep-clear circle.
        start_clear_m: No ball within this distance of the sweep's start corner.
        geofence_margin_m: Every ball (a target: its orbit circle) at least this far
            inside the mission's geofence.
        ball_size_m: Diameter of every generated ball.
        max_tries: Candidate positions drawn before giving up (rejection sampling).
    """

    generator: Literal["task3"]
    targets_min: int = Field(2, ge=0, le=100)
    targets_max: int = Field(3, ge=0, le=100)
    hazards_min: int = Field(2, ge=0, le=100)
    hazards_max: int = Field(3, ge=0, le=100)
    hazard_colour: str = "black"
    area_margin_m: float = Field(3.0, ge=0.0)
    min_spacing_m: float = Field(8.0, ge=0.0)
    orbit_margin_m: float = Field(2.0, ge=0.0)
    start_clear_m: float = Field(10.0, ge=0.0)
    geofence_margin_m: float = Field(2.0, ge=0.0)
    ball_size_m: float = Field(0.5, gt=0.0, le=10.0)
    max_tries: int = Field(20000, ge=1, le=1_000_000)


LayoutSettings = NoLayout | Task2Layout | Task3Layout

#: The generator names a layout section may give, with their settings models.
GENERATORS: dict[str, type[_Layout]] = {
    "none": NoLayout,
    "task2": Task2Layout,
    "task3": Task3Layout,
}

# (lower field, upper field) pairs that must be ordered.
_RANGES = {
    Task2Layout: (
        ("gate_width_min_m", "gate_width_max_m"),
        ("start_gate_min_m", "start_gate_max_m"),
        ("end_gate_min_m", "end_gate_max_m"),
    ),
    Task3Layout: (("targets_min", "targets_max"), ("hazards_min", "hazards_max")),
}


def parse_layout(world: World) -> LayoutSettings | None:
    """The world's layout settings, validated; None when the world has no layout.

    Raises:
        WorldError: Naming the world and every bad field (``layout.<field>: ...``).
    """
    data: Any = world.layout
    if data is None:
        return None
    where = f"world {world.name}: layout"
    generator = data.get("generator")
    if generator is None:
        raise WorldError(f"{where}.generator: missing (one of {', '.join(GENERATORS)})")
    if not isinstance(generator, str) or generator not in GENERATORS:
        raise WorldError(
            f"{where}.generator: {generator!r} is not one of {', '.join(GENERATORS)}"
        )
    model = GENERATORS[generator]
    try:
        settings = model.model_validate(data)
    except ValidationError as exc:
        problems = []
        for err in exc.errors():
            field = ".".join(str(p) for p in err["loc"])
            problems.append(f"{where}.{field}: {err['msg']}")
        raise WorldError("; ".join(problems)) from None
    for low, high in _RANGES.get(model, ()):
        lo, hi = getattr(settings, low), getattr(settings, high)
        if hi < lo:
            raise WorldError(f"{where}.{high}: {hi} is below {low} ({lo})")
    assert isinstance(settings, (NoLayout, Task2Layout, Task3Layout))
    return settings
