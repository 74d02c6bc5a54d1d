"""docs/scoring.md: its Python example runs as written, and it explains every figure."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from missionkit.engine.registry import Registry
from missionkit.mission.validate import validate_file
from missionkit.scoring import (
    PlannedPath,
    RunRecord,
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
    task2 = validate_file(ROOT / "missions" / "task2_obstacle.yaml", Registry.discover()).mission
    names = {*score_task1(rec).figures, *score_task2(rec, task2).figures,
             *score_task3(rec).figures, *score_generic(rec).figures}
    names = {re.sub(r"^obstacle_\d+_", "obstacle_N_", name) for name in names}
    text = GUIDE.read_text(encoding="utf-8")
    missing = sorted(name for name in names if f"`{name}`" not in text)
    assert not missing, missing
