"""The operator in the simulator: a timeline of ground-station events (--event, a world's
`timeline:`, a scenario's `events:`), the `return` event and home, `return_home`, and a
default run length that leaves time to come home."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from missionkit.cli import main
from missionkit.mission.timeline import TimelineError, parse_event
from missionkit.simrun.run import default_duration, run_simulation
from missionkit.simrun.setup import load_mission
from missionkit.testing.scenario_file import run_scenario_file

PATROL = """\
version: 1
mission: patrol
description: Laps of a square round the harbour mouth.
origin: {lat: 22.0185, lon: 113.7120}
guidance: {speed: 1.5 m/s, victory_radius: 3 m}
limits: {time: LIMIT}
initial: patrol
states:
  patrol:
    description: The laps.
    action:
      follow_path:
        waypoints: [{x: 0, y: 0}, {x: 60, y: 0}, {x: 60, y: 60}, {x: 0, y: 60}, {x: 0, y: 0}]
        repeat: 3
  going_home:
    description: Time is up; back to the start.
    action: return_home
  finished:
    description: Done; thrusters at zero.
    action: stop
    final: true
transitions:
  - {from: patrol, to: finished, when: path_done}
  - {from: patrol, to: going_home, on: time_limit}
  - {from: going_home, to: finished, when: done}
"""


def write(tmp_path: Path, limit: str = "15 min", extra: str = "") -> Path:
    path = tmp_path / "patrol.yaml"
    path.write_text(PATROL.replace("LIMIT", limit) + extra)
    return path


def test_events_are_read_as_written_or_refused_with_the_reason() -> None:
    assert parse_event("60s:pause").pair() == (60.0, "pause")
    assert parse_event("1.5 min:return").pair() == (90.0, "return")
    assert parse_event("90:resume").pair() == (90.0, "resume")
    for text, why in (("pause", "write TIME:EVENT"), ("60s:jump", "no operator event 'jump'"),
                      ("60 furlongs:pause", "unknown unit"), ("x:pause", "as a time")):
        with pytest.raises(TimelineError, match=why):
            parse_event(text)


def test_sim_event_flag_errors_are_one_line(tmp_path: Path, capsys) -> None:
    assert main(["sim", str(write(tmp_path)), "--event", "60s:jump"]) == 2
    assert capsys.readouterr().err.strip() == (
        "missionkit sim: --event '60s:jump': no operator event 'jump' "
        "(one of start, abort, pause, resume, return)")


def test_the_operators_return_goes_home_and_ends_the_run_there(tmp_path: Path) -> None:
    run = run_simulation(write(tmp_path), world="worlds/calm.yaml", seed=0,
                         timeline=[(40.0, "pause"), (60.0, "resume"), (100.0, "return")])
    assert run.returned_home and not run.completed
    x, y = run.log.column("true_x_m"), run.log.column("true_y_m")
    assert math.hypot(x[run.log.n - 1], y[run.log.n - 1]) < 4.0  # home is the start
    t = run.log.column("t_s")[: run.log.n]
    speed = run.log.column("sog_mps")[: run.log.n]
    paused = (t > 45.0) & (t < 58.0)
    assert speed[paused].max() < 0.8  # held station while paused
    assert 100.0 < run.duration_s < 100.0 + 120.0


def test_a_worlds_timeline_is_the_same_as_the_flag(tmp_path: Path) -> None:
    world = tmp_path / "harbour.yaml"
    world.write_text("name: harbour\ntimeline:\n  - {at: 100 s, send: return}\n")
    by_world = run_simulation(write(tmp_path), world=world, seed=0)
    by_flag = run_simulation(write(tmp_path), world="worlds/calm.yaml", seed=0,
                             timeline=[(100.0, "return")])
    assert by_world.returned_home and by_world.duration_s == by_flag.duration_s


def test_a_mission_that_goes_home_after_its_time_limit_gets_the_time_to(
        tmp_path: Path) -> None:
    path = write(tmp_path, limit="2 min")
    mission = load_mission(path)
    # the limit, then 1.5 x the farthest waypoint (84.9 m) at 1.5 m/s and 60 s
    assert default_duration(mission) == pytest.approx(120.0 + 1.5 * 84.85 / 1.5 + 60.0,
                                                      abs=0.1)
    run = run_simulation(path, world="worlds/calm.yaml", seed=0)
    assert [c.dest for c in run.transitions][-2:] == ["going_home", "finished"]
    assert run.final_state == "finished" and run.duration_s > 120.0


def test_a_missions_own_return_transition_wins_over_the_built_in_way_home(
        tmp_path: Path) -> None:
    path = write(tmp_path, extra="  - {from: patrol, to: going_home, on: return}\n")
    run = run_simulation(path, world="worlds/calm.yaml", seed=0, timeline=[(50.0, "return")])
    assert not run.returned_home and run.final_state == "finished"
    assert "going_home" in [c.dest for c in run.transitions]


def test_a_scenario_sends_the_same_events(tmp_path: Path) -> None:
    write(tmp_path)
    scenario = tmp_path / "home.yaml"
    scenario.write_text(
        "mission: patrol.yaml\nduration: 2 min\n"
        "events: [{at: 0 s, send: start}, {at: 30 s, send: return}]\n"
        "expect: {not_visited: [finished, going_home]}\n")
    outcome, diags, _ = run_scenario_file(scenario)
    assert outcome.passed and not diags, (outcome.failures, diags)
    trace = outcome.trace
    assert trace is not None
    # the kinematic boat went home and held there: its last position is at the start
    _, x, y, _ = trace.positions[-1]
    assert math.hypot(x, y) < 3.0
    assert any(e.kind == "return" for e in trace.entries)
