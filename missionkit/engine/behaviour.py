"""The base class of action behaviours: py_trees behaviours that never raise and never block.

A plugin's behaviour subclasses :class:`ActionBehaviour` and fills in three hooks,
following the py_trees lifecycle (configuration in ``__init__``, just-in-time checks
in ``initialise()``, a non-blocking ``update()``):

- ``start()``: the action begins (state entered); plan what is needed.
- ``step() -> Status``: one tick; write a guidance request with ``self.request(...)``.
- ``end(status)``: the action ends (finished, or its state left).
- ``retuned()``: the mission's guidance defaults (cruise speed, victory radius) were
  changed live by the operator; rebuild what was built from them (a request). The
  plan's progress is kept by guidance, so a rebuilt request goes on from the same leg.

The base class wraps each hook: an exception stops the boat (the engine hands a
zero-thrust request), is recorded with the plugin's name and the state, and the
behaviour fails. It also sets ``feedback_message`` whenever a hook leaves it empty.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import py_trees
from py_trees.common import Access, Status

from missionkit.guidance.requests import GuidanceRequest
from missionkit.mission.model import GuidanceSpec

from .world import WorldModel

#: Blackboard keys, declared once. Every behaviour reads `world` and writes
#: `request`; the plugin's `needs` add write access to `plans` and `target`.
KEYS: dict[str, str] = {
    "world": "the world model: navigation, tracks, statuses, plans, clock",
    "request": "the guidance request of this tick",
    "plans": "plans with their progress, shared across states",
    "target": "the target track the state works on",
}
_NEED_KEYS = {"plan": ("plans",), "tracks": ("target",), "nav": ()}


@dataclass(frozen=True)
class Fault:
    """An exception raised by a plugin, as the engine records it."""

    t_s: float
    plugin: str
    state: str
    error: str
    detail: str


@dataclass
class ActionContext:
    """What every behaviour of one engine shares."""

    namespace: str
    guidance: GuidanceSpec
    report_fault: Callable[[ActionBehaviour, BaseException], None]
    state: str = ""
    #: Bumped each time ``guidance`` is changed live (:meth:`Engine.set_guidance`).
    revision: int = 0


class ActionBehaviour(py_trees.behaviour.Behaviour):
    """Base of every action plugin's behaviour.

    Args:
        plugin: The plugin's name (e.g. ``orbit``).
        params: The plugin's parsed params.
        ctx: The engine's shared context.
        needs: What the plugin reads from the world (its spec's ``needs``).
    """

    def __init__(
        self, plugin: str, params: Any, ctx: ActionContext, needs: tuple[str, ...] = ()
    ) -> None:
        super().__init__(name=plugin)
        self.plugin = plugin
        self.params = params
        self.ctx = ctx
        self.state = ctx.state
        self.bb = self.attach_blackboard_client(
            name=f"{plugin}@{ctx.state}", namespace=ctx.namespace
        )
        self.bb.register_key("world", access=Access.READ)
        self.bb.register_key("request", access=Access.WRITE)
        for need in needs:
            for key in _NEED_KEYS.get(need, ()):
                self.bb.register_key(key, access=Access.WRITE)

    # -- helpers for plugins ---------------------------------------------------------------

    @property
    def world(self) -> WorldModel:
        world: WorldModel = self.bb.world
        return world

    def request(self, req: GuidanceRequest) -> None:
        """Hand guidance the request of this tick."""
        self.bb.request = req

    def param_or_default(self, name: str) -> float:
        """A param that falls back to the mission's `guidance` default when None."""
        value = getattr(self.params, name, None)
        if value is None:
            value = getattr(self.ctx.guidance, name)
        return float(value)

    # -- hooks for plugins ---------------------------------------------------------------

    def start(self) -> None:
        """The action begins."""

    def step(self) -> Status:
        """One tick; return RUNNING, SUCCESS or FAILURE (every subclass overrides it)."""
        return Status.FAILURE

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if cls.step is ActionBehaviour.step:
            raise TypeError(f"action behaviour {cls.__name__} must define step()")
        for name in ("initialise", "update", "terminate", "stop", "tick"):
            if name in cls.__dict__:
                raise TypeError(
                    f"action behaviour {cls.__name__} overrides py_trees' {name}(); "
                    "use the hooks start(), step() and end() instead"
                )

    def end(self, new_status: Status) -> None:
        """The action ends with ``new_status`` (INVALID when its state was left)."""

    def retuned(self) -> None:
        """The mission's guidance defaults changed while the action runs (see above)."""

    # -- the py_trees lifecycle, guarded ------------------------------------------------

    def initialise(self) -> None:
        self._faulted = False
        self._revision = self.ctx.revision
        self.feedback_message = ""
        self._guard(self.start)
        if not self.feedback_message:
            self.feedback_message = "started"

    def update(self) -> Status:
        if self._faulted:
            return Status.FAILURE
        status: Status = Status.FAILURE
        try:
            if self._revision != self.ctx.revision:
                self._revision = self.ctx.revision
                self.retuned()
            status = self.step()
        except Exception as exc:
            self._fault(exc)
            return Status.FAILURE
        if not self.feedback_message:
            self.feedback_message = status.value
        return status

    def terminate(self, new_status: Status) -> None:
        self._guard(lambda: self.end(new_status))

    _faulted = False
    _revision = 0

    def _guard(self, hook: Callable[[], None]) -> None:
        try:
            hook()
        except Exception as exc:
            self._fault(exc)

    def _fault(self, exc: BaseException) -> None:
        self._faulted = True
        self.feedback_message = f"raised {type(exc).__name__}: {exc}"
        self.ctx.report_fault(self, exc)


def describe_exception(exc: BaseException) -> str:
    """The last frames of an exception, for the fault record."""
    return "".join(traceback.format_exception(type(exc), exc, exc.__traceback__, limit=-3))
