"""Validate a mission file: every problem with its position, and the mission if clean.

The pipeline: read bytes -> YAML with positions -> params -> `$name` substitution
-> lat/lon to the local frame -> top-level keys -> states (recursively, with
their actions and plugin params) -> transitions (triggers compiled) -> geofence
and reachability -> the boat's limits, when a boat is given
(:mod:`missionkit.mission.boat`). Each stage reports what it finds and the later
stages go on with whatever is still sound, so one mistake does not hide the others;
the findings come in position order with each follow-on right after its cause
(:meth:`~missionkit.mission.diagnostics.Report.sorted`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .boat import BoatLimits, check_boat
from .catalog import Catalog, CheckContext
from .diagnostics import Diagnostic, Report, closest, did_you_mean
from .geometry import point_in_polygon, self_intersection
from .loader import SourceMap, parse_yaml, read_text
from .model import LANGUAGE_VERSIONS, Mission, MissionFields, OriginSpec
from .prepare import Prepared, Undefined, convert_positions, read_params, substitute
from .states import build_states, build_transitions, check_reachability, state_topic
from .structure import validate_model


@dataclass
class Result:
    """The outcome of validating one file.

    Attributes:
        path: The file as the user named it.
        diagnostics: Every finding, sorted by position.
        mission: The validated mission, or None when there are errors.
        lines: The file's lines, for showing findings in context.
    """

    path: str
    diagnostics: list[Diagnostic]
    mission: Mission | None
    lines: list[str]

    @property
    def ok(self) -> bool:
        return not any(d.severity == "error" for d in self.diagnostics)


def validate_file(path: str | Path, catalog: Catalog, boat: BoatLimits | None = None) -> Result:
    """Validate the mission file at ``path`` against the installed plugins.

    Args:
        path: The mission file.
        catalog: The installed plugins.
        boat: The boat it is to run on: speeds above its top speed and circles tighter
            than it turns are warned of (:mod:`missionkit.mission.boat`). None: not checked.
    """
    display = str(path)
    report = Report(display)
    text = read_text(Path(path), display, report)
    if text is None:
        return Result(display, report.sorted(), None, [])
    return validate_text(text, catalog, display, report, boat)


def validate_text(
    text: str,
    catalog: Catalog,
    display: str = "<mission>",
    report: Report | None = None,
    boat: BoatLimits | None = None,
) -> Result:
    """Validate mission text (as if read from ``display``); ``boat`` as for validate_file."""
    report = report or Report(display)
    smap = SourceMap()
    data = parse_yaml(text, report, smap)
    mission = None
    if data is None and not report.has_errors:
        report.error(None, "empty", "file holds no mission (the document is empty or null)")
    elif data is not None:
        if isinstance(data, dict):
            mission = _check(data, catalog, smap, report, boat)
        else:
            report.error(
                smap.value(()),
                "not-a-mapping",
                "a mission file is a mapping of keys (version, mission, states, ...), "
                f"not {'a list' if isinstance(data, list) else 'a single value'}",
            )
    if report.has_errors:
        mission = None
    return Result(display, report.sorted(), mission, smap.lines)


def _check(
    data: dict[str, Any],
    catalog: Catalog,
    smap: SourceMap,
    report: Report,
    boat: BoatLimits | None = None,
) -> Mission | None:
    prep = Prepared(params=read_params(data, smap, report),
                    broken="params" in data and not isinstance(data["params"], dict | None))
    data = substitute(data, prep, smap, report, ())
    frame = _frame(data, smap, report)
    data = convert_positions(data, frame, prep, smap, report, ())

    top = validate_model(MissionFields, data, (), smap, report, what="the mission")
    version = data.get("version")
    if isinstance(version, int) and version not in LANGUAGE_VERSIONS:
        report.error(
            smap.value(("version",)),
            "unsupported-version",
            f"language version {version} is not supported; this missionkit reads "
            + ", ".join(map(str, LANGUAGE_VERSIONS)),
        )
    geofence = _geofence(top, smap, report) if top is not None else None

    raw_states = data.get("states")
    ctx = CheckContext(geofence=geofence)
    states = build_states(raw_states, catalog, ctx, smap, report) if isinstance(
        raw_states, dict
    ) else {}
    declared = _declared_names(raw_states)
    for key in ("initial", "fault"):
        name = data.get(key)
        if not isinstance(name, str):
            continue
        if name not in declared:
            report.error(
                smap.value((key,)),
                "unknown-state",
                f"`{key}: {name}` names no state",
                did_you_mean(name, declared),
                topic=state_topic(closest(name, declared)),
            )
        elif key == "initial" and name in states and states[name].parent is not None:
            report.error(
                smap.value((key,)),
                "bad-initial",
                f"`initial: {name}` is a child state; name a top-level state",
                f"name its parent `{states[name].parent}`, whose `initial` leads to it",
            )
    if isinstance(raw_states, dict) and not raw_states:
        report.error(smap.value(("states",)), "bad-value", "`states` declares no state")

    raw_transitions = data.get("transitions")
    edges: list[tuple[tuple[str, ...], str]] = []
    transitions = (
        build_transitions(
            raw_transitions, states, declared, prep.params, prep.used, smap, report, edges
        )
        if isinstance(raw_transitions, list)
        else []
    )
    if top is not None and isinstance(top.initial, str):
        check_reachability(states, edges, top.initial, top.fault, smap, report)

    if geofence is not None:
        for path, x, y in prep.points:
            if not point_in_polygon((x, y), [p.as_tuple() for p in geofence]):
                report.error(
                    smap.value(path),
                    "outside-geofence",
                    f"position ({x + 0.0:.1f} m N, {y + 0.0:.1f} m E) is outside the geofence",
                )
    if boat is not None:
        check_boat(states, top.guidance if top is not None else None, boat, smap, report)
    for name in prep.params:
        if name not in prep.used:
            report.warning(
                smap.key(("params", name)), "unused-param", f"param `{name}` is never used",
                after=f"param:{name}",
            )

    if top is None or report.has_errors:
        return None
    return Mission(
        name=top.mission,
        description=top.description,
        version=top.version,
        origin=top.origin,
        params=prep.params,
        guidance=top.guidance,
        limits=top.limits,
        keep_clear=tuple(top.keep_clear),
        initial=top.initial,
        fault=top.fault,
        states=states,
        transitions=tuple(transitions),
        top_level=tuple(raw_states or ()),
    )


def _frame(data: dict[str, Any], smap: SourceMap, report: Report) -> Any:
    origin = data.get("origin")
    if not isinstance(origin, dict):
        return None
    for key, limit in (("lat", 90.0), ("lon", 180.0)):
        value = origin.get(key)
        if isinstance(value, int | float) and not isinstance(value, bool) and not (
            -limit <= value <= limit
        ):
            report.error(
                smap.value(("origin", key)),
                "bad-position",
                f"`origin` {key} {value} is outside [-{limit:g}, {limit:g}] degrees",
            )
            data["origin"] = Undefined("bad origin")
            return None
    spec = validate_model(OriginSpec, origin, ("origin",), smap, report, what="`origin`")
    if spec is None:
        data["origin"] = Undefined("bad origin")  # reported once, here
        return None
    from missionkit.guidance.frame import LocalFrame

    try:
        return LocalFrame(spec.lat, spec.lon, spec.alt)
    except ValueError as exc:
        report.error(smap.value(("origin",)), "bad-position", f"`origin`: {exc}")
        return None


def _geofence(top: MissionFields, smap: SourceMap, report: Report) -> Any:
    fence = top.limits.geofence
    if fence is None:
        return None
    pos = smap.value(("limits", "geofence"))
    if len(fence) < 3:
        report.error(pos, "bad-geofence", f"a geofence needs at least 3 points, got {len(fence)}")
        return None
    crossing = self_intersection([p.as_tuple() for p in fence])
    if crossing is not None:
        i, j = crossing
        report.error(
            pos,
            "bad-geofence",
            f"geofence edges {i + 1}-{i + 2} and {j + 1}-{(j + 1) % len(fence) + 1} cross; "
            "list the corners in order around the area",
        )
        return None
    return fence


def _declared_names(raw_states: Any) -> set[str]:
    names: set[str] = set()
    if not isinstance(raw_states, dict):
        return names
    for name, node in raw_states.items():
        names.add(name)
        if isinstance(node, dict):
            names |= _declared_names(node.get("states"))
    return names
