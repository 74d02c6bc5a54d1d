"""The plugin API: how an action plugin declares itself.

A plugin module exposes one :class:`ActionSpec` (conventionally named ``ACTION``)
and registers it under the ``missionkit.actions`` entry-point group::

    [project.entry-points."missionkit.actions"]
    sweep_spiral = "my_pkg.spiral:ACTION"

The declaration is data first: the name, a typed params model (units, defaults,
docs), what the action needs from the world, an optional check of the params
against the mission (geometry), and what the action does for the rest of the
framework (``declares``: the area it sweeps, the course it follows, the balls it
circles; kinds in :mod:`missionkit.mission.declarations`, re-exported here).
Validation, ``missionkit plugins`` and the JSON Schema come from it; the layout
generator and the scorers read the declarations the validator attached to the
mission. The behaviour (a py_trees behaviour class) may be given as
the class itself or as ``"module:Class"``, imported only when a mission runs, so
validating a mission never imports a plugin's heavy dependencies.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel

from missionkit.mission.catalog import CheckContext, Finding
from missionkit.mission.declarations import (
    ApproachesTargets,
    CirclesTargets,
    Declaration,
    FollowsCourse,
    PassesGate,
    PassesObject,
    SweepsArea,
    TakesUploadedWaypoints,
)
from missionkit.mission.types import (
    Angle,
    Colour,
    Duration,
    Length,
    Params,
    Point,
    Speed,
    TurnRate,
)

#: What an action may need from the world model.
Need = Literal["nav", "plan", "tracks"]

Checker = Callable[[Any, CheckContext], Iterable[Finding]]
#: ``(params) -> declarations``: what the action does with these params.
Declarer = Callable[[Any], Iterable[Declaration]]


@dataclass(frozen=True)
class ActionSpec:
    """The declaration of one action plugin.

    Attributes:
        name: The name missions use (``lawnmower``); a Python identifier.
        params: The pydantic model of its params (subclass :class:`Params`).
        summary: One line for ``missionkit plugins`` and the docs.
        needs: What it reads from the world model.
        behaviour: The behaviour class, or ``"module:Class"`` to import lazily.
        checker: Optional ``(params, ctx) -> findings`` for checks beyond types.
        declares: Optional ``(params) -> declarations``: what the action does, for the
            layout generator, the scorers and the onboard runtime. Called only on
            params that passed the checks.
        declaration_kinds: The kinds ``declares`` may return (given with it), so
            ``missionkit plugins`` can say what the plugin declares without params.

    Raises:
        TypeError: ``declares`` without ``declaration_kinds`` (or the reverse), or a
            kind that is not a :class:`Declaration` subclass.
    """

    name: str
    params: type[BaseModel]
    summary: str
    needs: tuple[Need, ...] = ()
    behaviour: type | str | None = None
    checker: Checker | None = None
    declares: Declarer | None = None
    declaration_kinds: tuple[type[Declaration], ...] = ()

    def __post_init__(self) -> None:
        kinds = self.declaration_kinds
        if not isinstance(kinds, tuple) or not all(
            isinstance(k, type) and issubclass(k, Declaration) for k in kinds
        ):
            raise TypeError(
                f"action plugin `{self.name}`: declaration_kinds must be a tuple of "
                f"Declaration subclasses, got {kinds!r}"
            )
        if (self.declares is None) != (not kinds):
            raise TypeError(
                f"action plugin `{self.name}`: give `declares` and `declaration_kinds` "
                "together (the kinds say what `declares` may return)"
            )

    def check(self, params: BaseModel, ctx: CheckContext) -> Iterable[Finding]:
        """Run the plugin's own checks on validated params."""
        if self.checker is None:
            return ()
        return self.checker(params, ctx)

    def declarations(self, params: BaseModel) -> tuple[Declaration, ...]:
        """What the action does with these params (none without ``declares``).

        Raises:
            TypeError: ``declares`` returned something that is not one of its
                ``declaration_kinds``.
            Exception: Whatever ``declares`` raises (the validator reports it).
        """
        if self.declares is None:
            return ()
        out = tuple(self.declares(params))
        for item in out:
            if not isinstance(item, self.declaration_kinds):
                kinds = ", ".join(k.__name__ for k in self.declaration_kinds)
                raise TypeError(
                    f"declares returned a {type(item).__name__}, not one of its "
                    f"declaration_kinds ({kinds})"
                )
        return out

    def behaviour_class(self) -> type:
        """The behaviour class, importing it if it was named by string.

        Raises:
            LookupError: If the plugin declares no behaviour or it cannot be imported.
        """
        if self.behaviour is None:
            raise LookupError(f"action plugin `{self.name}` declares no behaviour")
        if isinstance(self.behaviour, str):
            module, _, attr = self.behaviour.partition(":")
            try:
                cls: type = getattr(importlib.import_module(module), attr)
                return cls
            except (ImportError, AttributeError) as exc:
                raise LookupError(
                    f"action plugin `{self.name}`: cannot import {self.behaviour}: {exc}"
                ) from exc
        return self.behaviour


__all__ = [
    "ActionSpec",
    "Angle",
    "ApproachesTargets",
    "CheckContext",
    "CirclesTargets",
    "Colour",
    "Declaration",
    "Declarer",
    "Duration",
    "Finding",
    "FollowsCourse",
    "Length",
    "Need",
    "Params",
    "PassesGate",
    "PassesObject",
    "Point",
    "Speed",
    "SweepsArea",
    "TakesUploadedWaypoints",
    "TurnRate",
]
