"""`missionkit sim MISSION`: run a mission closed loop in the simulator, write a run folder.

Only argparse is imported at module level (``missionkit validate`` stays fast); the
engine, simulator and matplotlib are imported by the handler.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, TextIO

DEFAULT_VESSEL = "vessels/iivc_catamaran.yaml"
_WORLD_CHOICES = ("worlds/iivc.yaml", "worlds/calm.yaml")


def default_world() -> str:
    """``worlds/iivc.yaml`` if present (the paper's sea), else ``worlds/calm.yaml``."""
    for candidate in _WORLD_CHOICES:
        if Path(candidate).is_file():
            return candidate
    return _WORLD_CHOICES[-1]


def register(subparsers: Any) -> None:
    """Add the ``sim`` subcommand to the ``missionkit`` parser."""
    p = subparsers.add_parser(
        "sim",
        help="run a mission in the simulator; writes a run folder (CSV, summary, plots)",
        description="Run MISSION closed loop in the built-in simulator (control 10 Hz, "
        "physics 20 Hz, simulated time) and write runs/<mission>-<seed>/ with the time "
        "series, summary.json, scene.json and the figures of `missionkit report` (trajectory, "
        "cross-track, state curve, speed and thrusters) as PNGs.",
    )
    p.add_argument("mission", metavar="MISSION", help="mission file (YAML)")
    p.add_argument("--world", metavar="W", default=None,
                   help="world file, or a shipped world's name (default: worlds/iivc.yaml "
                   "if this folder has one, else the shipped calm sea)")
    p.add_argument("--vessel", metavar="V", default=DEFAULT_VESSEL,
                   help=f"vessel file, or a shipped vessel's name (default: {DEFAULT_VESSEL}, "
                   "this folder's or the shipped one)")
    p.add_argument("--seed", metavar="N", type=int, default=0, help="seed (default 0)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="run folder (default: runs/<mission>-<seed>/)")
    p.add_argument("--duration", metavar="S", type=float, default=None,
                   help="stop after S simulated seconds (default: the mission's time limit)")
    p.add_argument("--event", metavar="T:EVENT", action="append", default=[],
                   help="an operator event at a time, e.g. 60s:pause, 90s:resume, "
                   "2min:return (start, abort, pause, resume, return; repeatable; "
                   "added to the world's timeline)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--no-mcap", action="store_true",
                   help="skip the MCAP log run.mcap (Foxglove; `missionkit replay` reads it; "
                   "an older one in the folder is removed)")
    p.add_argument("-q", "--quiet", action="store_true", help="print the summary only")
    p.set_defaults(func=cmd_sim)


class _Progress:
    """A progress bar on a terminal, plain lines otherwise."""

    def __init__(self, stream: TextIO, quiet: bool) -> None:
        self.stream = stream
        self.tty = stream.isatty()
        self.quiet = quiet
        self._drawn = False

    def bar(self, t_s: float, total_s: float) -> None:
        if self.quiet:
            return
        if self.tty:
            frac = min(1.0, t_s / total_s) if total_s > 0 else 1.0
            filled = round(30 * frac)
            self.stream.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] t={t_s:7.1f} s")
            self.stream.flush()
            self._drawn = True
        elif t_s > 0.0:
            self.stream.write(f"t={t_s:.1f} s\n")

    def line(self, text: str) -> None:
        if self.quiet:
            return
        if self._drawn:
            self.stream.write("\r" + " " * 50 + "\r")
            self._drawn = False
        self.stream.write(text + "\n")
        self.stream.flush()

    def done(self) -> None:
        if self._drawn:
            self.stream.write("\n")
            self._drawn = False


def _write_figures(folder: Path) -> bool:
    """Draw the run folder's PNGs (the report's figures); False, said why, if it cannot.
    Without matplotlib (the ``plots`` extra) it says so and skips them."""
    import importlib.util

    if importlib.util.find_spec("matplotlib") is None:
        print("missionkit sim: no PNG figures: matplotlib is not installed; "
              "pip install 'missionkit[plots]' (`missionkit report` draws them later)",
              file=sys.stderr)
        return True
    from missionkit.reports.figures import write_run_figures
    from missionkit.reports.runfolder import ReportError

    try:
        write_run_figures(folder)
    except (ReportError, OSError) as exc:
        print(f"missionkit sim: cannot draw the figures of {folder}: {exc}", file=sys.stderr)
        return False
    return True


def _boat_warnings(mission: str, vessel: str) -> str:
    """What the mission asks of the boat that it cannot do (speeds above its top speed,
    circles tighter than it turns), as `missionkit validate --vessel` says it; a vessel
    file that cannot be read is left to the run, which reports it."""
    from missionkit.cli.mission import boat_check_text
    from missionkit.sim.params import VesselError

    try:
        return boat_check_text(mission, vessel)
    except (VesselError, OSError):
        return ""


class _NoError(Exception):
    """Stands for the MCAP log's error when there is no log (never raised)."""


def cmd_sim(args: argparse.Namespace) -> int:
    """Handler of ``missionkit sim``; returns the exit code (0 ran, 1 could not run)."""
    import importlib.util

    from missionkit.engine.trace import StateChange
    from missionkit.mission.timeline import TimelineError, parse_event
    from missionkit.simrun.folder import MCAP_FILE, write_run_folder
    from missionkit.simrun.run import SimRun, run_simulation
    from missionkit.simrun.setup import SimRunError

    try:
        events = [parse_event(text).pair() for text in args.event]
    except TimelineError as exc:
        print(f"missionkit sim: --event {exc}", file=sys.stderr)
        return 2
    out = sys.stdout
    progress = _Progress(out, args.quiet)
    world = args.world or default_world()
    warned = _boat_warnings(args.mission, args.vessel)
    if warned:
        print(warned, file=sys.stderr)

    def on_transition(tr: StateChange) -> None:
        progress.line(f"t={tr.t_s:.1f} s  {tr.source} -> {tr.dest}  ({tr.trigger})")

    def folder_of(run: SimRun) -> Path:
        return Path(args.out) if args.out else Path("runs") / f"{run.mission}-{args.seed}"

    recorder = None
    mcap_error: type[Exception] = _NoError
    missing = [m for m in ("foxglove", "mcap") if importlib.util.find_spec(m) is None]
    if not args.no_mcap and missing:
        print(f"missionkit sim: no MCAP log run.mcap (`missionkit replay` reads it): "
              f"{' and '.join(missing)} not installed; pip install 'missionkit[logs]'",
              file=sys.stderr)
    elif not args.no_mcap:
        from missionkit.logs.recorder import McapLogError, McapRecorder

        recorder = McapRecorder(lambda run: folder_of(run) / MCAP_FILE)
        mcap_error = McapLogError
    try:
        run = run_simulation(
            args.mission,
            world=world,
            vessel=args.vessel,
            seed=args.seed,
            duration_s=args.duration,
            on_transition=on_transition,
            on_progress=progress.bar,
            progress_every_s=5.0 if progress.tty else 30.0,
            recorder=recorder,
            timeline=events,
        )
    except (SimRunError, OSError) as exc:
        progress.done()
        print(f"missionkit sim: {exc}", file=sys.stderr)
        if recorder is not None and recorder.is_open:
            recorder.close()  # what was recorded up to the failure
            print(f"missionkit sim: the log up to the failure is in {recorder.path}",
                  file=sys.stderr)
        return 1
    except mcap_error as exc:
        progress.done()
        print(f"missionkit sim: {exc} (--no-mcap runs without it)", file=sys.stderr)
        return 1
    progress.done()
    folder = folder_of(run)
    if recorder is None:
        (folder / MCAP_FILE).unlink(missing_ok=True)  # a log of an earlier run would mislead
    try:
        write_run_folder(run, folder)
    except OSError as exc:
        print(f"missionkit sim: cannot write the run folder {folder}: {exc}", file=sys.stderr)
        return 1
    if not args.no_plots and not _write_figures(folder):
        return 1
    s = run.summary()
    outcome = "completed" if run.completed else f"not completed (final state {run.final_state})"
    limit = next((t for t in run.transitions if t.trigger in ("time_limit", "geofence", "abort")),
                 None)
    if not run.completed and limit is not None:  # a way home after the limit is not a pass
        outcome = (f"not completed ({limit.trigger} at {limit.t_s:.1f} s, then "
                   f"{limit.dest}; final state {run.final_state})")
    if run.returned_home:
        outcome += ", returned home on the operator's return"
    if run.halted_reason:
        outcome += f", halted: {run.halted_reason}"

    def fmt(v: object) -> str:
        return "n/a" if v is None else f"{v:.3f} m"

    print(
        f"{run.mission}: {outcome} in {run.duration_s:.1f} s simulated "
        f"({s['realtime_factor']:.0f}x real time); mean cross-track "
        f"{fmt(s['mean_cross_track_m'])}, straight P95 {fmt(s['straight_p95_m'])}, "
        f"corner overshoot {fmt(s['corner_overshoot_m'])}",
        file=out,
    )
    print(f"run folder: {folder}", file=out)
    return 0
