"""The checks a mission's declarations call for, on hand-written run folders.

Each check has a passing and a failing run: keep-clear clearances, targets of the
mission's colour circled, holds, sweep coverage, geofence and the time limit; the
generic scorer is those checks, and `--task task3` names red targets red. One run that
breaks a clearance is scored by `missionkit score` against a golden text output.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest
from scoring_folders import write_run

from missionkit.cli import main
from missionkit.engine.registry import Registry
from missionkit.mission.model import Mission
from missionkit.mission.validate import validate_text
from missionkit.scoring import (
    MIN_COVERAGE,
    load_run,
    score_generic,
    score_run,
    score_task3,
    sweep_coverage,
)
from missionkit.scoring.checks import (
    coverage_check,
    geofence_check,
    hold_check,
    keep_clear_check,
    targets_check,
    time_check,
)

HERE = Path(__file__).resolve().parent
GOLDEN = HERE / "golden"
DT = 0.1

PATROL = """\
version: 1
mission: patrol
description: North past a black buoy, then hold where it arrived.
origin: {lat: 22.0185, lon: 113.7120}
keep_clear:
  - {colour: black, clearance: 3 m}
limits:
  time: 60 s
  geofence: [{x: -10, y: -10}, {x: 60, y: -10}, {x: 60, y: 10}, {x: -10, y: 10}]
initial: go
states:
  go:
    description: North along y = 0.
    action: {follow_path: {waypoints: [{x: 0, y: 0}, {x: 40, y: 0}]}}
  wait:
    description: Hold where it arrived.
    action: {hold: {radius: 3 m}}
    final: true
transitions:
  - {from: go, to: wait, when: path_done}
"""

RED_RESCUE = """\
version: 1
mission: red_rescue
description: Sweep an area and circle every red ball.
origin: {lat: 22.0185, lon: 113.7120}
limits: {time: 10 min}
guidance: {victory_radius: 1 m}
initial: sweep
states:
  sweep:
    description: Sweep the area in lanes 10 m apart.
    action:
      lawnmower:
        area: [{x: 0, y: 0}, {x: 40, y: 0}, {x: 40, y: 20}, {x: 0, y: 20}]
        spacing: 10 m
  close_in:
    description: Head for the red ball.
    action: {approach: {colour: red}}
  circle:
    description: Circle it.
    action: {orbit: {colour: red, radius: 5 m}}
  done:
    description: Stop.
    action: stop
    final: true
transitions:
  - {from: sweep, to: close_in, when: seen(red)}
  - {from: close_in, to: circle, when: d_ball < 10 m}
  - {from: circle, to: sweep, when: arrived(5)}
  - {from: sweep, to: done, when: path_done}
"""


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.discover()


def _mission(registry: Registry, text: str) -> Mission:
    result = validate_text(text, registry, "test.yaml")
    assert result.mission is not None, result.diagnostics
    return result.mission


def _line(x0: float, y0: float, x1: float, y1: float, speed: float = 1.0) -> np.ndarray:
    n = max(2, round(math.hypot(x1 - x0, y1 - y0) / (speed * DT)) + 1)
    return np.column_stack((np.linspace(x0, x1, n), np.linspace(y0, y1, n)))


def _circle(cx: float, cy: float, r: float, start_deg: float = 180.0, turns: float = 1.1
            ) -> np.ndarray:
    a = np.radians(start_deg) + np.linspace(0.0, 2 * math.pi * turns, 400)
    return np.column_stack((cx + r * np.cos(a), cy + r * np.sin(a)))


def _run(tmp_path: Path, legs: list[tuple[str, np.ndarray]], *, name: str = "patrol",
         balls: list[dict[str, object]] | None = None, completed: bool = True,
         mission_file: str | None = None) -> Path:
    xy = np.vstack([track for _, track in legs])
    states = [s for s, track in legs for _ in range(len(track))]
    t = np.arange(len(xy)) * DT
    return write_run(tmp_path / "run", t, xy[:, 0], xy[:, 1], states, objects=balls,
                     mission=name, completed=completed, mission_file=mission_file)


def _ball(ident: int, colour: str, x: float, y: float) -> dict[str, object]:
    return {"id": ident, "colour": colour, "x_m": x, "y_m": y, "size_m": 0.5, "role": None}


# ------------------------------------------------------------------- coverage


def test_coverage_of_one_lane_is_its_width_over_the_area() -> None:
    area = [(0.0, 0.0), (20.0, 0.0), (20.0, 10.0), (0.0, 10.0)]
    lane = np.array([[-5.0, 5.0], [25.0, 5.0]])  # two points: the leg between them counts
    assert sweep_coverage(lane, area, 4.0) == pytest.approx(0.4)
    assert sweep_coverage(lane, area, 4.0, cell_m=0.25) == pytest.approx(0.4)
    assert sweep_coverage(lane, area, 30.0) == 1.0
    assert sweep_coverage(np.empty((0, 2)), area, 4.0) == 0.0
    assert sweep_coverage(np.array([[100.0, 100.0]]), area, 4.0) == 0.0


def test_coverage_of_a_disc_and_a_triangle() -> None:
    square = [(-20.0, -20.0), (20.0, -20.0), (20.0, 20.0), (-20.0, 20.0)]
    share = sweep_coverage(np.array([[0.0, 0.0]]), square, 20.0, cell_m=0.2)
    assert share == pytest.approx(math.pi * 100 / 1600, rel=0.01)
    triangle = [(0.0, 0.0), (10.0, 0.0), (0.0, 10.0)]
    assert sweep_coverage(np.array([[0.0, 0.0]]), triangle, 2 * 15.0) == 1.0
    # The left half of the triangle's x range: 1 - (1/2)^2 of its area.
    left = np.array([[0.0, -50.0], [0.0, 50.0]])
    assert sweep_coverage(left, triangle, 10.0, cell_m=0.1) == pytest.approx(0.75, abs=0.01)


@pytest.mark.parametrize(
    ("args", "words"),
    [
        ((np.zeros((3, 2)), [(0, 0), (1, 0)], 2.0), "at least 3"),
        ((np.zeros((3, 2)), [(0, 0), (10, 0), (0, 10)], 0.0), "footprint_m"),
        ((np.zeros((3, 2)), [(0, 0), (10, 0), (0, 10)], 2.0, -1.0), "cell_m"),
        ((np.zeros(3), [(0, 0), (10, 0), (0, 10)], 2.0), "shape"),
        ((np.zeros((3, 2)), [(0, 0), (0.1, 0), (0, 0.1)], 2.0), "smaller than one"),
    ],
)
def test_coverage_refuses_bad_input(args: tuple[object, ...], words: str) -> None:
    with pytest.raises(ValueError, match=words):
        sweep_coverage(*args)  # type: ignore[arg-type]


def test_coverage_of_a_long_run_is_quick() -> None:
    # Not a timing test (the number is in docs/scoring.md): a 20-minute track at 10 Hz
    # over a 60 x 40 m area is measured, not asserted tight.
    area = [(30.0, -20.0), (90.0, -20.0), (90.0, 20.0), (30.0, 20.0)]
    t = np.arange(12_000) * DT
    track = np.column_stack((60 + 30 * np.sin(t / 40), 18 * np.sin(t / 7)))
    start = time.perf_counter()
    share = sweep_coverage(track, area, 16.0)
    assert time.perf_counter() - start < 2.0 and 0.5 < share <= 1.0


# ------------------------------------------------------------------- keep_clear


def test_keep_clear_measures_from_the_reference_point_to_the_centre(
    registry: Registry, tmp_path: Path
) -> None:
    mission = _mission(registry, PATROL)
    balls = [_ball(4, "black", 20.0, 2.0), _ball(5, "black", 30.0, -8.0),
             _ball(6, "yellow", 10.0, 0.5)]  # yellow: no rule, never judged
    rec = load_run(_run(tmp_path, [("go", _line(0, 0, 40, 0)), ("wait", _line(40, 0, 40, 0))],
                        balls=balls))
    result = keep_clear_check(rec, mission)
    assert result.figures["clearance_black_min_m"] == pytest.approx(2.0)
    assert result.figures["clearance_black_required_m"] == 3.0
    assert "clearance_yellow_min_m" not in result.figures
    (reason,) = result.failures
    assert reason.startswith("keep_clear black: black ball (id 4) at (20.0, 2.0): the boat "
                             "came 2.00 m from its centre at t=20.0 s, closer than the 3 m "
                             "clearance (inside it from t=17.8 to 22.2 s)")


def test_keep_clear_passes_at_the_clearance_and_without_balls(
    registry: Registry, tmp_path: Path
) -> None:
    mission = _mission(registry, PATROL)
    rec = load_run(_run(tmp_path, [("go", _line(0, 0, 40, 0))],
                        balls=[_ball(1, "black", 20.0, 3.0)]))
    assert keep_clear_check(rec, mission).failures == ()
    bare = keep_clear_check(load_run(_run(tmp_path / "b", [("go", _line(0, 0, 40, 0))])),
                            mission)
    nearest = bare.figures["clearance_black_min_m"]
    assert bare.failures == () and nearest != nearest  # NaN: no black ball to measure


# ------------------------------------------------------------------- targets


def _rescue_track(cx: float, cy: float, r: float) -> list[tuple[str, np.ndarray]]:
    return [("sweep", _line(0, 5, 40, 5)), ("sweep", _line(40, 5, 40, 15)),
            ("sweep", _line(40, 15, 0, 15)), ("close_in", _line(0, 15, cx - r, cy)),
            ("circle", _circle(cx, cy, r)), ("done", _line(cx - r, cy, 0, 0))]


def test_red_targets_circled_at_the_orbit_radius(registry: Registry, tmp_path: Path) -> None:
    mission = _mission(registry, RED_RESCUE)
    balls = [_ball(2, "red", 20.0, 10.0), _ball(3, "yellow", 30.0, 10.0)]
    rec = load_run(_run(tmp_path, _rescue_track(20.0, 10.0, 5.0), name="red_rescue",
                        balls=balls))
    result = targets_check(rec, mission)
    assert result.figures == {"targets_red_total": 1, "targets_red_circled": 1}
    assert result.failures == ()


def test_a_circle_far_outside_the_orbit_does_not_count(registry: Registry, tmp_path: Path
                                                       ) -> None:
    # The 5 m orbit with a 1 m victory radius: the ring is 4 m out to 10 m (Task 3's
    # count, the orbit flown swings wider than its waypoints); a circle at 12 m and one
    # at 2 m (too close) do not count.
    mission = _mission(registry, RED_RESCUE)
    for r in (12.0, 2.0):
        rec = load_run(_run(tmp_path / f"r{r:g}", _rescue_track(20.0, 10.0, r),
                            name="red_rescue", balls=[_ball(2, "red", 20.0, 10.0)]))
        result = targets_check(rec, mission)
        assert result.figures["targets_red_circled"] == 0
        (reason,) = result.failures
        assert reason.startswith("red ball (id 2) at (20.0, 10.0): not circled 4-10 m from "
                                 "its centre (the 5 m orbit of circle)"), reason


def test_task3_on_a_red_mission_names_the_targets_red(registry: Registry, tmp_path: Path
                                                      ) -> None:
    mission = _mission(registry, RED_RESCUE)
    track = [("sweep", _line(0, 5, 40, 5)), ("sweep", _line(40, 5, 0, 15))]
    folder = _run(tmp_path, track, name="red_rescue", balls=[_ball(2, "red", 20.0, 10.0)])
    score = score_task3(load_run(folder), mission)
    assert score.figures["yellow_total"] == 1  # the targets' column keeps its name
    assert any(r.startswith("red ball (id 2) at (20.0, 10.0): not circled") for r in
               score.failures)
    assert not any("yellow" in r for r in score.failures)
    full = score_run(load_run(folder), mission, "task3")
    assert full.figures["targets_red_total"] == 1 and not full.passed


# ------------------------------------------------------------------- hold


def test_hold_from_the_entry_point(registry: Registry, tmp_path: Path) -> None:
    mission = _mission(registry, PATROL)
    drift = _line(40, 0, 44, 0, speed=0.1)  # held at (40, 0), drifts 4 m north
    rec = load_run(_run(tmp_path, [("go", _line(0, 0, 40, 0)), ("wait", drift)]))
    result = hold_check(rec, mission)
    assert result.figures["hold_wait_radius_m"] == 3.0
    assert result.figures["hold_wait_max_m"] == pytest.approx(4.0)
    (reason,) = result.failures
    assert reason.startswith("hold wait: 4.00 m from the hold point (40.0, 0.0) at t=")
    assert "outside its 3 m radius" in reason
    kept = load_run(_run(tmp_path / "kept", [("go", _line(0, 0, 40, 0)),
                                             ("wait", _line(40, 0, 42, 0, speed=0.1))]))
    assert hold_check(kept, mission).failures == ()


def test_hold_of_a_given_point_counts_from_arrival(registry: Registry, tmp_path: Path) -> None:
    text = PATROL.replace("{hold: {radius: 3 m}}", "{hold: {position: {x: 50, y: 0}, "
                          "radius: 2 m}}")
    mission = _mission(registry, text)
    legs = [("go", _line(0, 0, 40, 0)), ("wait", _line(40, 0, 50, 0)),
            ("wait", _line(50, 0, 51.5, 0, speed=0.1))]
    result = hold_check(load_run(_run(tmp_path, legs)), mission)
    assert result.failures == () and result.figures["hold_wait_max_m"] == pytest.approx(2.0)
    never = hold_check(load_run(_run(tmp_path / "n", [("go", _line(0, 0, 40, 0)),
                                                      ("wait", _line(40, 0, 45, 0))])), mission)
    (reason,) = never.failures
    assert reason.startswith("hold wait: never within 2 m of (50.0, 0.0) while wait was active")
    assert never.figures["hold_wait_max_m"] != never.figures["hold_wait_max_m"]  # NaN


# ------------------------------------------------------------------- coverage, geofence, time


def test_sweep_coverage_fails_below_the_threshold_when_completed(
    registry: Registry, tmp_path: Path
) -> None:
    mission = _mission(registry, RED_RESCUE)
    full = load_run(_run(tmp_path / "full", _rescue_track(20.0, 10.0, 5.0), name="red_rescue"))
    assert float(coverage_check(full, mission).figures["coverage"]) >= MIN_COVERAGE
    half = [("sweep", _line(0, 5, 40, 5)), ("done", _line(40, 5, 40, 5))]
    rec = load_run(_run(tmp_path / "half", half, name="red_rescue"))
    result = coverage_check(rec, mission)
    assert result.figures["coverage"] == pytest.approx(0.5)
    (reason,) = result.failures
    assert reason == ("sweep of sweep: covered 50.0% of its area (within 5 m of the track), "
                      "less than 97%")
    unfinished = load_run(_run(tmp_path / "u", half, name="red_rescue", completed=False))
    assert coverage_check(unfinished, mission).failures == ()


def test_two_sweeps_have_a_figure_each(registry: Registry, tmp_path: Path) -> None:
    text = RED_RESCUE.replace("  close_in:\n", "  sweep_b:\n    description: Another area.\n"
                              "    action: {lawnmower: {area: [{x: 0, y: 30}, {x: 40, y: 30}, "
                              "{x: 40, y: 50}, {x: 0, y: 50}], spacing: 10 m}}\n  close_in:\n")
    text += "  - {from: done, to: sweep_b, on: start}\n  - {from: sweep_b, to: done, " \
            "when: path_done}\n"
    mission = _mission(registry, text)
    half = [("sweep", _line(0, 5, 40, 5)), ("sweep", _line(40, 5, 40, 15)),
            ("sweep", _line(40, 15, 0, 15)), ("sweep_b", _line(0, 35, 40, 35))]
    result = coverage_check(load_run(_run(tmp_path, half, name="red_rescue")), mission)
    assert result.figures["coverage_sweep"] == 1.0
    assert result.figures["coverage_sweep_b"] == pytest.approx(0.5)
    assert result.figures["coverage"] == pytest.approx(0.5)


def test_geofence_every_stretch_outside_with_its_times(registry: Registry, tmp_path: Path
                                                       ) -> None:
    mission = _mission(registry, PATROL)
    legs = [("go", _line(0, 0, 40, 0)), ("go", _line(40, 0.05, 40, 14.05)),
            ("go", _line(40, 13.95, 40, 0)), ("wait", _line(40, 0, 40, 0))]
    rec = load_run(_run(tmp_path, legs))
    result = geofence_check(rec, mission)
    assert result.figures["geofence_exits"] == 1
    assert result.figures["geofence_max_outside_m"] == pytest.approx(4.05)
    out = np.flatnonzero(rec.y_m > 10.0)
    top = int(np.argmax(rec.y_m))
    (reason,) = result.failures
    assert reason == (f"geofence: left it at t={rec.t_s[out[0]]:.1f} s, up to 4.05 m outside "
                      f"at t={rec.t_s[top]:.1f} s (40.0, 14.1), back in at "
                      f"t={rec.t_s[out[-1] + 1]:.1f} s")
    inside = geofence_check(load_run(_run(tmp_path / "in", [("go", _line(0, 0, 40, 0))])),
                            mission)
    assert inside.failures == () and inside.figures["geofence_exits"] == 0


def test_time_limit(registry: Registry, tmp_path: Path) -> None:
    mission = _mission(registry, PATROL)
    slow = load_run(_run(tmp_path, [("go", _line(0, 0, 40, 0, speed=0.5))]))
    result = time_check(slow, mission)
    assert result.figures["time_limit_s"] == 60.0
    assert result.failures == ("took 80.0 s, over the time limit of 60 s",)


# ------------------------------------------------------------------- the generic scorer


def test_the_generic_scorer_is_built_from_the_checks(registry: Registry, tmp_path: Path
                                                     ) -> None:
    mission = _mission(registry, PATROL)
    rec = load_run(_run(tmp_path, [("go", _line(0, 0, 40, 0)), ("wait", _line(40, 0, 40, 0))],
                        balls=[_ball(4, "black", 20.0, 2.0)]))
    bare = score_generic(rec)
    assert bare.passed and list(bare.figures) == [
        "completed", "time_s", "balls_total", "contacts", "min_clearance_m"]
    score = score_generic(rec, mission)
    assert not score.passed and score == score_run(rec, mission)
    assert list(score.figures)[:5] == list(bare.figures)
    for name in ("time_limit_s", "clearance_black_min_m", "clearance_black_required_m",
                 "hold_wait_max_m", "hold_wait_radius_m", "geofence_exits",
                 "geofence_max_outside_m"):
        assert name in score.figures, name
    assert [r.split(":")[0] for r in score.failures] == ["keep_clear black"]


def test_the_task_rules_are_kept_and_the_checks_added(registry: Registry, tmp_path: Path
                                                      ) -> None:
    mission = _mission(registry, RED_RESCUE)
    folder = _run(tmp_path, _rescue_track(20.0, 10.0, 5.0), name="red_rescue",
                  balls=[_ball(2, "red", 20.0, 10.0)])
    rec = load_run(folder)
    task = score_task3(rec, mission)
    full = score_run(rec, mission, "task3")
    assert task.passed and full.passed
    assert list(full.figures)[: len(task.figures)] == list(task.figures)
    assert {k: full.figures[k] for k in task.figures} == task.figures
    assert full.figures["coverage"] == 1.0 and full.figures["targets_red_circled"] == 1


# ------------------------------------------------------------------- the command


def test_missionkit_score_golden_output_of_a_broken_clearance(
    registry: Registry, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mission_file = tmp_path / "patrol.yaml"
    mission_file.write_text(PATROL)
    legs = [("go", _line(0, 0, 40, 0)), ("wait", _line(40, 0, 40, 0))]
    folder = _run(tmp_path, legs, balls=[_ball(4, "black", 20.0, 2.0)],
                  mission_file=str(mission_file))
    assert main(["score", str(folder)]) == 1
    out = capsys.readouterr().out.replace(str(folder), "RUN")
    expected = (GOLDEN / "score_clearance.txt").read_text(encoding="utf-8")
    assert out == expected, out
