"""Closed-loop simulated runs: Task 1 accuracy, the run folder, determinism."""

from __future__ import annotations

import ast
import csv
import json
from pathlib import Path

import pytest

from missionkit.sim import load_world
from missionkit.sim.perception.models import world_tracks
from missionkit.simrun.folder import write_run_folder
from missionkit.simrun.run import SimRun, run_simulation
from missionkit.simrun.setup import SimRunError
from missionkit.simrun.timeseries import COLUMNS

ROOT = Path(__file__).resolve().parents[2]
TASK1 = ROOT / "missions" / "task1_path.yaml"
CALM = ROOT / "worlds" / "calm.yaml"
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
SUMMARY_KEYS = {
    "mean_cross_track_m", "straight_p95_m", "corner_overshoot_m", "duration_s", "completed",
    "final_state", "seed", "world", "vessel", "realtime_factor", "mission",
}  # fmt: skip


@pytest.fixture(scope="module")
def calm_run() -> SimRun:
    return run_simulation(TASK1, CALM, VESSEL, seed=0)


@pytest.fixture(scope="module")
def folder(calm_run: SimRun, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run")
    write_run_folder(calm_run, out)
    return out


def test_task1_calm_completes_accurately(calm_run: SimRun) -> None:
    assert calm_run.completed
    assert calm_run.final_state == "finished"
    s = calm_run.scores
    assert s is not None
    assert s.mean_cross_track_m < 0.3
    assert s.samples > 500
    # Five legs of 30-60 m at 1.5 m/s with four pivots: about two to four minutes.
    assert 120.0 < calm_run.duration_s < 240.0
    assert [t.dest for t in calm_run.transitions] == ["follow", "finished"]
    assert len(calm_run.paths) == 1 and len(calm_run.paths[0]) == 6


def test_log_is_consistent(calm_run: SimRun) -> None:
    log = calm_run.log
    t = log.column("t_s")
    assert t[0] == 0.0
    assert t[1:] - t[:-1] == pytest.approx(0.1)
    assert log.n == len(t) == round(calm_run.duration_s / 0.1) + 1
    # The INS tracks the truth to a few centimetres in calm water.
    dx = log.column("x_m")[1:] - log.column("true_x_m")[1:]
    assert abs(dx).max() < 0.2
    # Leg index runs 0..4 in order.
    legs = [int(v) for v in log.column("leg") if v >= 0]
    assert legs == sorted(legs) and legs[-1] == 4
    assert "corner_turn" in log.text("mode")
    assert max(log.column("true_sog_mps")) < 2.0


def test_run_folder_has_every_file_and_column(folder: Path) -> None:
    names = {p.name for p in folder.iterdir()}
    # Data only: `missionkit sim` draws the figures from the folder (missionkit.reports).
    assert names == {"timeseries.csv", "summary.json", "scene.json"}
    with (folder / "timeseries.csv").open(newline="") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == COLUMNS
    for required in ("t_s", "x_m", "y_m", "heading_rad", "course_rad", "sog_mps",
                     "yaw_rate_rps", "roll_rad", "pitch_rad", "true_x_m", "true_y_m",
                     "cross_track_m", "to_go_m", "leg", "state", "cmd_speed", "cmd_turn",
                     "cmd_left", "cmd_right", "mode"):
        assert required in rows[0]
    assert all(len(r) == len(COLUMNS) for r in rows[1:])
    last = dict(zip(rows[0], rows[-1], strict=True))
    assert last["state"] == "finished"
    assert float(last["t_s"]) > 100.0


def test_summary_keys_and_values(folder: Path, calm_run: SimRun) -> None:
    summary = json.loads((folder / "summary.json").read_text())
    assert set(summary) >= SUMMARY_KEYS
    assert summary["completed"] is True
    assert summary["seed"] == 0
    assert summary["world"] == "calm" and summary["vessel"] == "iivc_catamaran"
    assert summary["mean_cross_track_m"] == pytest.approx(
        calm_run.scores.mean_cross_track_m, abs=1e-4  # type: ignore[union-attr]
    )
    assert summary["realtime_factor"] > 10.0
    assert len(summary["corner_overshoots_m"]) == 4


def test_the_run_folder_writer_draws_nothing(calm_run: SimRun, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="write_run_figures"):
        write_run_folder(calm_run, tmp_path, plots=True)
    # simrun sits below reports: no module of it imports missionkit.reports.
    for module in (ROOT / "missionkit" / "simrun").glob("*.py"):
        for node in ast.walk(ast.parse(module.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            assert not any(n.startswith("missionkit.reports") for n in names), module.name


def test_same_seed_same_csv_other_seed_different(tmp_path: Path) -> None:
    world = ROOT / "worlds" / "iivc.yaml"
    texts = []
    for i, seed in enumerate((3, 3, 4)):
        run = run_simulation(TASK1, world, VESSEL, seed=seed, duration_s=25.0)
        write_run_folder(run, tmp_path / str(i))
        texts.append((tmp_path / str(i) / "timeseries.csv").read_bytes())
    assert texts[0] == texts[1]
    assert texts[0] != texts[2]
    assert texts[0].count(b"\n") == 1 + 251  # header + t = 0.0 ... 25.0


def test_duration_limits_the_run() -> None:
    run = run_simulation(TASK1, CALM, VESSEL, seed=1, duration_s=12.0)
    assert run.duration_s == pytest.approx(12.0)
    assert not run.completed and run.final_state == "follow"


def test_world_objects_become_tracks(tmp_path: Path) -> None:
    path = tmp_path / "balls.yaml"
    path.write_text("sea_state: calm\nobjects:\n  - {colour: yellow, x_m: 10, y_m: 2}\n"
                    "  - {id: 7, colour: red, x_m: 60, y_m: 0}\n")
    tracks = world_tracks(load_world(path))
    assert [(t.id, t.colour, t.x_m, t.y_m) for t in tracks] == [
        (1, "yellow", 10.0, 2.0), (7, "red", 60.0, 0.0)
    ]


def test_bad_inputs_raise_sim_run_error(tmp_path: Path) -> None:
    with pytest.raises(SimRunError, match="no such mission file"):
        run_simulation(tmp_path / "none.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text(TASK1.read_text().replace("lookahead: 3.8 m", "lookahed: 3.8 m"))
    with pytest.raises(SimRunError, match="lookahed"):
        run_simulation(broken, CALM, VESSEL)
    with pytest.raises(SimRunError, match="no such world"):
        run_simulation(TASK1, tmp_path / "w.yaml", VESSEL)
    with pytest.raises(SimRunError, match="seed"):
        run_simulation(TASK1, CALM, VESSEL, seed=1.5)  # type: ignore[arg-type]
    with pytest.raises(SimRunError, match="duration_s"):
        run_simulation(TASK1, CALM, VESSEL, duration_s=-1.0)


def test_autopilot_overrides_reach_the_autopilot() -> None:
    slow = run_simulation(TASK1, CALM, VESSEL, seed=0, duration_s=40.0,
                          autopilot_overrides={"pivot_max_effort": 0.3})
    base = run_simulation(TASK1, CALM, VESSEL, seed=0, duration_s=40.0)
    # The first corner (about t = 25 s) pivots on the thrusters at the set effort.
    for run, effort in ((base, 0.6), (slow, 0.3)):
        pivot = [m == "corner_turn" for m in run.log.text("mode")]
        left = run.log.column("cmd_left")
        assert max(abs(v) for v, p in zip(left, pivot, strict=True) if p) == pytest.approx(effort)
    with pytest.raises(SimRunError, match="autopilot settings"):
        run_simulation(TASK1, CALM, VESSEL, duration_s=1.0, autopilot_overrides={"kpp": 1.0})
    with pytest.raises(SimRunError, match="autopilot settings"):
        run_simulation(TASK1, CALM, VESSEL, duration_s=1.0,
                       autopilot_overrides={"lookahead_m": -1.0})


def test_an_error_during_the_run_names_time_and_state(monkeypatch: pytest.MonkeyPatch) -> None:
    from missionkit.guidance.autopilot import Autopilot
    from missionkit.guidance.errors import ControlError

    step = Autopilot.step

    def failing(self: Autopilot, nav, request, dt_s, *rest):  # type: ignore[no-untyped-def]
        if nav.t_s > 2.0:
            raise ControlError("Autopilot.step: navigation state has a non-finite field")
        return step(self, nav, request, dt_s, *rest)

    monkeypatch.setattr(Autopilot, "step", failing)
    with pytest.raises(SimRunError, match=r"stopped at t=2\.\d s in state follow: ControlError"):
        run_simulation(TASK1, CALM, VESSEL, duration_s=10.0)
