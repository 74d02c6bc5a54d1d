"""Speed of a Task 3 trial on the synthetic sensors: real-time factor and where the time goes.

The trial is ``missions/task3_rescue.yaml`` on ``vessels/iivc_catamaran.yaml``, seed 0,
in ``worlds/task3_sensors.yaml`` when that file exists, else ``worlds/task3_demo.yaml``
with its perception section set to ``mode: sensors`` (camera 10 fps 1280 x 720, lidar
10 Hz). Every tick runs the whole closed loop (engine, guidance, 20 Hz physics, INS)
and the ``sensors`` perception model: both renderers, the real OpenCV detector and
Open3D lidar pipeline, fusion and the tracker (:mod:`missionkit.sim.perception.sensors`).

Printed: the real-time factor (simulated time over the loop's wall time, as
``SimRun.realtime_factor``) and the split per frame as medians: render camera,
render lidar, camera pipeline, lidar pipeline, fusion + tracker, and the rest of the
tick (engine, guidance, physics, logging), each in ms per 100 ms of sim time. The
goal of issue #7 is >= 5x real time on one core (OMP_NUM_THREADS=1, set here).

Usage:
    .venv/bin/python benchmarks/bench_trial_speed.py [--duration 120] [--profile]
"""

from __future__ import annotations

import os

os.environ["OMP_NUM_THREADS"] = "1"

import argparse
import cProfile
import pstats
import statistics
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import missionkit.simrun.run as simrun  # noqa: E402
from missionkit.sim.perception.config import PerceptionSim  # noqa: E402
from missionkit.sim.perception.sensors import STAGES, SensorPerception  # noqa: E402
from missionkit.sim.world import World, load_world  # noqa: E402
from missionkit.simrun.run import RunRecorder, TickRecord, run_simulation  # noqa: E402

MISSION = ROOT / "missions" / "task3_rescue.yaml"
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
GOAL = 5.0


def sensors_world() -> tuple[World, str]:
    """The trial's world and where it came from."""
    path = ROOT / "worlds" / "task3_sensors.yaml"
    if path.is_file():
        world = load_world(path)
        if world.perception.mode == "sensors":
            return world, str(path.relative_to(ROOT))
    world = load_world(ROOT / "worlds" / "task3_demo.yaml")
    return (world.model_copy(update={"perception": PerceptionSim(mode="sensors")}),
            "worlds/task3_demo.yaml with perception mode sensors")


class TickTimer(RunRecorder):
    """Wall time between two recorder calls: one whole control tick each."""

    def __init__(self) -> None:
        self.last: float | None = None
        self.ticks_s: list[float] = []

    def tick(self, record: TickRecord) -> None:
        now = time.perf_counter()
        if self.last is not None:
            self.ticks_s.append(now - self.last)
        self.last = now


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=120.0,
                        help="simulated seconds (default 120: first lanes and one rescue)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--profile", action="store_true", help="print the top cProfile costs")
    args = parser.parse_args(argv)

    world, source = sensors_world()
    made: list[SensorPerception] = []
    original = simrun.make_perception

    def timed_perception(*a: Any, **kw: Any) -> Any:
        perception = original(*a, **kw)
        if isinstance(perception, SensorPerception):
            perception.timer = time.perf_counter
            made.append(perception)
        return perception

    simrun.make_perception = timed_perception
    timer = TickTimer()
    profiler = cProfile.Profile() if args.profile else None
    if profiler is not None:
        profiler.enable()
    run = run_simulation(MISSION, world=world, vessel=VESSEL, seed=args.seed,
                         duration_s=args.duration, recorder=timer)
    if profiler is not None:
        profiler.disable()
    simrun.make_perception = original
    if not made:
        print("the world's perception is not 'sensors'", file=sys.stderr)
        return 1
    perception = made[0]
    cfg = world.perception
    print(f"Task 3 trial, {source}, seed {args.seed}: {run.duration_s:.1f} s simulated in "
          f"{run.wall_s:.1f} s wall: {run.realtime_factor:.1f}x real time "
          f"(goal >= {GOAL:g}x, OMP_NUM_THREADS=1{', under cProfile' if profiler else ''})")
    print(f"camera {cfg.camera_width_px}x{cfg.camera_height_px} at {cfg.camera_fps:g} fps, "
          f"lidar {cfg.lidar_hz:g} Hz; transitions: "
          + " ".join(f"{t.dest}@{t.t_s:.0f}" for t in run.transitions))
    stage = perception.stage_s
    print(f"{'stage':<17} {'frames':>6} {'median ms':>10} {'mean ms':>8} {'p90 ms':>7}")
    for name in STAGES:
        values = stage[name]
        if not values:
            print(f"{name:<17} {0:>6}")
            continue
        ordered = sorted(values)
        p90 = ordered[min(len(ordered) - 1, int(0.9 * len(ordered)))]
        print(f"{name:<17} {len(values):>6} {1e3 * statistics.median(values):>10.2f} "
              f"{1e3 * statistics.fmean(values):>8.2f} {1e3 * p90:>7.2f}")
    ticks = timer.ticks_s
    total_stage_s = sum(sum(v) for v in stage.values())
    rest_ms = 1e3 * (sum(ticks) - total_stage_s) / max(len(ticks), 1)
    print(f"{'rest of the tick':<17} {len(ticks):>6} {'':>10} {rest_ms:>8.2f}   "
          "(engine, guidance, physics, INS, log: mean of the tick minus the stages)")
    print(f"{'whole tick':<17} {len(ticks):>6} {1e3 * statistics.median(ticks):>10.2f} "
          f"{1e3 * statistics.fmean(ticks):>8.2f}   per 100 ms of sim time")
    print(f"pipeline errors: {perception.errors}; frames lost to dropouts: "
          f"{perception.dropout.n_lost} of {perception.dropout.n_steps}")
    if profiler is not None:
        pstats.Stats(profiler).sort_stats("tottime").print_stats(25)
    return 0 if run.realtime_factor >= GOAL else 2


if __name__ == "__main__":
    sys.exit(main())
