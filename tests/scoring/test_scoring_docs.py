"""docs/scoring.md: its Python example runs as written, and it explains every figure."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from missionkit.engine.registry import Registry
from missionkit.mission.model import Mission
from missionkit.mission.validate import validate_file, validate_text
from missionkit.scoring import (
    PlannedPath,
    RunRecord,
    check_mission,
    score_generic,
    score_task1,
    score_task2,
    score_task3,
)

ROOT = Path(__file__).resolve().parents[2]
GUIDE = ROOT / "docs" / "scoring.md"


def test_scoring_guide_example_runs(monkeypatch: pytest.MonkeyPatch,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    (block,) = re.findall(r"```python\n(.*?)```", GUIDE.read_text(encoding="utf-8"), re.DOTALL)
    monkeypatch.chdir(ROOT)
    exec(compile(block, "docs/scoring.md", "exec"), {})
    assert capsys.readouterr().out.startswith("task3 ")


def test_scoring_guide_explains_every_figure() -> None:
    n = 30
    rec = RunRecord(t_s=np.arange(n) * 0.1, x_m=np.linspace(0.0, 3.0, n), y_m=np.zeros(n),
                    heading_rad=np.zeros(n), state=("a",) * n, transitions=(), objects=(),
                    paths=(PlannedPath(((0.0, 0.0), (3.0, 0.0)), 1.0),), hull_length_m=2.5,
                    hull_beam_m=1.4, mission="m", completed=True, duration_s=2.9)
    registry = Registry.discover()
    task2 = validate_file(ROOT / "missions" / "task2_obstacle.yaml", registry).mission
    task3 = validate_file(ROOT / "missions" / "task3_rescue.yaml", registry).mission
    assert task2 is not None and task3 is not None
    names = {*score_task1(rec).figures, *score_task2(rec, task2).figures,
             *score_task3(rec).figures, *score_generic(rec).figures,
             *check_mission(rec, task2).figures, *check_mission(rec, task3).figures,
             *check_mission(rec, _every_check(registry)).figures}
    names = {re.sub(r"^obstacle_\d+_", "obstacle_N_", name) for name in names}
    names = {re.sub(r"^(clearance|targets)_[a-z]+_", r"\1_<colour>_", name) for name in names}
    names = {re.sub(r"^hold_[A-Za-z0-9_]+?_(max_m|radius_m)$", r"hold_<state>_\1", name)
             for name in names}
    names = {re.sub(r"^coverage_.+", "coverage_<state>", name) for name in names}
    text = GUIDE.read_text(encoding="utf-8")
    missing = sorted(name for name in names if f"`{name}`" not in text)
    assert not missing, missing


EVERY_CHECK = """\
version: 1
mission: every_check
description: one of each thing the checks read
origin: {lat: 22.0185, lon: 113.7120}
keep_clear: [{colour: black, clearance: 3 m}]
limits:
  time: 5 min
  geofence: [{x: -50, y: -50}, {x: 50, y: -50}, {x: 50, y: 50}, {x: -50, y: 50}]
initial: a
states:
  a: {description: sweep one, action: {lawnmower: {area: [{x: 0, y: 0}, {x: 20, y: 0},
      {x: 20, y: 10}], spacing: 5 m}}}
  b: {description: sweep two, action: {lawnmower: {area: [{x: 0, y: 0}, {x: -20, y: 0},
      {x: -20, y: 10}], spacing: 5 m}}}
  c: {description: circle, action: {orbit: {colour: red}}}
  d: {description: hold, action: hold, final: true}
transitions:
  - {from: a, to: b, when: path_done}
  - {from: b, to: c, when: path_done}
  - {from: c, to: d, when: arrived(5)}
"""


def _every_check(registry: Registry) -> Mission:
    result = validate_text(EVERY_CHECK, registry, "every_check.yaml")
    assert result.mission is not None, result.diagnostics
    return result.mission
