"""Cost of the MCAP run log on a trial: the same run with and without the recorder.

The trial is ``missions/task3_rescue.yaml`` on ``vessels/iivc_catamaran.yaml``, seed 0,
by default in ``worlds/task3_iivc.yaml`` (track-level perception through the real
tracker: the tracks move every tick, so ``/tracks`` and ``/scene`` have the most to
write). Runs alternate, without and with
:class:`~missionkit.logs.recorder.McapRecorder`, so a shared, noisy machine slows both
alike; each run is timed in CPU time of this process (``time.process_time``: the
recorder's writer threads count too) and in wall time, mission validation outside
(the mission is loaded once).

Printed: the median of each side, the ratio of medians (with / without) and the log's
cost as that ratio minus one, the median of the ratios of each pair (a without run and
the with run after it: less sensitive to a load that changes during the benchmark),
plus the log's size and message counts. The goal of the log is a cost of at most 20 % on
a track-level trial.

Usage:
    .venv/bin/python benchmarks/bench_mcap_log.py [--repeats 15] [--world W] [--duration S]
        [--profile]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import cProfile
import pstats
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from missionkit.engine.registry import Registry  # noqa: E402
from missionkit.logs.read import read_run  # noqa: E402
from missionkit.logs.recorder import McapRecorder  # noqa: E402
from missionkit.mission.model import Mission  # noqa: E402
from missionkit.simrun.run import SimRun, run_simulation  # noqa: E402
from missionkit.simrun.setup import load_mission  # noqa: E402

MISSION = ROOT / "missions" / "task3_rescue.yaml"
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
WORLD = ROOT / "worlds" / "task3_iivc.yaml"
GOAL = 0.20


def timed(mission: Mission, world: Path, registry: Registry, seed: int, duration_s: float | None,
          path: Path | None) -> tuple[float, float, SimRun]:
    """One run: CPU seconds, wall seconds and the run (with the log when ``path``)."""
    recorder = None if path is None else McapRecorder(path)
    cpu, wall = time.process_time(), time.perf_counter()
    run = run_simulation(mission, world, VESSEL, seed, duration_s, registry=registry,
                         recorder=recorder)
    return time.process_time() - cpu, time.perf_counter() - wall, run


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15,
                        help="runs of each side (default 15)")
    parser.add_argument("--world", type=Path, default=WORLD)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--duration", type=float, default=None,
                        help="simulated seconds (default: the mission's time limit)")
    parser.add_argument("--profile", action="store_true",
                        help="also profile one logged run (top costs by own time)")
    parser.add_argument("--top", type=int, default=30)
    args = parser.parse_args(argv)
    registry = Registry.discover()
    mission = load_mission(MISSION, registry)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.mcap"
        timed(mission, args.world, registry, args.seed, args.duration, path)  # warm up
        cpu: dict[bool, list[float]] = {False: [], True: []}
        wall: dict[bool, list[float]] = {False: [], True: []}
        ticks = 0
        for i in range(2 * args.repeats):
            logged = i % 2 == 1
            c, w, run = timed(mission, args.world, registry, args.seed, args.duration,
                              path if logged else None)
            cpu[logged].append(c)
            wall[logged].append(w)
            ticks = run.log.n
        size = path.stat().st_size
        counts = read_run(path).counts()
        if args.profile:
            prof = cProfile.Profile()
            prof.enable()
            timed(mission, args.world, registry, args.seed, args.duration, path)
            prof.disable()
    world = args.world.resolve()
    name = world.relative_to(ROOT) if world.is_relative_to(ROOT) else world
    print(f"Task 3 trial, {name}, seed {args.seed}: {ticks} ticks; "
          f"{args.repeats} alternating repeats of each side (CPU time of this process)")
    print(f"{'':<14} {'CPU median s':>12} {'wall median s':>13} {'CPU min s':>10}")
    for logged, label in ((False, "recorder=None"), (True, "McapRecorder")):
        print(f"{label:<14} {statistics.median(cpu[logged]):>12.3f} "
              f"{statistics.median(wall[logged]):>13.3f} {min(cpu[logged]):>10.3f}")
    ratio = statistics.median(cpu[True]) / statistics.median(cpu[False])
    wall_ratio = statistics.median(wall[True]) / statistics.median(wall[False])
    per_tick_us = 1e6 * (statistics.median(cpu[True]) - statistics.median(cpu[False])) / ticks
    pairs = statistics.median(b / a for a, b in zip(cpu[False], cpu[True], strict=True))
    print(f"ratio of medians: CPU {ratio:.3f} (log cost {100 * (ratio - 1):+.1f} %, "
          f"{per_tick_us:.0f} us a tick), wall {wall_ratio:.3f} "
          f"({100 * (wall_ratio - 1):+.1f} %); goal <= {100 * GOAL:.0f} %: "
          f"{'met' if ratio - 1 <= GOAL else 'MISSED'}")
    print(f"median of the {args.repeats} pairs' CPU ratios: {pairs:.3f}; ratio of the minima: "
          f"{min(cpu[True]) / min(cpu[False]):.3f}")
    print(f"log: {size / 1e6:.2f} MB; messages: "
          + ", ".join(f"{t} {n}" for t, n in sorted(counts.items())))
    if args.profile:
        print()
        pstats.Stats(prof).sort_stats("tottime").print_stats(args.top)
    return 0


if __name__ == "__main__":
    sys.exit(main())
