"""Seeded layouts: determinism, every fairness rule over 300 seeds, and the errors."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from missionkit.engine.registry import Registry
from missionkit.mission.model import Mission
from missionkit.sim.layout import resolve_objects
from missionkit.sim.world import World, WorldError, WorldObject, world_from_mapping
from missionkit.simrun.setup import load_mission

ROOT = Path(__file__).resolve().parents[2]
SEEDS = range(300)


@pytest.fixture(scope="module")
def missions() -> dict[str, Mission]:
    registry = Registry.discover()
    return {
        task: load_mission(ROOT / "missions" / f"{name}.yaml", registry)
        for task, name in (("task1", "task1_path"), ("task2", "task2_obstacle"),
                           ("task3", "task3_rescue"))
    }


def world(layout: dict[str, Any] | None, objects: list[dict[str, Any]] | None = None,
          name: str = "w") -> World:
    data: dict[str, Any] = {"name": name, "sea_state": "calm", "layout": layout}
    if objects is not None:
        data["objects"] = objects
    return world_from_mapping(data)


def xy(o: WorldObject) -> tuple[float, float]:
    return (o.x_m, o.y_m)


def depth_in_rectangle(p: tuple[float, float], x0: float, x1: float, y0: float,
                       y1: float) -> float:
    return min(p[0] - x0, x1 - p[0], p[1] - y0, y1 - p[1])


# --- determinism -------------------------------------------------------------------


@pytest.mark.parametrize("task", ["task2", "task3"])
def test_same_seed_same_balls_other_seeds_other_balls(
    task: str, missions: dict[str, Mission]
) -> None:
    w = world({"generator": task})
    first = resolve_objects(w, missions[task], 7)
    again = resolve_objects(w, missions[task], 7)
    assert first == again and len(first) >= 4
    assert [(o.x_m, o.y_m) for o in first] == [(o.x_m, o.y_m) for o in again]  # bit for bit
    layouts = {tuple(xy(o) for o in resolve_objects(w, missions[task], s)) for s in (1, 2, 3)}
    assert len(layouts) == 3


def test_layout_stream_is_not_the_seas() -> None:
    # The simulator seeds its sea with `seed`; the layout must not draw the same numbers.
    from missionkit.sim.layout import LAYOUT_SALT

    plain = np.random.default_rng(5).uniform(size=4)
    salted = np.random.default_rng([5, LAYOUT_SALT]).uniform(size=4)
    assert not np.allclose(plain, salted)


# --- task 2 rules ------------------------------------------------------------------


def test_task2_rules_hold_over_300_seeds(missions: dict[str, Mission]) -> None:
    m = missions["task2"]
    fence_x, fence_y = (-20.0, 190.0), (-40.0, 40.0)  # missions/task2_obstacle.yaml
    a, b = np.array([0.0, 0.0]), np.array([160.0, 0.0])  # line A-B, 160 m north
    length = float(np.linalg.norm(b - a))
    t = (b - a) / length
    n = np.array([-t[1], t[0]])
    w = world({"generator": "task2"})
    widths = []
    for seed in SEEDS:
        balls = resolve_objects(w, m, seed)
        assert [o.role for o in balls] == ["gate"] * 2 + ["obstacle"] * 3 + ["gate"] * 2
        assert [o.colour for o in balls] == ["black"] * 2 + ["yellow"] * 3 + ["black"] * 2
        assert [o.id for o in balls] == list(range(1, 8))
        along = [float((np.array(xy(o)) - a) @ t) for o in balls]
        across = [float((np.array(xy(o)) - a) @ n) for o in balls]
        gates = []
        for i in (0, 5):
            p, q = np.array(xy(balls[i])), np.array(xy(balls[i + 1]))
            width = float(np.linalg.norm(q - p))
            widths.append(width)
            assert 6.0 - 1e-3 <= width <= 8.0 + 1e-3, seed
            centre = (p + q) / 2
            assert abs(float((centre - a) @ n)) <= 0.5 + 1e-3, seed  # centre near the line
            assert across[i] * across[i + 1] < 0, seed  # the balls straddle the line
            skew = math.degrees(math.acos(min(1.0, abs(float((q - p) @ n)) / width)))
            assert skew <= 10.0 + 0.05, seed
            gates.append(float((centre - a) @ t))
        assert 15.0 - 1e-3 <= gates[0] <= 25.0 + 1e-3, seed
        assert length - 25.0 - 1e-3 <= gates[1] <= length - 15.0 + 1e-3, seed
        obstacles = along[2:5]
        assert obstacles == sorted(obstacles), seed  # in order along the line
        assert all(abs(c) <= 1.0 + 1e-3 for c in across[2:5]), seed
        assert min(np.diff(obstacles)) >= 25.0 - 1e-3, seed
        assert obstacles[0] - gates[0] >= 20.0 - 1e-3 and gates[1] - obstacles[2] >= 20.0 - 1e-3
        for o in balls:
            assert depth_in_rectangle(xy(o), *fence_x, *fence_y) >= 5.0, seed
    assert max(widths) - min(widths) > 1.5  # the widths do vary over the range


def test_task2_settings_change_the_layout(missions: dict[str, Mission]) -> None:
    w = world({"generator": "task2", "obstacles": 2, "gate_width_min_m": 9.0,
               "gate_width_max_m": 10.0, "ball_size_m": 0.8})
    balls = resolve_objects(w, missions["task2"], 3)
    assert [o.role for o in balls].count("obstacle") == 2
    assert all(o.size_m == 0.8 for o in balls)
    assert 9.0 - 1e-3 <= math.dist(xy(balls[0]), xy(balls[1])) <= 10.0 + 1e-3


# --- task 3 rules ------------------------------------------------------------------


def test_task3_rules_hold_over_300_seeds(missions: dict[str, Mission]) -> None:
    m = missions["task3"]
    area = (30.0, 90.0, -20.0, 20.0)  # missions/task3_rescue.yaml, in the local frame
    corner = (30.0, -20.0)  # start_corner 1
    orbit_r, black_clear, yellow_clear = 4.0, 3.0, 2.0
    w = world({"generator": "task3"})
    counts = set()
    for seed in SEEDS:
        balls = resolve_objects(w, m, seed)
        yellow = [o for o in balls if o.colour == "yellow"]
        black = [o for o in balls if o.colour == "black"]
        assert all(o.role == "target" for o in yellow) and all(o.role == "hazard" for o in black)
        assert 2 <= len(yellow) <= 3 and 2 <= len(black) <= 3 and len(balls) == len(yellow) + len(
            black)
        counts.add((len(yellow), len(black)))
        for o in balls:
            assert depth_in_rectangle(xy(o), *area) >= 3.0 - 0.01, seed  # 1 cm: the mission's
            # area corners are converted from lat/lon
            assert math.dist(xy(o), corner) >= 10.0 - 0.01, seed
        for p, q in itertools.combinations(balls, 2):
            assert math.dist(xy(p), xy(q)) >= 8.0, seed
        for y, k in itertools.product(yellow, black):
            assert math.dist(xy(y), xy(k)) >= orbit_r + black_clear + 2.0, seed
        for p, q in itertools.combinations(yellow, 2):
            assert math.dist(xy(p), xy(q)) >= orbit_r + yellow_clear + 2.0, seed
    assert counts == {(2, 2), (2, 3), (3, 2), (3, 3)}


def test_task3_keeps_hand_placed_balls_first_and_clear(missions: dict[str, Mission]) -> None:
    placed = [{"colour": "black", "x_m": 60.0, "y_m": 0.0},
              {"id": 9, "colour": "red", "x_m": 45.0, "y_m": 10.0}]
    w = world({"generator": "task3", "min_spacing_m": 10.0}, objects=placed)
    for seed in range(20):
        balls = resolve_objects(w, missions["task3"], seed)
        assert [o.id for o in balls[:2]] == [1, 9] and xy(balls[0]) == (60.0, 0.0)
        assert [o.id for o in balls[2:]] == list(range(10, len(balls) + 8))
        for o in balls[2:]:
            assert math.dist(xy(o), (60.0, 0.0)) >= 10.0 and math.dist(xy(o), (45.0, 10.0)) >= 10.0


def test_generator_none_and_no_layout_give_the_hand_placed_balls(
    missions: dict[str, Mission]
) -> None:
    objects = [{"colour": "yellow", "x_m": 5.0, "y_m": 1.0}]
    for layout in ({"generator": "none"}, None):
        balls = resolve_objects(world(layout, objects), missions["task1"], 0)
        assert [(o.id, o.colour, o.x_m) for o in balls] == [(1, "yellow", 5.0)]
    assert resolve_objects(world({"generator": "none"}), None, 0) == ()


# --- errors ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("layout", "message"),
    [
        ({"generator": "task2", "gate_widht_min_m": 5}, r"world bad: layout\.gate_widht_min_m: "
                                                        r"Extra inputs"),
        ({"generator": "task2", "gate_width_min_m": -1}, r"layout\.gate_width_min_m: .*greater"),
        ({"generator": "task2", "gate_width_min_m": "wide"}, r"layout\.gate_width_min_m: "),
        ({"generator": "task2", "gate_width_min_m": 9, "gate_width_max_m": 7},
         r"layout\.gate_width_max_m: 7\.0 is below gate_width_min_m \(9\.0\)"),
        ({"generator": "task3", "targets_min": 4}, r"layout\.targets_max: 3 is below targets_min"),
        ({"generator": "task3", "min_spacing_m": float("nan")}, r"layout\.min_spacing_m: "),
        ({"generator": "task4"}, r"layout\.generator: 'task4' is not one of none, task2, task3"),
        ({"gate_width_min_m": 5}, r"layout\.generator: missing"),
        ({"generator": "none", "obstacles": 3}, r"layout\.obstacles: Extra inputs"),
    ],
)
def test_bad_layout_fields_name_the_world_and_field(
    layout: dict[str, Any], message: str, missions: dict[str, Mission]
) -> None:
    with pytest.raises(WorldError, match=message):
        resolve_objects(world(layout, name="bad"), missions["task2"], 0)


def test_a_mission_without_the_course_is_an_error(missions: dict[str, Mission]) -> None:
    with pytest.raises(WorldError, match=r"task2 needs a course in mission task3_rescue, but "
                                         r"no action declares one \(FollowsCourse"):
        resolve_objects(world({"generator": "task2"}), missions["task3"], 0)
    with pytest.raises(WorldError, match=r"task3 needs a sweep in mission task1_path, but no "
                                         r"action declares one \(SweepsArea"):
        resolve_objects(world({"generator": "task3"}), missions["task1"], 0)
    with pytest.raises(WorldError, match=r"needs the mission's course"):
        resolve_objects(world({"generator": "task3"}), None, 0)


def test_a_negative_seed_is_an_error(missions: dict[str, Mission]) -> None:
    with pytest.raises(WorldError, match=r"seed must be an int >= 0, got -1"):
        resolve_objects(world({"generator": "task3"}), missions["task3"], -1)


@pytest.mark.parametrize(
    ("task", "layout", "rule"),
    [
        # 30 balls 20 m apart in a 60 x 40 m area
        ("task3", {"targets_min": 15, "targets_max": 15, "hazards_min": 15, "hazards_max": 15,
                   "min_spacing_m": 20.0, "max_tries": 3000}, "min_spacing_m"),
        ("task3", {"area_margin_m": 25.0, "max_tries": 500}, "area_margin_m"),
        ("task3", {"start_clear_m": 200.0, "max_tries": 500}, "start_clear_m"),
        ("task3", {"targets_min": 3, "hazards_min": 3, "orbit_margin_m": 30.0,
                   "max_tries": 2000}, "orbit_margin_m"),
        ("task3", {"geofence_margin_m": 60.0, "max_tries": 500}, "geofence_margin_m"),
        ("task2", {"obstacles": 10}, "obstacle_spacing_min_m"),
        ("task2", {"geofence_margin_m": 45.0, "max_tries": 200}, "geofence_margin_m"),
        ("task2", {"gate_width_min_m": 4.0, "gate_width_max_m": 6.0}, "gate_width_min_m"),
        ("task2", {"gate_width_min_m": 10.0, "gate_width_max_m": 25.0}, "gate_width_max_m"),
        ("task2", {"gate_offset_max_m": 3.0}, "gate_offset_max_m"),
        ("task2", {"gate_offset_max_m": 2.0, "gate_skew_max_deg": 60.0}, "gate_offset_max_m"),
    ],
)
def test_impossible_rules_name_the_rule(
    task: str, layout: dict[str, Any], rule: str, missions: dict[str, Mission]
) -> None:
    w = world({"generator": task, **layout}, name="tight")
    with pytest.raises(WorldError, match=rf"^world tight: layout\.{rule}: "):
        resolve_objects(w, missions[task], 0)
