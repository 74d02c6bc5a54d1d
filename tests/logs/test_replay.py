"""`missionkit replay`: the mission logic re-run on a recorded Task 3 run. Unchanged it
makes every recorded decision; a changed parameter is caught at the first tick it
matters, which the tests find independently from the recording."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from missionkit.cli import main
from missionkit.logs.read import read_run
from missionkit.logs.recorder import McapRecorder
from missionkit.logs.replay import (
    ReplayError,
    apply_overrides,
    parse_overrides,
    replay_run,
)
from missionkit.simrun.run import SimRun, run_simulation

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "missions" / "task3_rescue.yaml"
WORLD = ROOT / "worlds" / "task3_demo.yaml"
PID_MODES = ("follow", "approach", "hold_heading")


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, SimRun, Any]:
    out = tmp_path_factory.mktemp("replay") / "task3_rescue-0"
    run = run_simulation(MISSION, WORLD, seed=0, recorder=McapRecorder(out / "run.mcap"))
    return out, run, read_run(out / "run.mcap")


def test_unchanged_replay_makes_every_recorded_decision(
        folder: tuple[Path, SimRun, Any]) -> None:
    out, run, _log = folder
    result = replay_run(out)
    assert result.identical and result.first is None
    assert result.ticks == run.log.n
    assert "every decision matches" in result.format_text()


def test_heading_gain_differs_at_the_first_unsaturated_turn(
        folder: tuple[Path, SimRun, Any]) -> None:
    out, _run, log = folder
    # kp shows in the command once the heading PID's turn is not at its limit (where a
    # larger gain saturates the same): the first such tick of the recording.
    expected = next(
        m.data["tick"] for m in log.messages["/command"]
        if m.data["mode"] in PID_MODES and m.data["command"]["type"] == "CtrlCommand"
        and abs(m.data["command"]["turn"]) < 1.0)
    result = replay_run(out, overrides=["guidance.kp=1.2"])
    assert result.first is not None and result.first.tick == expected >= 1
    fields = {d.field for d in result.first_tick()}
    assert "command.turn" in fields and "state" not in fields and "request" not in fields
    assert result.differing_ticks > 100


def test_engage_distance_differs_where_the_ball_came_within_ten_metres(
        folder: tuple[Path, SimRun, Any]) -> None:
    out, run, log = folder
    ticks = list(log.ticks())
    # independently: the first tick in S3 (to ball) whose INS position is within 10 m of
    # a yellow track, from the recorded stream
    previous = {t.index: ticks[i - 1].state for i, t in enumerate(ticks) if i}
    d_ball_tick = next(
        t.index for t in ticks
        if previous.get(t.index) == "S3" and t.nav is not None and any(
            o.colour == "yellow" and math.hypot(o.x_m - t.nav.x_m, o.y_m - t.nav.y_m) < 10.0
            for o in t.tracks))
    (s3_s4,) = [tr for tr in run.transitions if (tr.source, tr.dest) == ("S3", "S4")][:1]
    assert d_ball_tick == round(s3_s4.t_s / 0.1)
    result = replay_run(out, overrides=["engage=8 m"])
    assert result.first is not None and result.first.tick == d_ball_tick
    state = [d for d in result.first_tick() if d.field == "state"]
    assert [(d.recorded, d.replayed) for d in state] == [("S4", "S3")]
    assert result.first.t_s == pytest.approx(s3_s4.t_s)


def test_overrides_edit_only_the_value() -> None:
    text = MISSION.read_text(encoding="utf-8")
    edited = apply_overrides(text, parse_overrides(["engage=8 m", "guidance.kp=1.2"]))
    old, new = text.splitlines(), edited.splitlines()
    assert len(old) == len(new)
    changed = [(a, b) for a, b in zip(old, new, strict=True) if a != b]
    assert [b.split("#")[0].strip() for _a, b in changed] == ["engage: 8 m", "kp: 1.2"]
    added = apply_overrides("guidance:\n  kp: 0.8\nlimits: {time: 5 min}\n",
                            parse_overrides(["guidance.ki=0.1", "limits.geofence_m=3"]))
    assert added == "guidance:\n  kp: 0.8\n  ki: 0.1\nlimits: {time: 5 min, geofence_m: 3}\n"
    with pytest.raises(ReplayError, match="no param `engag`"):
        apply_overrides(text, parse_overrides(["engag=8 m"]))
    with pytest.raises(ReplayError, match="expected NAME=VALUE"):
        parse_overrides(["engage"])
    with pytest.raises(ReplayError, match="has no `nosuch`"):
        apply_overrides(text, parse_overrides(["nosuch.kp=1"]))


def test_cli_folder_json_and_errors(folder: tuple[Path, SimRun, Any],
                                    capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out, _run, _log = folder
    assert main(["replay", str(out)]) == 0
    assert "every decision matches" in capsys.readouterr().out
    assert main(["replay", str(out / "run.mcap"), "--set", "engage=8 m", "--format",
                 "json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["identical"] is False and report["first"]["tick"] > 0
    assert report["first"]["differences"][0]["field"] == "state"
    assert main(["replay", str(tmp_path / "nothing.mcap")]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and "no such file" in captured.err
    assert main(["replay", str(out), "--set", "engage"]) == 2
    assert "expected NAME=VALUE" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text(MISSION.read_text(encoding="utf-8").replace("initial: S0", "initial: S9"))
    assert main(["replay", str(out), "--mission", str(bad)]) == 2
    assert "S9" in capsys.readouterr().err


def test_tolerance_covers_numeric_differences_only(folder: tuple[Path, SimRun, Any]) -> None:
    out, _run, _log = folder
    # a heading gain changes the commands but none of the mission's decisions
    loose = replay_run(out, overrides=["guidance.kp=1.2"], tolerance=10.0)
    assert loose.identical
    # a different engage distance changes the state: no tolerance hides that
    assert not replay_run(out, overrides=["engage=8 m"], tolerance=10.0).identical
    with pytest.raises(ReplayError, match="tolerance"):
        replay_run(out, tolerance=-1.0)


def test_a_truncated_log_is_replayed_to_its_last_whole_record(
        folder: tuple[Path, SimRun, Any], tmp_path: Path) -> None:
    out, run, _log = folder
    data = (out / "run.mcap").read_bytes()
    cut = tmp_path / "run.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])  # killed: no footer, a chunk cut short
    result = replay_run(cut, mission=str(MISSION))
    assert result.truncated and result.identical
    assert 0 < result.ticks < run.log.n
    assert "truncated log" in result.format_text() and "mcap recover" in result.format_text()
