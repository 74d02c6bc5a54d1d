"""The Python examples of docs/plugins.md and docs/testing.md run as written."""

from __future__ import annotations

import re
import sys
import textwrap
from pathlib import Path

import pytest

from missionkit.engine.registry import Registry
from missionkit.mission.declarations import SweepsArea
from missionkit.mission.types import Point
from missionkit.mission.validate import validate_text
from missionkit.sim.layout import resolve_objects
from missionkit.sim.world import world_from_mapping
from missionkit.testing import Scenario, run_mission
from missionkit.testing.contract import check_plugin_contract

ROOT = Path(__file__).resolve().parents[2]


def python_blocks(name: str) -> list[str]:
    text = (ROOT / "docs" / name).read_text(encoding="utf-8")
    return re.findall(r"```python[^\n]*\n(.*?)```", text, re.DOTALL)


@pytest.fixture()
def spiral_package(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    pkg = tmp_path / "my_search"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    modules = []
    for block in python_blocks("plugins.md"):
        first = block.splitlines()[0]
        if first.startswith("# my_search/"):
            name = first.split()[1].removeprefix("my_search/").rstrip(":")
            (pkg / name).write_text(block)
            modules.append(name)
    assert modules == ["spiral.py", "spiral_check.py", "spiral_behaviour.py", "spiral_sweep.py"]
    monkeypatch.syspath_prepend(str(tmp_path))
    yield
    for mod in [m for m in sys.modules if m.startswith("my_search")]:
        del sys.modules[mod]


SPIRAL_MISSION = textwrap.dedent(
    """\
    version: 1
    mission: spiral_search
    description: spiral out from a datum
    origin: {lat: 22.0, lon: 113.0}
    initial: idle
    states:
      idle: {description: wait, action: stop}
      search:
        description: spiral
        action: {spiral: {centre: {x: 30, y: 0}, turns: 2, spacing: 8 m}}
      done: {description: finished, action: stop, final: true}
    transitions:
      - {from: idle, to: search, on: start}
      - {from: search, to: done, when: done}
    """
)


def test_the_spiral_plugin_keeps_the_contract_and_runs(spiral_package) -> None:
    from my_search.spiral import ACTION  # type: ignore[import-not-found]

    check_plugin_contract(ACTION)
    registry = Registry.of(ACTION, *Registry.discover().load_all()[0])
    mission = validate_text(SPIRAL_MISSION, registry).mission
    assert mission is not None
    trace = run_mission(mission, Scenario(duration_s=300.0), registry=registry)
    assert trace.state_sequence == ["idle", "search", "done"] and trace.faults == []


def test_the_checker_and_the_finishing_spiral_run(spiral_package) -> None:
    from dataclasses import replace

    from my_search.spiral import ACTION
    from my_search.spiral_check import check_spiral  # type: ignore[import-not-found]
    from my_search.spiral_sweep import FinishingSpiral  # type: ignore[import-not-found]

    action = replace(ACTION, checker=check_spiral, behaviour=FinishingSpiral)
    assert check_plugin_contract(action).ok
    registry = Registry.of(action, *Registry.discover().load_all()[0])
    too_far = SPIRAL_MISSION.replace("turns: 2, spacing: 8 m", "turns: 60, spacing: 10 m")
    (diag,) = validate_text(too_far, registry).diagnostics
    assert (diag.line, diag.code) == (10, "geometry") and "reaches 600 m out" in diag.message
    mission = validate_text(SPIRAL_MISSION.replace("spacing: 8 m", "spacing: 8 m, speed: 2"),
                            registry).mission
    assert mission is not None
    trace = run_mission(mission, Scenario(duration_s=1500.0), registry=registry)
    assert trace.state_sequence == ["idle", "search", "done"] and trace.faults == []


def test_the_spiral_declares_its_sweep_and_gets_a_task3_layout(spiral_package) -> None:
    from my_search.spiral import ACTION

    registry = Registry.of(ACTION, *Registry.discover().load_all()[0])
    mission = validate_text(SPIRAL_MISSION, registry).mission
    assert mission is not None
    ((state, sweep),) = mission.declared(SweepsArea)
    corners = [(p.x, p.y) for p in sweep.area]
    assert state == "search" and corners == [(14, -16), (46, -16), (46, 16), (14, 16)]
    assert sweep.start == Point(x=30, y=0) and sweep.lane_spacing_m == 8.0
    world = world_from_mapping({"name": "spiral", "sea_state": "calm",
                                "layout": {"generator": "task3"}})
    balls = resolve_objects(world, mission, 0)
    assert len(balls) >= 4
    assert all(17 <= b.x_m <= 43 and -13 <= b.y_m <= 13 for b in balls)  # 3 m inside


def test_the_testing_guide_example_passes(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    for block in python_blocks("testing.md"):
        namespace: dict[str, object] = {}
        exec(block, namespace)
        tests = [v for k, v in namespace.items() if k.startswith("test_") and callable(v)]
        assert tests
        for test in tests:
            test()
