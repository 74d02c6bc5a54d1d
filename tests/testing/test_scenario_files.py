"""`missionkit test`: scenario files with expectations, for mission authors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from missionkit.mission.diagnostics import format_text
from missionkit.testing.scenario_file import read_scenario, run_scenario_file

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.name)
def test_shipped_scenarios_pass(path: Path) -> None:
    outcome, diags, _ = run_scenario_file(path)
    assert diags == []
    assert outcome.passed, outcome.failures


def test_a_failed_expectation_is_reported(tmp_path: Path) -> None:
    text = (ROOT / "scenarios" / "task3_one_ball_left.yaml").read_text()
    path = tmp_path / "wrong.yaml"
    path.write_text(
        text.replace("../missions/", str(ROOT / "missions") + "/").replace("rescued: 1",
                                                                           "rescued: 2")
    )
    outcome, _, _ = run_scenario_file(path)
    assert not outcome.passed
    assert outcome.failures == ["1 ball(s) rescued, expected 2"]


def test_a_broken_scenario_file_gets_positions(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(
        f"mission: {ROOT / 'missions' / 'task3_rescue.yaml'}\n"
        "duration: 5 m\n"
        "objects:\n"
        "  - {id: 1, colour: yelow, x: 1, y: 2, dropouts: [[5, 1]]}\n"
        "expect: {rescued: one}\n"
    )
    sf, diags, _ = read_scenario(path)
    assert sf is None
    got = {(d.line, d.col, d.code) for d in diags}
    assert got == {
        (2, 11, "wrong-dimension"),
        (4, 21, "bad-value"),
        (4, 50, "bad-value"),
        (5, 19, "wrong-type"),
    }


def test_cli_runs_a_folder_and_exits_by_the_verdict(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "missionkit", "test", str(ROOT / "scenarios" / "task3_abort.yaml"),
         str(ROOT / "scenarios" / "task1_course.yaml")],
        capture_output=True, text=True, timeout=120,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "2 passed, 0 failed" in out.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text("mission: nowhere.yaml\n")
    out = subprocess.run(
        [sys.executable, "-m", "missionkit", "test", str(bad)],
        capture_output=True, text=True, timeout=60,
    )
    assert out.returncode == 1
    assert "bad.yaml:1:10: error [io-error]" in out.stdout
    assert "Traceback" not in out.stdout + out.stderr


def test_names_the_mission_does_not_have_are_flagged_where_they_stand(tmp_path: Path) -> None:
    path = tmp_path / "names.yaml"
    path.write_text(
        f"mission: {ROOT / 'missions' / 'task3_rescue.yaml'}\n"
        "faults: [{at: 10 s, plugin: orbitt}]\n"
        "objects:\n"
        "  - {id: 1, colour: yellow, x: 60, y: -19}\n"
        "expect:\n"
        "  sequence: [S0, S1, SS2, S3]\n"
        "  visits: [s4, rescue]\n"
        "  final_state: finished\n"
        "  clearance: [{object: 2, at_least: 2 m}]\n"
    )
    outcome, diags, lines = run_scenario_file(path)
    assert not outcome.passed and outcome.trace is None
    where = "mission `task3_rescue` (task3_rescue.yaml)"
    assert format_text(diags, {str(path): lines}).replace(str(path), "names.yaml") == "\n".join([
        f"names.yaml:2:29: error [unknown-plugin] {where} uses no plugin `orbitt`; the fault "
        "would never happen (did you mean `orbit`?)",
        "    faults: [{at: 10 s, plugin: orbitt}]",
        "                                ^",
        f"names.yaml:6:22: error [unknown-state] no state named `SS2` in {where} "
        "(did you mean `S2`?)",
        "      sequence: [S0, S1, SS2, S3]",
        "                         ^",
        f"names.yaml:7:12: error [unknown-state] no state named `s4` in {where} "
        "(did you mean `S4`?)",
        "      visits: [s4, rescue]",
        "               ^",
        f"names.yaml:7:16: error [unknown-state] `rescue` in visits is a parent state of "
        f"{where}; a run enters its leaf states only (one of `S1`, `S2`, `S3`, `S4`)",
        "      visits: [s4, rescue]",
        "                   ^",
        f"names.yaml:8:16: error [unknown-state] no state named `finished` in {where} "
        "(states: S0, S1, S2, S3, S4)",
        "      final_state: finished",
        "                   ^",
        "names.yaml:9:24: error [bad-value] clearance: the scenario has no object 2 (objects: 1)",
        "      clearance: [{object: 2, at_least: 2 m}]",
        "                           ^",
    ])


def test_cli_reports_a_misspelled_state_and_fails(tmp_path: Path) -> None:
    text = (ROOT / "scenarios" / "task3_one_ball_left.yaml").read_text()
    assert "S4" in text
    path = tmp_path / "typo.yaml"
    path.write_text(text.replace("../missions/", str(ROOT / "missions") + "/")
                    .replace("S4", "S_4", 1))
    out = subprocess.run([sys.executable, "-m", "missionkit", "test", str(path)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 1
    assert "error [unknown-state] no state named `S_4`" in out.stdout
    assert "(did you mean `S4`?)" in out.stdout
    assert "FAIL  " + str(path) in out.stdout and "0 passed, 1 failed" in out.stdout
