"""The files of a campaign: the per-trial table, a summary, PNG figures and one HTML page.

    runs/campaign-task3_rescue/
        trials.csv        one row per trial: outcome, the scorer's figures, the rerun command
        summary.json      pass rate, errors, median / P95 / worst of every numeric figure
        distributions.png histograms of the numeric figures
        worst.png         maps of the worst trials: the run report's trajectory
                          (:func:`missionkit.reports.trajectory.draw_trajectory`), small,
                          with the mission's keep-clear zones
        report.html       all of it on one self-contained page (images embedded; the
                          table of every trial scrolls in its own box)

The worst trials are the failed ones first (errors, then most failures), then those worst
on the task's headline figure (:data:`HEADLINE`).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from missionkit.campaigns.campaign import (
    BASE_COLUMNS,
    TRACK_EVERY_TICKS,
    CampaignResult,
    TrialResult,
)
from missionkit.reports.runfolder import RunFolder
from missionkit.reports.states import states_at

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["HEADLINE", "figure_stats", "trial_run", "worst_trials", "write_campaign"]

#: Per scorer: the figure that ranks passing trials, and whether larger is worse.
HEADLINE: dict[str, tuple[str, bool]] = {
    "task1": ("mean_tracking_error_m", True),
    "task2": ("min_clearance_m", False),
    "task3": ("min_black_clearance_m", False),
}
_SKIP = {"trial", "seed", "wall_s", "realtime_factor"}


def _numeric(rows: list[dict[str, Any]], key: str) -> np.ndarray:
    vals = []
    for row in rows:
        v = row.get(key)
        if isinstance(v, bool) or (isinstance(v, (int, float)) and math.isfinite(v)):
            vals.append(float(v))
    return np.asarray(vals, dtype=float)


def figure_stats(result: CampaignResult) -> dict[str, dict[str, float]]:
    """Median, P95, min, max and mean of every numeric (or boolean) figure."""
    rows = [t.row for t in result.trials]
    out: dict[str, dict[str, float]] = {}
    for key in result.columns():
        if key in _SKIP or key in ("error", "failures", "final_state", "rerun"):
            continue
        v = _numeric(rows, key)
        if v.size == 0:
            continue
        out[key] = {
            "n": int(v.size),
            "median": round(float(np.median(v)), 4),
            "p95": round(float(np.quantile(v, 0.95)), 4),
            "min": round(float(v.min()), 4),
            "max": round(float(v.max()), 4),
            "mean": round(float(v.mean()), 4),
        }
    return out


def worst_trials(result: CampaignResult, n: int = 4) -> list[TrialResult]:
    """The ``n`` worst trials (see the module docstring)."""
    task = _task_of(result)
    key, larger_worse = HEADLINE.get(task, ("duration_s", True))

    def badness(t: TrialResult) -> tuple[float, float, float]:
        row = t.row
        v = row.get(key)
        head = float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else 0.0
        fails = len([f for f in str(row.get("failures") or "").split("; ") if f])
        return (
            0.0 if row.get("error") else (1.0 if not t.passed else 2.0),
            -float(fails),
            -head if larger_worse else head,
        )

    return sorted(result.trials, key=badness)[:n]


def _task_of(result: CampaignResult) -> str:
    for t in result.trials:
        task = t.row.get("task")
        if task:
            return str(task)
    return Path(result.mission).stem.split("_")[0]


def write_campaign(result: CampaignResult, out_dir: str | Path, plots: bool = True
                   ) -> list[Path]:
    """Write the table, the summary and (unless ``plots`` is False) the figures and page.

    Raises:
        OSError: The folder cannot be written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cols = result.columns()
    if "rerun" not in cols:
        cols.append("rerun")
    table = out / "trials.csv"
    with table.open("w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for t in result.trials:
            w.writerow({c: t.row.get(c, "") for c in cols})
    stats = figure_stats(result)
    summary = {
        "mission": result.mission,
        "world": result.world,
        "vessel": result.vessel,
        "trials": len(result.trials),
        "passed": result.passed,
        "pass_rate": round(result.passed / len(result.trials), 4),
        "errors": result.errors,
        "seeds": [int(result.trials[0].row["seed"]), int(result.trials[-1].row["seed"])],
        "backend": result.backend,
        "workers": result.workers,
        "wall_s": round(result.wall_s, 2),
        "simulated_s": round(result.simulated_s, 1),
        "speedup": round(result.simulated_s / result.wall_s, 1) if result.wall_s > 0 else None,
        "figures": stats,
        "worst": [{"trial": t.row["trial"], "seed": t.row["seed"], "passed": t.passed,
                   "failures": t.row.get("failures", ""), "error": t.row.get("error", ""),
                   "rerun": t.row.get("rerun", "")} for t in worst_trials(result)],
    }
    path_summary = out / "summary.json"
    path_summary.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    written = [table, path_summary]
    if plots:
        written.extend(_write_figures(result, stats, out))
        written.append(_write_html(result, summary, out))
    return written


def _write_figures(result: CampaignResult, stats: dict[str, dict[str, float]], out: Path
                   ) -> list[Path]:
    dist = out / "distributions.png"
    _distributions_figure(result, stats).savefig(dist, dpi=90)
    worst_png = out / "worst.png"
    _worst_figure(result).savefig(worst_png, dpi=90)
    return [dist, worst_png]


def _distributions_figure(result: CampaignResult, stats: dict[str, dict[str, float]]
                          ) -> Figure:
    """``distributions.png``: a histogram per figure that varies, with its median."""
    from matplotlib.figure import Figure

    rows = [t.row for t in result.trials]
    keys = [k for k in stats if k not in BASE_COLUMNS or k == "duration_s"]
    keys = [k for k in keys if stats[k]["max"] > stats[k]["min"]] or keys[:1]
    keys = keys[:12]
    ncol = 3 if len(keys) > 4 else max(1, len(keys))
    nrow = max(1, math.ceil(len(keys) / ncol))
    fig = Figure(figsize=(4.2 * ncol, 3.0 * nrow))
    axes = fig.subplots(nrow, ncol, squeeze=False)
    for ax, key in zip(axes.flat, keys, strict=False):
        v = _numeric(rows, key)
        ax.hist(v, bins=min(20, max(5, v.size // 3)), color="#4a7ab5", edgecolor="white")
        med = float(np.median(v))
        ax.axvline(med, color="#c03030", lw=1.2, label=f"median {med:.3g}")
        ax.set_title(key, fontsize=9)
        ax.set_ylabel("trials", fontsize=8)
        ax.tick_params(labelsize=8)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(keys):]:
        ax.set_visible(False)
    fig.suptitle(f"{Path(result.mission).stem} in {Path(result.world).stem}: {len(rows)} "
                 f"trials, {result.passed} passed", fontsize=11)
    fig.tight_layout()
    return fig


def trial_run(result: CampaignResult, trial: TrialResult,
              keep_clear: list[dict[str, Any]] | None = None) -> RunFolder:
    """A trial as run data for the reports' figures: its thinned track, balls, paths.

    The state of each track sample comes from the trial's state changes, so the map is
    coloured by state as a run report's is.

    Args:
        result: The campaign.
        trial: One of its trials.
        keep_clear: The mission's keep-clear rules as ``scene.json`` lists them (default:
            read from the campaign's mission file).
    """
    from missionkit.simrun.folder import keep_clear_rules
    from missionkit.simrun.run import CONTROL_DT_S

    track = np.array(trial.track_m, dtype=float).reshape(-1, 2)
    t_s = np.arange(len(track)) * (TRACK_EVERY_TICKS * CONTROL_DT_S)
    transitions = [{"t_s": ts, "from": src, "to": dest, "trigger": label}
                   for ts, src, dest, label in trial.transitions]
    summary = {"mission": Path(result.mission).stem, "world": Path(result.world).stem,
               "seed": trial.row.get("seed"), "transitions": transitions}
    scene = {
        "objects": [{"id": ident, "colour": colour, "x_m": x, "y_m": y, "size_m": size,
                     "role": role} for ident, colour, x, y, size, role in trial.objects],
        "paths": [{"waypoints_m": [list(p) for p in path]} for path in trial.paths],
        "keep_clear": keep_clear_rules(result.mission) if keep_clear is None else keep_clear,
    }
    return RunFolder(columns={"t_s": t_s, "true_x_m": track[:, 0], "true_y_m": track[:, 1]},
                     text={"state": states_at(t_s, transitions)}, summary=summary, scene=scene)


def _worst_figure(result: CampaignResult) -> Figure:
    """``worst.png``: the map of each worst trial (the run report's, small), two a row."""
    from matplotlib.figure import Figure

    from missionkit.reports.states import state_indices
    from missionkit.reports.trajectory import draw_trajectory

    worst = [t for t in worst_trials(result) if t.track_m]
    ncol = 2 if len(worst) > 1 else 1
    nrow = max(1, math.ceil(len(worst) / ncol))
    fig = Figure(figsize=(6.0 * ncol, 6.4 * nrow + 0.8), layout="constrained")
    axes = fig.subplots(nrow, ncol, squeeze=False)
    legend: dict[str, Any] = {}
    from missionkit.simrun.folder import keep_clear_rules

    keep_clear = keep_clear_rules(result.mission)  # the mission is read once, not per panel
    runs = [trial_run(result, t, keep_clear) for t in worst]
    # One colour per state across the panels (each trial enters its states in its order).
    states: list[str] = []
    for run in runs:
        states.extend(run.texts("state"))
    labels = state_indices(states)[1]
    for ax, t, run in zip(axes.flat, worst, runs, strict=False):
        for h in draw_trajectory(ax, run, detail=False, state_labels=labels):
            legend.setdefault(h.get_label(), h)
        row = t.row
        status = "error" if row.get("error") else ("passed" if t.passed else "failed")
        ax.set_title(f"trial {row['trial']} (seed {row['seed']}): {status}", fontsize=9)
        why = str(row.get("error") or row.get("failures") or "")
        if why:
            ax.text(0.01, 0.01, _wrap(why, 60), transform=ax.transAxes, fontsize=6.5,
                    va="bottom", color="#a02020",
                    bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none"})
    for ax in list(axes.flat)[len(worst):]:
        ax.set_visible(False)
    if not worst:
        axes[0][0].set_visible(True)
        axes[0][0].text(0.5, 0.5, "no trajectory (every trial errored)", ha="center")
    fig.suptitle(f"worst trials of {Path(result.mission).stem}", fontsize=11)
    if legend:
        fig.legend(handles=list(legend.values()), loc="outside lower center", ncol=4,
                   fontsize=7, frameon=False)
    return fig


def _wrap(text: str, width: int) -> str:
    words, lines, line = text.split(), [], ""
    for w in words:
        if len(line) + len(w) + 1 > width:
            lines.append(line)
            line = w
        else:
            line = f"{line} {w}".strip()
    lines.append(line)
    return "\n".join(lines[:6])


def _write_html(result: CampaignResult, summary: dict[str, Any], out: Path) -> Path:
    from missionkit.reports.html import (
        figure,
        heading,
        key_value_table,
        page,
        scroll_box,
        table,
    )

    s = summary
    head = [
        ("mission", s["mission"]), ("world", s["world"]), ("vessel", s["vessel"]),
        ("trials", s["trials"]), ("passed", f"{s['passed']} ({100 * s['pass_rate']:.1f} %)"),
        ("errors", s["errors"]), ("seeds", f"{s['seeds'][0]} .. {s['seeds'][1]}"),
        ("ran on", f"{s['backend']}, {s['workers']} workers"),
        ("wall time", f"{s['wall_s']:.1f} s for {s['simulated_s']:.0f} s simulated "
                      f"({s['speedup']}x)"),
    ]  # fmt: skip
    stats_rows = [[k, v["median"], v["p95"], v["min"], v["max"], v["mean"]]
                  for k, v in s["figures"].items()]
    worst_rows = [[w["trial"], w["seed"], "yes" if w["passed"] else "no",
                   w["error"] or w["failures"], w["rerun"]] for w in s["worst"]]
    cols = [c for c in result.columns() if c not in ("rerun",)]
    trial_rows = [[t.row.get(c, "") for c in cols] for t in result.trials]
    title = f"campaign: {Path(result.mission).stem} in {Path(result.world).stem}"
    body = [
        heading(title, 1), heading("Summary"), key_value_table(head),
        heading("Figures over all trials"),
        table(["figure", "median", "P95", "min", "max", "mean"], stats_rows),
        figure(out / "distributions.png", "distributions of the figures"),
        heading("Worst trials"),
        table(["trial", "seed", "passed", "why", "re-run alone"], worst_rows),
        figure(out / "worst.png", "trajectories of the worst trials"),
        heading("Every trial"), scroll_box(table(cols, trial_rows)),
    ]
    path = out / "report.html"
    path.write_text(page(title, "\n".join(body)), encoding="utf-8")
    return path
