"""PNG plots of a simulated run (matplotlib, Agg backend).

- ``trajectory.png``: the true track over the planned path, waypoints numbered, victory
  circles, start and end marked; equal axes with north up and east to the right (as the
  paper's Fig. 17 and 18).
- ``cross_track.png``: true and INS cross-track error over time, corner turns shaded.
- ``thrusters.png``: left and right thruster demands, and the /Ctrl speed and turn.
- ``states.png``: which state was active when.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from missionkit.simrun.run import SimRun

__all__ = ["PLOT_FILES", "write_plots"]

PLOT_FILES = ("trajectory.png", "cross_track.png", "thrusters.png", "states.png")


def _segments(mask: np.ndarray, t: np.ndarray) -> list[tuple[float, float]]:
    """(start, width) of each run of True in ``mask``."""
    out = []
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.1
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        out.append((float(t[a]), float(t[b - 1] - t[a] + dt)))
    return out


def _title(run: SimRun, what: str) -> str:
    return f"{run.mission}: {what}  (world {run.world}, vessel {run.vessel}, seed {run.seed})"


def _trajectory(run: SimRun, plt: Any, path: Path) -> None:
    log = run.log
    fig, ax = plt.subplots(figsize=(8, 7))
    for p, wps in enumerate(run.paths):
        xs = [w[0] for w in wps]
        ys = [w[1] for w in wps]
        ax.plot(ys, xs, "--", color="0.45", lw=1.2, label="planned path" if p == 0 else None)
        radius = run.victory_radii_m[p]
        for i, (wx, wy) in enumerate(wps):
            if i > 0:
                ax.add_patch(plt.Circle((wy, wx), radius, fill=False, color="tab:green",
                                        lw=0.8, alpha=0.7,
                                        label="victory radius" if p == 0 and i == 1 else None))
            ax.plot(wy, wx, "s", color="tab:green", ms=5)
            name = f"WP{i}"
            ax.annotate(name, (wy, wx), textcoords="offset points", xytext=(6, 6),
                        fontsize=9, color="darkgreen")
    x, y = log.column("true_x_m"), log.column("true_y_m")
    ax.plot(y, x, color="tab:blue", lw=1.4, label="boat (true position)")
    if len(x):
        ax.plot(y[0], x[0], "o", color="tab:blue", ms=6)
        ax.plot(y[-1], x[-1], "x", color="tab:red", ms=8, mew=2, label="end")
    s = run.scores
    if s is not None and s.mean_cross_track_m == s.mean_cross_track_m:
        ax.text(0.02, 0.02, f"mean cross-track {s.mean_cross_track_m:.3f} m\n"
                f"straight P95 {s.straight_p95_m:.3f} m\n"
                f"corner overshoot {s.corner_overshoot_m:.2f} m",
                transform=ax.transAxes, fontsize=9, va="bottom",
                bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.7"})
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("y east [m]")
    ax.set_ylabel("x north [m]")
    ax.set_title(_title(run, "trajectory"), fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _cross_track(run: SimRun, plt: Any, path: Path) -> None:
    log = run.log
    t = log.column("t_s")
    fig, ax = plt.subplots(figsize=(9, 4))
    mode = np.array(log.text("mode"))
    for i, (a, w) in enumerate(_segments(mode == "corner_turn", t)):
        ax.axvspan(a, a + w, color="tab:green", alpha=0.15, lw=0,
                   label="corner turn (pivot)" if i == 0 else None)
    ax.plot(t, log.column("true_cross_track_m"), color="tab:blue", lw=1.8,
            label="true $y_e$")
    # Drawn thin and dashed on top: the two differ by the INS error only (centimetres).
    ax.plot(t, log.column("cross_track_m"), color="tab:orange", lw=0.7, ls="--",
            label="INS $y_e$ (what guidance sees)")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("cross-track error $y_e$ [m] (+ starboard)")
    ax.set_title(_title(run, "cross-track error"), fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _thrusters(run: SimRun, plt: Any, path: Path) -> None:
    log = run.log
    t = log.column("t_s")
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    ax1.plot(t, log.column("cmd_left"), color="tab:red", lw=1.0, label="left (port)")
    ax1.plot(t, log.column("cmd_right"), color="tab:green", lw=1.0, label="right (starboard)")
    ax1.set_ylabel("thruster demand [-1, 1]")
    ax1.set_ylim(-1.05, 1.05)
    ax1.legend(loc="upper right", fontsize=8)
    ax1.grid(True, alpha=0.3)
    ax1.set_title(_title(run, "thruster commands"), fontsize=10)
    ax2.plot(t, log.column("cmd_speed"), color="tab:blue", lw=1.0, label="/Ctrl speed")
    ax2.plot(t, log.column("cmd_turn"), color="tab:purple", lw=1.0, label="/Ctrl turn")
    ax2.set_ylabel("/Ctrl command (gaps: /Diff)")
    ax2.set_ylim(-1.05, 1.05)
    ax2.set_xlabel("t [s]")
    ax2.legend(loc="upper right", fontsize=8)
    ax2.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _states(run: SimRun, plt: Any, path: Path) -> None:
    log = run.log
    t = log.column("t_s")
    states = np.array(log.text("state"))
    order = list(dict.fromkeys(states.tolist()))
    fig, ax = plt.subplots(figsize=(9, 0.8 + 0.45 * max(1, len(order))))
    colours = plt.get_cmap("tab10")
    span = float(t[-1] - t[0]) if len(t) > 1 else 1.0
    for i, name in enumerate(order):
        # A state held for one tick still shows: bars at least 0.5 % of the run wide.
        bars = [(a, max(w, 0.005 * span)) for a, w in _segments(states == name, t)]
        ax.broken_barh(bars, (i - 0.35, 0.7), color=colours(i % 10))
    row = {name: i for i, name in enumerate(order)}
    for tr in run.transitions:
        ax.axvline(tr.t_s, color="0.5", lw=0.6, ls=":")
        if len(run.transitions) <= 30 and tr.dest in row:
            # The trigger that entered the state, at the start of its bar.
            ax.annotate(tr.label, (tr.t_s, row[tr.dest]), xytext=(3, 0),
                        textcoords="offset points", fontsize=7, va="center",
                        ha="right" if tr.t_s > 0.8 * span else "left")
    ax.set_yticks(range(len(order)), order)
    ax.set_ylim(len(order) - 0.5, -0.5)
    ax.set_xlim(0.0, 1.01 * span + 0.1)
    ax.set_xlabel("t [s]")
    ax.set_title(_title(run, "state timeline"), fontsize=10)
    ax.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_plots(run: SimRun, out_dir: str | Path) -> list[Path]:
    """Write the four PNGs of :data:`PLOT_FILES` into ``out_dir``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    paths = [out / name for name in PLOT_FILES]
    _trajectory(run, plt, paths[0])
    _cross_track(run, plt, paths[1])
    _thrusters(run, plt, paths[2])
    _states(run, plt, paths[3])
    return paths
