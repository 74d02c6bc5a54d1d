"""The mission zoo (issue 12, item 6): every mission of examples/zoo/ as a campaign.

Each zoo mission runs as ``missionkit campaign MISSION --world WORLD --trials N --out
runs/zoo/<name>`` (docs/campaigns.md), scored by the scorer named in the table below
(``--task``: the scorer is otherwise picked from the mission's name, and no zoo mission
is called ``task*``). The example plugin package ``examples/plugins/zoo_search`` (the
``expanding_square`` and ``zigzag`` actions two of the missions use) is installed into
the running interpreter's environment first when it is missing.

One row per mission: completed and passed trials, then from the campaign's per-trial
table (trials.csv) every column whose name starts with ``clearance_``, ``coverage``,
``hold_`` or ``targets_`` (a dash where a mission's table has none; one placeholder
column per prefix that no table has), and the nearest approach to any ball (hull to ball
surface, the smallest over the trials of ``min_clearance_m``, ``min_black_clearance_m``,
``min_yellow_clearance_m``: whichever the table has). A numeric column is shown as
``min/median/max`` over the trials, a yes/no column as the count of trials where it
holds. After the table, the operator scenarios of examples/zoo/scenarios/ (``missionkit
test``), which send the ground-station events a simulated run never gets.

Usage:
    .venv/bin/python benchmarks/bench_zoo.py [--quick] [--trials N] [--only NAME[,NAME]]
        [--jobs J] [--out runs/zoo] [--wide]
"""

from __future__ import annotations

import argparse
import csv
import importlib.metadata
import math
import re
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ZOO = Path("examples/zoo")
PLUGIN_DIR = Path("examples/plugins/zoo_search")
PLUGIN_DIST = "missionkit-zoo-search"
PLUGIN_ACTIONS = ("expanding_square", "zigzag")
PREFIXES = ("clearance_", "coverage", "hold_", "targets_")
NEAREST = "nearest_ball_m"
#: The scorers' smallest hull-to-ball clearances: generic and Task 2 `min_clearance_m`,
#: Task 3 `min_yellow_clearance_m` and `min_black_clearance_m` (by colour).
NEAREST_COLUMN = re.compile(r"^min_(\w+_)?clearance_m$")


@dataclass(frozen=True)
class Entry:
    name: str
    world: str
    task: str  # the scorer: task1 (waypoints in order), task2 (gates), task3 (targets), generic


#: Every zoo mission: examples/zoo/missions/<name>.yaml in examples/zoo/worlds/<world>.yaml.
MISSIONS: tuple[Entry, ...] = (
    Entry("patrol_square", "zoo_open", "task1"),
    Entry("patrol_laps", "zoo_open", "task1"),
    Entry("hold_then_go", "zoo_open", "generic"),
    Entry("hold_in_current", "zoo_current", "generic"),
    Entry("search_mark_red", "zoo_search_red", "task3"),
    Entry("gate_run", "zoo_gates", "task2"),
    # task2 would fail every slalom trial: it needs a start and an end gate.
    Entry("slalom", "zoo_slalom", "generic"),
    Entry("operator_events", "zoo_open", "generic"),
    Entry("square_search", "zoo_search_red", "task3"),
    Entry("zigzag_sweep", "zoo_search_red", "task3"),
    # written after the others, on nobody's tuning: survey, keep-clear, hold, home
    Entry("survey_hold", "zoo_survey_buoys", "generic"),
    Entry("pentagon_survey", "zoo_pentagon_buoys", "generic"),
    Entry("anchorage_survey", "zoo_anchorage", "generic"),
)


@dataclass
class Row:
    entry: Entry
    trials: int = 0
    completed: int = 0
    passed: int = 0
    wall_s: float = 0.0
    error: str = ""
    columns: dict[str, list[str]] = field(default_factory=dict)


def missionkit() -> str:
    """The `missionkit` command of the running interpreter's environment."""
    exe = Path(sys.executable).parent / "missionkit"
    return str(exe) if exe.exists() else "missionkit"


def plugin_installed() -> bool:
    names = {ep.name for ep in importlib.metadata.entry_points(group="missionkit.actions")}
    return all(a in names for a in PLUGIN_ACTIONS)


def ensure_plugin() -> None:
    if plugin_installed():
        return
    print(f"installing {PLUGIN_DIST} from {PLUGIN_DIR} ...", flush=True)
    cmd = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "-e", str(PLUGIN_DIR)]
    subprocess.run(cmd, cwd=ROOT, check=True)
    importlib.invalidate_caches()
    if not plugin_installed():
        sys.exit(f"bench_zoo: {PLUGIN_DIST} installed but its actions are not registered")


def run_campaign(entry: Entry, trials: int, jobs: int | None, out_root: Path) -> Row:
    out = out_root / entry.name
    cmd = [
        missionkit(),
        "campaign",
        str(ZOO / "missions" / f"{entry.name}.yaml"),
        "--world",
        str(ZOO / "worlds" / f"{entry.world}.yaml"),
        "--trials",
        str(trials),
        "--task",
        entry.task,
        "--out",
        str(out),
        "-q",
    ]
    if jobs is not None:
        cmd += ["--jobs", str(jobs)]
    row = Row(entry)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    row.wall_s = time.perf_counter() - t0
    table = ROOT / out / "trials.csv"
    if proc.returncode not in (0, 1) or not table.exists():
        lines = (proc.stderr or proc.stdout).strip().splitlines()
        row.error = f"exit {proc.returncode}: {lines[-1] if lines else 'no output'}"
        return row
    with table.open(newline="") as f:
        records = list(csv.DictReader(f))
    row.trials = len(records)
    row.completed = sum(r.get("completed") == "True" for r in records)
    row.passed = sum(r.get("passed") == "True" for r in records)
    errors = [r["error"] for r in records if r.get("error")]
    if errors:
        row.error = f"{len(errors)} trial(s) raised: {errors[0]}"
    names = list(records[0].keys()) if records else []
    for name in names:
        if name.startswith(PREFIXES):
            row.columns[name] = [r[name] for r in records]
    nearest = [n for n in names if NEAREST_COLUMN.match(n)]
    if nearest:
        # per trial, the nearest approach to any ball: the smallest of those columns
        row.columns[NEAREST] = [
            str(min((v for n in nearest if (v := _number(r[n])) is not None), default=math.nan))
            for r in records
        ]
    return row


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return None if value != value else value  # NaN: nothing to measure


def cell(name: str, values: list[str] | None) -> str:
    if values is None:
        return "-"
    if all(v in ("True", "False") for v in values):
        return f"{sum(v == 'True' for v in values)}/{len(values)}"
    numbers = [n for n in map(_number, values) if n is not None]
    if not numbers:
        return "n/a"
    if name == NEAREST:
        return f"{min(numbers):.2f}"
    lo, med, hi = min(numbers), statistics.median(numbers), max(numbers)
    if lo == hi:
        return f"{lo:.3g}"
    return f"{lo:.3g}/{med:.3g}/{hi:.3g}"


def _render(head: list[str], body: list[list[str]]) -> str:
    widths = [max(len(x) for x in col) for col in zip(head, *body, strict=True)]
    lines = [head, *body]
    return "\n".join(
        "  ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)).rstrip() for line in lines
    )


def _counts(r: Row) -> list[str]:
    if r.error and not r.trials:
        return [r.entry.name, r.entry.task, "-", "-", "-"]
    return [
        r.entry.name,
        r.entry.task,
        str(r.trials),
        f"{r.completed}/{r.trials}",
        f"{r.passed}/{r.trials}",
    ]


def table(rows: list[Row], wide: bool = False) -> str:
    """One row per mission; the guarantee figures one column each (`wide`) or grouped."""
    head = ["mission", "scorer", "trials", "completed", "passed"]
    found = sorted({c for r in rows for c in r.columns if c != NEAREST})
    if wide:
        guarantee = [
            *found,
            *(f"{p}*" for p in PREFIXES if not any(c.startswith(p) for c in found)),
        ]
        body = [
            [
                *_counts(r),
                *[cell(c, r.columns.get(c)) for c in guarantee],
                cell(NEAREST, r.columns.get(NEAREST)),
            ]
            for r in rows
        ]
        return _render([*head, *guarantee, NEAREST], body)
    body = []
    for r in rows:
        groups = []
        for prefix in PREFIXES:
            items = [
                f"{c.removeprefix(prefix) or c}={cell(c, r.columns[c])}"
                for c in found
                if c.startswith(prefix) and c in r.columns
            ]
            groups.append(" ".join(items) or "-")
        body.append([*_counts(r), *groups, cell(NEAREST, r.columns.get(NEAREST))])
    return _render([*head, *(f"{p}*" for p in PREFIXES), NEAREST], body)


def run_scenarios() -> str:
    cmd = [missionkit(), "test", str(ZOO / "scenarios")]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    out = (proc.stdout + proc.stderr).strip()
    return out or f"missionkit test: exit {proc.returncode}, no output"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=10, help="trials per mission (default 10)")
    ap.add_argument("--quick", action="store_true", help="3 trials per mission")
    ap.add_argument("--only", action="append", default=[], help="NAME[,NAME]: these only")
    ap.add_argument("--jobs", type=int, default=None, help="campaign workers (default: cores)")
    ap.add_argument("--out", type=Path, default=Path("runs/zoo"), help="campaign folders")
    ap.add_argument("--wide", action="store_true", help="one column per guarantee figure")
    args = ap.parse_args(argv)
    trials = 3 if args.quick else args.trials
    wanted = {n for item in args.only for n in item.split(",") if n}
    known = {e.name for e in MISSIONS}
    if wanted - known:
        ap.error(
            f"unknown mission(s): {', '.join(sorted(wanted - known))}; known: "
            f"{', '.join(sorted(known))}"
        )
    entries = [e for e in MISSIONS if not wanted or e.name in wanted]

    ensure_plugin()
    rows: list[Row] = []
    t0 = time.perf_counter()
    for entry in entries:
        print(f"{entry.name}: {trials} trials in {entry.world} ...", end=" ", flush=True)
        row = run_campaign(entry, trials, args.jobs, args.out)
        note = f"  {row.error}" if row.error else ""
        print(f"{row.passed}/{row.trials} passed, {row.wall_s:.1f} s{note}", flush=True)
        rows.append(row)
    print()
    print(
        f"mission zoo: {trials} trials per mission, campaigns in {args.out}/<mission>/ "
        f"({time.perf_counter() - t0:.0f} s wall)"
    )
    print("guarantee figures (name=value, the column's prefix left out): min/median/max over")
    print("the trials, or one value when all agree; yes/no figures: trials where it holds;")
    print("nearest_ball_m: smallest hull-to-ball clearance over the trials (min_*clearance_m)")
    print()
    print(table(rows, wide=args.wide))
    if not wanted or "operator_events" in wanted:
        print()
        print("operator scenarios (missionkit test examples/zoo/scenarios):")
        print(run_scenarios())
    failed = [r for r in rows if r.error]
    for r in failed:
        print(f"{r.entry.name}: {r.error}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
