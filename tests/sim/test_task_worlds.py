"""The Task 1-3 world files load with their perception and layout, and Tasks 2 and 3 run
closed loop on generated layouts (perfect perception: the noisy modes are not run here)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from missionkit.engine.registry import Registry
from missionkit.mission.model import Mission
from missionkit.sim.layout import resolve_objects
from missionkit.sim.perception.config import PerceptionSim
from missionkit.sim.seastate import SEA_STATES
from missionkit.sim.world import World, load_world
from missionkit.simrun.run import run_simulation
from missionkit.simrun.setup import load_mission

ROOT = Path(__file__).resolve().parents[2]
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
MISSION_OF = {"task1": "task1_path", "task2": "task2_obstacle", "task3": "task3_rescue"}
TRACKS = {"task1_iivc": 0.05, "task2_iivc": 0.05, "task3_iivc": 0.05, "task3_dropouts": 0.3}
SENSORS = ("task1_sensors", "task2_sensors", "task3_sensors")


@pytest.fixture(scope="module")
def registry() -> Registry:
    return Registry.discover()


@pytest.fixture(scope="module")
def missions(registry: Registry) -> dict[str, Mission]:
    return {t: load_mission(ROOT / "missions" / f"{n}.yaml", registry)
            for t, n in MISSION_OF.items()}


def perfect(name: str) -> World:
    return load_world(ROOT / "worlds" / f"{name}.yaml").model_copy(
        update={"perception": PerceptionSim()}
    )


@pytest.mark.parametrize("name", [*TRACKS, *SENSORS])
def test_task_world_loads_with_the_iivc_sea(name: str) -> None:
    path = ROOT / "worlds" / f"{name}.yaml"
    assert path.read_text(encoding="utf-8").startswith(f"# World '{name}'")
    w = load_world(path)
    assert w.name == name and w.sea_state == "iivc" and w.objects == ()
    for section in ("current", "wind", "waves", "ins"):
        assert getattr(w, section) == getattr(SEA_STATES["iivc"], section), section


@pytest.mark.parametrize("name", list(TRACKS))
def test_tracks_worlds_have_the_track_level_noise(name: str) -> None:
    p = load_world(ROOT / "worlds" / f"{name}.yaml").perception
    assert p.mode == "tracks"
    assert (p.range_m, p.detect_probability, p.position_sigma_m) == (25.0, 0.9, 0.3)
    assert (p.colour_error_probability, p.false_alarms_per_frame) == (0.02, 0.05)
    assert p.dropout_fraction == TRACKS[name]
    assert p.dropout_burst_s == (2.0 if name == "task3_dropouts" else 1.0)


@pytest.mark.parametrize("name", SENSORS)
def test_sensor_worlds_render_camera_and_lidar_with_the_same_layout(
    name: str, missions: dict[str, Mission]
) -> None:
    task = name.split("_")[0]
    w = load_world(ROOT / "worlds" / f"{name}.yaml")
    p = w.perception
    assert (p.mode, p.camera_fps, p.camera_width_px, p.camera_height_px, p.lidar_hz) == (
        "sensors", 10.0, 1280, 720, 10.0)
    twin = load_world(ROOT / "worlds" / f"{task}_iivc.yaml")
    assert w.layout == twin.layout
    assert resolve_objects(w, missions[task], 4) == resolve_objects(twin, missions[task], 4)


def test_task1_worlds_place_no_balls(missions: dict[str, Mission]) -> None:
    for name in ("task1_iivc", "task1_sensors"):
        assert resolve_objects(load_world(ROOT / "worlds" / f"{name}.yaml"),
                               missions["task1"], 0) == ()


def test_task3_worlds_share_one_layout(missions: dict[str, Mission]) -> None:
    a = resolve_objects(load_world(ROOT / "worlds" / "task3_iivc.yaml"), missions["task3"], 2)
    b = resolve_objects(load_world(ROOT / "worlds" / "task3_dropouts.yaml"), missions["task3"], 2)
    assert a == b and len(a) >= 4


def crossed(x: np.ndarray, y: np.ndarray, a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Whether the track (x, y) crosses the segment a-b."""
    x0, y0, x1, y1 = x[:-1], y[:-1], x[1:], y[1:]
    # Sides of the track's ends from the gate line, and of the gate's ends from each step.
    s0 = (b[0] - a[0]) * (y0 - a[1]) - (b[1] - a[1]) * (x0 - a[0])
    s1 = (b[0] - a[0]) * (y1 - a[1]) - (b[1] - a[1]) * (x1 - a[0])
    ta = (x1 - x0) * (a[1] - y0) - (y1 - y0) * (a[0] - x0)
    tb = (x1 - x0) * (b[1] - y0) - (y1 - y0) * (b[0] - x0)
    return bool(np.any((s0 * s1 < 0) & (ta * tb < 0)))


@pytest.mark.parametrize("seed", [0, 1])
def test_task2_closed_loop_on_a_generated_layout(
    seed: int, registry: Registry, missions: dict[str, Mission]
) -> None:
    run = run_simulation(missions["task2"], world=perfect("task2_iivc"), vessel=VESSEL,
                         seed=seed, registry=registry)
    assert run.completed and run.final_state == "finished"
    assert [t.dest for t in run.transitions] == [
        "to_start_gate", "start_gate", "line_1", "obstacle_1", "line_2", "obstacle_2",
        "line_3", "obstacle_3", "line_4", "end_gate", "finished",
    ]
    x, y = run.log.column("true_x_m"), run.log.column("true_y_m")
    gates = [o for o in run.objects if o.role == "gate"]
    assert len(gates) == 4
    for a, b in ((gates[0], gates[1]), (gates[2], gates[3])):
        assert crossed(x, y, (a.x_m, a.y_m), (b.x_m, b.y_m))  # between the two balls
    for o in run.objects:  # obstacles: 3 m clearance; gate balls: 2 m keep-clear
        closest = float(np.min(np.hypot(x - o.x_m, y - o.y_m)))
        assert closest > (2.5 if o.role == "obstacle" else 2.0), (o, closest)


@pytest.mark.parametrize("seed", [0, 1])
def test_task3_closed_loop_rescues_every_generated_target(
    seed: int, registry: Registry, missions: dict[str, Mission]
) -> None:
    run = run_simulation(missions["task3"], world=perfect("task3_iivc"), vessel=VESSEL,
                         seed=seed, registry=registry)
    assert run.completed and run.final_state == "S0"
    targets = [o for o in run.objects if o.role == "target"]
    assert len(targets) >= 2
    assert [t.dest for t in run.transitions].count("S4") == len(targets)  # each one orbited
    x, y = run.log.column("true_x_m"), run.log.column("true_y_m")
    for o in targets:  # the boat came round each one
        assert float(np.min(np.hypot(x - o.x_m, y - o.y_m))) < 6.0
