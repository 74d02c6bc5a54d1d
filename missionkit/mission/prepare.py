"""First passes over the raw document: `$param` substitution and positions to the local frame.

After these passes every ``$name`` that stood for a whole value holds the param's
value, and every ``{lat, lon}`` mapping is an ``{x, y}`` mapping in metres in the
mission's local frame (through :class:`missionkit.guidance.frame.LocalFrame`).
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass, field
from typing import Any

from .diagnostics import Report, closest, did_you_mean
from .loader import PathKey, SourceMap

_REF = re.compile(r"^\$([A-Za-z_][A-Za-z0-9_]*)$")
_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_GEO_KEYS = {"lat", "lon", "alt"}


class Undefined(str):
    """Stands in for a value already reported as wrong (an undefined `$name`, a bad
    position), so the checks after it do not report it again."""

    __slots__ = ()


@dataclass
class Prepared:
    """What the first passes found.

    Attributes:
        params: Declared params by name.
        used: Params referenced somewhere.
        points: Local positions found in states, with their paths.
        broken: ``params`` itself is unreadable (every reference then follows from it).
    """

    params: dict[str, Any] = field(default_factory=dict)
    used: set[str] = field(default_factory=set)
    points: list[tuple[PathKey, float, float]] = field(default_factory=list)
    broken: bool = False


def read_params(data: dict[str, Any], smap: SourceMap, report: Report) -> dict[str, Any]:
    """The mission's params, with bad names reported."""
    raw = data.get("params")
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        report.error(
            smap.value(("params",)),
            "wrong-type",
            "`params` must be a mapping of names to values",
            topic="params",
        )
        return {}
    out = {}
    for name, value in raw.items():
        if not _IDENT.match(name):
            report.error(
                smap.key(("params", name)),
                "bad-value",
                f"param name `{name}` must be an identifier (letters, digits, `_`)",
            )
            continue
        if isinstance(value, str) and _REF.match(value):
            report.error(
                smap.value(("params", name)),
                "bad-value",
                f"param `{name}` refers to `{value}`; params cannot refer to other params",
            )
            continue
        out[name] = value
    return out


def substitute(data: Any, prep: Prepared, smap: SourceMap, report: Report, path: PathKey) -> Any:
    """Replace whole-value ``$name`` references by the param's value (a deep copy)."""
    if isinstance(data, dict):
        top = path == ()
        return {
            k: v if top and k == "params" else substitute(v, prep, smap, report, (*path, k))
            for k, v in data.items()
        }
    if isinstance(data, list):
        return [substitute(v, prep, smap, report, (*path, i)) for i, v in enumerate(data)]
    if isinstance(data, str):
        m = _REF.match(data)
        if m:
            name = m.group(1)
            if name not in prep.params:
                meant = closest(name, prep.params)
                report.error(
                    smap.value(path),
                    "undefined-param",
                    f"param `${name}` is not declared in `params`",
                    did_you_mean(name, prep.params),
                    topic=f"param:{meant}" if meant is not None else "",
                    after="params" if prep.broken else "",
                )
                return Undefined(data)
            prep.used.add(name)
            # Inside the value, point where it is written in `params`; the value as a
            # whole keeps the position of the `$name` reference.
            smap.alias(path, ("params", name))
            return copy.deepcopy(prep.params[name])
    return data


def convert_positions(
    data: Any,
    frame: Any,
    prep: Prepared,
    smap: SourceMap,
    report: Report,
    path: PathKey,
) -> Any:
    """Turn every ``{lat, lon}`` mapping into local ``{x, y}`` metres; record state points.

    Args:
        frame: A LocalFrame, or None when the origin is unusable (lat/lon are then
            left alone; the origin's own problem is reported elsewhere).
    """
    if isinstance(data, list):
        return [
            convert_positions(v, frame, prep, smap, report, (*path, i)) for i, v in enumerate(data)
        ]
    if not isinstance(data, dict):
        return data
    if path == ("origin",) or (path and path[0] == "params"):
        return data
    keys = set(data)
    if keys & {"lat", "lon"}:
        return _geodetic(data, frame, prep, smap, report, path)
    if {"x", "y"} <= keys and keys <= {"x", "y", "z"}:
        x, y = data["x"], data["y"]
        if _is_number(x) and _is_number(y) and path and path[0] == "states":
            prep.points.append((path, float(x), float(y)))
        return data
    return {
        k: convert_positions(v, frame, prep, smap, report, (*path, k)) for k, v in data.items()
    }


def _geodetic(
    data: dict[str, Any],
    frame: Any,
    prep: Prepared,
    smap: SourceMap,
    report: Report,
    path: PathKey,
) -> Any:
    keys = set(data)
    if not keys <= _GEO_KEYS or not {"lat", "lon"} <= keys:
        extra = sorted(keys - _GEO_KEYS)
        missing = sorted({"lat", "lon"} - keys)
        what = (
            f"mixes `{extra[0]}` with lat/lon" if extra else f"lacks `{missing[0]}`"
        )
        report.error(
            smap.value(path),
            "bad-position",
            f"position {what}; write either {{lat, lon}} or {{x, y}}",
        )
        return Undefined("bad position")
    lat, lon = data["lat"], data["lon"]
    for key, value, limit in (("lat", lat, 90.0), ("lon", lon, 180.0)):
        if not _is_number(value):
            report.error(
                smap.value((*path, key)),
                "bad-position",
                f"`{key}` must be a number of degrees, got {value!r}",
            )
            return Undefined("bad position")
        if not -limit <= float(value) <= limit:
            report.error(
                smap.value((*path, key)),
                "bad-position",
                f"`{key}` {value} is outside [-{limit:g}, {limit:g}] degrees",
            )
            return Undefined("bad position")
    if frame is None:
        return Undefined("no usable origin")  # the origin's own problem is reported
    x, y = frame.to_local(float(lat), float(lon))
    if path and path[0] == "states":
        prep.points.append((path, x, y))
    smap.alias((*path, "x"), (*path, "lat"))
    smap.alias((*path, "y"), (*path, "lon"))
    return {"x": x, "y": y}


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
