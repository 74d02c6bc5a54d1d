"""The figures of one run, from its run folder: the same PNGs for ``sim`` and ``report``.

:data:`FIGURE_FILES`, each drawn by one function from a :class:`~.runfolder.RunFolder`
(read once):

- ``trajectory.png`` (:func:`~.trajectory.trajectory_figure`, the paper's Fig. 17-20a):
  the track coloured by state over the planned paths, balls, targets, state changes;
- ``cross_track.png`` (:func:`cross_track_figure`, Fig. 14): true and INS cross-track
  error over time, path-following stretches shaded, mean and P95 of ``|y_e|`` noted;
- ``states.png`` (:func:`state_curve_figure`, Fig. 20b): the state transition curve,
  state index against control step;
- ``speed.png`` (:func:`speed_figure`): speed over ground against the demand, the
  thruster demands, the ``/Ctrl`` speed and turn.

:func:`write_run_figures` writes them for a run folder (``missionkit sim`` into the
folder itself, ``missionkit report`` into ``RUN/report/``). Matplotlib is used through
:class:`~matplotlib.figure.Figure` only (no pyplot, no global backend).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .html import format_value
from .runfolder import RunFolder, cross_track_stats, following, load_run_folder
from .states import mask_runs, state_indices
from .trajectory import CIRCLE_RADIUS_M, trajectory_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "FIGURE_FILES",
    "cross_track_figure",
    "speed_figure",
    "state_curve_figure",
    "write_figures",
    "write_run_figures",
]

FIGURE_FILES = ("trajectory.png", "cross_track.png", "states.png", "speed.png")
_DPI = 110
#: Beyond this many state changes, the state curve's dots are not labelled.
_MANY_LABELS = 25


def _num(value: object) -> float:
    return float(value) if isinstance(value, int | float) else math.nan


def cross_track_figure(run: RunFolder) -> Figure:
    """``cross_track.png``: true and INS ``y_e`` over time, path following shaded."""
    from matplotlib.figure import Figure

    t = run.col("t_s")
    fig = Figure(figsize=(10, 4.2))
    ax = fig.subplots()
    for k, (a, b) in enumerate(mask_runs(following(run))):
        ax.axvspan(t[a], t[b - 1], color="tab:green", alpha=0.13, lw=0,
                   label="path following" if k == 0 else None)
    ax.plot(t, run.col("true_cross_track_m"), color="tab:blue", lw=1.4, label="true $y_e$")
    # Thin and dashed on top: the two differ by the INS error only (centimetres).
    ax.plot(t, run.col("cross_track_m"), color="tab:orange", lw=0.7, ls="--",
            label="INS $y_e$ (what guidance sees)")
    ax.axhline(0.0, color="k", lw=0.6)
    mean, p95, n = cross_track_stats(run)
    if p95 == p95:
        for sign in (1.0, -1.0):
            ax.axhline(sign * p95, color="0.4", lw=0.8, ls=":",
                       label="$\\pm$P95 $|y_e|$ while following" if sign > 0 else None)
    notes = [f"following ({n} ticks): mean $|y_e|$ {format_value(mean)} m, "
             f"P95 {format_value(p95)} m"]
    s = run.summary
    if "mean_cross_track_m" in s:
        notes.append(f"paper metric (5 m around waypoints left out): mean "
                     f"{format_value(_num(s.get('mean_cross_track_m')))} m, straight P95 "
                     f"{format_value(_num(s.get('straight_p95_m')))} m")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("cross-track error $y_e$ [m] (+ starboard)")
    ax.set_title(f"Cross-track error: {run.label()}\n" + ";  ".join(notes), fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def state_curve_figure(run: RunFolder) -> Figure:
    """``states.png``: the state index against the control step (the paper's Fig. 20b).

    Each state change is a dot labelled with its trigger; a "lost" one (the paper's S3
    that does not reach S4) is red and counted in the legend.
    """
    from matplotlib.figure import Figure

    t = run.col("t_s")
    dt = float(np.median(np.diff(t))) if run.n > 1 else 0.1
    step = np.rint((t - t[0]) / dt)
    idx, labels = state_indices(run.texts("state"))
    fig = Figure(figsize=(10, 1.6 + 0.5 * max(2, len(labels))))
    ax = fig.subplots()
    ax.step(step, idx, where="post", color="tab:blue", lw=1.6, label="state")
    trs = run.transitions
    lost = [tr for tr in trs if "lost" in str(tr.get("trigger", "")).lower()]
    row = {s: k for k, s in enumerate(labels) if s}
    for tr in trs:
        k = (float(tr["t_s"]) - t[0]) / dt
        dest = row.get(str(tr.get("to", "")))
        if dest is None:
            continue
        colour = "tab:red" if tr in lost else "tab:blue"
        ax.plot(k, dest, "o", ms=4, color=colour, zorder=3)
        if len(trs) <= _MANY_LABELS:
            ax.annotate(str(tr.get("trigger", "")), (k, dest), textcoords="offset points",
                        xytext=(3, 4), fontsize=6.5,
                        color="tab:red" if tr in lost else "0.3")
    if lost:
        ax.plot([], [], "o", ms=4, color="tab:red", label=f"lost ball location ({len(lost)})")
    ax.set_yticks(range(len(labels)), labels)
    ax.set_ylim(-0.5, max(1, len(labels)) - 0.5)
    ax.set_xlim(0, max(1.0, float(step[-1])) * 1.01)
    ax.set_xlabel(f"time step (control tick, {dt:g} s)")
    ax.set_ylabel("state")
    def step_to_s(k: Any) -> Any:
        return k * dt

    def s_to_step(t_s: Any) -> Any:
        return t_s / dt

    top = ax.secondary_xaxis("top", functions=(step_to_s, s_to_step))
    top.set_xlabel("t [s]", fontsize=8)
    top.tick_params(labelsize=8)
    ax.set_title(f"State transitions: {run.label()}", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return fig


def speed_figure(run: RunFolder) -> Figure:
    """``speed.png``: speed against the demand; thruster demands; ``/Ctrl`` speed and turn.

    The ``/Ctrl`` curves have gaps where the autopilot drove the thrusters directly
    (``/Diff``: pivots, stops).
    """
    from matplotlib.figure import Figure

    t = run.col("t_s")
    fig = Figure(figsize=(10, 7.2))
    ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True, height_ratios=(1.1, 1.0, 0.8))
    ax1.plot(t, run.col("true_sog_mps"), color="tab:blue", lw=1.2, label="speed over ground")
    ax1.plot(t, run.col("desired_speed_mps"), color="tab:orange", lw=1.0, ls="--",
             label="demanded speed")
    ax1.set_ylabel("speed [m/s]")
    ax1.set_title(f"Speed and thrusters: {run.label()}", fontsize=10)
    ax2.plot(t, run.col("cmd_left"), color="tab:red", lw=0.9, label="left (port)")
    ax2.plot(t, run.col("cmd_right"), color="tab:green", lw=0.9, label="right (starboard)")
    ax2.set_ylabel("thruster demand")
    ax3.plot(t, run.col("cmd_speed"), color="tab:blue", lw=0.9, label="/Ctrl speed")
    ax3.plot(t, run.col("cmd_turn"), color="tab:purple", lw=0.9, label="/Ctrl turn")
    ax3.set_ylabel("/Ctrl (gaps: /Diff)")
    ax3.set_xlabel("t [s]")
    for ax in (ax2, ax3):
        ax.set_ylim(-1.05, 1.05)
    for ax in (ax1, ax2, ax3):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def write_figures(run: RunFolder, out_dir: str | Path, *,
                  circle_radius_m: float = CIRCLE_RADIUS_M) -> list[Path]:
    """Write the PNGs of :data:`FIGURE_FILES` of ``run`` into ``out_dir``.

    Args:
        run: The run's data (:func:`~.runfolder.load_run_folder`).
        out_dir: Where to write (created if missing).
        circle_radius_m: Radius drawn dashed around target balls (0: none).

    Returns:
        The PNGs written, in :data:`FIGURE_FILES` order.

    Raises:
        OSError: The folder cannot be written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    makers: dict[str, Callable[[RunFolder], Figure]] = {
        "trajectory.png": lambda r: trajectory_figure(r, circle_radius_m),
        "cross_track.png": cross_track_figure,
        "states.png": state_curve_figure,
        "speed.png": speed_figure,
    }
    written = []
    for name in FIGURE_FILES:
        path = out / name
        makers[name](run).savefig(path, dpi=_DPI)
        written.append(path)
    return written


def write_run_figures(folder: str | Path, out_dir: str | Path | None = None, *,
                      circle_radius_m: float = CIRCLE_RADIUS_M) -> list[Path]:
    """Read a run folder once and write its figures (``missionkit sim``'s PNGs).

    Args:
        folder: The run folder (``timeseries.csv``, ``summary.json``, ``scene.json``).
        out_dir: Where to write (default: the run folder itself).
        circle_radius_m: Radius drawn dashed around target balls (0: none).

    Returns:
        The PNGs written.

    Raises:
        ReportError: The run folder cannot be read.
        OSError: The output folder cannot be written.
    """
    run = load_run_folder(folder)
    return write_figures(run, folder if out_dir is None else out_dir,
                         circle_radius_m=circle_radius_m)
