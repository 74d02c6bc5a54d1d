"""The files of a campaign: the per-trial table, a summary, PNG figures and one HTML page.

    runs/campaign-task3_rescue/
        trials.csv        one row per trial: outcome, the scorer's figures, the rerun command
        summary.json      pass rate, errors, median / P95 / worst of every numeric figure
        distributions.png histograms of the numeric figures
        worst.png         trajectories of the worst trials, with their balls and paths
        report.html       all of it on one self-contained page (images embedded)

The worst trials are the failed ones first (errors, then most failures), then those worst
on the task's headline figure (:data:`HEADLINE`).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from missionkit.campaigns.campaign import BASE_COLUMNS, CampaignResult, TrialResult

__all__ = ["HEADLINE", "figure_stats", "worst_trials", "write_campaign"]

#: Per scorer: the figure that ranks passing trials, and whether larger is worse.
HEADLINE: dict[str, tuple[str, bool]] = {
    "task1": ("mean_tracking_error_m", True),
    "task2": ("min_clearance_m", False),
    "task3": ("min_black_clearance_m", False),
}
_SKIP = {"trial", "seed", "wall_s", "realtime_factor"}
_BALL_FACE = {"yellow": "#f2d024", "black": "#202020", "red": "#d03030", "green": "#30a040",
              "orange": "#f08020", "white": "#f0f0f0", "blue": "#3060d0"}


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
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [t.row for t in result.trials]
    keys = [k for k in stats if k not in BASE_COLUMNS or k == "duration_s"]
    keys = [k for k in keys if stats[k]["max"] > stats[k]["min"]] or keys[:1]
    keys = keys[:12]
    ncol = 3 if len(keys) > 4 else max(1, len(keys))
    nrow = max(1, math.ceil(len(keys) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.0 * nrow), squeeze=False)
    title = f"{Path(result.mission).stem} in {Path(result.world).stem}: {len(rows)} trials, " \
            f"{result.passed} passed"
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
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    dist = out / "distributions.png"
    fig.savefig(dist, dpi=90)
    plt.close(fig)

    worst = [t for t in worst_trials(result) if t.track_m]
    n = max(1, len(worst))
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 5.2), squeeze=False)
    for ax, t in zip(axes.flat, worst, strict=False):
        _draw_trial(ax, t)
    if not worst:
        axes[0][0].text(0.5, 0.5, "no trajectory (every trial errored)", ha="center")
    fig.suptitle(f"worst trials of {Path(result.mission).stem}", fontsize=11)
    fig.tight_layout()
    worst_png = out / "worst.png"
    fig.savefig(worst_png, dpi=90)
    plt.close(fig)
    return [dist, worst_png]


def _draw_trial(ax: Any, t: TrialResult) -> None:
    from matplotlib.patches import Circle

    for path in t.paths:
        if path:
            px = [p[1] for p in path]
            py = [p[0] for p in path]
            ax.plot(px, py, "--", color="#999999", lw=0.8)
    if t.track_m:
        ax.plot([p[1] for p in t.track_m], [p[0] for p in t.track_m], color="#1f5fa0", lw=1.1)
        ax.plot(t.track_m[0][1], t.track_m[0][0], "o", color="#1f5fa0", ms=4)
    for ident, colour, x, y, size, _role in t.objects:
        face = _BALL_FACE.get(str(colour), "#a0a0a0")
        ax.add_patch(Circle((y, x), max(size / 2.0, 0.6), facecolor=face,
                            edgecolor="#000000" if colour != "black" else "#808080", lw=0.8))
        ax.annotate(str(ident), (y, x), xytext=(3, 3), textcoords="offset points", fontsize=7)
    row = t.row
    status = "error" if row.get("error") else ("passed" if t.passed else "failed")
    ax.set_title(f"trial {row['trial']} (seed {row['seed']}): {status}", fontsize=9)
    why = str(row.get("error") or row.get("failures") or "")
    if why:
        ax.text(0.01, 0.01, _wrap(why, 60), transform=ax.transAxes, fontsize=6.5,
                va="bottom", color="#a02020")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east (m)", fontsize=8)
    ax.set_ylabel("north (m)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3)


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
    from missionkit.reports.html import figure, heading, key_value_table, page, table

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
        heading("Every trial"), table(cols, trial_rows),
    ]
    path = out / "report.html"
    path.write_text(page(title, "\n".join(body)), encoding="utf-8")
    return path
