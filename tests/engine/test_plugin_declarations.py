"""What the built-in plugins declare they do, golden for each plugin and each task mission;
every registered plugin's declarations are of its declared kinds; and no core module
names a built-in plugin (the rest of missionkit reads declarations, not names)."""

from __future__ import annotations

import ast
import re
import textwrap
from dataclasses import fields
from pathlib import Path
from typing import Any

import pytest

from missionkit.engine.registry import Registry
from missionkit.mission.declarations import (
    ApproachesTargets,
    CirclesTargets,
    Declaration,
    FollowsCourse,
    HoldsStation,
    PassesGate,
    PassesObject,
    SweepsArea,
    TakesUploadedWaypoints,
)
from missionkit.mission.model import Mission
from missionkit.mission.types import Point
from missionkit.mission.validate import validate_file, validate_text
from missionkit.testing.contract import example_params

ROOT = Path(__file__).resolve().parents[2]
REGISTRY = Registry.discover()
SPECS, _ = REGISTRY.load_all()
BUILT_IN = sorted(
    n for n, ep in REGISTRY.found.items() if ep.value.startswith("missionkit_plugins.")
)

SKELETON = """\
version: 1
mission: declarations
description: one action
origin: {lat: 22.0, lon: 113.0}
initial: only
states:
  only:
    description: the action
    action: ACTION
    final: true
"""


def P(x: float, y: float) -> Point:
    return Point(x=x, y=y)


def declared(action: str) -> list[Declaration]:
    result = validate_text(SKELETON.replace("ACTION", action), REGISTRY)
    assert result.mission is not None, result.diagnostics
    return [d for _, d in result.mission.declared(Declaration)]


RECTANGLE = "[{x: 0, y: 0}, {x: 60, y: 0}, {x: 60, y: 40}, {x: 0, y: 40}]"
CORNERS = (P(0, 0), P(60, 0), P(60, 40), P(0, 40))

GOLDEN: list[tuple[str, list[Declaration]]] = [
    ("{follow_path: {waypoints: [{x: 0, y: 0}, {x: 40, y: 0}, {x: 40, y: 30}], "
     "victory_radius: 4 m}}",
     [FollowsCourse((P(0, 0), P(40, 0), P(40, 30)), victory_radius_m=4.0)]),
    ("{follow_path: {waypoints: [{x: 0, y: 0}, {x: 40, y: 0}], from_ground_station: true}}",
     [FollowsCourse((P(0, 0), P(40, 0))), TakesUploadedWaypoints("waypoints")]),
    ("{follow_line: {start: {x: 0, y: 0}, end: {x: 160, y: 0}}}",
     [FollowsCourse((P(0, 0), P(160, 0)))]),
    ("{follow_line: {start: {x: 0, y: 0}, end: {x: 0, y: 80}, victory_radius: 250 cm}}",
     [FollowsCourse((P(0, 0), P(0, 80)), victory_radius_m=2.5)]),
    (f"{{lawnmower: {{area: {RECTANGLE}, spacing: 10 m, start_corner: 3}}}}",
     [SweepsArea(CORNERS, start=P(60, 40), lane_spacing_m=10.0)]),
    (f"{{lawnmower: {{area: {RECTANGLE}, footprint: 20 m, overlap: 0.25}}}}",
     [SweepsArea(CORNERS, start=P(0, 0), lane_spacing_m=15.0, footprint_m=20.0)]),
    ("gate_center", [PassesGate("black", min_width_m=1.0, max_width_m=20.0)]),
    ("{gate_center: {colour: red, min_width: 4 m, max_width: 12 m}}",
     [PassesGate("red", min_width_m=4.0, max_width_m=12.0)]),
    ("orbit", [CirclesTargets("yellow", radius_m=4.0, points=5)]),
    ("{orbit: {colour: red, radius: 6 m, points: 8}}",
     [CirclesTargets("red", radius_m=6.0, points=8)]),
    ("approach", [ApproachesTargets("yellow")]),
    ("{approach: {colour: green, stop_distance: 2 m}}", [ApproachesTargets("green")]),
    ("{avoid: {colour: yellow, side: around}}",
     [PassesObject("yellow", "around", clearance_m=3.0)]),
    ("{avoid: {colour: black, side: left, clearance: 5 m}}",
     [PassesObject("black", "left", clearance_m=5.0)]),
    ("{goto: {target: {x: 10, y: 5}}}", []),
    ("hold", [HoldsStation(None, 3.0)]),
    ("stop", []),
    ("return_home", []),
    ("turn_in_place", []),
]


@pytest.mark.parametrize(("action", "expected"), GOLDEN, ids=[g[0][:40] for g in GOLDEN])
def test_built_in_declarations(action: str, expected: list[Declaration]) -> None:
    assert declared(action) == expected


def test_every_built_in_plugin_has_a_golden_case() -> None:
    named = {re.sub(r"^\{?(\w+).*", r"\1", action) for action, _ in GOLDEN}
    assert named == set(BUILT_IN)


def _brief(d: Declaration) -> tuple[Any, ...]:
    """The declaration with positions to the centimetre, for a readable golden."""
    out: list[Any] = [type(d).__name__]
    for f in fields(d):
        value = getattr(d, f.name)
        if isinstance(value, Point):
            value = (round(value.x, 2), round(value.y, 2))
        elif isinstance(value, tuple):
            value = tuple((round(p.x, 2), round(p.y, 2)) for p in value)
        out.append(value)
    return tuple(out)


SQUARE_3 = ((30.0, -20.0), (90.0, -20.0), (90.0, 20.0), (30.0, 20.0))
LINE_AB = ((0.0, 0.0), (159.99, 0.0))
MISSION_GOLDEN: dict[str, list[tuple[str, tuple[Any, ...]]]] = {
    "task1_path": [
        ("follow", ("FollowsCourse", ((0.0, 0.0), (40.0, 0.0), (40.0, 45.0), (0.0, 20.0),
                                      (10.0, 70.0), (50.0, 80.0)), None)),
    ],
    "task2_obstacle": [
        ("to_start_gate", ("FollowsCourse", LINE_AB, None)),
        ("start_gate", ("PassesGate", "black", 1.0, 20.0)),
        ("line_1", ("FollowsCourse", LINE_AB, None)),
        ("obstacle_1", ("PassesObject", "yellow", "left", 3.0)),
        ("line_2", ("FollowsCourse", LINE_AB, None)),
        ("obstacle_2", ("PassesObject", "yellow", "around", 3.0)),
        ("line_3", ("FollowsCourse", LINE_AB, None)),
        ("obstacle_3", ("PassesObject", "yellow", "right", 3.0)),
        ("line_4", ("FollowsCourse", LINE_AB, None)),
        ("end_gate", ("PassesGate", "black", 1.0, 20.0)),
    ],
    "task3_rescue": [
        ("S1", ("SweepsArea", SQUARE_3, (30.0, -20.0), 12.0, 16.0)),
        ("S2", ("SweepsArea", SQUARE_3, (30.0, -20.0), 12.0, 16.0)),
        ("S3", ("ApproachesTargets", "yellow")),
        ("S4", ("CirclesTargets", "yellow", 4.0, 5)),
    ],
}


def _mission(name: str) -> Mission:
    result = validate_file(ROOT / "missions" / f"{name}.yaml", REGISTRY)
    assert result.mission is not None, result.diagnostics
    return result.mission


@pytest.mark.parametrize("name", list(MISSION_GOLDEN))
def test_task_mission_declarations(name: str) -> None:
    got = [(state, _brief(d)) for state, d in _mission(name).declared(Declaration)]
    assert got == MISSION_GOLDEN[name]


def test_declared_filters_by_kind_in_file_order() -> None:
    mission = _mission("task2_obstacle")
    assert [s for s, _ in mission.declared(PassesObject)] == ["obstacle_1", "obstacle_2",
                                                              "obstacle_3"]
    assert [d.side for _, d in mission.declared(PassesObject)] == ["left", "around", "right"]
    assert mission.declared(SweepsArea) == []


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_declarations_are_of_the_declared_kinds(spec: Any) -> None:
    # The same example params as the contract suite (a lawnmower needs a spacing).
    raw = example_params(spec.params)
    if spec.name == "lawnmower":
        raw["spacing"] = 10.0
    params = spec.params.model_validate(raw)
    out = spec.declarations(params)
    assert isinstance(out, tuple)
    assert all(isinstance(d, spec.declaration_kinds) for d in out)
    assert bool(spec.declaration_kinds) == (spec.declares is not None)
    for d in out:
        hash(d)  # frozen, plain data: a mission with them can be pickled and compared


# --- no core module names a built-in plugin -------------------------------------------

#: Built-in plugin names that are also words of other vocabularies: the autopilot's
#: modes (guidance), the failsafe actions (onboard config). Code may use those words;
#: it may not compare a plugin's name with them.
SHARED_WORDS = {"stop", "hold", "approach", "turn_in_place"}

#: Known places that still name plugins, with the reason.
ALLOWED = {
    # The plain waypoint mission written when an upload finds no action that takes
    # uploaded waypoints: a mission file of built-in plugins, like missions/*.yaml.
    ("missionkit/onboard/uploaded.py", "follow_path"),
}


def _docstrings(tree: ast.AST) -> set[int]:
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                out.add(id(body[0].value))
    return out


def _is_plugin_attr(node: ast.AST) -> bool:
    return isinstance(node, ast.Attribute) and node.attr == "plugin"


def _names_of_plugins(source: str, rel: str) -> list[str]:
    """Where ``source`` names a built-in plugin outside its docstrings."""
    only_plugins = set(BUILT_IN) - SHARED_WORDS
    tree = ast.parse(source)
    docs = _docstrings(tree)
    found: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Compare) and any(
            map(_is_plugin_attr, [node.left, *node.comparators])
        ):
            found.append((node.lineno, "compares a plugin's name"))
        if not isinstance(node, ast.Constant) or not isinstance(node.value, str):
            continue
        if id(node) in docs:
            continue
        for name in sorted(only_plugins):
            if (rel, name) in ALLOWED:
                continue
            if node.value == name or re.search(rf"(?<![\w`]){name}:", node.value):
                found.append((node.lineno, f"names plugin `{name}`"))
    return [f"{rel}:{line}: {what}" for line, what in sorted(found)]


def test_no_core_module_names_a_built_in_plugin() -> None:
    found = []
    for path in sorted((ROOT / "missionkit").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        found += _names_of_plugins(path.read_text(encoding="utf-8"), rel)
    assert found == [], "\n".join(found)


def test_the_scan_catches_the_old_lookups() -> None:
    # The shapes the consumers had before they read declarations.
    old = textwrap.dedent(
        """\
        def f(mission, action):
            \"\"\"Docstrings may say follow_path: it is how people know the plugins.\"\"\"
            lines = _actions(mission, "follow_line")
            text = "states: {s: {action: {lawnmower: {area: []}}}}"
            return action.plugin == "stop" and lines and text
        """
    )
    assert _names_of_plugins(old, "x.py") == [
        "x.py:3: names plugin `follow_line`",
        "x.py:4: names plugin `lawnmower`",
        "x.py:5: compares a plugin's name",
    ]
