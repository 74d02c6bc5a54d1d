"""`repeat: N` on follow_path: the laps in one plan, numbered on, checked by the validator,
declared as the whole course, flown closed loop and shown to the ground station."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest
from missionkit_plugins._common import laps

from missionkit.engine.registry import Registry
from missionkit.engine.world import Plan
from missionkit.guidance.frame import LocalFrame
from missionkit.mission.declarations import FollowsCourse
from missionkit.mission.types import Point
from missionkit.mission.validate import validate_text
from missionkit.onboard.status import publish_plan
from missionkit.simrun.run import run_simulation

PATROL = """\
version: 1
mission: patrol
description: Laps of a square round the harbour mouth.
origin: {lat: 22.0185, lon: 113.7120}
guidance: {speed: 1.5 m/s, victory_radius: 3 m}
limits: {time: 15 min}
initial: patrol
states:
  patrol:
    description: The laps.
    action:
      follow_path:
        waypoints:
          - {x: 0, y: 0}
          - {x: 40, y: 0}
          - {x: 40, y: 40}
          - {x: 0, y: 40}
          - {x: 0, y: 0}
        corners: turn_in_place
        repeat: REPEAT
  finished:
    description: Done; thrusters at zero.
    action: stop
    final: true
transitions:
  - {from: patrol, to: finished, when: path_done}
"""

REGISTRY = Registry.discover()
SQUARE = [Point(x=0, y=0), Point(x=40, y=0), Point(x=40, y=40), Point(x=0, y=40)]


def test_a_closed_path_goes_on_from_its_first_leg_an_open_one_goes_back() -> None:
    closed = [*SQUARE, Point(x=0, y=0)]
    assert [(p.x, p.y) for p in laps(closed, 3)] == [
        (0, 0), (40, 0), (40, 40), (0, 40)] * 3 + [(0, 0)]
    assert laps(SQUARE, 2) == SQUARE + SQUARE  # back from (0, 40) to (0, 0), then again
    assert laps(SQUARE, 1) == SQUARE


@pytest.mark.parametrize("bad", ["0", "101", "1.5", "three"])
def test_the_validator_names_a_bad_repeat_where_it_is(bad: str) -> None:
    result = validate_text(PATROL.replace("REPEAT", bad), REGISTRY, "patrol.yaml")
    assert result.mission is None
    [diag] = [d for d in result.diagnostics if d.severity == "error"]
    assert "`repeat`" in diag.message and diag.line == 20, diag


def test_the_whole_course_is_declared() -> None:
    result = validate_text(PATROL.replace("REPEAT", "3"), REGISTRY, "patrol.yaml")
    assert result.mission is not None, result.diagnostics
    [(_, course)] = result.mission.declared(FollowsCourse)
    assert len(course.waypoints) == 13


def test_three_laps_closed_loop_and_the_ground_stations_mission(tmp_path: Path) -> None:
    path = tmp_path / "patrol.yaml"
    path.write_text(PATROL.replace("REPEAT", "3"))
    run = run_simulation(path, world="worlds/calm.yaml", seed=0)
    assert run.completed, (run.final_state, run.halted_reason)
    [flown] = run.paths
    assert len(flown) == 13  # one plan: 12 legs, numbered on through the laps
    legs = run.log.column("leg")
    assert int(legs.max()) == 11 and sorted(set(legs[legs >= 0].astype(int))) == list(range(12))

    class Gcs:  # stands for MavlinkGcsLink: its mission transfer and set_mission
        def __init__(self) -> None:
            self.mission = SimpleNamespace(busy=False)
            self.items: list[tuple[float, float]] = []

        def set_mission(self, items: list[tuple[float, float]]) -> None:
            self.items = items

    gcs = Gcs()
    plan = Plan("patrol", tuple(flown))
    assert publish_plan(gcs, LocalFrame(22.0185, 113.7120), plan, None) == plan.waypoints
    assert len(gcs.items) == 13  # a download gets every lap's waypoints
