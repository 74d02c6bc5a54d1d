"""Task 1 benchmark: path-following accuracy by sea state and strategy, closed loop.

Usage:
    .venv/bin/python benchmarks/bench_task1.py                      # full: 20 seeds x 6 x 5
    .venv/bin/python benchmarks/bench_task1.py --seeds 3 --states calm,iivc
    .venv/bin/python benchmarks/bench_task1.py --strategies improved --set "lookahead=5 m"
    .venv/bin/python benchmarks/bench_task1.py --proposed               # proposed tuning
    .venv/bin/python benchmarks/bench_task1.py --json results.json

Each run is ``missions/task1_path.yaml`` (five legs of 30-60 m, two acute turns, 1.5 m/s
cruise) in ``worlds/<state>.yaml`` on ``vessels/iivc_catamaran.yaml``, through the same
loop as ``missionkit sim``. Strategies are variants of the validated mission text:

- ``common``: Algorithm 1 (corners none: switch legs at 5 m to go);
- ``improved``: Algorithm 2 (turn in place at 3 m to go, to 10 deg of the next leg);
- ``improved+ilos`` / ``improved+alos``: with integral / adaptive LOS;
- ``improved+course``: with course-over-ground feedback to the heading PID.

Sea states are the worlds of the same name in ``worlds/``, plus ``wind_3`` (3 m/s wind
alone, built in memory here) for the goal on wind alone.

Scores are on the true position (missionkit.simrun.metrics): the paper's mean
cross-track error (samples within 5 m of a waypoint excluded), straight-leg P95 (samples
10 m or more from every waypoint), corner overshoot (largest distance outside a corner)
and completion time. The table gives medians over seeds, and the goals are checked.
"""

from __future__ import annotations

import argparse
import ast
import json
import re
import statistics
import sys
import time
from multiprocessing import Pool
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

STATES = ("calm", "iivc", "current_0.3", "current_0.5", "gusty_5", "poor_heading", "wind_3")
#: Sea states built here rather than read from worlds/: the goal's "wind alone, 3 m/s"
#: (calm water, 3 m/s from 270 deg with the iivc world's 0.6 m/s gusts).
EXTRA_WORLDS: dict[str, dict[str, Any]] = {
    "wind_3": {
        "name": "wind_3",
        "sea_state": "calm",
        "description": "3 m/s wind from 270 deg, gusts 0.6 m/s, no current",
        "wind": {"speed_mps": 3.0, "from_deg": 270.0, "gust_sigma_mps": 0.6,
                 "gust_direction_sigma_deg": 10.0},
    },
}
STRATEGIES = ("common", "improved", "improved+ilos", "improved+alos", "improved+course")
MISSION = ROOT / "missions" / "task1_path.yaml"
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
# (state, metric, bound): the goals of the brief; the strategy judged is the best one.
GOALS = (
    ("calm", "mean_cross_track_m", 0.08),
    ("calm", "straight_p95_m", 0.10),
    ("wind_3", "mean_cross_track_m", 0.08),
    ("wind_3", "straight_p95_m", 0.10),
    ("iivc", "mean_cross_track_m", 0.12),
    ("iivc", "corner_overshoot_m", 1.0),
    ("current_0.3", "mean_cross_track_m", 0.2),
)
FOLLOW_PATH_KEYS = ("turn_threshold", "heading_tolerance", "slow_down", "speed")
#: Proposed tuning (see the report in BENCHMARKS.md): slow down before sharp corners so
#: the pivot starts from a crawl, a stiffer heading loop, pivot to 5 deg of the new leg.
PROPOSED = ["slow_down=true", "kp=1.6", "heading_tolerance=5 deg"]
METRICS = ("mean_cross_track_m", "straight_p95_m", "corner_overshoot_m", "duration_s")


def mission_text(strategy: str, overrides: dict[str, str]) -> str:
    """The Task 1 mission text for a strategy, with guidance fields overridden."""
    text = MISSION.read_text(encoding="utf-8")
    fields = dict(overrides)
    if strategy == "common":
        text = text.replace("corners: turn_in_place", "corners: none")
    elif strategy != "improved":
        extra = strategy.split("+", 1)[1]
        if extra in ("ilos", "alos"):
            fields.setdefault("law", extra)
        elif extra == "course":
            fields.setdefault("feedback", "course")
        else:
            raise SystemExit(f"bench_task1: unknown strategy {strategy!r}")
    for key, value in fields.items():
        # follow_path's own params sit under its mapping; the rest are guidance fields.
        indent, anchor = (
            ("            ", r"^(            corners:.*)$") if key in FOLLOW_PATH_KEYS
            else ("  ", r"^(guidance:.*)$")
        )
        pattern = re.compile(rf"^{indent}{re.escape(key)}:.*$", re.MULTILINE)
        if pattern.search(text):
            text = pattern.sub(f"{indent}{key}: {value}", text, count=1)
        else:
            text = re.sub(anchor, rf"\1\n{indent}{key}: {value}", text, count=1,
                          flags=re.MULTILINE)
    return text


_CACHE: dict[tuple[str, str], Any] = {}


def _mission(strategy: str, overrides_json: str) -> Any:
    key = (strategy, overrides_json)
    if key not in _CACHE:
        from missionkit.engine.registry import Registry
        from missionkit.mission.diagnostics import format_text
        from missionkit.mission.validate import validate_text

        registry = Registry.discover()
        text = mission_text(strategy, json.loads(overrides_json))
        result = validate_text(text, registry, f"task1[{strategy}]")
        if result.mission is None:
            raise SystemExit(format_text(result.diagnostics, {result.path: result.lines}))
        _CACHE[key] = (result.mission, registry)
    return _CACHE[key]


def one_run(job: tuple[str, str, int, str, str]) -> dict[str, Any]:
    """Run one (state, strategy, seed) and return its summary."""
    from missionkit.simrun.run import run_simulation

    state, strategy, seed, overrides_json, autopilot_json = job
    mission, registry = _mission(strategy, overrides_json)
    world: Any = ROOT / "worlds" / f"{state}.yaml"
    if state in EXTRA_WORLDS:
        from missionkit.sim.world import world_from_mapping

        world = world_from_mapping(EXTRA_WORLDS[state], state)
    run = run_simulation(mission, world, VESSEL, seed,
                         registry=registry, autopilot_overrides=json.loads(autopilot_json))
    s = run.summary()
    s.pop("transitions")
    s.update(state=state, strategy=strategy)
    return s


def _median(rows: list[dict[str, Any]], key: str) -> float:
    values = [r[key] for r in rows if r[key] is not None]
    return statistics.median(values) if values else float("nan")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--seeds", type=int, default=20, help="seeds per cell (default 20)")
    parser.add_argument("--states", default=",".join(STATES))
    parser.add_argument("--strategies", default=",".join(STRATEGIES))
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a guidance field (e.g. 'lookahead=5 m', kd=0.4) or a "
                        "follow_path param (turn_threshold, heading_tolerance, slow_down)")
    parser.add_argument("--proposed", action="store_true",
                        help="apply the proposed tuning: " + ", ".join(PROPOSED))
    parser.add_argument("--autopilot", action="append", default=[], metavar="FIELD=VALUE",
                        help="set an AutopilotConfig field the mission cannot, e.g. "
                        "pivot_max_effort=1.0 (a number or a literal)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", metavar="FILE", help="write every run's summary here")
    args = parser.parse_args(argv)
    states = [s for s in args.states.split(",") if s]
    strategies = [s for s in args.strategies.split(",") if s]
    for s in states:
        if s not in EXTRA_WORLDS and not (ROOT / "worlds" / f"{s}.yaml").is_file():
            parser.error(f"unknown sea state {s!r} (known: {', '.join(STATES)})")
    overrides = dict(kv.split("=", 1) for kv in (PROPOSED if args.proposed else []) + args.set)
    ojson = json.dumps(overrides, sort_keys=True)
    autopilot = {k: ast.literal_eval(v) for k, v in (kv.split("=", 1) for kv in args.autopilot)}
    ajson = json.dumps(autopilot, sort_keys=True)
    jobs = [(st, sg, seed, ojson, ajson) for st in states for sg in strategies
            for seed in range(args.seeds)]
    t0 = time.perf_counter()
    if args.workers > 1 and len(jobs) > 1:
        with Pool(args.workers) as pool:
            rows = pool.map(one_run, jobs, chunksize=4)
    else:
        rows = [one_run(j) for j in jobs]
    wall = time.perf_counter() - t0
    sim_s = sum(r["duration_s"] for r in rows)
    print(f"# Task 1, {args.seeds} seed(s) per cell, mission overrides {overrides or 'none'}, "
          f"autopilot overrides {autopilot or 'none'}; "
          f"{len(rows)} runs, {sim_s:.0f} s simulated in {wall:.1f} s wall "
          f"({args.workers} worker(s))")
    print("| sea state | strategy | mean y_e [m] | straight P95 [m] | corner overshoot [m] "
          "| time [s] | completed |")
    print("|---|---|---|---|---|---|---|")
    cells: dict[tuple[str, str], dict[str, float]] = {}
    for st in states:
        for sg in strategies:
            sel = [r for r in rows if r["state"] == st and r["strategy"] == sg]
            med = {k: _median(sel, k) for k in METRICS}
            cells[(st, sg)] = med
            done = sum(bool(r["completed"]) for r in sel)
            print(f"| {st} | {sg} | {med['mean_cross_track_m']:.3f} | "
                  f"{med['straight_p95_m']:.3f} | {med['corner_overshoot_m']:.2f} | "
                  f"{med['duration_s']:.1f} | {done}/{len(sel)} |")
    print()
    for st, metric, bound in GOALS:
        mine = {sg: cells[(st, sg)][metric] for sg in strategies if (st, sg) in cells}
        if not mine:
            continue
        best = min(mine, key=lambda k: mine[k])
        verdict = "met" if mine[best] <= bound else "MISSED"
        print(f"goal {st} {metric} <= {bound}: {verdict} (best {best} {mine[best]:.3f}; "
              + ", ".join(f"{k} {v:.3f}" for k, v in mine.items()) + ")")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
