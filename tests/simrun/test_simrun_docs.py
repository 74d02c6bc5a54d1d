"""The Python example of docs/simulation-runs.md runs; the documented columns exist."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from missionkit.simrun.timeseries import COLUMNS

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "simulation-runs.md").read_text(encoding="utf-8")


def test_python_example_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    (snippet,) = re.findall(r"```python\n(.*?)```", DOC, flags=re.S)
    exec(compile(snippet, "docs/simulation-runs.md", "exec"), {})


def test_every_column_is_documented() -> None:
    for name in COLUMNS:
        assert re.search(rf"(?<![\w.]){re.escape(name)}(?!\w)", DOC), name
