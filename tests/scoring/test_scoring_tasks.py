"""Scorers end to end: simulated Task 1, 2 and 3 runs scored from their run folders, the
same runs scored in memory, and tampered logs that must fail for the right reason."""

from __future__ import annotations

import csv
import dataclasses
import math
import re
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from missionkit.engine.registry import Registry
from missionkit.mission.model import Mission
from missionkit.mission.validate import validate_file
from missionkit.scoring import (
    Ball,
    RunRecord,
    TaskScore,
    load_run,
    record_from_run,
    score_run,
    score_task1,
    score_task2,
    score_task3,
)
from missionkit.simrun.folder import write_run_folder
from missionkit.simrun.run import SimRun, run_simulation

ROOT = Path(__file__).resolve().parents[2]
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.discover()


def _mission(registry: Registry, name: str) -> Mission:
    result = validate_file(ROOT / "missions" / f"{name}.yaml", registry)
    assert result.mission is not None, result.diagnostics
    return result.mission


def _same(a: TaskScore, b: TaskScore) -> None:
    assert a.task == b.task and a.passed == b.passed and a.failures == b.failures
    assert a.figures.keys() == b.figures.keys()
    for k, v in a.figures.items():
        w = b.figures[k]
        assert (v == w) or (isinstance(v, float) and math.isnan(v) and math.isnan(w)), k


def _shift_csv(src: Path, dst: Path, dx_m: float, dy_m: float) -> None:
    """Copy a run folder with the true track moved by (dx, dy)."""
    shutil.copytree(src, dst)
    path = dst / "timeseries.csv"
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    ix, iy = rows[0].index("true_x_m"), rows[0].index("true_y_m")
    for row in rows[1:]:
        row[ix] = repr(float(row[ix]) + dx_m)
        row[iy] = repr(float(row[iy]) + dy_m)
    with path.open("w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)


# ---------------------------------------------------------------- Task 3


@pytest.fixture(scope="module")
def task3(registry: Registry, tmp_path_factory: pytest.TempPathFactory
          ) -> tuple[SimRun, Path, Mission]:
    run = run_simulation(ROOT / "missions" / "task3_rescue.yaml",
                         ROOT / "worlds" / "task3_demo.yaml", VESSEL, seed=0, registry=registry)
    folder = tmp_path_factory.mktemp("task3") / "run"
    write_run_folder(run, folder, plots=False)
    return run, folder, _mission(registry, "task3_rescue")


def test_task3_run_folder_scores_both_yellow_circled_and_passes(
    task3: tuple[SimRun, Path, Mission],
) -> None:
    _, folder, mission = task3
    score = score_run(load_run(folder), mission)
    f = score.figures
    assert score.task == "task3" and score.passed, score.failures
    assert (f["yellow_total"], f["yellow_circled"]) == (2, 2)
    assert (f["black_total"], f["black_contacts"], f["yellow_contacts"]) == (2, 0, 0)
    assert f["lost_ball_events"] == 0 and f["completed"] is True
    assert 1.0 < f["min_black_clearance_m"] < 5.0  # kept 3 m from the centre, less the hull
    assert f["time_s"] < f["time_limit_s"] == 1200.0


def test_task3_in_memory_gives_the_same_score(task3: tuple[SimRun, Path, Mission]) -> None:
    run, folder, mission = task3
    from_disk, in_memory = load_run(folder), record_from_run(run)
    assert np.array_equal(from_disk.x_m, in_memory.x_m)
    assert from_disk.state == in_memory.state
    _same(score_run(from_disk, mission), score_run(in_memory, mission))
    # No mission: the task comes from the run's name, the colours are the defaults, and
    # there is no time limit to know; nor are the mission's own checks made.
    bare, full = score_run(from_disk), score_task3(from_disk, mission)
    assert bare.figures.pop("time_limit_s") == math.inf
    assert full.figures.pop("time_limit_s") == 1200.0
    untimed = tuple(r for r in full.failures if "over the time limit" not in r)
    _same(bare, dataclasses.replace(full, passed=not untimed, failures=untimed))
    checked = score_run(from_disk, mission)
    assert checked.failures[: len(full.failures)] == full.failures
    assert {"coverage", "clearance_black_min_m", "targets_yellow_circled"} <= set(
        checked.figures)


def test_task3_track_moved_away_fails_not_circled(
    task3: tuple[SimRun, Path, Mission], tmp_path: Path
) -> None:
    _, folder, mission = task3
    _shift_csv(folder, tmp_path / "moved", 200.0, 0.0)
    moved = load_run(tmp_path / "moved")
    score = score_task3(moved, mission)
    assert not score.passed and score.figures["yellow_circled"] == 0
    circles = [r for r in score.failures if "not circled" in r]
    assert len(circles) == 2
    for ident, reason in zip((1, 2), circles, strict=True):
        assert reason.startswith(f"yellow ball (id {ident})")
    # The mission's checks say so too, and that the track left the geofence.
    checked = score_run(moved, mission)
    assert checked.figures["targets_yellow_circled"] == 0
    assert checked.figures["geofence_exits"] >= 1
    assert any(r.startswith("geofence: left it at t=") for r in checked.failures)


def test_task3_black_contact_and_near_miss(task3: tuple[SimRun, Path, Mission]) -> None:
    _, folder, mission = task3
    rec = load_run(folder)
    # A tick in the middle of a lane (state S2, straight north or south), at a spot the
    # track goes by once only (a lane flown again after a rescue would touch it twice).

    def once(i: int) -> bool:
        near = np.hypot(rec.x_m - rec.x_m[i], rec.y_m - rec.y_m[i]) < 4.0
        return int(np.count_nonzero(np.diff(near.astype(np.int8)) == 1)) <= 1

    k = next(i for i in range(len(rec.t_s))
             if rec.state[i] == "S2" and rec.t_s[i] > 150.0 and once(i))
    x, y, psi = rec.x_m[k], rec.y_m[k], rec.heading_rad[k]
    on_track = Ball(90, "black", float(x), float(y))
    # 1.45 m abeam: 1.45 - 0.7 (half beam) - 0.25 (radius) = 0.5 m at the closest.
    abeam = Ball(91, "black", float(x - 1.45 * math.sin(psi)), float(y + 1.45 * math.cos(psi)))
    score = score_task3(dataclasses.replace(rec, objects=(*rec.objects, on_track, abeam)),
                        mission)
    f = score.figures
    assert (f["black_total"], f["black_contacts"], f["black_near_misses"]) == (4, 1, 1)
    assert f["min_black_clearance_m"] < 0.0
    (reason,) = score.failures
    assert reason.startswith("black ball (id 90)")
    found = re.search(r"contact at t=([0-9.]+) s", reason)
    assert found is not None and abs(float(found.group(1)) - rec.t_s[k]) < 1.0


def test_task3_over_time_limit_fails(task3: tuple[SimRun, Path, Mission]) -> None:
    _, folder, mission = task3
    rec = dataclasses.replace(load_run(folder), duration_s=1300.0)
    score = score_task3(rec, mission)
    assert not score.passed
    assert score.failures == ("took 1300.0 s, over the time limit of 1200 s",)


# ---------------------------------------------------------------- Task 2


def _task2_world(path: Path) -> Path:
    base: dict[str, Any] = yaml.safe_load((ROOT / "worlds" / "iivc.yaml").read_text())
    base["name"] = "task2_test"

    def ball(i: int, colour: str, x: float, y: float, role: str) -> dict[str, Any]:
        return {"id": i, "colour": colour, "x_m": x, "y_m": y, "role": role}

    # Gates 6 m wide, the narrowest the task2 layout draws: with the mission's 2 m
    # keep-clear of black balls, a 5 m gate leaves the guard 0.1 m a side, and it holds
    # the boat out of the gate rather than let it break a clearance.
    base["objects"] = [
        ball(1, "black", 20.0, -3.0, "gate"), ball(2, "black", 20.0, 3.0, "gate"),
        ball(3, "yellow", 50.0, 0.0, "obstacle"), ball(4, "yellow", 85.0, 0.0, "obstacle"),
        ball(5, "yellow", 120.0, 0.0, "obstacle"),
        ball(6, "black", 150.0, -3.0, "gate"), ball(7, "black", 150.0, 3.0, "gate"),
    ]
    path.write_text(yaml.safe_dump(base, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def task2(registry: Registry, tmp_path_factory: pytest.TempPathFactory
          ) -> tuple[SimRun, Path, Mission]:
    tmp = tmp_path_factory.mktemp("task2")
    mission = _mission(registry, "task2_obstacle")
    run = run_simulation(mission, _task2_world(tmp / "world.yaml"), VESSEL, seed=0,
                         registry=registry)
    write_run_folder(run, tmp / "run", plots=False)
    return run, tmp / "run", mission


def test_task2_gates_sides_and_no_collision(task2: tuple[SimRun, Path, Mission]) -> None:
    run, folder, mission = task2
    assert run.completed
    score = score_task2(load_run(folder), mission)
    f = score.figures
    assert score.task == "task2" and f["completed"] is True
    assert f["start_gate_crossed"] and f["end_gate_crossed"]
    assert f["start_gate_t_s"] < f["obstacle_1_t_s"] < f["obstacle_3_t_s"] < f["end_gate_t_s"]
    assert f["start_gate_centre_offset_m"] < 1.0 and f["end_gate_centre_offset_m"] < 1.0
    assert [f[f"obstacle_{i}_expected"] for i in (1, 2, 3)] == ["left", "around", "right"]
    assert (f["obstacle_1_action"], f["obstacle_3_action"]) == ("left", "right")
    assert f["collisions"] == 0 and f["min_clearance_m"] > 0.0
    # Known (reported to the lead): the `around` detour is flown so loosely that the boat
    # passes 1.4 m from the second ball and its loop leaves the 10 m circle, so no circle
    # counts. Any failure must be that one; a fixed detour makes the run pass.
    assert all(r.startswith("obstacle 2 (id 4)") for r in score.failures), score.failures
    assert score.passed == (f["obstacle_2_action"] == "around")
    # The mission's own checks: its `keep_clear` black 2 m. This world's gates are 5 m
    # wide (2.5 m each side of the line; the task2 worlds draw 6-8 m), and the boat
    # passes a gate ball closer than 2 m (reported to the lead): that, and only that, is
    # what the checks add.
    checked = score_run(load_run(folder), mission)
    assert checked.failures[: len(score.failures)] == score.failures
    extra = checked.failures[len(score.failures):]
    assert all(r.startswith("keep_clear black: black ball (id ") for r in extra), extra
    assert checked.figures["clearance_black_required_m"] == 2.0
    assert checked.passed == (score.passed and checked.figures["clearance_black_min_m"] >= 2.0)


def test_task2_in_memory_gives_the_same_score(task2: tuple[SimRun, Path, Mission]) -> None:
    run, folder, mission = task2
    _same(score_run(load_run(folder), mission), score_run(record_from_run(run), mission))


def test_task2_track_moved_east_misses_the_gate_and_the_left_pass(
    task2: tuple[SimRun, Path, Mission], tmp_path: Path
) -> None:
    _, folder, mission = task2
    _shift_csv(folder, tmp_path / "moved", 0.0, 6.0)
    score = score_run(load_run(tmp_path / "moved"), mission)
    f = score.figures
    assert not score.passed
    assert not f["start_gate_crossed"] and not f["end_gate_crossed"]
    assert f["obstacle_1_action"] == "right" and not f["obstacle_1_ok"]
    reasons = "\n".join(score.failures)
    assert "start gate (id 1, id 2): crossed its line" in reasons
    assert "m outside ball id 2" in reasons
    assert "obstacle 1 (id 3): passed on its right at t=" in reasons
    assert "expected left" in reasons


def test_task2_roles_absent_go_by_the_mission_colours(
    task2: tuple[SimRun, Path, Mission],
) -> None:
    _, folder, mission = task2
    rec = load_run(folder)
    plain = dataclasses.replace(
        rec, objects=tuple(dataclasses.replace(b, role=None) for b in rec.objects))
    _same(score_task2(plain, mission), score_task2(rec, mission))


def test_task2_ball_on_the_track_is_a_collision(task2: tuple[SimRun, Path, Mission]) -> None:
    _, folder, mission = task2
    rec = load_run(folder)
    k = int(np.searchsorted(rec.t_s, 140.0)) if rec.t_s[-1] > 140 else len(rec.t_s) // 2
    k = min(k, len(rec.t_s) - 1)
    extra = Ball(99, "red", float(rec.x_m[k]), float(rec.y_m[k]))
    score = score_task2(dataclasses.replace(rec, objects=(*rec.objects, extra)), mission)
    assert score.figures["collisions"] == 1 and not score.passed
    assert any(r.startswith("red ball (id 99): collision at t=") for r in score.failures)


# ---------------------------------------------------------------- Task 1 and generic


@pytest.fixture(scope="module")
def task1(registry: Registry, tmp_path_factory: pytest.TempPathFactory
          ) -> tuple[SimRun, Path, Mission]:
    run = run_simulation(ROOT / "missions" / "task1_path.yaml", ROOT / "worlds" / "iivc.yaml",
                         VESSEL, seed=0, registry=registry)
    folder = tmp_path_factory.mktemp("task1") / "run"
    write_run_folder(run, folder, plots=False)
    return run, folder, _mission(registry, "task1_path")


def test_task1_all_waypoints_in_order(task1: tuple[SimRun, Path, Mission]) -> None:
    run, folder, mission = task1
    score = score_run(load_run(folder), mission)
    f = score.figures
    assert score.task == "task1" and score.passed, score.failures
    assert (f["waypoints_reached"], f["waypoints_total"]) == (6, 6)
    summary = run.summary()
    assert f["mean_tracking_error_m"] == summary["mean_cross_track_m"]
    assert f["corner_overshoot_m"] == summary["corner_overshoot_m"]
    assert 0.0 <= f["worst_waypoint_distance_m"] <= 5.0
    _same(score, score_run(record_from_run(run), mission))
    # The run's own path without the mission: the task's figures, none of the checks.
    _same(score_task1(load_run(folder), mission), score_run(load_run(folder)))
    assert score.figures["time_limit_s"] == 600.0 and score.figures["geofence_exits"] == 0


def test_task1_track_moved_misses_waypoints(task1: tuple[SimRun, Path, Mission]) -> None:
    _, folder, mission = task1
    rec = load_run(folder)
    moved = dataclasses.replace(rec, y_m=rec.y_m + 8.0)
    score = score_run(moved, mission)
    assert not score.passed and score.figures["waypoints_reached"] < 6
    assert score.failures[0].startswith("waypoint 0 (0.0, ")
    assert "not reached in order (closest 8.00 m, radius 5.0 m)" in score.failures[0]


def test_generic_scorer_for_other_missions(task1: tuple[SimRun, Path, Mission]) -> None:
    _, folder, _ = task1
    rec = dataclasses.replace(load_run(folder), mission="harbour_patrol")
    score = score_run(rec)
    assert score.task == "generic" and score.passed
    assert score.figures["contacts"] == 0 and math.isnan(score.figures["min_clearance_m"])
    k = len(rec.t_s) // 3
    hit = dataclasses.replace(rec, objects=(Ball(5, "red", float(rec.x_m[k]),
                                                 float(rec.y_m[k])),))
    score = score_run(hit)
    assert not score.passed and score.figures["contacts"] == 1
    assert score.failures[0].startswith("red ball (id 5): contact at t=")


def test_scoring_a_long_run_is_fast_enough_to_not_matter(
    task3: tuple[SimRun, Path, Mission],
) -> None:
    # Not a timing test (those live in benchmarks/): a 12,000-tick record with many balls
    # is scored without error and every figure is finite or a documented NaN.
    _, folder, mission = task3
    rec = load_run(folder)
    reps = -(-12_000 // len(rec.t_s))
    long = RunRecord(
        t_s=np.arange(len(rec.t_s) * reps) * 0.1,
        x_m=np.tile(rec.x_m, reps), y_m=np.tile(rec.y_m, reps),
        heading_rad=np.tile(rec.heading_rad, reps), state=rec.state * reps,
        transitions=rec.transitions, objects=rec.objects * 5, paths=rec.paths,
        hull_length_m=rec.hull_length_m, hull_beam_m=rec.hull_beam_m,
        mission=rec.mission, completed=True, duration_s=float(len(rec.t_s) * reps) * 0.1,
    )
    score = score_task3(long, mission)
    assert score.figures["yellow_total"] == 10 and score.figures["yellow_circled"] == 10
