"""What the validator needs to know of action plugins, as a protocol.

The language knows nothing of the engine: the CLI hands the validator a catalog
(``missionkit.engine.registry.Registry``) that satisfies :class:`Catalog`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Protocol

from pydantic import BaseModel

from .declarations import Declaration
from .types import Point


@dataclass(frozen=True, slots=True)
class Finding:
    """A problem a plugin's own check found in its params.

    Attributes:
        field: Path of the param inside the plugin's params (e.g. ``("area", 2)``).
        code: A diagnostic code (usually ``geometry``).
        message: What is wrong.
        hint: How to fix it.
        severity: ``error`` or ``warning``.
    """

    field: tuple[str | int, ...]
    code: str
    message: str
    hint: str = ""
    severity: str = "error"


@dataclass(frozen=True, slots=True)
class CheckContext:
    """Mission-wide facts a plugin check may use."""

    geofence: Sequence[Point] | None = None


class ActionDecl(Protocol):
    """A plugin's declaration: its name, params model, optional check, what it does."""

    @property
    def name(self) -> str: ...

    @property
    def params(self) -> type[BaseModel]: ...

    @property
    def summary(self) -> str: ...

    @property
    def declaration_kinds(self) -> tuple[type[Declaration], ...]:
        """The kinds of :mod:`~missionkit.mission.declarations` it may declare."""
        ...

    def check(self, params: BaseModel, ctx: CheckContext) -> Iterable[Finding]: ...

    def declarations(self, params: BaseModel) -> Sequence[Declaration]:
        """What the action does with these (checked) params; may raise if the plugin is
        broken (the validator reports it)."""
        ...


class Catalog(Protocol):
    """The installed action plugins."""

    def names(self) -> list[str]: ...

    def get(self, name: str) -> ActionDecl | None:
        """The plugin's declaration, loading it if needed; None if absent or broken."""
        ...

    def load_error(self, name: str) -> str | None:
        """Why an installed plugin failed to load, or None."""
        ...
