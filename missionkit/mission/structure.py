"""Validate a piece of the document against a pydantic model and report with positions.

Pydantic's error locations are paths of keys and indices; the source map turns them
into line:col. Unknown keys get a did-you-mean from the model's own fields.
"""

from __future__ import annotations

import types
import typing
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from .diagnostics import Report, closest, did_you_mean
from .loader import PathKey, SourceMap
from .prepare import Undefined

M = TypeVar("M", bound=BaseModel)

_TYPE_ERRORS = {
    "string_type": "text",
    "int_type": "a whole number",
    "int_parsing": "a whole number",
    "int_from_float": "a whole number",
    "float_type": "a number",
    "float_parsing": "a number",
    "bool_type": "true or false",
    "bool_parsing": "true or false",
    "dict_type": "a mapping",
    "list_type": "a list",
    "model_type": "a mapping",
    "model_attributes_type": "a mapping",
    "none_required": "nothing",
    "finite_number": "a finite number",
}


def validate_model(
    model: type[M],
    data: Any,
    base: PathKey,
    smap: SourceMap,
    report: Report,
    *,
    what: str = "",
) -> M | None:
    """Validate ``data`` (found at ``base``) as ``model``; report every error.

    Args:
        what: How to name the place in messages (e.g. ``"plugin `orbit`"``).
    """
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        for err in exc.errors(include_url=False):
            _report_error(model, data, base, tuple(err["loc"]), err, smap, report, what)
        return None


def _report_error(
    model: type[BaseModel],
    data: Any,
    base: PathKey,
    loc: tuple[Any, ...],
    err: Any,
    smap: SourceMap,
    report: Report,
    what: str,
) -> None:
    if isinstance(err.get("input"), Undefined):
        return  # an undefined `$name`, reported where it was found
    rel = _data_path(data, loc)
    path = base + rel
    etype: str = err["type"]
    ctx = err.get("ctx") or {}
    where = f" in {what}" if what else ""
    name = _name(rel, what)
    if etype == "extra_forbidden":
        allowed = _fields_at(model, rel[:-1])
        meant = closest(name, allowed)
        hint = did_you_mean(name, allowed) or (
            "allowed: " + ", ".join(sorted(allowed)) if allowed else ""
        )
        # A misspelled key leaves the key it stands for missing: that follows from it.
        topic = _key_topic(path[:-1], meant) if meant is not None else ""
        report.error(smap.key(path), "unknown-key", f"unknown key `{name}`{where}", hint,
                     topic=topic)
        return
    if etype == "missing":
        missing = str(loc[-1])
        mapping = path[:-1] if rel and rel[-1] == loc[-1] else path
        report.error(
            smap.value(mapping),
            "missing-key",
            f"missing key `{missing}`{where}",
            after=_key_topic(mapping, missing),
        )
        return
    if etype.startswith("mk_"):
        code = etype[3:].replace("_", "-")
        report.error(smap.value(path), code, f"`{name}`{where}: {ctx.get('message', '')}",
                     str(ctx.get("hint", "")))
        return
    if etype in _TYPE_ERRORS:
        got = err.get("input")
        report.error(
            smap.value(path),
            "wrong-type",
            f"`{name}`{where} must be {_TYPE_ERRORS[etype]}, got {_describe(got)}",
        )
        return
    msg = str(err.get("msg", "invalid value"))
    msg = msg[0].lower() + msg[1:] if msg else msg
    if msg.startswith("value error, "):
        msg = msg[len("value error, "):]
    report.error(smap.value(path), "bad-value", f"`{name}`{where}: {msg}")


def _key_topic(mapping: PathKey, key: str) -> str:
    return "key:" + "/".join(map(str, (*mapping, key)))


def _name(rel: PathKey, what: str) -> str:
    """How to name the value at ``rel`` in a message: `waypoints[2]`, `speed`."""
    if not rel:
        return what or "value"
    i = len(rel)
    while i > 0 and isinstance(rel[i - 1], int):
        i -= 1
    base = str(rel[i - 1]) if i > 0 else "item"
    return base + "".join(f"[{k}]" for k in rel[i:])


def _data_path(data: Any, loc: tuple[Any, ...]) -> PathKey:
    """Keep only the parts of a pydantic location that index into the data."""
    out: list[str | int] = []
    node = data
    for part in loc:
        in_dict = isinstance(node, dict) and isinstance(part, str) and part in node
        in_list = isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node)
        if in_dict or in_list:
            out.append(part)
            node = node[part]
        elif isinstance(node, dict) and isinstance(part, str) and part == loc[-1]:
            out.append(part)  # a missing or unknown key names itself last
            break
    return tuple(out)


def _fields_at(model: type[BaseModel], rel: PathKey) -> list[str]:
    """The field names (aliases first) of the model found at ``rel`` under ``model``."""
    current: Any = model
    for part in rel:
        current = _step(current, part)
        if current is None:
            return []
    cls = _model_of(current)
    if cls is None:
        return []
    return [f.alias or n for n, f in cls.model_fields.items()]


def _step(tp: Any, part: str | int) -> Any:
    cls = _model_of(tp)
    if cls is not None and isinstance(part, str):
        for n, f in cls.model_fields.items():
            if part in (n, f.alias):
                return f.annotation
        return None
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (list, tuple) and args:
        return args[0]
    if origin is dict and len(args) == 2:
        return args[1]
    return None


def _model_of(tp: Any) -> type[BaseModel] | None:
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return tp
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        for arg in typing.get_args(tp):
            found = _model_of(arg)
            if found is not None:
                return found
    if origin is typing.Annotated:
        return _model_of(typing.get_args(tp)[0])
    return None


def _describe(value: Any) -> str:
    if value is None:
        return "nothing"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
