"""The contract every action plugin must keep, as reusable checks.

A plugin author runs them on their own plugin (``check_plugin_contract(spec)``);
missionkit's own suite runs them on every registered plugin. A plugin keeps the
contract when:

- its params survive a round trip (dump -> validate gives the same params) and
  give a JSON Schema;
- its behaviour class can be imported and built from example params;
- ticking it in a world with nothing in it (no navigation, no tracks, no plan)
  neither raises nor blocks, and it reports a status and a feedback message;
- with navigation and tracks, each tick returns quickly with a valid guidance
  request.
"""

from __future__ import annotations

import math
import time
import types
import typing
from collections.abc import Iterator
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


def example_params(model: type[BaseModel]) -> dict[str, Any]:
    """Params that satisfy a plugin's required fields, built from the field types."""
    out: dict[str, Any] = {}
    points = 0
    for name, info in model.model_fields.items():
        if info.default is not PydanticUndefined or info.default_factory is not None:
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


def check_plugin_contract(spec: ActionSpec, params: dict[str, Any] | None = None) -> None:
    """Check one plugin against the contract; raise :class:`ContractError` if it breaks it."""
    raw = example_params(spec.params) if params is None else params
    try:
        parsed = spec.params.model_validate(raw)
    except Exception as exc:
        raise ContractError(f"{spec.name}: example params {raw} do not validate: {exc}") from exc
    again = spec.params.model_validate(parsed.model_dump())
    if again != parsed:
        raise ContractError(f"{spec.name}: params do not survive a dump/validate round trip")
    problems = [f for f in spec.check(parsed, CheckContext()) if f.severity == "error"]
    if problems:
        raise ContractError(
            f"{spec.name}: example params fail the plugin's own check ({problems[0].message});"
            " pass valid params to check_plugin_contract"
        )
    spec.params.model_json_schema()
    try:
        cls = spec.behaviour_class()
    except LookupError as exc:
        raise ContractError(str(exc)) from exc
    if not (isinstance(cls, type) and issubclass(cls, ActionBehaviour)):
        raise ContractError(f"{spec.name}: behaviour {cls!r} is not an ActionBehaviour")
    for label, world in _worlds():
        _check_ticks(spec, cls, parsed, world, label)


def _check_ticks(spec: ActionSpec, cls: type, params: Any, world: WorldModel, label: str) -> None:
    import py_trees

    faults: list[BaseException] = []
    namespace = f"/contract/{spec.name}/{id(world)}"
    bb = py_trees.blackboard.Client(name="contract", namespace=namespace)
    for key in ("world", "request", "plans", "target"):
        bb.register_key(key, access=py_trees.common.Access.WRITE)
    bb.world, bb.request, bb.plans, bb.target = world, None, world.plans, None
    ctx = ActionContext(namespace, GuidanceSpec(), lambda _b, exc: faults.append(exc), "S")
    behaviour = cls(spec.name, params, ctx, spec.needs)
    try:
        for k in range(20):
            world.t_s = 0.1 * k
            t0 = time.perf_counter()
            behaviour.tick_once()
            took = time.perf_counter() - t0
            if took > MAX_TICK_S:
                raise ContractError(f"{spec.name} ({label}): a tick took {took * 1e3:.0f} ms")
            if faults:
                raise ContractError(f"{spec.name} ({label}) raised: {faults[0]!r}")
            if behaviour.status not in (
                py_trees.common.Status.RUNNING,
                py_trees.common.Status.SUCCESS,
                py_trees.common.Status.FAILURE,
            ):
                raise ContractError(f"{spec.name} ({label}): status {behaviour.status}")
            if not behaviour.feedback_message:
                raise ContractError(f"{spec.name} ({label}): no feedback_message")
            request = bb.request
            if request is not None and not isinstance(request, REQUEST_TYPES):
                raise ContractError(f"{spec.name} ({label}): request {request!r} is not one")
            if world.nav is not None and request is None and (
                behaviour.status == py_trees.common.Status.RUNNING
            ):
                raise ContractError(f"{spec.name} ({label}): running without a request")
            if world.nav is not None:
                nav = world.nav
                world.update_nav(NavState(t_s=world.t_s, x_m=nav.x_m + 0.1 * math.cos(
                    nav.heading_rad), y_m=nav.y_m, heading_rad=nav.heading_rad, sog_mps=1.0))
    finally:
        behaviour.stop(py_trees.common.Status.INVALID)
        storage = py_trees.blackboard.Blackboard.storage
        for key in [k for k in storage if k.startswith(namespace + "/")]:
            del storage[key]
