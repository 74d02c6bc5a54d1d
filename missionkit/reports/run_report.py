"""``missionkit report RUN``: a run folder's figures and one self-contained HTML page.

Reads the run folder once (:func:`~.runfolder.load_run_folder`), draws the figures of
:data:`~.figures.FIGURE_FILES` from it (the same functions as ``missionkit sim``'s PNGs),
scores the same data (:mod:`.score`) and writes into ``RUN/report/`` the PNGs and
``report.html``: every PNG inline, a summary table, the score, the transitions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from . import html as hp
from .figures import write_figures
from .runfolder import RunFolder, cross_track_stats, load_run_folder
from .score import ScoreView, score_view
from .trajectory import CIRCLE_RADIUS_M

__all__ = ["HTML_FILE", "write_report"]

HTML_FILE = "report.html"

_CAPTIONS = {
    "trajectory.png": "True track coloured by state (INS track faint), planned paths and "
    "waypoints (revisited ones merged), balls to scale with their id, circling radius "
    "around targets, state changes marked.",
    "cross_track.png": "Cross-track error over time; path-following stretches shaded.",
    "states.png": "State transition curve (paper Fig. 20b): state index against control "
    "step.",
    "speed.png": "Speed over ground against the demand; thruster commands; /Ctrl speed "
    "and turn (gaps where /Diff drove the thrusters).",
}


def _num(value: object) -> float:
    return float(value) if isinstance(value, int | float) else float("nan")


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
    body += (hp.scroll_box(hp.table(["t [s]", "from", "to", "trigger"], rows,
                                    row_classes=classes))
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
        score: Score the run with :mod:`missionkit.scoring` for a score table.
        mission_file: Mission the score is computed against (default: the run's, from
            ``scene.json``).

    Returns:
        The files written: the PNGs of :data:`~.figures.FIGURE_FILES`, then
        ``report.html``.

    Raises:
        ReportError: The run folder cannot be read.
        OSError: The output folder cannot be written.
    """
    run = load_run_folder(run_dir)
    out = Path(out_dir) if out_dir is not None else Path(run_dir) / "report"
    images = write_figures(run, out, circle_radius_m=circle_radius_m)
    view = (score_view(run, mission_file) if score
            else ScoreView(False, note="scoring not asked for"))
    html_path = out / HTML_FILE
    html_path.write_text(_html(run, images, view), encoding="utf-8")
    return [*images, html_path]
