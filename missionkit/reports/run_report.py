"""Paper-style figures of one run folder and a self-contained HTML page (``missionkit report``).

Reads a run folder (``timeseries.csv``, ``summary.json``, ``scene.json``, as
:func:`missionkit.simrun.folder.write_run_folder` leaves it) with its own small
csv + json loader, so a folder copied off another machine reports the same, and
writes into ``RUN/report/``:

- ``trajectory.png``: the true track coloured by state (INS track faint), the planned
  paths with their waypoints, the balls to scale in their colour with their id, the
  circling radius (10 m, the paper's ``d_ball < 10 m``) dashed around target balls,
  start, end and a marker at every state change (the paper's Fig. 17-20a);
- ``cross_track.png``: true and INS cross-track error over time, path-following
  stretches highlighted, mean and P95 of ``|y_e|`` noted (Fig. 14);
- ``states.png``: the state transition curve, state index against control step
  (Fig. 20b);
- ``speed.png``: speed over ground against the demand, and the thruster commands;
- ``report.html``: one page with every PNG inline, a summary table, the transitions
  and, when :mod:`missionkit.scoring` is installed, the competition score.

Axes are metres with north up: east on the horizontal axis, north vertical, equal aspect.
"""

from __future__ import annotations

import csv
import importlib
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import missionkit.reports.html as hp
from missionkit.scoring.record import read_json_object
from missionkit.simrun.folder import CSV_FILE, SCENE_FILE, SUMMARY_FILE
from missionkit.simrun.timeseries import TEXT_COLUMNS

__all__ = [
    "CIRCLE_RADIUS_M",
    "FIGURE_FILES",
    "HTML_FILE",
    "PATH_MODES",
    "REQUIRED_COLUMNS",
    "ReportError",
    "RunFolder",
    "ScoreView",
    "cross_track_stats",
    "load_run_folder",
    "score_view",
    "state_indices",
    "write_report",
]

#: The paper's S3 -> S4 threshold (``d_ball < 10 m``), drawn around target balls.
CIRCLE_RADIUS_M = 10.0
FIGURE_FILES = ("trajectory.png", "cross_track.png", "states.png", "speed.png")
HTML_FILE = "report.html"
#: Columns a time series must have; the others are NaN (or empty text) when absent.
REQUIRED_COLUMNS = ("t_s", "true_x_m", "true_y_m", "state")
#: Guidance modes that follow a planned path (the samples the path scores count).
PATH_MODES = ("follow", "corner_turn")
_DPI = 110
#: Paths planned on the way; not a tab10 colour, which the states use.
_REPLAN_COLOUR = "teal"
#: Beyond this many paths planned on the way, they are drawn faint and unnumbered.
_MANY_PATHS = 15
#: Beyond this many state changes, their markers are smaller and not labelled.
_MANY_CHANGES = 40
_STATE_NUMBER = re.compile(r"S(\d+)")


class ReportError(Exception):
    """A run folder that cannot be reported on (missing file, bad CSV or JSON)."""


@dataclass(frozen=True)
class RunFolder:
    """One run folder as read from disk.

    Attributes:
        path: The folder.
        columns: Numeric columns by name (NaN where the CSV cell is empty or the
            column is absent).
        text: Text columns (``state``, ``mode``) by name.
        summary: ``summary.json`` content.
        scene: ``scene.json`` content.
    """

    path: Path
    columns: Mapping[str, np.ndarray]
    text: Mapping[str, tuple[str, ...]]
    summary: Mapping[str, Any]
    scene: Mapping[str, Any]

    @property
    def n(self) -> int:
        """Number of ticks."""
        return len(self.columns["t_s"])

    def col(self, name: str) -> np.ndarray:
        """A numeric column; all NaN when the CSV does not have it."""
        c = self.columns.get(name)
        return c if c is not None else np.full(self.n, math.nan)

    def label(self) -> str:
        """``mission / world / seed`` for titles."""
        return (f"{self.summary.get('mission', '?')}  (world {self.summary.get('world', '?')}, "
                f"seed {self.summary.get('seed', '?')})")

    @property
    def paths(self) -> list[list[tuple[float, float]]]:
        """Planned paths from the scene, as lists of (x north, y east)."""
        return [[(float(w[0]), float(w[1])) for w in p["waypoints_m"]]
                for p in self.scene.get("paths", [])]

    @property
    def objects(self) -> list[Mapping[str, Any]]:
        """Balls of the scene."""
        return list(self.scene.get("objects", []))

    @property
    def transitions(self) -> list[Mapping[str, Any]]:
        """State changes from the summary (``t_s``, ``from``, ``to``, ``trigger``)."""
        return list(self.summary.get("transitions", []))


@dataclass(frozen=True)
class ScoreView:
    """What the report shows of :mod:`missionkit.scoring`'s verdict.

    Attributes:
        available: Whether a score was computed.
        task: Scorer used (``task3``...), empty when not available.
        passed: Verdict.
        figures: Figure name -> value.
        failures: Human-readable failure reasons.
        note: Why there is no score, when ``available`` is False.
    """

    available: bool
    task: str = ""
    passed: bool = False
    figures: Mapping[str, object] = field(default_factory=dict)
    failures: tuple[str, ...] = ()
    note: str = ""


# ---------------------------------------------------------------------------- loading


def _read_json(path: Path) -> dict[str, Any]:
    return read_json_object(path, ReportError, "not a run folder? `missionkit sim` writes one")


def _check_scene(path: Path, scene: Mapping[str, Any]) -> None:
    objects = scene.get("objects", [])
    if not isinstance(objects, list):
        raise ReportError(f"{path}: `objects` must be a list")
    for i, o in enumerate(objects):
        if not isinstance(o, dict):
            raise ReportError(f"{path}: objects[{i}]: expected an object")
        for key in ("x_m", "y_m"):
            if not isinstance(o.get(key), int | float) or isinstance(o.get(key), bool):
                raise ReportError(f"{path}: objects[{i}].{key}: expected a number")
        size = o.get("size_m", 0.5)
        if not isinstance(size, int | float) or size <= 0:
            raise ReportError(f"{path}: objects[{i}].size_m: expected a positive number")
    paths = scene.get("paths", [])
    if not isinstance(paths, list):
        raise ReportError(f"{path}: `paths` must be a list")
    for i, p in enumerate(paths):
        wps = p.get("waypoints_m") if isinstance(p, dict) else None
        if not isinstance(wps, list) or not all(
            isinstance(w, list) and len(w) == 2
            and all(isinstance(v, int | float) for v in w) for w in wps
        ):
            raise ReportError(f"{path}: paths[{i}].waypoints_m: expected a list of [x, y]")


def _check_transitions(path: Path, summary: Mapping[str, Any]) -> None:
    trs = summary.get("transitions", [])
    if not isinstance(trs, list):
        raise ReportError(f"{path}: `transitions` must be a list")
    for i, tr in enumerate(trs):
        if not isinstance(tr, dict) or not isinstance(tr.get("t_s"), int | float):
            raise ReportError(f"{path}: transitions[{i}]: expected an object with t_s")


def _read_csv(path: Path) -> tuple[dict[str, np.ndarray], dict[str, tuple[str, ...]]]:
    if not path.is_file():
        raise ReportError(f"{path}: missing (not a run folder? `missionkit sim` writes one)")
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ReportError(f"{path}: cannot read: {exc}") from None
    if not rows:
        raise ReportError(f"{path}: empty (no header)")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise ReportError(f"{path}:1: missing column(s) {', '.join(missing)}")
    body = [r for r in rows[1:] if r]
    if not body:
        raise ReportError(f"{path}: no data rows")
    numeric: dict[str, list[float]] = {h: [] for h in header if h not in TEXT_COLUMNS}
    text: dict[str, list[str]] = {h: [] for h in header if h in TEXT_COLUMNS}
    for line, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(header):
            raise ReportError(f"{path}:{line}: {len(row)} cells, the header has {len(header)}")
        for name, cell in zip(header, row, strict=True):
            if name in text:
                text[name].append(cell)
                continue
            try:
                numeric[name].append(float(cell) if cell != "" else math.nan)
            except ValueError:
                raise ReportError(
                    f"{path}:{line}: column {name}: not a number: {cell!r}") from None
    cols = {k: np.asarray(v, dtype=float) for k, v in numeric.items()}
    t = cols["t_s"]
    if not np.all(np.isfinite(t)):
        bad = int(np.flatnonzero(~np.isfinite(t))[0]) + 2
        raise ReportError(f"{path}:{bad}: column t_s: empty or not finite")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        bad = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 3
        raise ReportError(f"{path}:{bad}: column t_s: time does not increase")
    return cols, {k: tuple(v) for k, v in text.items()}


def load_run_folder(folder: str | Path) -> RunFolder:
    """Read a run folder's time series, summary and scene.

    Raises:
        ReportError: The folder or one of its files is missing or malformed; the message
            names the file (and the line for the CSV).
    """
    path = Path(folder)
    if not path.is_dir():
        what = "not a folder" if path.exists() else "no such run folder"
        raise ReportError(f"{path}: {what}")
    summary_path, scene_path = path / SUMMARY_FILE, path / SCENE_FILE
    summary = _read_json(summary_path)
    scene = _read_json(scene_path)
    _check_scene(scene_path, scene)
    _check_transitions(summary_path, summary)
    cols, text = _read_csv(path / CSV_FILE)
    for name in TEXT_COLUMNS:
        text.setdefault(name, ("",) * len(cols["t_s"]))
    return RunFolder(path=path, columns=cols, text=text, summary=summary, scene=scene)


# ---------------------------------------------------------------------------- figures


def state_indices(states: Sequence[str]) -> tuple[np.ndarray, list[str]]:
    """Each tick's state as a y-axis index, and the label of every index.

    States named ``S0``, ``S1``... (the paper's Table 1) keep their number; any other
    naming is indexed in order of first entry. Ticks without a state get NaN.

    Returns:
        (index per tick, labels) where ``labels[i]`` names index ``i`` (empty when no
        state has that number).
    """
    names = [s for s in dict.fromkeys(states) if s]
    if names and all(_STATE_NUMBER.fullmatch(s) for s in names):
        number = {s: int(s[1:]) for s in names}
        labels = [""] * (max(number.values()) + 1)
        for s, k in number.items():
            labels[k] = s
    else:
        number = {s: i for i, s in enumerate(names)}
        labels = list(names)
    idx = np.array([number.get(s, math.nan) for s in states], dtype=float)
    return idx, labels


def _runs(values: Sequence[str]) -> list[tuple[int, int, str]]:
    """(start, end exclusive, value) of each stretch of equal consecutive values."""
    out: list[tuple[int, int, str]] = []
    start = 0
    for i in range(1, len(values) + 1):
        if i == len(values) or values[i] != values[start]:
            out.append((start, i, values[start]))
            start = i
    return out


def _mask_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def _state_colours(labels: Sequence[str], plt: Any) -> dict[str, Any]:
    """A colour per state label: tab10 up to ten states, tab20 beyond (Task 2 has 12)."""
    n = 10 if len(labels) <= 10 else 20
    cmap = plt.get_cmap("tab10" if n == 10 else "tab20")
    return {s: cmap(i % n) for i, s in enumerate(labels) if s}


def _is_target(obj: Mapping[str, Any], any_role: bool) -> bool:
    """A ball to circle: role ``target``; when no ball has a role, a yellow ball."""
    if any_role:
        return obj.get("role") == "target"
    return str(obj.get("colour", "")).lower() == "yellow"


def _ball_colour(name: str) -> tuple[str, str]:
    from matplotlib.colors import is_color_like

    face = name if is_color_like(name) else "magenta"
    edge = "black" if name.lower() == "yellow" else "0.5" if name.lower() == "black" else "0.2"
    return face, edge


def _trajectory(run: RunFolder, plt: Any, out: Path, circle_radius_m: float) -> None:
    from matplotlib.lines import Line2D

    fig, ax = plt.subplots(figsize=(10, 8.5))
    states = run.text["state"]
    _, labels = state_indices(states)
    colours = _state_colours(labels, plt)
    handles: list[Any] = []
    # Planned paths: the first is the mission's own (the sweep, the line), later ones
    # are plans made on the way (approaches, orbits, detours); many of them (a run whose
    # perception flickers) are drawn faint and unnumbered.
    few = len(run.paths) <= _MANY_PATHS
    for p, wps in enumerate(run.paths):
        if not wps:
            continue
        xs = [w[0] for w in wps]
        ys = [w[1] for w in wps]
        main = p == 0
        if main:
            ax.plot(ys, xs, "--", color="0.35", lw=1.2, marker="s", ms=4, zorder=2)
        else:
            ax.plot(ys, xs, ":", color=_REPLAN_COLOUR, lw=1.0 if few else 0.6, marker=".",
                    ms=5 if few else 3, alpha=1.0 if few else 0.5, zorder=2)
        if main or few:
            for i, (wx, wy) in enumerate(wps):
                ax.annotate(f"WP{i}" if main else str(i), (wy, wx), xytext=(4, 4),
                            textcoords="offset points", fontsize=7 if main else 6,
                            color="0.25" if main else _REPLAN_COLOUR, zorder=3)
    if run.paths:
        handles.append(Line2D([], [], ls="--", marker="s", ms=4, color="0.35",
                              label="planned path, waypoints WP0..."))
    if len(run.paths) > 1:
        handles.append(Line2D([], [], ls=":", marker=".", color=_REPLAN_COLOUR,
                              label=f"paths planned on the way ({len(run.paths) - 1})"))
    # Balls to scale, and the circling radius around the targets.
    any_role = any(o.get("role") for o in run.objects)
    drew_circle = False
    for o in run.objects:
        bx, by = float(o["x_m"]), float(o["y_m"])
        face, edge = _ball_colour(str(o.get("colour", "")))
        ax.add_patch(plt.Circle((by, bx), float(o.get("size_m", 0.5)) / 2, facecolor=face,
                                edgecolor=edge, lw=1.0, zorder=6))
        ax.annotate(str(o.get("id", "")), (by, bx), textcoords="offset points",
                    xytext=(5, -10), fontsize=8, fontweight="bold", zorder=7)
        if _is_target(o, any_role) and circle_radius_m > 0:
            ax.add_patch(plt.Circle((by, bx), circle_radius_m, fill=False, ls="--", lw=0.9,
                                    edgecolor="darkgoldenrod", zorder=2))
            drew_circle = True
    for colour in dict.fromkeys(str(o.get("colour", "")) for o in run.objects):
        face, edge = _ball_colour(colour)
        handles.append(Line2D([], [], ls="", marker="o", mfc=face, mec=edge, ms=7,
                              label=f"{colour} ball (to scale, id)"))
    if drew_circle:
        handles.append(Line2D([], [], ls="--", color="darkgoldenrod",
                              label=f"{circle_radius_m:g} m circling radius (targets)"))
    # Tracks: INS faintly, the truth coloured by the state it was in.
    xi, yi = run.col("x_m"), run.col("y_m")
    if np.isfinite(xi).any():
        ax.plot(yi, xi, color="0.55", lw=0.8, alpha=0.45, zorder=3)
        handles.append(Line2D([], [], color="0.55", alpha=0.45, label="INS track"))
    x, y = run.col("true_x_m"), run.col("true_y_m")
    for a, b, s in _runs(states):
        end = min(b + 1, run.n)  # join each stretch to the next one
        ax.plot(y[a:end], x[a:end], color=colours.get(s, "0.2"), lw=1.6, zorder=4)
    for s in (s for s in labels if s and s in set(states)):
        handles.append(Line2D([], [], color=colours[s], lw=2, label=f"true track in {s}"))
    t = run.col("t_s")
    trs = run.transitions
    for tr in trs:
        i = min(int(np.searchsorted(t, float(tr["t_s"]) - 1e-6)), run.n - 1)
        dest = str(tr.get("to", ""))
        ax.plot(y[i], x[i], "o", ms=5 if len(trs) <= _MANY_CHANGES else 3.5,
                mfc=colours.get(dest, "white"), mec="black", mew=0.7, zorder=8)
        if len(trs) <= _MANY_CHANGES:
            ax.annotate(dest, (y[i], x[i]), textcoords="offset points", xytext=(-4, 5),
                        ha="right", fontsize=6.5, zorder=8)
    if trs:
        handles.append(Line2D([], [], ls="", marker="o", mfc="white", mec="black", ms=5,
                              label="state change (state entered)"))
    ax.plot(y[0], x[0], "^", color="tab:green", ms=10, mec="black", zorder=9)
    ax.plot(y[-1], x[-1], "X", color="tab:red", ms=10, mec="black", zorder=9)
    handles.append(Line2D([], [], ls="", marker="^", color="tab:green", mec="black", ms=9,
                          label="start"))
    handles.append(Line2D([], [], ls="", marker="X", color="tab:red", mec="black", ms=9,
                          label="end"))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("y east [m]")
    ax.set_ylabel("x north [m]")
    ax.set_title(f"Trajectory: {run.label()}", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8,
              borderaxespad=0.0)
    fig.tight_layout()
    fig.savefig(out, dpi=_DPI)
    plt.close(fig)


def _following(run: RunFolder) -> np.ndarray:
    """Ticks where guidance follows a planned path."""
    mode = np.array(run.text["mode"])
    on_path = np.isin(mode, PATH_MODES)
    path_id = run.col("path")
    return on_path & (np.isnan(path_id) | (path_id >= 0))


def cross_track_stats(run: RunFolder) -> tuple[float, float, int]:
    """Mean and P95 of the true ``|y_e|`` on path-following ticks, and their count."""
    err = np.abs(run.col("true_cross_track_m")[_following(run)])
    err = err[np.isfinite(err)]
    if not err.size:
        return math.nan, math.nan, 0
    return float(err.mean()), float(np.percentile(err, 95)), int(err.size)


def _num(value: object) -> float:
    return float(value) if isinstance(value, int | float) and value is not None else math.nan


def _cross_track(run: RunFolder, plt: Any, out: Path) -> None:
    t = run.col("t_s")
    fig, ax = plt.subplots(figsize=(10, 4.2))
    follow = _following(run)
    for k, (a, b) in enumerate(_mask_runs(follow)):
        ax.axvspan(t[a], t[b - 1], color="tab:green", alpha=0.13, lw=0,
                   label="path following" if k == 0 else None)
    ax.plot(t, run.col("true_cross_track_m"), color="tab:blue", lw=1.4, label="true $y_e$")
    ax.plot(t, run.col("cross_track_m"), color="tab:orange", lw=0.7, ls="--",
            label="INS $y_e$ (what guidance sees)")
    ax.axhline(0.0, color="k", lw=0.6)
    mean, p95, n = cross_track_stats(run)
    if p95 == p95:
        for sign in (1.0, -1.0):
            ax.axhline(sign * p95, color="0.4", lw=0.8, ls=":",
                       label="$\\pm$P95 $|y_e|$ while following" if sign > 0 else None)
    notes = [f"following ({n} ticks): mean $|y_e|$ {hp.format_value(mean)} m, "
             f"P95 {hp.format_value(p95)} m"]
    s = run.summary
    if "mean_cross_track_m" in s:
        notes.append(f"paper metric (5 m around waypoints left out): mean "
                     f"{hp.format_value(_num(s.get('mean_cross_track_m')))} m, straight P95 "
                     f"{hp.format_value(_num(s.get('straight_p95_m')))} m")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("cross-track error $y_e$ [m] (+ starboard)")
    ax.set_title(f"Cross-track error: {run.label()}\n" + ";  ".join(notes), fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=_DPI)
    plt.close(fig)


def _states(run: RunFolder, plt: Any, out: Path) -> None:
    t = run.col("t_s")
    dt = float(np.median(np.diff(t))) if run.n > 1 else 0.1
    step = np.rint((t - t[0]) / dt)
    idx, labels = state_indices(run.text["state"])
    fig, ax = plt.subplots(figsize=(10, 1.6 + 0.5 * max(2, len(labels))))
    ax.step(step, idx, where="post", color="tab:blue", lw=1.6, label="state")
    trs = run.transitions
    lost = [tr for tr in trs if "lost" in str(tr.get("trigger", "")).lower()]
    label_of = {s: k for k, s in enumerate(labels) if s}
    for tr in trs:
        k = (float(tr["t_s"]) - t[0]) / dt
        dest = label_of.get(str(tr.get("to", "")))
        if dest is None:
            continue
        bad = tr in lost
        ax.plot(k, dest, "o", ms=4, color="tab:red" if bad else "tab:blue", zorder=3)
        if len(trs) <= 25:
            ax.annotate(str(tr.get("trigger", "")), (k, dest), textcoords="offset points",
                        xytext=(3, 4), fontsize=6.5, color="tab:red" if bad else "0.3")
    if lost:
        ax.plot([], [], "o", ms=4, color="tab:red", label=f"lost ball location ({len(lost)})")
    ax.set_yticks(range(len(labels)), labels)
    ax.set_ylim(-0.5, max(1, len(labels)) - 0.5)
    ax.set_xlim(0, max(1.0, float(step[-1])) * 1.01)
    ax.set_xlabel(f"time step (control tick, {dt:g} s)")
    ax.set_ylabel("state")
    top = ax.secondary_xaxis("top", functions=(lambda k: k * dt, lambda s: s / dt))
    top.set_xlabel("t [s]", fontsize=8)
    top.tick_params(labelsize=8)
    ax.set_title(f"State transitions: {run.label()}", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=_DPI)
    plt.close(fig)


def _speed(run: RunFolder, plt: Any, out: Path) -> None:
    t = run.col("t_s")
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    ax1.plot(t, run.col("true_sog_mps"), color="tab:blue", lw=1.2, label="speed over ground")
    ax1.plot(t, run.col("desired_speed_mps"), color="tab:orange", lw=1.0, ls="--",
             label="demanded speed")
    ax1.set_ylabel("speed [m/s]")
    ax1.grid(True, alpha=0.3)
    ax1.legend(loc="upper right", fontsize=8)
    ax1.set_title(f"Speed and thrusters: {run.label()}", fontsize=10)
    ax2.plot(t, run.col("cmd_left"), color="tab:red", lw=0.9, label="left (port)")
    ax2.plot(t, run.col("cmd_right"), color="tab:green", lw=0.9, label="right (starboard)")
    ax2.set_ylim(-1.05, 1.05)
    ax2.set_ylabel("thruster demand [-1, 1]")
    ax2.set_xlabel("t [s]")
    ax2.grid(True, alpha=0.3)
    ax2.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=_DPI)
    plt.close(fig)


# ---------------------------------------------------------------------------- score


def _load_mission(run: RunFolder, mission_file: str | Path | None) -> tuple[Any, str]:
    """The mission to score against, and a note saying which (or why none).

    ``mission_file`` when given, else ``scene.json``'s ``files.mission``.
    """
    name: object = mission_file
    if name is None:
        files = run.scene.get("files")
        name = files.get("mission") if isinstance(files, dict) else None
    if not isinstance(name, str | Path) or not str(name):
        return None, "no mission file in scene.json: scored without the mission"
    if not Path(name).is_file():
        return None, f"mission file {name} not found: scored without the mission"
    try:
        from missionkit.engine.registry import Registry
        from missionkit.mission.validate import validate_file

        mission = validate_file(name, Registry.discover()).mission
    except Exception as exc:  # the score goes on without the mission's expectations
        return None, f"mission file {name} cannot be read ({exc}): scored without it"
    if mission is None:
        return None, f"mission file {name} has errors: scored without the mission"
    return mission, f"scored against the mission file {name}"


def score_view(run: RunFolder, mission_file: str | Path | None = None) -> ScoreView:
    """The competition score by :mod:`missionkit.scoring` when it is installed.

    Calls ``missionkit.scoring.load_run(folder)`` and ``score_run(record, mission)``
    (``score_run(record)`` when the mission cannot be loaded); any failure there
    becomes a note on the page, never an error of the report.

    Args:
        run: The run folder.
        mission_file: Mission to score against (default: ``scene.json``'s).
    """
    try:
        scoring = importlib.import_module("missionkit.scoring")
    except ModuleNotFoundError as exc:
        if exc.name is not None and "missionkit.scoring.".startswith(exc.name + "."):
            return ScoreView(False, note="missionkit.scoring is not installed")
        return ScoreView(False, note=f"missionkit.scoring cannot be imported: {exc}")
    except Exception as exc:
        return ScoreView(False, note=f"missionkit.scoring cannot be imported: {exc}")
    load_run = getattr(scoring, "load_run", None)
    score_run = getattr(scoring, "score_run", None)
    if not callable(load_run) or not callable(score_run):
        return ScoreView(False, note="missionkit.scoring has no load_run/score_run")
    try:
        record = load_run(run.path)
        mission, note = _load_mission(run, mission_file)
        score = score_run(record, mission) if mission is not None else score_run(record)
        figures = dict(getattr(score, "figures", {}) or {})
        failures = tuple(str(f) for f in (getattr(score, "failures", ()) or ()))
        return ScoreView(True, task=str(getattr(score, "task", "")),
                         passed=bool(getattr(score, "passed", False)), figures=figures,
                         failures=failures, note=note)
    except Exception as exc:  # shown on the page: the figures are still worth having
        return ScoreView(False, note=f"not scored: {type(exc).__name__}: {exc}")


# ---------------------------------------------------------------------------- page


def _outcome(summary: Mapping[str, Any]) -> str:
    if summary.get("completed"):
        text = "completed"
    else:
        text = f"not completed (final state {summary.get('final_state', '?')})"
    if summary.get("halted_reason"):
        text += f", halted: {summary['halted_reason']}"
    return text


def _summary_rows(run: RunFolder) -> list[tuple[str, object]]:
    s, sc = run.summary, run.scene
    mean, p95, n = cross_track_stats(run)
    rows: list[tuple[str, object]] = [
        ("mission", s.get("mission", sc.get("mission"))),
        ("world", s.get("world", sc.get("world"))),
        ("vessel", s.get("vessel", sc.get("vessel"))),
        ("seed", s.get("seed", sc.get("seed"))),
        ("perception", sc.get("perception")),
        ("outcome", _outcome(s)),
        ("duration [s]", _num(s.get("duration_s"))),
        ("state changes", len(run.transitions)),
        ("mean cross-track, paper metric [m]", _num(s.get("mean_cross_track_m"))),
        ("straight-leg P95 cross-track [m]", _num(s.get("straight_p95_m"))),
        ("max cross-track [m]", _num(s.get("max_cross_track_m"))),
        ("corner overshoot [m]", _num(s.get("corner_overshoot_m"))),
        (f"mean |y_e| while following ({n} ticks) [m]", mean),
        ("P95 |y_e| while following [m]", p95),
        ("balls", len(run.objects)),
        ("planned paths", len(run.paths)),
    ]
    files = sc.get("files")
    if isinstance(files, dict):
        rows.extend((f"{k} file", v) for k, v in files.items())
    return rows


def _score_html(score: ScoreView) -> str:
    out = hp.heading("Score", anchor="score")
    if not score.available:
        return out + hp.paragraph(f"No competition score: {score.note}.", "note")
    verdict = "pass" if score.passed else "fail"
    out += (f'<p>Scorer <b>{hp.escape(score.task or "?")}</b>: '
            f'<span class="{verdict}">{verdict.upper()}</span></p>\n')
    if score.note:
        out += hp.paragraph(score.note[:1].upper() + score.note[1:] + ".", "note")
    out += hp.key_value_table(score.figures.items(), caption="Figures")
    if score.failures:
        out += hp.table(["failure"], [[f] for f in score.failures], caption="Failures",
                        row_classes=["bad"] * len(score.failures))
    return out


_CAPTIONS = {
    "trajectory.png": "True track coloured by state (INS track faint), planned paths and "
    "waypoints, balls to scale with their id, circling radius around targets, "
    "state changes marked.",
    "cross_track.png": "Cross-track error over time; path-following stretches shaded.",
    "states.png": "State transition curve (paper Fig. 20b): state index against control "
    "step.",
    "speed.png": "Speed over ground against the demand; thruster commands.",
}


def _html(run: RunFolder, images: Sequence[Path], score: ScoreView) -> str:
    title = f"Run report: {run.label()}"
    body = hp.heading(title, level=1)
    body += hp.paragraph(f"Run folder {run.path}. Everything on this page is inline; it "
                         "opens without a network.", "note")
    body += hp.heading("Summary", anchor="summary")
    body += hp.key_value_table(_summary_rows(run))
    body += _score_html(score)
    body += hp.heading("Figures", anchor="figures")
    for img in images:
        body += hp.figure(img, img.stem.replace("_", " "), _CAPTIONS.get(img.name, img.name))
    body += hp.heading("Transitions", anchor="transitions")
    rows = [[_num(tr.get("t_s")), tr.get("from", ""), tr.get("to", ""), tr.get("trigger", "")]
            for tr in run.transitions]
    classes = ["bad" if "lost" in str(r[3]).lower() else None for r in rows]
    body += (hp.table(["t [s]", "from", "to", "trigger"], rows, row_classes=classes)
             if rows else hp.paragraph("No state change.", "note"))
    return hp.page(title, body, script=hp.IMAGE_COUNT_SCRIPT)


def write_report(
    run_dir: str | Path,
    out_dir: str | Path | None = None,
    *,
    circle_radius_m: float = CIRCLE_RADIUS_M,
    score: bool = True,
    mission_file: str | Path | None = None,
) -> list[Path]:
    """Write the figures and ``report.html`` of a run folder.

    Args:
        run_dir: The run folder.
        out_dir: Where to write (default ``run_dir/report``).
        circle_radius_m: Radius drawn dashed around target balls (0: none).
        score: Try :mod:`missionkit.scoring` for a score table.
        mission_file: Mission the score is computed against (default: the run's, from
            ``scene.json``).

    Returns:
        The files written: the PNGs of :data:`FIGURE_FILES`, then ``report.html``.

    Raises:
        ReportError: The run folder cannot be read.
        OSError: The output folder cannot be written.
    """
    run = load_run_folder(run_dir)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir) if out_dir is not None else run.path / "report"
    out.mkdir(parents=True, exist_ok=True)
    images = [out / name for name in FIGURE_FILES]
    _trajectory(run, plt, images[0], circle_radius_m)
    _cross_track(run, plt, images[1])
    _states(run, plt, images[2])
    _speed(run, plt, images[3])
    view = (score_view(run, mission_file) if score
            else ScoreView(False, note="scoring not asked for"))
    page = _html(run, images, view)
    html_path = out / HTML_FILE
    html_path.write_text(page, encoding="utf-8")
    return [*images, html_path]
