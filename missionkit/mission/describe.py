"""Describe a plugin for people: its params (name, type, unit, default, doc) and what it
declares it does (the kinds of :mod:`missionkit.mission.declarations`)."""

from __future__ import annotations

import inspect
import math
import types
import typing
from typing import Any

from pydantic_core import PydanticUndefined

from .catalog import ActionDecl
from .types import field_unit
from .units import UNITS
from .vocabulary import COLOURS


def describe_plugin(spec: ActionDecl) -> dict[str, Any]:
    """A plain description of a plugin (for `missionkit plugins` and the docs)."""
    params = []
    for name, info in spec.params.model_fields.items():
        dimension, unit = _unit_of(info.annotation, info.metadata)
        default = info.default
        required = default is PydanticUndefined and info.default_factory is None
        shown: Any = None
        if not required:
            if default is None:
                shown = "mission's" if name in ("speed", "victory_radius", "lookahead") else "none"
            elif unit and isinstance(default, int | float) and not isinstance(default, bool):
                value = default / UNITS[unit].to_si
                shown = f"{_num(value)} {unit}"
            else:
                shown = default if isinstance(default, int | float | str | bool) else str(default)
        params.append(
            {
                "name": name,
                "type": "colour"
                if _is_colour(info.metadata)
                else _type_name(info.annotation, dimension),
                "dimension": dimension,
                "unit": unit,
                "required": required,
                "default": shown,
                "doc": info.description or "",
            }
        )
    module = inspect.getmodule(spec.params)
    details = inspect.cleandoc(module.__doc__ or "") if module is not None else ""
    return {
        "name": spec.name,
        "summary": spec.summary,
        "details": details.split("\n", 1)[1].strip() if "\n" in details else "",
        "needs": list(getattr(spec, "needs", ())),
        "declares": [
            {"kind": kind.__name__, "doc": _first_line(kind)} for kind in spec.declaration_kinds
        ],
        "params": params,
    }


def _first_line(kind: type) -> str:
    doc = inspect.getdoc(kind) or ""
    return doc.split("\n", 1)[0].strip().rstrip(".")


def declares_line(described: dict[str, Any]) -> str:
    """``SweepsArea (sweeps an area to search it), ...``: what a described plugin declares."""
    return ", ".join(
        f"{d['kind']} ({d['doc'][:1].lower() + d['doc'][1:]})" if d["doc"] else d["kind"]
        for d in described.get("declares", ())
    )


def _is_colour(metadata: list[Any]) -> bool:
    return any(
        isinstance(getattr(m, "json_schema", None), dict)
        and m.json_schema.get("enum") == list(COLOURS)
        for m in metadata
    )


def _num(value: float) -> str:
    return f"{value:.6g}" if not math.isclose(value, round(value)) else str(round(value))


def _unit_of(annotation: Any, metadata: list[Any]) -> tuple[str, str]:
    dim, unit = field_unit(metadata)
    if dim:
        return dim, unit
    if typing.get_origin(annotation) is typing.Annotated:
        return field_unit(list(typing.get_args(annotation)[1:]))
    for arg in typing.get_args(annotation):
        found = _unit_of(arg, [])
        if found[0]:
            return found
    return "", ""


def _type_name(annotation: Any, dimension: str) -> str:
    if dimension:
        return dimension
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Literal:
        return " / ".join(str(a) for a in args)
    if origin in (typing.Union, types.UnionType):
        parts = [_type_name(a, "") for a in args if a is not type(None)]
        return " or ".join(parts)
    if origin is typing.Annotated:
        return "colour" if _is_colour(list(args[1:])) else _type_name(args[0], "")
    if origin is list:
        return f"list of {_type_name(args[0], '')}" if args else "list"
    if isinstance(annotation, type):
        return {
            "str": "text",
            "float": "number",
            "int": "integer",
            "bool": "true/false",
            "Point": "point",
        }.get(annotation.__name__, annotation.__name__)
    return str(annotation)


def plugins_markdown(described: list[dict[str, Any]]) -> str:
    """The reference tables of docs/plugins.md, one section per plugin."""
    out = []
    for d in described:
        out.append(f"### `{d['name']}`\n")
        out.append(d["summary"] + "\n")
        if d.get("details"):
            out.append(d["details"] + "\n")
        if d["needs"]:
            out.append(f"Needs from the world: {', '.join(d['needs'])}.\n")
        if d.get("declares"):
            kinds = ", ".join(f"`{k['kind']}`" for k in d["declares"])
            out.append(f"Declares ([what it does](#what-an-action-declares)): {kinds}.\n")
        if d["params"]:
            out.append("| param | type | unit | default | meaning |")
            out.append("|---|---|---|---|---|")
            for p in d["params"]:
                default = "**required**" if p["required"] else f"`{p['default']}`"
                doc = p["doc"].replace("|", "\\|")
                out.append(
                    f"| `{p['name']}` | {p['type']} | {p['unit'] or ''} | {default} | {doc} |"
                )
        else:
            out.append("No params.")
        out.append("")
    return "\n".join(out)


def vocabulary_markdown() -> str:
    """The trigger reference tables of docs/missions.md."""
    from .units import DIMENSION_WORDS, SI_UNIT, UNITS
    from .vocabulary import COLOURS, EVENTS, FUNCTIONS, NAMES, STATUSES

    out = ["| name | kind | meaning |", "|---|---|---|"]
    for n in NAMES.values():
        unit = SI_UNIT.get(n.dimension, "")
        kind = DIMENSION_WORDS[n.dimension] + (f" ({unit})" if unit else "")
        out.append(f"| `{n.name}` | {kind} | {n.doc} |")
    out += ["", "| function | argument | result | meaning |", "|---|---|---|---|"]
    for f in FUNCTIONS.values():
        out.append(
            f"| `{f.name}({f.arg})` | a {f.arg if f.arg != 'count' else 'number from 1'} "
            f"| {DIMENSION_WORDS[f.dimension]} | {f.doc} |"
        )
    out += ["", "| unit | dimension | name |", "|---|---|---|"]
    for u in UNITS.values():
        out.append(f"| `{u.symbol}` | {u.dimension} | {u.name} |")
    out += ["", "Colours: " + ", ".join(f"`{c}`" for c in COLOURS) + ".", ""]
    out += ["| status | given when |", "|---|---|"]
    out += [f"| `{k}` | {v} |" for k, v in STATUSES.items()]
    out += ["", "| event | sent when |", "|---|---|"]
    out += [f"| `{k}` | {v} |" for k, v in EVENTS.items()]
    return "\n".join(out) + "\n"
