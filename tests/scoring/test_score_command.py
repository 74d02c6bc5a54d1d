"""`missionkit score RUN_DIR`: exit codes, text and JSON output, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from scoring_folders import write_folder

from missionkit.cli import main

ROOT = Path(__file__).resolve().parents[2]


def test_passed_run_exits_0_with_one_line_per_figure(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = write_folder(tmp_path / "run")  # generic: completed, the ball 5 m off the track
    assert main(["score", str(folder)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"{folder}: lap (generic): PASSED"
    assert [line.split()[0] for line in out[1:]] == [
        "completed", "time_s", "balls_total", "contacts", "min_clearance_m"]
    assert out[1].split() == ["completed", "yes"]
    assert out[5].split() == ["min_clearance_m", "4.050"]  # 5 - 0.7 half beam - 0.25


def test_failed_run_exits_1_and_lists_the_reasons(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scene = {"objects": [{"id": 8, "colour": "red", "x_m": 2.0, "y_m": 0.5}]}
    folder = write_folder(tmp_path / "run", scene=scene, summary={"completed": False})
    assert main(["score", str(folder)]) == 1
    out = capsys.readouterr().out
    assert out.splitlines()[0].endswith("lap (generic): FAILED")
    assert "  failed: not completed: final state S2 at t=4.9 s\n" in out
    assert "  failed: red ball (id 8): contact at t=" in out


def test_json_format(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = write_folder(tmp_path / "run", scene={"objects": []})
    assert main(["score", str(folder), "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["task"] == "generic" and doc["passed"] is True and doc["failures"] == []
    assert doc["figures"]["min_clearance_m"] is None  # NaN (no ball) is null, valid JSON
    assert doc["figures"]["balls_total"] == 0


def test_task_option_and_mission_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                      ) -> None:
    folder = write_folder(tmp_path / "run")
    mission = str(ROOT / "missions" / "task3_rescue.yaml")
    # Scored as Task 3 against the rescue mission: no yellow ball, the time is short, so
    # the task's rules pass; but the 5 s run swept none of the mission's area.
    assert main(["score", str(folder), "--task", "task3", "--mission", mission]) == 1
    out = capsys.readouterr().out
    assert "(task3): FAILED" in out and "time_limit_s" in out and "yellow_circled" in out
    assert out.count("  failed: ") == 1
    assert "  failed: sweep of S1, S2: covered 0.0% of its area" in out


def _one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("missionkit score: ")
    return lines[0]


def test_missing_folder_and_broken_scene_exit_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    line = _one_line_error(capsys, ["score", str(tmp_path / "nope")])
    assert line == f"missionkit score: {tmp_path / 'nope'}: no such run folder"
    folder = write_folder(tmp_path / "run")
    (folder / "scene.json").write_text('{"objects": [')
    line = _one_line_error(capsys, ["score", str(folder)])
    assert line.startswith(f"missionkit score: {folder / 'scene.json'}:1:")
    assert "bad JSON" in line


def test_mission_that_cannot_be_found_or_task2_without_one_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = write_folder(tmp_path / "run", scene={"files": {"mission": "gone/task2.yaml"}})
    line = _one_line_error(capsys, ["score", str(folder)])
    assert line.endswith("gone/task2.yaml: mission file not found (give --mission FILE)")
    folder = write_folder(tmp_path / "run2")
    line = _one_line_error(capsys, ["score", str(folder), "--task", "task2"])
    assert line.endswith("task 2 needs the mission (its avoid actions are the expected ones)")


def test_as_a_user_runs_it(tmp_path: Path) -> None:
    folder = write_folder(tmp_path / "run", summary={"completed": False})
    proc = subprocess.run(
        [sys.executable, "-m", "missionkit", "score", str(folder)],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"},
    )
    assert proc.returncode == 1, proc.stderr
    assert "FAILED" in proc.stdout and proc.stderr == ""
    (folder / "summary.json").unlink()
    proc = subprocess.run(
        [sys.executable, "-m", "missionkit", "score", str(folder)],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"},
    )
    assert proc.returncode == 2
    assert proc.stderr == f"missionkit score: {folder / 'summary.json'}: missing (not a run " \
                          "folder?)\n"
