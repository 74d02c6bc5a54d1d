"""The contract every action plugin must keep, as reusable checks.

A plugin author runs them on their own plugin, from the command line
(``missionkit plugins --check NAME``) or from Python (``check_plugin_contract(spec)``
returns a :class:`ContractReport` and raises :class:`ContractError` on the first
broken clause; ``run_plugin_contract(spec)`` returns the report without raising);
missionkit's own suite runs them on every registered plugin. A plugin keeps the
contract when:

- its example params validate, pass its own check, survive a round trip (dump ->
  validate gives the same params), declare only its ``declaration_kinds``, and its
  params model gives a JSON Schema;
- its behaviour class can be imported and built from example params;
- ticking it in a world with nothing in it (no navigation, no tracks, no plan)
  neither raises nor blocks, and it reports a status and a feedback message;
- with navigation and tracks, each tick returns quickly with a valid guidance
  request.
"""

from __future__ import annotations

import functools
import math
import time
import types
import typing
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from missionkit.engine.behaviour import ActionBehaviour, ActionContext
from missionkit.engine.plugin import ActionSpec
from missionkit.engine.world import TrackedObject, WorldModel
from missionkit.guidance.requests import (
    ApproachPoint,
    FollowLegs,
    HoldHeading,
    HoldPosition,
    Stop,
    TurnInPlace,
)
from missionkit.guidance.state import NavState
from missionkit.mission.catalog import CheckContext
from missionkit.mission.model import GuidanceSpec

REQUEST_TYPES = (FollowLegs, HoldHeading, TurnInPlace, ApproachPoint, HoldPosition, Stop)
MAX_TICK_S = 0.05

_EXAMPLE_POINTS = [{"x": 10.0, "y": 0.0}, {"x": 30.0, "y": 0.0}, {"x": 30.0, "y": 20.0},
                   {"x": 10.0, "y": 20.0}]


class ContractError(AssertionError):
    """A plugin broke its contract; the message says which clause."""


def example_params(model: type[BaseModel], *, optional: bool = False) -> dict[str, Any]:
    """Params that satisfy a plugin's required fields, built from the field types.

    Args:
        model: The params model.
        optional: Also give the fields whose default is None a value (for a plugin
            whose own check wants one of them: the lawnmower's `spacing` or `footprint`).
    """
    out: dict[str, Any] = {}
    points = 0
    for name, info in model.model_fields.items():
        defaulted = info.default is not PydanticUndefined or info.default_factory is not None
        if defaulted and not (optional and info.default is None):
            continue
        value = _example(info.annotation, info.metadata)
        if isinstance(value, dict) and set(value) == {"x", "y"}:
            value = dict(_EXAMPLE_POINTS[points % len(_EXAMPLE_POINTS)])  # distinct points
            points += 1
        out[name] = value
    return out


def _example(annotation: Any, metadata: list[Any]) -> Any:
    for meta in metadata:
        schema = getattr(meta, "json_schema", None)
        if isinstance(schema, dict):
            if "enum" in schema:
                return schema["enum"][0]
            if "x-dimension" in schema:
                return 5.0
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Literal:
        return args[0]
    if origin is typing.Annotated:
        return _example(args[0], list(args[1:]))
    if origin in (typing.Union, types.UnionType):
        return _example(next(a for a in args if a is not type(None)), [])
    if origin is list:
        item = args[0] if args else Any
        if isinstance(item, type) and item.__name__ == "Point":
            return list(_EXAMPLE_POINTS)
        return [_example(item, [])]
    if isinstance(annotation, type):
        if annotation.__name__ == "Point":
            return dict(_EXAMPLE_POINTS[1])
        if issubclass(annotation, bool):
            return False
        if issubclass(annotation, int):
            return 3
        if issubclass(annotation, float):
            return 5.0
        if issubclass(annotation, str):
            return "yellow"
        if issubclass(annotation, BaseModel):
            return example_params(annotation)
    return None


def _worlds() -> Iterator[tuple[str, WorldModel]]:
    yield "an empty world", WorldModel()
    w = WorldModel()
    w.update_nav(NavState(t_s=0.0, x_m=0.0, y_m=0.0, heading_rad=0.0, sog_mps=1.0))
    yield "navigation only", w
    w = WorldModel()
    w.update_nav(NavState(t_s=0.0, x_m=0.0, y_m=0.0, heading_rad=0.3, sog_mps=1.0))
    w.update_tracks([
        TrackedObject(1, "yellow", 15.0, 3.0, last_detection_t_s=0.0),
        TrackedObject(2, "black", 25.0, -5.0, last_detection_t_s=0.0),
        TrackedObject(3, "black", 25.0, 5.0, last_detection_t_s=0.0),
        TrackedObject(4, "red", 20.0, 1.0, last_detection_t_s=0.0),
    ])
    yield "navigation and tracks", w


@dataclass(frozen=True)
class ClauseResult:
    """The verdict on one clause of the contract.

    Attributes:
        clause: What was checked, in a few words.
        passed: True, False, or None when it was skipped (an earlier clause it
            depends on failed).
        reason: Why it failed or was skipped (empty when it passed).
    """

    clause: str
    passed: bool | None
    reason: str = ""


@dataclass
class ContractReport:
    """What :func:`check_plugin_contract` found: one :class:`ClauseResult` per clause."""

    plugin: str
    results: list[ClauseResult] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """Whether every clause passed (none failed, none skipped)."""
        return all(r.passed for r in self.results)

    @property
    def failures(self) -> list[ClauseResult]:
        return [r for r in self.results if r.passed is False]

    def raise_for_failure(self) -> None:
        """Raise :class:`ContractError` naming the first clause that failed."""
        if self.failures:
            first = self.failures[0]
            raise ContractError(f"{self.plugin}: {first.clause}: {first.reason}")

    def text(self) -> str:
        """The report as `missionkit plugins --check` prints it."""
        out = [self.plugin]
        for r in self.results:
            verdict = {True: "pass", False: "FAIL", None: "skip"}[r.passed]
            out.append(f"  {verdict}  {r.clause}" + (f": {r.reason}" if r.reason else ""))
        failed = len(self.failures)
        verdict = (
            "keeps the contract" if self.ok
            else f"breaks the contract ({failed} of {len(self.results)} clauses failed)"
        )
        out.append(f"{self.plugin}: {verdict}")
        return "\n".join(out)

    def as_dict(self) -> dict[str, Any]:
        return {"plugin": self.plugin, "ok": self.ok,
                "results": [{"clause": r.clause, "passed": r.passed, "reason": r.reason}
                            for r in self.results]}


def check_plugin_contract(spec: ActionSpec, params: dict[str, Any] | None = None) -> ContractReport:
    """Check one plugin against the contract and return the report.

    Args:
        spec: The plugin's declaration.
        params: Params to build it with; default: :func:`example_params` of its model.

    Raises:
        ContractError: The plugin breaks a clause (the first that failed); use
            :func:`run_plugin_contract` for the report without raising.
    """
    report = run_plugin_contract(spec, params)
    report.raise_for_failure()
    return report


def run_plugin_contract(spec: ActionSpec, params: dict[str, Any] | None = None) -> ContractReport:
    """Check every clause of the contract on one plugin; never raises for a broken plugin."""
    report = ContractReport(spec.name)
    add = report.results.append
    parsed: Any = None
    try:
        raw = example_params(spec.params) if params is None else params
        parsed = spec.params.model_validate(raw)
        if params is None and _own_check(spec, parsed) is not None:
            # the plugin's own check wants an optional field: give those values too
            fuller = spec.params.model_validate(example_params(spec.params, optional=True))
            if _own_check(spec, fuller) is None:
                parsed = fuller
        add(ClauseResult("params validate", True))
    except Exception as exc:
        what = "example params" if params is None else "the params given"
        add(ClauseResult("params validate", False, f"{what} do not validate: {_short(exc)}"))
    after_params = "the params do not validate"
    add(_clause("params survive a dump/validate round trip", parsed, after_params,
                lambda: None if spec.params.model_validate(parsed.model_dump()) == parsed
                else "dump -> validate gives different params"))
    add(own := _clause("the plugin's own check accepts them", parsed, after_params,
                       lambda: _own_check(spec, parsed, given=params is not None)))
    add(_clause("declarations are of its declaration_kinds", parsed if own.passed else None,
                "the plugin's own check rejects the params" if parsed is not None
                else after_params, lambda: _declares(spec, parsed)))
    add(_clause("params give a JSON Schema", True, "", lambda: _schema(spec)))
    cls: Any = None
    try:
        cls = spec.behaviour_class()
        if isinstance(cls, type) and issubclass(cls, ActionBehaviour):
            add(ClauseResult("behaviour imports and is an ActionBehaviour", True))
        else:
            add(ClauseResult("behaviour imports and is an ActionBehaviour", False,
                             f"behaviour {cls!r} is not an ActionBehaviour"))
            cls = None
    except LookupError as exc:
        add(ClauseResult("behaviour imports and is an ActionBehaviour", False, str(exc)))
    ready = parsed if (own.passed and cls is not None) else None
    why = (after_params if parsed is None else "the plugin's own check rejects the params"
           if not own.passed else "the behaviour is not usable")
    for label, world in _worlds():
        add(_clause(f"ticks: {label}", ready, why, functools.partial(
            _check_ticks, spec, cls, parsed, world, label)))
    return report


def _clause(clause: str, needed: Any, skipped: str,
            check: Callable[[], str | None]) -> ClauseResult:
    """Run one clause: ``check`` returns a reason to fail, or None; None ``needed`` skips."""
    if needed is None:
        return ClauseResult(clause, None, skipped)
    try:
        reason = check()
    except ContractError as exc:
        reason = str(exc)
    except Exception as exc:
        reason = f"raised {exc!r}"
    return ClauseResult(clause, reason is None, reason or "")


def _short(exc: Exception) -> str:
    return " ".join(str(exc).split())[:300]


def _own_check(spec: ActionSpec, parsed: Any, *, given: bool = False) -> str | None:
    problems = [f for f in spec.check(parsed, CheckContext()) if f.severity == "error"]
    if not problems:
        return None
    if given:
        return f"the params given fail it ({problems[0].message})"
    return (f"example params fail it ({problems[0].message}); give valid params "
            "(`--params` on the command line, `check_plugin_contract(spec, params)`)")


def _schema(spec: ActionSpec) -> str | None:
    spec.params.model_json_schema()
    return None


def _declares(spec: ActionSpec, parsed: Any) -> str | None:
    try:
        spec.declarations(parsed)
    except TypeError as exc:
        return str(exc)
    return None


def _check_ticks(spec: ActionSpec, cls: type, params: Any, world: WorldModel,
                 label: str) -> str | None:
    """Tick the behaviour 20 times in ``world``; the first broken clause, or None."""
    import py_trees

    faults: list[BaseException] = []
    namespace = f"/contract/{spec.name}/{id(world)}"
    bb = py_trees.blackboard.Client(name="contract", namespace=namespace)
    for key in ("world", "request", "plans", "target"):
        bb.register_key(key, access=py_trees.common.Access.WRITE)
    bb.world, bb.request, bb.plans, bb.target = world, None, world.plans, None
    ctx = ActionContext(namespace, GuidanceSpec(), lambda _b, exc: faults.append(exc), "S")
    try:
        behaviour = cls(spec.name, params, ctx, spec.needs)
    except Exception as exc:
        _clear(namespace)
        return f"building the behaviour raised {exc!r}"
    try:
        for k in range(20):
            world.t_s = 0.1 * k
            t0 = time.perf_counter()
            behaviour.tick_once()
            took = time.perf_counter() - t0
            if took > MAX_TICK_S:
                return f"a tick took {took * 1e3:.0f} ms (at most {MAX_TICK_S * 1e3:.0f} ms)"
            if faults:
                return f"it raised {faults[0]!r}"
            if behaviour.status not in (
                py_trees.common.Status.RUNNING,
                py_trees.common.Status.SUCCESS,
                py_trees.common.Status.FAILURE,
            ):
                return f"status {behaviour.status}"
            if not behaviour.feedback_message:
                return "no feedback_message"
            request = bb.request
            if request is not None and not isinstance(request, REQUEST_TYPES):
                return f"request {request!r} is not a guidance request"
            if world.nav is not None and request is None and (
                behaviour.status == py_trees.common.Status.RUNNING
            ):
                return "running without a request, though it has navigation"
            if world.nav is not None:
                nav = world.nav
                world.update_nav(NavState(t_s=world.t_s, x_m=nav.x_m + 0.1 * math.cos(
                    nav.heading_rad), y_m=nav.y_m, heading_rad=nav.heading_rad, sog_mps=1.0))
    finally:
        behaviour.stop(py_trees.common.Status.INVALID)
        _clear(namespace)
    return None


def _clear(namespace: str) -> None:
    import py_trees

    storage = py_trees.blackboard.Blackboard.storage
    for key in [k for k in storage if k.startswith(namespace + "/")]:
        del storage[key]
