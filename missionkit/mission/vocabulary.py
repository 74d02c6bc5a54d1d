"""The trigger vocabulary: every name, function, colour, status and event a mission can use.

This one table is read by the validator (names, dimensions, did-you-mean), by the
docs (``missionkit vocabulary`` and docs/missions.md are generated from it) and by
the engine (which must provide a value for each name and function, see
``missionkit.engine.world``). Adding a word here is the whole of teaching the
language a new word; the engine's contract test fails until the engine serves it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .units import Dimension

ArgKind = Literal["colour", "status", "count", "none"]


@dataclass(frozen=True, slots=True)
class Name:
    """A value a trigger can read.

    Attributes:
        name: The word in the expression.
        dimension: Its dimension (``bool`` for conditions).
        doc: Its exact meaning, for the docs and for engine authors.
    """

    name: str
    dimension: Dimension
    doc: str


@dataclass(frozen=True, slots=True)
class Function:
    """A function a trigger can call with one argument.

    Attributes:
        name: The word in the expression.
        arg: What the argument is: a colour, a status, or a count (a waypoint number).
        dimension: The dimension of the result.
        doc: Its exact meaning.
    """

    name: str
    arg: ArgKind
    dimension: Dimension
    doc: str


NAMES: dict[str, Name] = {
    n.name: n
    for n in (
        Name(
            "y_e",
            "length",
            "Absolute cross-track error to the active leg of the active plan: the distance "
            "from the boat to the leg's straight line, whichever side, as guidance computed "
            "it at its last step on the plan. Unknown (so every comparison is false) while no "
            "plan is active or guidance is not on it (a keep-clear detour, an override).",
        ),
        Name(
            "x_e",
            "length",
            "Distance still to go along the active leg to its end waypoint (the x_e of the "
            "paper's Algorithms 1-2), as guidance computed it; negative once the boat is past "
            "the end waypoint. Unknown when `y_e` is.",
        ),
        Name(
            "d_ball",
            "length",
            "Distance to the target ball: the nearest tracked, not yet rescued ball of the "
            "colour the active state's action declares it works on (approach, orbit, avoid, "
            "gate). Unknown when there is no such track.",
        ),
        Name("d_wp", "length", "Distance from the boat to the active waypoint."),
        Name("t_state", "time", "Time since the active state was entered."),
        Name("t_mission", "time", "Time since the mission was started."),
        Name("speed", "speed", "Speed over ground."),
        Name(
            "heading_error",
            "angle",
            "Absolute difference between the desired and the measured heading, in [0, 180] deg.",
        ),
        Name("leg", "count", "Number (1-based) of the active leg of the active plan."),
        Name(
            "path_done",
            "bool",
            "The active plan's last waypoint has been reached (for a lawn-mower sweep: its "
            "last corner, the paper's `Arrive H`, and then the parts of its area a detour "
            "or a cut corner left unseen).",
        ),
        Name(
            "done",
            "bool",
            "The active state's action has finished with success (a gate crossed, an orbit "
            "closed, a point reached).",
        ),
        Name("failed", "bool", "The active state's action has finished with failure."),
    )
}

FUNCTIONS: dict[str, Function] = {
    f.name: f
    for f in (
        Function(
            "seen",
            "colour",
            "bool",
            "A confirmed track of this colour exists and has not been rescued or passed; "
            "a track predicted through a short dropout still counts.",
        ),
        Function(
            "lost",
            "colour",
            "time",
            "Time since the target track of this colour was last really detected (not "
            "predicted). Unknown when there is no such track, so `lost(c) > 2 s` is false then.",
        ),
        Function(
            "dist",
            "colour",
            "length",
            "Distance to the nearest confirmed, not yet rescued or passed track of this colour.",
        ),
        Function(
            "tracked",
            "colour",
            "count",
            "Number of confirmed tracks of this colour that are not yet rescued or passed.",
        ),
        Function(
            "arrived",
            "count",
            "bool",
            "Waypoint n (1-based) of the active plan has been reached (`arrived(5)` is the "
            "paper's `Arrive waypoint 5` on a 5-point orbit).",
        ),
        Function(
            "count",
            "status",
            "count",
            "Number of tracked objects with this status this mission (e.g. `count(rescued)`).",
        ),
    )
}

#: Colours the perception pipeline knows (its HSV thresholds live in the vessel's
#: perception config).
COLOURS: tuple[str, ...] = ("yellow", "red", "black", "green", "blue", "white", "orange")

#: Statuses the engine gives tracked objects.
STATUSES: dict[str, str] = {
    "rescued": "circled by an orbit action (Task 3's drowning person rescued)",
    "passed": "passed by an avoid or gate_center action",
    "visited": "reached by an approach or goto action",
}

#: Events the engine sends through the machine; transitions take them with `on:`.
EVENTS: dict[str, str] = {
    "start": "the ground station's start command (MAV_CMD_MISSION_START)",
    "abort": "the ground station's abort command",
    "pause": "the ground station's pause command (MAV_CMD_DO_PAUSE_CONTINUE 0)",
    "resume": "the ground station's resume command (MAV_CMD_DO_PAUSE_CONTINUE 1); also "
              "ends a `return` the mission had no transition for",
    "return": "the ground station's return (MAV_CMD_NAV_RETURN_TO_LAUNCH, mode RTL); with "
              "no transition for it the boat goes home (where it had its first fix, or "
              "where the operator set it) and holds there",
    "time_limit": "the mission's `limits.time` has run out",
    "geofence": "the boat has left the mission's `limits.geofence`",
    "fault": "an action plugin raised, or a sensor went stale",
}
