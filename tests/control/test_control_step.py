"""The control step: one tick order for every driver, live tuning in place, overrides kept clear."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from missionkit.control import ControlSetupError, ControlStep, StepResult
from missionkit.engine.registry import Registry
from missionkit.guidance.requests import ApproachPoint, HoldPosition
from missionkit.guidance.state import NavState
from missionkit.mission.load import load_mission_text
from missionkit.simrun.run import run_simulation
from missionkit.testing import Scenario, ScriptedObject, run_mission

ROOT = Path(__file__).resolve().parents[2]
TASK1 = ROOT / "missions" / "task1_path.yaml"
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"

RETURN_MISSION = """\
version: 1
mission: out_and_back
description: two legs out; the operator calls the boat home across a keep-clear zone
origin: {lat: 22.0185, lon: 113.7120}
guidance: {speed: 1.5 m/s, victory_radius: 3 m}
keep_clear:
  - {colour: black, clearance: 3 m}
initial: ready
states:
  ready: {description: wait for start, action: stop}
  out:
    description: out along two legs
    action: {follow_path: {waypoints: [{x: 0, y: 0}, {x: 40, y: 0}, {x: 40, y: 40}]}}
  done: {description: finished, action: stop, final: true}
transitions:
  - {from: ready, to: out, on: start}
  - {from: out, to: done, when: path_done}
"""


def test_the_tick_order_is_written_in_one_place() -> None:
    """Only the control step ticks the engine and steps the autopilot."""
    callers: dict[str, set[str]] = {r"\.tick\(t": set(), r"autopilot\.step\(": set(),
                                    r"keep_clear\.apply\(": set()}
    for path in (ROOT / "missionkit").rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        for pattern, files in callers.items():
            if re.search(pattern, text):
                files.add(str(path.relative_to(ROOT)))
    assert callers[r"\.tick\(t"] == {"missionkit/control/step.py"}
    assert callers[r"autopilot\.step\("] == {"missionkit/control/step.py"}
    assert callers[r"keep_clear\.apply\("] == {"missionkit/control/safety.py"}


def _task1_on_leg(leg: int, **retune: float) -> tuple[list[int], list[str]]:
    """Task 1 on the kinematic boat, retuned once the plan is on ``leg`` with every
    waypoint before it reached; the legs of every later output, and the states."""
    legs_after: list[int] = []
    done = {"retuned": False}

    def on_step(control: ControlStep, result: StepResult) -> None:
        plan = control.engine.world.active_plan
        if done["retuned"]:
            if result.output is not None and result.output.leg_index is not None:
                legs_after.append(result.output.leg_index)
            return
        if plan is not None and plan.leg_index == leg and set(range(leg + 1)) <= plan.reached:
            for name, value in retune.items():
                control.retune(name, value)
            done["retuned"] = True

    trace = run_mission(TASK1, Scenario(duration_s=600.0), on_step=on_step)
    assert done["retuned"]
    return legs_after, trace.state_sequence


def test_a_mid_leg_retune_keeps_the_leg_and_the_reached_waypoints() -> None:
    """The bug of issue 11: a PARAM_SET rebuilt the autopilot, and the next output was
    leg 0 - the boat turned back to the first waypoint."""
    legs, states = _task1_on_leg(2, PID_KP=1.2, LOS_LOOKAHEAD=5.0, PID_KI=0.0)
    assert legs[0] == 2 and min(legs) == 2  # never back to an earlier leg
    assert legs == sorted(legs) and max(legs) == 4  # on to the last leg, in order
    assert states == ["ready", "follow", "finished"]


def test_a_speed_or_radius_retune_rebuilds_the_request_on_the_same_leg() -> None:
    legs, states = _task1_on_leg(1, CRUISE_SPEED=1.0, WP_RADIUS=4.0)
    assert legs[0] == 1 and legs == sorted(legs) and max(legs) == 4
    assert states == ["ready", "follow", "finished"]


def test_retune_refuses_unknown_names_and_values_out_of_range() -> None:
    control = ControlStep.for_mission(load_mission_text(RETURN_MISSION, Registry.discover()),
                                      Registry.discover())
    with pytest.raises(ControlSetupError, match="no parameter 'PID_KQ'"):
        control.retune("PID_KQ", 1.0)
    with pytest.raises(ControlSetupError, match="outside"):
        control.retune("CRUISE_SPEED", 50.0)


def _task1_sim(timeline: list) -> np.ndarray:  # type: ignore[type-arg]
    run = run_simulation(TASK1, world=ROOT / "worlds" / "task1_iivc.yaml", vessel=VESSEL,
                         seed=0, duration_s=120.0, timeline=timeline)
    return run.log.data[: run.log.n].copy()


def test_in_simulation_a_retune_to_the_same_values_changes_nothing() -> None:
    """In place means in place: a retune keeps every controller's state, so the same
    values give the very same trace, bit for bit."""
    plain = _task1_sim([])

    def same(control: ControlStep) -> None:
        control.retune("PID_KP", 0.8)
        control.retune("LOS_LOOKAHEAD", 3.8)
        control.retune("CRUISE_SPEED", 1.5)

    assert np.array_equal(plain, _task1_sim([(60.0, same)]), equal_nan=True)


def test_in_simulation_a_mid_leg_retune_keeps_the_leg() -> None:
    from missionkit.simrun.timeseries import INDEX

    data = _task1_sim([(60.0, lambda c: c.retune("PID_KP", 1.2))])
    t, leg = data[:, INDEX["t_s"]], data[:, INDEX["leg"]]
    before = leg[(t > 59.0) & (t < 60.0)]
    after = leg[(t >= 60.0) & (t < 62.0)]
    assert before.min() >= 1  # mid-course
    assert after.min() == before.max()  # the same leg after the retune
    moving = leg[leg >= 0]
    assert np.all(np.diff(moving) >= 0)  # and never back


def test_an_operator_return_keeps_clear_of_a_zone_on_its_straight_line() -> None:
    ball = (20.0, 20.0)  # off both legs out, on the straight line home from (40, 40)
    home_line_miss = abs(ball[0] - ball[1]) / math.sqrt(2)
    assert home_line_miss < 0.5  # a straight return would run it over
    sent = {"return": False}

    def on_step(control: ControlStep, result: StepResult) -> None:
        nav = result.nav
        if not sent["return"] and nav is not None and nav.y_m > 30.0:
            control.override(ApproachPoint(0.0, 0.0, 1.5, 3.0), "operator: return")
            sent["return"] = True

    trace = run_mission(
        load_mission_text(RETURN_MISSION, Registry.discover()),
        Scenario(objects=(ScriptedObject(1, "black", *ball, visible_within_m=60.0),),
                 duration_s=200.0),
        on_step=on_step,
    )
    assert sent["return"]
    assert trace.min_distance(*ball) >= 3.0
    _, x, y, _ = trace.positions[-1]
    assert math.hypot(x, y) < 4.0  # and it got home


def test_a_return_home_outside_the_geofence_stops_inside_it() -> None:
    mission = load_mission_text(
        RETURN_MISSION.replace(
            "initial: ready",
            "limits:\n  geofence: [{x: -10, y: -10}, {x: 60, y: -10}, {x: 60, y: 60}, "
            "{x: -10, y: 60}]\ninitial: ready"),
        Registry.discover())
    control = ControlStep.for_mission(mission, Registry.discover())
    control.send("start")
    control.override(HoldPosition(-50.0, 20.0, 3.0), "failsafe: hold far away")
    result = control.step(0.0, NavState(0.0, 10.0, 10.0, 0.0))
    assert isinstance(result.request, HoldPosition)
    assert (result.request.x_m, result.request.y_m) == pytest.approx((-7.0, 20.0), abs=0.01)
    assert result.planned is not None and result.override == "failsafe: hold far away"


def test_without_navigation_nothing_is_decided_and_the_thrusters_are_at_zero() -> None:
    control = ControlStep.for_mission(load_mission_text(RETURN_MISSION, Registry.discover()),
                                      Registry.discover())
    control.send("start")
    result = control.step(0.0, None)
    assert result.output is None and result.request is None
    assert result.command == control.zero and result.state == "ready"
    result = control.step(0.1, NavState(0.1, 0.0, 0.0, 0.0))
    assert result.state == "out" and [c.dest for c in result.changes] == ["out"]
