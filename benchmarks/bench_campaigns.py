"""The issue-7 goals: the three competition tasks over seeded layouts, scored, in campaigns.

Per task, ``--trials`` (default 50) seeded trials in the IIVC-like world with track-level
perception noise and dropouts (worlds/task{1,2,3}_iivc.yaml), Task 1 again with the
proposed tuning (``--set``, the shipped mission keeps the paper's gains), Task 3 again
with 30 % of
the perception frames dropped in bursts (worlds/task3_dropouts.yaml), and
``--sensor-trials`` (default 10) of them again with the synthetic camera and lidar and
the real perception pipeline (worlds/task{1,2,3}_sensors.yaml). Every campaign runs on
every local core through :func:`missionkit.campaigns.campaign.run_campaign` and is written
to ``runs/bench/<world>/`` (trials.csv, summary.json, report.html).

Goals checked (from the issue):
  * Task 1: every trial completes; mean tracking error <= 0.12 m (median over trials
    and every trial reported);
  * Task 2: every gate crossed and every obstacle action right in >= 98 % of trials; zero
    collisions;
  * Task 3: >= 95 % of yellow balls circled within the time limit, zero black-ball
    contacts (also with 30 % dropouts); no S3 -> S1 "lost ball" event ending a rescue;
  * speed: the sensors campaigns' real-time factor per trial (goal >= 5x on one core) and
    the campaign's speed-up over one core.

Usage:
    .venv/bin/python benchmarks/bench_campaigns.py [--trials 50] [--sensor-trials 10]
        [--only task3_iivc,task3_sensors] [--jobs N]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from missionkit.campaigns.campaign import CampaignResult, run_campaign  # noqa: E402
from missionkit.campaigns.page import write_campaign  # noqa: E402
from missionkit.cli.campaign import write_variant  # noqa: E402

MISSIONS = {
    "task1": "missions/task1_path.yaml",
    "task2": "missions/task2_obstacle.yaml",
    "task3": "missions/task3_rescue.yaml",
}
#: The tuning proposed by the Task 1 study (BENCHMARKS.md, Task 1 accuracy) as
#: `missionkit campaign --set` items: the shipped mission keeps the paper's gains.
FOLLOW = "states.course.states.follow.action.follow_path"
PROPOSED_TASK1 = ("guidance.kp=1.6", "guidance.feedback=course", f"{FOLLOW}.slow_down=true",
                  f"{FOLLOW}.heading_tolerance=5 deg")
#: (name, world stem, task, uses the sensors, mission overrides)
CAMPAIGNS: tuple[tuple[str, str, str, bool, tuple[str, ...]], ...] = (
    ("task1_iivc", "task1_iivc", "task1", False, ()),
    ("task1_iivc_proposed", "task1_iivc", "task1", False, PROPOSED_TASK1),
    ("task2_iivc", "task2_iivc", "task2", False, ()),
    ("task3_iivc", "task3_iivc", "task3", False, ()),
    ("task3_dropouts", "task3_dropouts", "task3", False, ()),
    ("task1_sensors", "task1_sensors", "task1", True, ()),
    ("task2_sensors", "task2_sensors", "task2", True, ()),
    ("task3_sensors", "task3_sensors", "task3", True, ()),
)


def _num(row: dict[str, Any], key: str) -> float | None:
    v = row.get(key)
    if isinstance(v, bool):
        return float(v)
    return float(v) if isinstance(v, (int, float)) else None


def _sum(rows: list[dict[str, Any]], key: str) -> float:
    return sum(_num(r, key) or 0.0 for r in rows)


def check_goals(task: str, result: CampaignResult) -> tuple[dict[str, Any], list[str]]:
    """Figures of one campaign and the goals it misses (with seeds and reasons)."""
    rows = [t.row for t in result.trials]
    n = len(rows)
    misses: list[str] = []
    errors = [r for r in rows if r.get("error")]
    for r in errors:
        misses.append(f"seed {r['seed']}: error: {r['error']}")
    figures: dict[str, Any] = {"trials": n, "passed": result.passed, "errors": len(errors)}
    rtf = [r["realtime_factor"] for r in rows if isinstance(r.get("realtime_factor"), float)]
    figures["realtime_factor_median"] = round(statistics.median(rtf), 1) if rtf else None
    figures["realtime_factor_min"] = round(min(rtf), 1) if rtf else None
    figures["campaign_speedup"] = round(result.simulated_s / result.wall_s, 1)
    figures["wall_s"] = round(result.wall_s, 1)
    if task == "task1":
        errs = [e for r in rows if (e := _num(r, "mean_tracking_error_m")) is not None]
        figures["completed"] = sum(bool(r.get("completed")) for r in rows)
        figures["mean_tracking_error_m_median"] = round(statistics.median(errs), 4) if errs \
            else None
        figures["mean_tracking_error_m_max"] = round(max(errs), 4) if errs else None
        for r in rows:
            if not r.get("completed"):
                misses.append(f"seed {r['seed']}: not completed ({r.get('final_state')}): "
                              f"{r.get('failures')}")
            e = _num(r, "mean_tracking_error_m")
            if e is not None and e > 0.12:
                misses.append(f"seed {r['seed']}: mean tracking error {e:.3f} m > 0.12 m")
    elif task == "task2":
        ok = [r for r in rows if r.get("passed")]
        figures["all_gates_and_actions_pct"] = round(100.0 * len(ok) / n, 1)
        figures["collisions"] = int(_sum(rows, "collisions"))
        if len(ok) < 0.98 * n:
            misses.append(f"gates and actions right in {len(ok)}/{n} trials (< 98 %)")
        for r in rows:
            if not r.get("passed"):
                misses.append(f"seed {r['seed']}: {r.get('failures') or r.get('error')}")
    else:
        circled, total = _sum(rows, "yellow_circled"), _sum(rows, "yellow_total")
        figures["yellow_circled_pct"] = round(100.0 * circled / total, 1) if total else None
        figures["black_contacts"] = int(_sum(rows, "black_contacts"))
        figures["lost_ball_events"] = int(_sum(rows, "lost_ball_events"))
        if total and circled < 0.95 * total:
            misses.append(f"yellow balls circled {circled:.0f}/{total:.0f} (< 95 %)")
        if figures["black_contacts"]:
            misses.append(f"{figures['black_contacts']} black-ball contacts")
        for r in rows:
            if not r.get("passed"):
                misses.append(f"seed {r['seed']}: {r.get('failures') or r.get('error')}")
    return figures, misses


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=50)
    parser.add_argument("--sensor-trials", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=None)
    parser.add_argument("--only", default="", help="comma-separated world stems")
    parser.add_argument("--out", default="runs/bench")
    args = parser.parse_args(argv)
    only = {s for s in args.only.split(",") if s}
    report: dict[str, Any] = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python "
                   f"{platform.python_version()}",
        "campaigns": {},
    }
    for stem, world_stem, task, sensors, sets in CAMPAIGNS:
        if only and stem not in only:
            continue
        world = f"worlds/{world_stem}.yaml"
        trials = args.sensor_trials if sensors else args.trials
        out = Path(args.out) / stem
        mission = MISSIONS[task]
        if sets:
            mission = str(write_variant(mission, list(sets), out))
        t0 = time.perf_counter()
        result = run_campaign(mission, world, trials, jobs=args.jobs, task=task)
        write_campaign(result, out)
        figures, misses = check_goals(task, result)
        report["campaigns"][stem] = {"figures": figures, "misses": misses}
        print(f"\n{stem} ({trials} trials, {time.perf_counter() - t0:.0f} s):")
        for k, v in figures.items():
            print(f"  {k}: {v}")
        for m in misses:
            print(f"  MISS {m}")
    Path(args.out).mkdir(parents=True, exist_ok=True)
    out = Path(args.out) / "bench_campaigns.json"
    out.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    print(f"\nwritten: {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
