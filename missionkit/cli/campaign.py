"""`missionkit campaign MISSION --world W --trials N`: seeded Monte Carlo trials, scored.

Only argparse is imported at module level; the handler imports the campaign runner.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path
from typing import Any, TextIO

from missionkit.cli.sim import DEFAULT_VESSEL, default_world


def register(subparsers: Any) -> None:
    """Add the ``campaign`` subcommand to the ``missionkit`` parser."""
    p = subparsers.add_parser(
        "campaign",
        help="run N seeded trials of a mission in parallel and score them",
        description="Run N seeded trials of MISSION in WORLD on every local core (or a Ray "
        "cluster), score each the way the competition would, and write a folder with "
        "trials.csv, summary.json, PNG figures and report.html. Trial k uses seed "
        "SEED + k; `missionkit sim MISSION --world W --seed S` re-runs one alone.",
    )
    p.add_argument("mission", metavar="MISSION", help="mission file (YAML)")
    p.add_argument("--world", metavar="W", default=None,
                   help="world file (default: worlds/iivc.yaml, else worlds/calm.yaml)")
    p.add_argument("--trials", metavar="N", type=int, default=10, help="trials (default 10)")
    p.add_argument("--seed", metavar="S", type=int, default=0,
                   help="seed of the first trial (default 0)")
    p.add_argument("--vessel", metavar="V", default=DEFAULT_VESSEL,
                   help=f"vessel file (default: {DEFAULT_VESSEL})")
    p.add_argument("-j", "--jobs", metavar="J", type=int, default=None,
                   help="worker processes (default: one per core)")
    p.add_argument("--ray", metavar="ADDRESS", default=None,
                   help="run the trials as Ray tasks: 'local' starts a local Ray instance, "
                   "otherwise the cluster address (e.g. ray://head:10001 or auto)")
    p.add_argument("--duration", metavar="S", type=float, default=None,
                   help="longest simulated time per trial (default: the mission's limit)")
    p.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                   help="run a variant of the mission: a param (engage=8 m) or a key path "
                   "(guidance.kp=1.2); the variant is written into the output folder "
                   "and every trial's re-run command names it")
    p.add_argument("--task", choices=("task1", "task2", "task3", "generic"), default=None,
                   help="scorer (default: from the mission's name)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="output folder (default: runs/campaign-<mission>-<world>/)")
    p.add_argument("--event", metavar="T:EVENT", action="append", default=[],
                   help="an operator event in every trial, e.g. 60s:pause (as for "
                   "`missionkit sim`; repeatable)")
    p.add_argument("--no-plots", action="store_true", help="table and summary only")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_campaign)


class _Bar:
    """Trials done, passed and failed, and the time left; a bar on a terminal."""

    def __init__(self, stream: TextIO, quiet: bool) -> None:
        self.stream, self.quiet, self.tty = stream, quiet, stream.isatty()
        self.t0 = time.perf_counter()
        self.failed = 0

    def update(self, result: Any, done: int, total: int) -> None:
        if not result.passed:
            self.failed += 1
        if self.quiet:
            return
        spent = time.perf_counter() - self.t0
        eta = spent / done * (total - done)
        text = f"{done}/{total} trials, {self.failed} not passed, {eta:5.0f} s left"
        if self.tty:
            filled = round(30 * done / total)
            self.stream.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {text}")
            if done == total:
                self.stream.write("\n")
        else:
            row = result.row
            what = row.get("error") or ("passed" if result.passed else row.get("failures"))
            self.stream.write(f"trial {row['trial']} (seed {row['seed']}): {what}  [{text}]\n")
        self.stream.flush()


def write_variant(mission: str, sets: list[str], out_dir: Path) -> Path:
    """The mission with ``NAME=VALUE`` overrides applied, written as
    ``<out_dir>/<stem>-variant.yaml`` (the text is edited in place, so diagnostics keep
    the original line numbers).

    Raises:
        ValueError: A bad ``NAME=VALUE`` or a path the mission lacks.
        OSError: The mission cannot be read or the variant written.
    """
    from missionkit.logs.replay import ReplayError, apply_overrides, parse_overrides

    try:
        text = apply_overrides(Path(mission).read_text(encoding="utf-8"),
                               parse_overrides(sets))
    except ReplayError as exc:
        raise ValueError(str(exc)) from None
    out_dir.mkdir(parents=True, exist_ok=True)
    variant = out_dir / f"{Path(mission).stem}-variant.yaml"
    header = f"# {mission} with " + ", ".join(sets) + " (missionkit campaign --set)\n"
    variant.write_text(header + text, encoding="utf-8")
    return variant


def cmd_campaign(args: argparse.Namespace) -> int:
    """Handler of ``missionkit campaign``; 0 every trial passed, 1 some did not, 2 error."""
    from missionkit.campaigns.campaign import CampaignError, run_campaign
    from missionkit.campaigns.page import write_campaign
    from missionkit.mission.timeline import TimelineError, parse_event

    try:
        events = [parse_event(text).pair() for text in args.event]
    except TimelineError as exc:
        print(f"missionkit campaign: --event {exc}", file=sys.stderr)
        return 2
    world = args.world or default_world()
    name = f"campaign-{Path(args.mission).stem}-{Path(world).stem}"
    out = Path(args.out) if args.out else Path("runs") / name
    mission = args.mission
    if args.set:
        try:
            mission = str(write_variant(args.mission, args.set, out))
        except (OSError, ValueError) as exc:
            print(f"missionkit campaign: {exc}", file=sys.stderr)
            return 2
    bar = _Bar(sys.stdout, args.quiet)
    try:
        result = run_campaign(
            mission, world, args.trials, vessel=args.vessel, seed=args.seed,
            jobs=args.jobs, duration_s=args.duration, task=args.task, ray_address=args.ray,
            on_result=bar.update, events=events,
        )  # fmt: skip
    except CampaignError as exc:
        print(f"missionkit campaign: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\nmissionkit campaign: interrupted", file=sys.stderr)
        return 2
    plots = not args.no_plots
    if plots and importlib.util.find_spec("matplotlib") is None:
        print("missionkit campaign: no figures and no report.html (trials.csv and "
              "summary.json only): matplotlib is not installed; pip install "
              "'missionkit[plots]'", file=sys.stderr)
        plots = False
    try:
        write_campaign(result, out, plots=plots)
    except OSError as exc:
        print(f"missionkit campaign: cannot write {out}: {exc}", file=sys.stderr)
        return 2
    n = len(result.trials)
    print(
        f"{Path(args.mission).stem} in {Path(world).stem}: {result.passed}/{n} passed, "
        f"{result.errors} errors; {result.simulated_s:.0f} s simulated in "
        f"{result.wall_s:.1f} s on {result.workers} "
        + ("worker processes" if result.backend == "processes" else "Ray CPUs")
    )
    failed = [t for t in result.trials if not t.passed]
    for t in failed[:10]:
        print(f"  seed {t.row['seed']}: {t.row.get('error') or t.row.get('failures')}"
                  f"  (re-run: {t.row['rerun']})")
    if len(failed) > 10:
        print(f"  ... and {len(failed) - 10} more (trials.csv)")
    print(f"campaign folder: {out}")
    return 0 if result.passed == n else 1
