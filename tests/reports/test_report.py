"""`missionkit report RUN` on a real Task 3 run folder: files, PNGs, the HTML page, errors.

Also the figure functions on their own (the map's merged labels) and the score from the
data loaded once.
"""

from __future__ import annotations

import base64
import csv
import dataclasses
import json
import re
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from matplotlib import image as mpimg

import missionkit.scoring
import missionkit.scoring.record
from missionkit.cli import main
from missionkit.reports import html as hp
from missionkit.reports import run_report as rp
from missionkit.reports import runfolder
from missionkit.reports.figures import FIGURE_FILES, write_run_figures
from missionkit.reports.runfolder import (
    REQUIRED_COLUMNS,
    RunFolder,
    cross_track_stats,
    load_run_folder,
)
from missionkit.reports.score import run_record, score_view
from missionkit.reports.states import state_indices, states_at
from missionkit.reports.trajectory import trajectory_figure, waypoint_labels
from missionkit.scoring import RunRecord
from missionkit.simrun.folder import keep_clear_rules, write_run_folder
from missionkit.simrun.run import SimRun, run_simulation

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def task3(tmp_path_factory: pytest.TempPathFactory) -> tuple[SimRun, Path]:
    run = run_simulation(
        ROOT / "missions" / "task3_rescue.yaml",
        world=ROOT / "worlds" / "task3_demo.yaml",
        vessel=ROOT / "vessels" / "iivc_catamaran.yaml",
        seed=0,
    )
    folder = tmp_path_factory.mktemp("run") / "task3_rescue-0"
    write_run_folder(run, folder)
    return run, folder


@pytest.fixture(scope="module")
def written(task3: tuple[SimRun, Path]) -> list[Path]:
    return rp.write_report(task3[1])


def test_report_writes_every_figure_and_the_page(task3: tuple[SimRun, Path],
                                                 written: list[Path]) -> None:
    folder = task3[1]
    assert [p.name for p in written] == [*FIGURE_FILES, rp.HTML_FILE]
    assert all(p.parent == folder / "report" for p in written)
    for png in written[:-1]:
        img = mpimg.imread(png)
        h, w = img.shape[:2]
        assert 700 <= w <= 1600 and 300 <= h <= 1200, (png.name, img.shape)
        assert float(np.std(img[..., :3])) > 0.02, f"{png.name} looks blank"
    # The trajectory is the tall one (north up, 60 m wide by 100 m high sweep).
    traj = mpimg.imread(written[0])
    assert traj.shape[0] > 800


def test_page_is_self_contained_and_embeds_every_png(written: list[Path]) -> None:
    page = written[-1].read_text(encoding="utf-8")
    assert hp.external_urls(page) == []
    assert "http://" not in page and "https://" not in page
    imgs = re.findall(r'<img src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)
    assert len(imgs) == len(FIGURE_FILES) == page.count("<img")
    for png, b64 in zip(written[:-1], imgs, strict=True):
        assert base64.b64decode(b64) == png.read_bytes(), png.name
    assert "<script>" in page and "naturalWidth" in page  # image check for the browser test


def test_page_tables_summary_and_transitions(task3: tuple[SimRun, Path],
                                             written: list[Path]) -> None:
    run = task3[0]
    page = written[-1].read_text(encoding="utf-8")
    assert "<td>task3_rescue</td>" in page and "<td>task3_demo</td>" in page
    assert "<td>completed</td>" in page
    assert f'<td class="num">{run.duration_s:.3f}</td>' in page
    trs = page.split('id="transitions"')[1]
    assert trs.count("<tr>") == len(run.transitions) + 1  # header + one row each
    assert "<td>d_ball &lt; 10 m</td>" in trs  # escaped trigger text
    # missionkit.scoring (on main) judged the run against its mission.
    score = page.split('id="score"')[1].split('id="figures"')[0]
    assert '<b>task3</b>: <span class="pass">PASS</span>' in score
    assert "Scored against the mission file" in score
    assert "<td>yellow_circled</td><td class=\"num\">2</td>" in score


def test_loaded_folder_matches_the_run_in_memory(task3: tuple[SimRun, Path]) -> None:
    run, folder = task3
    loaded = load_run_folder(folder)
    assert loaded.n == run.log.n
    np.testing.assert_array_equal(loaded.col("true_x_m"), run.log.column("true_x_m"))
    assert list(loaded.text["state"]) == run.log.text("state")
    assert len(loaded.paths) == len(run.paths) and len(loaded.objects) == 4
    # Mean |y_e| while following, recomputed from the in-memory log.
    mode = np.array(run.log.text("mode"))
    sel = np.isin(mode, ("follow", "corner_turn")) & (run.log.column("path") >= 0)
    err = np.abs(run.log.column("true_cross_track_m")[sel])
    mean, p95, n = cross_track_stats(loaded)
    assert n == int(np.isfinite(err).sum()) > 1000
    assert mean == pytest.approx(float(np.nanmean(err)))
    assert p95 == pytest.approx(float(np.nanpercentile(err, 95)))


def test_state_curve_follows_table_1_numbering(task3: tuple[SimRun, Path]) -> None:
    run, folder = task3
    idx, labels = state_indices(load_run_folder(folder).text["state"])
    assert labels == ["S0", "S1", "S2", "S3", "S4"]
    changes = idx[np.flatnonzero(np.diff(idx)) + 1].astype(int).tolist()
    assert changes == [int(t.dest[1:]) for t in run.transitions]
    assert changes == [1, 2, 3, 4, 1, 2, 3, 4, 1, 2, 0]


def test_state_indices_by_first_entry_when_not_numbered() -> None:
    idx, labels = state_indices(["ready", "line_1", "", "obstacle_1", "line_1", "ready"])
    assert labels == ["ready", "line_1", "obstacle_1"]
    assert idx[[0, 1, 3, 4, 5]].tolist() == [0, 1, 2, 1, 0] and np.isnan(idx[2])
    idx, labels = state_indices(["S0", "S2", "S0"])
    assert labels == ["S0", "", "S2"] and idx.tolist() == [0, 2, 0]


def test_cli_prints_the_files_and_honours_out(task3: tuple[SimRun, Path],
                                              tmp_path: Path) -> None:
    out = tmp_path / "rep"
    proc = subprocess.run(
        [sys.executable, "-m", "missionkit", "report", str(task3[1]), "--out", str(out),
         "--no-score"],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg"},
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == [str(out / n) for n in (*FIGURE_FILES, rp.HTML_FILE)]
    assert "No competition score: scoring not asked for." in (out / rp.HTML_FILE).read_text()


def _copy_folder(src: Path, dst: Path) -> Path:
    dst.mkdir()
    for name in ("timeseries.csv", "summary.json", "scene.json"):
        (dst / name).write_bytes((src / name).read_bytes())
    return dst


def _report_error(capsys: pytest.CaptureFixture[str], folder: Path) -> str:
    code = main(["report", str(folder), "--no-score"])
    err = capsys.readouterr().err
    assert code == 2
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert err.startswith("missionkit report: ")
    return err


def test_errors_are_one_line_exit_2(task3: tuple[SimRun, Path], tmp_path: Path,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    src = task3[1]
    assert "no such run folder" in _report_error(capsys, tmp_path / "nope")

    no_scene = _copy_folder(src, tmp_path / "no_scene")
    (no_scene / "scene.json").unlink()
    assert "scene.json: missing" in _report_error(capsys, no_scene)

    bad_json = _copy_folder(src, tmp_path / "bad_json")
    (bad_json / "summary.json").write_text('{"mission": "x",\n  "seed": }\n')
    assert "summary.json:2:11: bad JSON" in _report_error(capsys, bad_json)

    bad_cell = _copy_folder(src, tmp_path / "bad_cell")
    lines = (bad_cell / "timeseries.csv").read_text().splitlines()
    cells = lines[5].split(",")
    cells[1] = "north"
    lines[5] = ",".join(cells)
    (bad_cell / "timeseries.csv").write_text("\n".join(lines) + "\n")
    assert "timeseries.csv:6: column x_m: not a number: 'north'" in _report_error(
        capsys, bad_cell)

    short_row = _copy_folder(src, tmp_path / "short_row")
    lines = (short_row / "timeseries.csv").read_text().splitlines()
    lines[3] = lines[3].rsplit(",", 2)[0]
    (short_row / "timeseries.csv").write_text("\n".join(lines) + "\n")
    assert "timeseries.csv:4: 33 cells, the header has 35" in _report_error(capsys, short_row)

    no_col = _copy_folder(src, tmp_path / "no_col")
    lines = (no_col / "timeseries.csv").read_text().splitlines()
    (no_col / "timeseries.csv").write_text(lines[0].replace("state", "stat") + "\n"
                                           + "\n".join(lines[1:]) + "\n")
    assert "timeseries.csv:1: missing column(s) state" in _report_error(capsys, no_col)

    bad_scene = _copy_folder(src, tmp_path / "bad_scene")
    scene = json.loads((bad_scene / "scene.json").read_text())
    scene["objects"][1]["x_m"] = "far"
    (bad_scene / "scene.json").write_text(json.dumps(scene))
    assert "objects[1].x_m: expected a number" in _report_error(capsys, bad_scene)


@dataclass(frozen=True)
class _FakeScore:
    task: str = "task3"
    passed: bool = False
    figures: dict[str, object] = field(default_factory=lambda: {
        "yellow_circled": 1, "yellow_total": 2, "min_black_clearance_m": 2.75})
    failures: tuple[str, ...] = ("yellow ball 2 (id 2): not circled",)


def test_score_table_from_the_data_already_loaded(task3: tuple[SimRun, Path], tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[RunRecord] = []

    def score_run(record: RunRecord, mission: object = None) -> _FakeScore:
        seen.append(record)
        return _FakeScore()

    def no_second_read(folder: object) -> None:
        raise AssertionError("the report read the run folder a second time")

    monkeypatch.setattr(missionkit.scoring, "score_run", score_run)
    monkeypatch.setattr(missionkit.scoring, "load_run", no_second_read)
    monkeypatch.setattr(missionkit.scoring.record, "load_run", no_second_read)
    page = rp.write_report(task3[1], tmp_path / "a")[-1].read_text()
    assert len(seen) == 1 and seen[0].source == str(task3[1])
    np.testing.assert_array_equal(seen[0].x_m, task3[0].log.column("true_x_m"))
    assert '<span class="fail">FAIL</span>' in page and "<b>task3</b>" in page
    assert "<td>min_black_clearance_m</td><td class=\"num\">2.750</td>" in page
    assert '<tr class="bad"><td>yellow ball 2 (id 2): not circled</td></tr>' in page

    def broken(record: RunRecord, mission: object = None) -> None:
        raise RuntimeError("no scorer for this mission")

    monkeypatch.setattr(missionkit.scoring, "score_run", broken)
    page = rp.write_report(task3[1], tmp_path / "b")[-1].read_text()
    assert "not scored: RuntimeError: no scorer for this mission" in page

    monkeypatch.setitem(sys.modules, "missionkit.scoring", None)  # import fails
    assert score_view(load_run_folder(task3[1])).note == "missionkit.scoring is not installed"


def test_the_record_from_loaded_data_is_the_scorers_own(task3: tuple[SimRun, Path]) -> None:
    ours = run_record(load_run_folder(task3[1]))
    theirs = missionkit.scoring.load_run(task3[1])
    for f in dataclasses.fields(RunRecord):
        a, b = getattr(ours, f.name), getattr(theirs, f.name)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b, err_msg=f.name)
        else:
            assert a == b or (a != a and b != b), f.name  # NaN == NaN here


def test_a_report_parses_the_csv_once(task3: tuple[SimRun, Path], tmp_path: Path,
                                      monkeypatch: pytest.MonkeyPatch) -> None:
    reads: list[Path] = []
    for module in (runfolder, missionkit.scoring.record):
        original = module._read_csv

        def counted(path: Path, original=original):  # type: ignore[no-untyped-def]
            reads.append(path)
            return original(path)

        monkeypatch.setattr(module, "_read_csv", counted)
    page = rp.write_report(task3[1], tmp_path)[-1].read_text()
    assert reads == [task3[1] / "timeseries.csv"]
    assert '<span class="pass">PASS</span>' in page


def test_sim_and_report_draw_the_same_figures(task3: tuple[SimRun, Path],
                                              written: list[Path], tmp_path: Path) -> None:
    # `missionkit sim` calls write_run_figures on the folder it wrote.
    pngs = write_run_figures(task3[1], tmp_path)
    assert [p.name for p in pngs] == list(FIGURE_FILES)
    for a, b in zip(pngs, written[:-1], strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_revisited_waypoints_share_one_label() -> None:
    square = [(0.0, 0.0), (40.0, 0.0), (40.0, 45.0), (0.0, 45.0)]
    loop = [*square, *square, (0.0, 0.2)]  # back to the start twice, the last 0.2 m off
    assert waypoint_labels(loop) == [((0.0, 0.0), "WP0/4/8"), ((40.0, 0.0), "WP1/5"),
                                     ((40.0, 45.0), "WP2/6"), ((0.0, 45.0), "WP3/7")]
    assert [t for _, t in waypoint_labels([(0.0, 0.0), (5.0, 0.0)], prefix="")] == ["0", "1"]


def _loop_run() -> RunFolder:
    """A run in memory: twice round a square, two state changes two ticks apart."""
    t = np.arange(0.0, 60.0, 0.1)
    x = np.interp(t, [0, 15, 30, 45, 60], [0, 40, 40, 0, 0])
    y = np.interp(t, [0, 15, 30, 45, 60], [0, 0, 45, 45, 0])
    transitions = [{"t_s": 0.1, "from": "ready", "to": "follow", "trigger": "start"},
                   {"t_s": 20.0, "from": "follow", "to": "pivot", "trigger": "corner"},
                   {"t_s": 20.1, "from": "pivot", "to": "follow", "trigger": "done"}]
    square = [[0.0, 0.0], [40.0, 0.0], [40.0, 45.0], [0.0, 45.0]]
    return RunFolder(
        columns={"t_s": t, "true_x_m": x, "true_y_m": y},
        text={"state": states_at(t, transitions)},
        summary={"mission": "loop", "world": "calm", "seed": 0, "transitions": transitions},
        scene={"objects": [{"id": 1, "colour": "yellow", "x_m": 20.0, "y_m": 20.0}],
               "paths": [{"waypoints_m": [*square, *square, [0.0, 0.0]],
                          "victory_radius_m": 5.0}]},
    )


def test_the_map_merges_labels_that_would_overlap() -> None:
    run = _loop_run()
    assert run.texts("state")[:3] == ("ready", "follow", "follow")
    ax = trajectory_figure(run).axes[0]
    texts = [t.get_text() for t in ax.texts]
    assert {"WP0/4/8", "WP1/5", "WP2/6", "WP3/7"} <= set(texts)
    assert not any(t.startswith("WP4") for t in texts)
    assert "pivot \u2192 follow" in texts  # entered two ticks apart: one label, in order
    assert "follow" in texts and "1" in texts  # the start; the ball's id


def test_waypoint_labels_stay_readable_over_the_track() -> None:
    ax = trajectory_figure(_loop_run()).axes[0]
    track = max(line.get_zorder() for line in ax.get_lines() if line.get_linewidth() >= 1.6)
    label = next(t for t in ax.texts if t.get_text() == "WP0/4/8")
    assert label.get_zorder() > track  # the boat passes through it on every lap
    box = label.get_bbox_patch()
    assert box is not None and box.get_facecolor()[:3] == (1.0, 1.0, 1.0)


def _circles(fig: object) -> list[tuple[tuple[float, float], float, bool]]:
    """(centre east, north), radius and whether it is filled, of every circle on the map."""
    from matplotlib.patches import Circle

    ax = fig.axes[0]  # type: ignore[attr-defined]
    return [((round(float(p.center[0]), 3), round(float(p.center[1]), 3)),
             round(float(p.radius), 3), bool(p.fill))
            for p in ax.patches if isinstance(p, Circle)]


def test_the_map_draws_balls_targets_and_keep_clear_zones() -> None:
    run = _loop_run()
    scene = {**run.scene, "objects": [
        {"id": 1, "colour": "yellow", "x_m": 20.0, "y_m": 20.0, "size_m": 0.5, "role": "target"},
        {"id": 2, "colour": "black", "x_m": 10.0, "y_m": 30.0, "size_m": 0.4, "role": "hazard"},
    ], "keep_clear": [{"colour": "black", "clearance_m": 3.0}]}
    fig = trajectory_figure(dataclasses.replace(run, scene=scene))
    circles = _circles(fig)
    assert ((20.0, 20.0), 0.25, True) in circles  # the yellow ball, to scale
    assert ((20.0, 20.0), 10.0, False) in circles  # its circling radius
    assert ((30.0, 10.0), 0.2, True) in circles  # the black ball
    assert ((30.0, 10.0), 3.0, True) in circles and ((30.0, 10.0), 3.0, False) in circles
    assert not any(r == 3.0 for c, r, _ in circles if c == (20.0, 20.0))  # yellow: no rule
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "keep clear of black (3 m)" in legend
    assert "10 m circling radius (targets)" in legend


def test_a_sim_run_folder_names_the_keep_clear_rules_the_map_draws(
        task3: tuple[SimRun, Path]) -> None:
    run = load_run_folder(task3[1])
    assert run.keep_clear_m == {"black": 3.0, "yellow": 3.0}  # missions/task3_rescue.yaml
    circles = _circles(trajectory_figure(run))
    for o in run.objects:
        assert ((float(o["y_m"]), float(o["x_m"])), 3.0, True) in circles, o
    # A mission given in memory, or a file gone since: no rules, nothing drawn.
    assert keep_clear_rules(None) == [] and keep_clear_rules(task3[1] / "gone.yaml") == []


def test_external_urls_finds_what_would_need_the_network() -> None:
    body = hp.figure(b"\x89PNG\r\n\x1a\n" + bytes(range(256)), "x") + '<a href="#top">s</a>'
    assert hp.external_urls(hp.page("t", body)) == []
    # A base64 payload may spell an attribute; it is not one.
    assert hp.external_urls('<img src="data:image/png;base64,AB+src=CD/EF">') == []
    assert hp.external_urls('<img src="shot.png">') == ["shot.png"]
    assert hp.external_urls('<link href="https://cdn.example/x.css">')[0].startswith("https:")
    assert hp.external_urls("<style>@import 'a.css'; b { background: url(b.png) }</style>") \
        == ["a.css", "b.png"]
    with pytest.raises(ValueError, match="not a PNG"):
        hp.png_data_uri(b"GIF89a")
    with pytest.raises(ValueError, match="row 0: 1 cells, the header has 2"):
        hp.table(["a", "b"], [[1]])


def test_only_the_required_columns_still_report(task3: tuple[SimRun, Path],
                                                tmp_path: Path) -> None:
    src = _copy_folder(task3[1], tmp_path / "few")
    with (src / "timeseries.csv").open(newline="") as fh:
        rows = list(csv.reader(fh))
    keep = [rows[0].index(c) for c in REQUIRED_COLUMNS]
    with (src / "timeseries.csv").open("w", newline="") as fh:
        csv.writer(fh).writerows([[r[i] for i in keep] for r in rows])
    files = rp.write_report(src, score=False)
    assert [p.name for p in files] == [*FIGURE_FILES, rp.HTML_FILE]
    assert cross_track_stats(load_run_folder(src))[2] == 0  # no mode column
    assert "missing column(s) true_heading_rad" in score_view(load_run_folder(src)).note
    assert hp.external_urls(files[-1].read_text()) == []
