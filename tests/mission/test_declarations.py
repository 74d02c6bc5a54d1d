"""Declarations in the mission language: each kind checks its values, the validator
attaches them to the mission in file order, and a plugin that cannot declare is a
diagnostic at its position, never a traceback."""

from __future__ import annotations

import pickle
from collections.abc import Iterator
from typing import Any

import pytest
from pydantic import Field

from missionkit.engine.plugin import ActionSpec, CheckContext, Finding, Params
from missionkit.engine.registry import Registry
from missionkit.mission.declarations import (
    DECLARATION_KINDS,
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
from missionkit.mission.diagnostics import CODES
from missionkit.mission.model import PluginAction
from missionkit.mission.types import Point
from missionkit.mission.validate import validate_text

SQUARE = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]


# --- the kinds -----------------------------------------------------------------------


def test_points_may_be_given_as_pairs_and_are_kept_as_a_tuple_of_points() -> None:
    sweep = SweepsArea(SQUARE, start=(0, 0), lane_spacing_m=5)  # type: ignore[arg-type]
    assert sweep.area == tuple(Point(x=x, y=y) for x, y in SQUARE)
    assert sweep.start == Point(x=0.0, y=0.0) and sweep.lane_spacing_m == 5.0
    assert isinstance(sweep.lane_spacing_m, float)
    assert hash(sweep) == hash(SweepsArea(tuple(sweep.area), Point(x=0, y=0), 5.0))
    assert pickle.loads(pickle.dumps(sweep)) == sweep
    with pytest.raises(AttributeError):
        sweep.start = Point(x=1, y=1)  # type: ignore[misc]


@pytest.mark.parametrize(
    ("build", "error", "words"),
    [
        (lambda: SweepsArea(SQUARE[:2], (0, 0)), ValueError, "at least 3 points"),
        (lambda: SweepsArea(SQUARE, "corner"), TypeError, "SweepsArea.start"),
        (lambda: SweepsArea("abc", (0, 0)), TypeError, "sequence of points"),
        (lambda: SweepsArea(SQUARE, (0, 0), lane_spacing_m=0), ValueError, "above 0"),
        (lambda: SweepsArea(SQUARE, (0, 0), footprint_m=float("nan")), ValueError, "finite"),
        (lambda: FollowsCourse([(0, 0)]), ValueError, "at least 2 points"),
        (lambda: FollowsCourse([(0, 0), (1, 1)], victory_radius_m=-1), ValueError, "above 0"),
        (lambda: PassesGate("purple", 1, 5), ValueError, "not a colour perception knows"),
        (lambda: PassesGate("black", 5, 5), ValueError, "must be below"),
        (lambda: CirclesTargets("yellow", 0), ValueError, "radius_m"),
        (lambda: CirclesTargets("yellow", 4, points=2), ValueError, "int >= 3"),
        (lambda: CirclesTargets("yellow", True), TypeError, "must be a number"),
        (lambda: ApproachesTargets("Yellow"), ValueError, "not a colour"),
        (lambda: PassesObject("yellow", "port"), ValueError, "left, right, around"),
        (lambda: TakesUploadedWaypoints("way points"), ValueError, "must name a param"),
        (lambda: HoldsStation((1, 2), 0), ValueError, "HoldsStation.radius_m"),
        (lambda: HoldsStation("here", 3), TypeError, "HoldsStation.position"),
    ],
)
def test_kinds_refuse_bad_values(build: Any, error: type[Exception], words: str) -> None:
    with pytest.raises(error, match=words):
        build()


def test_the_kinds_missionkit_reads() -> None:
    assert set(DECLARATION_KINDS) == {SweepsArea, FollowsCourse, PassesGate, PassesObject,
                                      ApproachesTargets, CirclesTargets, HoldsStation,
                                      TakesUploadedWaypoints}
    assert all(issubclass(k, Declaration) for k in DECLARATION_KINDS)



# --- the spec ------------------------------------------------------------------------


class SweepParams(Params):
    """A square sweep round a centre."""

    centre: Point = Field(description="centre point")
    half: float = Field(10.0, description="half side, metres")


def _square(p: SweepParams) -> list[Declaration]:
    c, h = p.centre, p.half
    return [SweepsArea([(c.x - h, c.y - h), (c.x + h, c.y - h), (c.x + h, c.y + h),
                        (c.x - h, c.y + h)], start=c, lane_spacing_m=h / 2)]


def test_declares_and_its_kinds_go_together() -> None:
    with pytest.raises(TypeError, match="together"):
        ActionSpec("a", SweepParams, "s", declares=_square)
    with pytest.raises(TypeError, match="together"):
        ActionSpec("a", SweepParams, "s", declaration_kinds=(SweepsArea,))
    with pytest.raises(TypeError, match="Declaration subclasses"):
        ActionSpec("a", SweepParams, "s", declares=_square,
                   declaration_kinds=(dict,))  # type: ignore[arg-type]
    assert ActionSpec("a", SweepParams, "s").declarations(SweepParams(centre=Point(x=0, y=0))) == ()


# --- the validator -------------------------------------------------------------------

MISSION = """\
version: 1
mission: declared
description: two states with plugin actions
origin: {lat: 22.0, lon: 113.0}
initial: idle
states:
  idle:
    description: wait
    action: stop
    on_exit: {square: {centre: {x: 1, y: 2}, half: 4}}
  work:
    description: two sweeps in a sequence
    action:
      sequence:
        - {square: {centre: {x: 50, y: 0}}}
        - parallel: [stop, {square: {centre: {x: 80, y: 0}, half: 6}}]
    final: true
transitions:
  - {from: idle, to: work, on: start}
"""


def _registry(spec: ActionSpec) -> Registry:
    return Registry.of(spec, *Registry.discover().load_all()[0])


def _sweep(x: float, y: float, half: float) -> SweepsArea:
    c = Point(x=x, y=y)
    return SweepsArea([(x - half, y - half), (x + half, y - half), (x + half, y + half),
                       (x - half, y + half)], start=c, lane_spacing_m=half / 2)


def test_the_mission_holds_every_declaration_in_file_order() -> None:
    spec = ActionSpec("square", SweepParams, "a square sweep", declares=_square,
                      declaration_kinds=(SweepsArea,))
    result = validate_text(MISSION, _registry(spec))
    assert result.ok and result.mission is not None, result.diagnostics
    mission = result.mission
    assert mission.declared(SweepsArea) == [
        ("idle", _sweep(1, 2, 4)), ("work", _sweep(50, 0, 10)), ("work", _sweep(80, 0, 6)),
    ]
    assert mission.declared(Declaration) == mission.declared(SweepsArea)
    assert mission.declared(CirclesTargets) == []
    leaf = mission.states["idle"].action
    assert isinstance(leaf, PluginAction) and leaf.declarations == ()
    assert pickle.loads(pickle.dumps(mission)).declared(SweepsArea) == \
        mission.declared(SweepsArea)


def test_hold_declares_its_station() -> None:
    hold = HoldsStation((3, 4), 2)  # type: ignore[arg-type]
    assert hold.position == Point(x=3.0, y=4.0) and hold.radius_m == 2.0
    assert HoldsStation(None, 3.0).position is None
    text = MISSION.replace("action: stop\n    on_exit",
                           "action: {hold: {radius: 4 m}}\n    on_exit")
    spec = ActionSpec("square", SweepParams, "a square sweep", declares=_square,
                      declaration_kinds=(SweepsArea,))
    result = validate_text(text, _registry(spec), "hold.yaml")
    assert result.mission is not None, result.diagnostics
    assert result.mission.declared(HoldsStation) == [("idle", HoldsStation(None, 4.0))]


def _where(text: str, needle: str, occurrence: int = 1) -> tuple[int, int]:
    lines = text.splitlines()
    hits = [(i + 1, ln.index(needle) + 1) for i, ln in enumerate(lines) if needle in ln]
    return hits[occurrence - 1]


def _raises(p: SweepParams) -> list[Declaration]:
    if p.half > 5:
        raise ZeroDivisionError("the spiral has no turns")
    return _square(p)


@pytest.mark.parametrize(
    ("declares", "kinds", "words"),
    [
        (_raises, (SweepsArea,), "ZeroDivisionError: the spiral has no turns"),
        (lambda p: [CirclesTargets("yellow", 4.0)], (SweepsArea,),
         "TypeError: declares returned a CirclesTargets, not one of its declaration_kinds "
         "(SweepsArea)"),
        (lambda p: [SweepsArea([(0, 0), (1, 0)], (0, 0))], (SweepsArea,),
         "ValueError: SweepsArea.area needs at least 3 points"),
        (lambda p: [PassesGate("mauve", 1, 2)], (PassesGate,), "not a colour"),
        (lambda p: 42, (SweepsArea,), "TypeError"),
    ],
)
def test_a_plugin_that_cannot_declare_is_a_diagnostic_at_its_position(
    declares: Any, kinds: tuple[type[Declaration], ...], words: str
) -> None:
    spec = ActionSpec("square", SweepParams, "a square sweep", declares=declares,
                      declaration_kinds=kinds)
    result = validate_text(MISSION, _registry(spec), "m.yaml")
    assert result.mission is None
    errors = [d for d in result.diagnostics if d.code == "plugin-error"]
    assert errors and all(d.severity == "error" for d in errors)
    # The second `square` (work's first child, half 10) is always among them.
    positions = {(d.line, d.col) for d in errors}
    assert _where(MISSION, "square", 2) in positions
    assert all(words in d.message and "plugin `square`: its declarations failed" in d.message
               for d in errors)
    assert "plugin-error" in CODES
    assert {d.code for d in result.diagnostics} == {"plugin-error"}


def test_a_raising_check_is_a_diagnostic_too() -> None:
    def check(p: SweepParams, ctx: CheckContext) -> Iterator[Finding]:
        yield from ()
        raise KeyError("area")

    spec = ActionSpec("square", SweepParams, "a square sweep", checker=check,
                      declares=_square, declaration_kinds=(SweepsArea,))
    result = validate_text(MISSION, _registry(spec), "m.yaml")
    assert result.mission is None
    assert {(d.line, d.col) for d in result.diagnostics} == {
        _where(MISSION, "square", n) for n in (1, 2, 3)
    }
    assert all("its check failed on these params: KeyError" in d.message
               for d in result.diagnostics)


def test_a_check_error_stops_the_declarations() -> None:
    called = []

    def check(p: SweepParams, ctx: CheckContext) -> Iterator[Finding]:
        yield Finding(("half",), "geometry", "too big")

    def declares(p: SweepParams) -> list[Declaration]:
        called.append(p)
        return _square(p)

    spec = ActionSpec("square", SweepParams, "a square sweep", checker=check,
                      declares=declares, declaration_kinds=(SweepsArea,))
    result = validate_text(MISSION, _registry(spec), "m.yaml")
    assert {d.code for d in result.diagnostics} == {"geometry"} and called == []


class DefaultedParams(Params):
    """A sweep whose params all have defaults, so a mission may name it bare."""

    half: float = Field(10.0, description="half side, metres")


def test_a_bare_plugin_that_cannot_declare_points_at_its_name() -> None:
    spec = ActionSpec("square", DefaultedParams, "a square sweep",
                      declares=lambda p: [FollowsCourse([(0, 0)])],
                      declaration_kinds=(FollowsCourse,))
    text = MISSION.replace("    on_exit: {square: {centre: {x: 1, y: 2}, half: 4}}\n", "")
    text = text.replace("action: stop\n", "action: square\n", 1)
    result = validate_text(text.replace("centre: {x: 50, y: 0}", "half: 3")
                           .replace("centre: {x: 80, y: 0}, ", ""), _registry(spec), "m.yaml")
    line, col = _where(text, "action: square")
    assert (line, col + len("action: ")) in {
        (d.line, d.col) for d in result.diagnostics if d.code == "plugin-error"
    }
    assert {d.code for d in result.diagnostics} == {"plugin-error"}
