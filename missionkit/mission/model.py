"""The shape of a mission file (pydantic specs) and of a validated mission (dataclasses).

The ``*Spec`` models describe what a file may hold, key by key; they are checked
piecewise so one bad state does not hide the problems of the others. The frozen
dataclasses (:class:`Mission`, :class:`State`, :class:`Transition`, actions) are
what the validator hands on: every name resolved, every trigger compiled, every
plugin's params parsed into its own model with the declarations of what it does
(:mod:`missionkit.mission.declarations`), positions in the local frame.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field

from .declarations import Declaration
from .expr import Trigger
from .types import Colour, Duration, Length, Point, Speed

LANGUAGE_VERSIONS = (1,)

PathKey = tuple[str | int, ...]


class _Spec(BaseModel):
    # Strict: `version: true` is not 1, `final: yes` is not true, `"2"` is not 2.
    model_config = ConfigDict(
        extra="forbid", populate_by_name=False, strict=True, allow_inf_nan=False
    )


class OriginSpec(_Spec):
    """The anchor of the local north-east-down frame."""

    lat: float = Field(ge=-90, le=90, description="latitude, WGS-84 degrees")
    lon: float = Field(ge=-180, le=180, description="longitude, WGS-84 degrees")
    alt: float = Field(0.0, description="height above the ellipsoid, metres")


class LimitsSpec(_Spec):
    """Mission-wide limits the engine enforces whatever the state."""

    time: Duration | None = Field(
        None, gt=0, description="mission time limit (sends `time_limit`)"
    )
    geofence: list[Point] | None = Field(
        None, description="polygon the boat must stay inside (sends `geofence`)"
    )


class KeepClearSpec(_Spec):
    """Objects the boat must never approach, whatever the active plan."""

    colour: Colour = Field(description="colour of the tracked objects to keep clear of")
    clearance: Length = Field(3.0, gt=0, description="minimum distance from the object's centre")


class GuidanceSpec(_Spec):
    """Mission defaults for the LOS guidance and PID autopilot (plugins may override)."""

    speed: Speed = Field(1.5, ge=0, description="cruise speed")
    lookahead: Length = Field(
        3.8, gt=0, description="LOS lookahead distance Delta (paper: 3.8 m)"
    )
    kp: float = Field(0.8, ge=0, description="heading PID proportional gain, per radian of error")
    ki: float = Field(0.05, ge=0, description="heading PID integral gain, per radian second")
    kd: float = Field(0.2, ge=0, description="heading PID derivative gain, per radian per second")
    victory_radius: Length = Field(
        5.0, gt=0, description="distance to go at which a leg is done"
    )
    law: Literal["los", "ilos", "alos"] = Field(
        "los", description="plain LOS (Eq. 1), integral LOS or adaptive LOS"
    )
    feedback: Literal["heading", "course"] = Field(
        "heading", description="close the loop on heading (paper) or course over ground"
    )


class TransitionSpec(_Spec):
    """One transition, as written."""

    from_: str | list[str] = Field(alias="from", description="source state(s) or a parent")
    to: str = Field(description="destination state (a parent enters its initial child)")
    when: str | None = Field(None, description="trigger expression, e.g. `y_e < 3 m`")
    on: str | None = Field(None, description="event name, e.g. `start`")
    description: str | None = None

    model_config = ConfigDict(
        extra="forbid", populate_by_name=True, strict=True, allow_inf_nan=False
    )


class StateFields(_Spec):
    """The keys of one state (child states are checked one by one)."""

    description: str = Field(description="what the boat does in this state")
    action: Any = Field(None, description="a plugin, or sequence/selector/parallel")
    on_enter: Any = Field(None, description="action run once on entry")
    on_exit: Any = Field(None, description="action run once on exit")
    initial: str | None = Field(None, description="first child state (parent states)")
    states: dict[str, Any] | None = Field(None, description="child states")
    final: bool = Field(False, description="the mission ends here (no way out expected)")


class MissionFields(_Spec):
    """The top-level keys of a mission file (states and transitions checked one by one)."""

    version: int = Field(description="language version; this missionkit reads 1")
    mission: str = Field(description="mission name")
    description: str = Field(description="what the mission is for")
    origin: OriginSpec
    params: dict[str, Any] = Field(default_factory=dict)
    guidance: GuidanceSpec = Field(default_factory=GuidanceSpec)
    limits: LimitsSpec = Field(default_factory=LimitsSpec)
    keep_clear: list[KeepClearSpec] = Field(default_factory=list)
    initial: str
    fault: str | None = Field(None, description="state to enter when an action raises")
    states: dict[str, Any]
    transitions: list[Any] = Field(default_factory=list)


# --- the validated mission ------------------------------------------------------


@dataclass(frozen=True)
class PluginAction:
    """A leaf action: one plugin with its parsed params and what it declares it does.

    Attributes:
        plugin: The plugin's name.
        params: Its params, parsed into the plugin's own model.
        path: Where the params are in the file.
        declarations: What the plugin declared for these params (its ``declares``).
    """

    plugin: str
    params: BaseModel
    path: PathKey = ()
    declarations: tuple[Declaration, ...] = ()


@dataclass(frozen=True)
class CompositeAction:
    """A behaviour-tree composite over child actions."""

    kind: Literal["sequence", "selector", "parallel"]
    children: tuple[Action, ...]
    policy: Literal["all", "one"] = "all"
    memory: bool = True
    path: PathKey = ()


Action = PluginAction | CompositeAction

D = TypeVar("D", bound=Declaration)


def plugin_leaves(action: Action | None) -> Iterator[PluginAction]:
    """Every plugin leaf of an action, depth first in file order."""
    if action is None:
        return
    if isinstance(action, PluginAction):
        yield action
        return
    for child in action.children:
        yield from plugin_leaves(child)


@dataclass(frozen=True)
class State:
    """One state, with its place in the hierarchy."""

    name: str
    description: str
    action: Action | None = None
    on_enter: Action | None = None
    on_exit: Action | None = None
    parent: str | None = None
    children: tuple[str, ...] = ()
    initial: str | None = None
    final: bool = False
    path: PathKey = ()


@dataclass(frozen=True)
class Transition:
    """One transition with its trigger compiled (or its event named)."""

    index: int
    sources: tuple[str, ...]
    dest: str
    trigger: Trigger | None = None
    event: str | None = None
    description: str = ""

    @property
    def label(self) -> str:
        if self.event is not None:
            return self.event
        return self.trigger.display if self.trigger is not None else ""


@dataclass(frozen=True)
class Mission:
    """A validated mission, ready for the engine."""

    name: str
    description: str
    version: int
    origin: OriginSpec
    params: dict[str, Any]
    guidance: GuidanceSpec
    limits: LimitsSpec
    keep_clear: tuple[KeepClearSpec, ...]
    initial: str
    fault: str | None
    states: dict[str, State]
    transitions: tuple[Transition, ...]
    source: str = ""
    top_level: tuple[str, ...] = field(default_factory=tuple)

    def ancestors(self, name: str) -> list[str]:
        """The state's parents, innermost first."""
        out = []
        parent = self.states[name].parent
        while parent is not None:
            out.append(parent)
            parent = self.states[parent].parent
        return out

    def declared(self, kind: type[D]) -> list[tuple[str, D]]:
        """``(state name, declaration)`` of every declaration of ``kind``, in file order.

        Every plugin action of every state counts (its ``action``, then ``on_enter``,
        then ``on_exit``); states come in the order of :attr:`states`. Subclasses of
        ``kind`` count as ``kind``.
        """
        out: list[tuple[str, D]] = []
        for name, state in self.states.items():
            for action in (state.action, state.on_enter, state.on_exit):
                for leaf in plugin_leaves(action):
                    out.extend((name, d) for d in leaf.declarations if isinstance(d, kind))
        return out

    def leaf_of(self, name: str) -> str:
        """The leaf entered when ``name`` is entered (following initial children)."""
        while self.states[name].children:
            name = self.states[name].initial or self.states[name].children[0]
        return name


__all__ = [
    "LANGUAGE_VERSIONS",
    "Action",
    "CompositeAction",
    "GuidanceSpec",
    "KeepClearSpec",
    "LimitsSpec",
    "Mission",
    "MissionFields",
    "OriginSpec",
    "PluginAction",
    "State",
    "StateFields",
    "Transition",
    "TransitionSpec",
    "plugin_leaves",
]
