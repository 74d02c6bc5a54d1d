"""Closed-loop simulation speed: Task 1 with engine, guidance, 20 Hz physics and logging.

Usage:
    .venv/bin/python benchmarks/bench_simspeed.py              # real-time factor, median of 5
    .venv/bin/python benchmarks/bench_simspeed.py --profile    # and the top costs (cProfile)

The real-time factor is simulated time over the wall time of the loop (what
``SimRun.realtime_factor`` measures: mission validation, plotting and CSV writing are
outside it) for ``missions/task1_path.yaml`` in ``worlds/iivc.yaml`` on
``vessels/iivc_catamaran.yaml``, seed 0, run to completion (about 180 s simulated).
The profile groups cumulative time by area (engine, guidance, simulator, logging).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from missionkit.engine.registry import Registry  # noqa: E402
from missionkit.simrun.run import run_simulation  # noqa: E402
from missionkit.simrun.setup import load_mission  # noqa: E402

MISSION = ROOT / "missions" / "task1_path.yaml"
WORLD = ROOT / "worlds" / "iivc.yaml"
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
GOAL = 1000.0
# Functions whose cumulative time stands for an area of the loop.
AREAS = {
    "control step (all of it)": ("step.py", "step"),
    "engine.tick": ("engine.py", "tick"),
    "safety layer": ("safety.py", "apply"),
    "autopilot.step": ("autopilot.py", "step"),
    "simulator.advance (physics, environment, INS)": ("simulator.py", "advance"),
    "simulator.nav": ("simulator.py", "nav"),
    "log append": ("timeseries.py", "append"),
    "world.update_tracks": ("world.py", "update_tracks"),
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--profile", action="store_true", help="also profile one run")
    parser.add_argument("--top", type=int, default=25, help="functions listed by the profile")
    args = parser.parse_args(argv)
    registry = Registry.discover()
    mission = load_mission(MISSION, registry)
    run_simulation(mission, WORLD, VESSEL, 0, registry=registry, duration_s=5.0)  # warm up
    factors, sims = [], []
    for _ in range(args.runs):
        run = run_simulation(mission, WORLD, VESSEL, 0, registry=registry)
        factors.append(run.realtime_factor)
        sims.append(run.duration_s)
    med = statistics.median(factors)
    print(f"Task 1 closed loop ({sims[0]:.1f} s simulated, control 10 Hz, physics 20 Hz, "
          f"logging): real-time factor median {med:.0f}x over {args.runs} runs "
          f"(min {min(factors):.0f}x, max {max(factors):.0f}x); goal >= {GOAL:.0f}x: "
          f"{'met' if med >= GOAL else 'MISSED'}")
    print(f"per control tick: {1e6 * 0.1 / med:.0f} us wall")
    if args.profile:
        prof = cProfile.Profile()
        prof.enable()
        run_simulation(mission, WORLD, VESSEL, 0, registry=registry)
        prof.disable()
        stats = pstats.Stats(prof)
        total = stats.total_tt  # type: ignore[attr-defined]
        raw = stats.stats  # type: ignore[attr-defined]
        print(f"\nprofile of one run (cProfile slows it down; shares are what matter), "
              f"total {total:.2f} s:")
        for area, (file_end, func) in AREAS.items():
            cum = sum(v[3] for k, v in raw.items() if k[0].endswith(file_end) and k[2] == func)
            print(f"  {area:<48} {cum:6.3f} s  {100 * cum / total:5.1f} %")
        print()
        stats.sort_stats("tottime").print_stats(args.top)
    return 0


if __name__ == "__main__":
    sys.exit(main())
