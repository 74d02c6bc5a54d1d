"""`missionkit sim` as a user runs it: a subprocess, exit codes, messages, run folder."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from missionkit.reports.figures import FIGURE_FILES

ROOT = Path(__file__).resolve().parents[2]


def _sim(*args: str, cwd: Path = ROOT, hash_seed: str = "0") -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "missionkit", "sim", *args],
        cwd=cwd, capture_output=True, text=True, timeout=120,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg",
             "PYTHONHASHSEED": hash_seed},
    )


def test_same_seed_same_csv_across_processes(tmp_path: Path) -> None:
    # Different string hashing in each process: nothing may depend on set or dict order.
    for h in ("1", "2"):
        proc = _sim("missions/task3_rescue.yaml", "--seed", "5", "--duration", "40",
                    "--no-plots", "-q", "--out", str(tmp_path / h), hash_seed=h)
        assert proc.returncode == 0, proc.stderr
    assert not list(tmp_path.glob("*/*.png"))  # --no-plots
    a = (tmp_path / "1" / "timeseries.csv").read_bytes()
    assert a == (tmp_path / "2" / "timeseries.csv").read_bytes()
    assert a.count(b"\n") == 402


def test_sim_subprocess_with_duration(tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = _sim("missions/task1_path.yaml", "--world", "worlds/calm.yaml", "--seed", "2",
                "--duration", "30", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    # Not a terminal: plain lines, the state change as it happened.
    assert "t=0.1 s  ready -> follow  (start)" in proc.stdout
    assert "\r" not in proc.stdout
    assert "run folder:" in proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["seed"] == 2 and summary["duration_s"] == 30.0
    assert summary["completed"] is False
    # The figures of `missionkit report`, drawn from the folder just written.
    assert sorted(p.name for p in out.glob("*.png")) == sorted(FIGURE_FILES)
    assert (out / "trajectory.png").stat().st_size > 10_000


def test_sim_default_run_folder(tmp_path: Path) -> None:
    for sub in ("missions", "worlds", "vessels"):
        (tmp_path / sub).symlink_to(ROOT / sub)
    proc = _sim("missions/task1_path.yaml", "--duration", "5", "--seed", "4", "--no-plots",
                "-q", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "runs" / "task1_path-4" / "summary.json").read_text())
    assert summary["world"] == "iivc"  # the default world when worlds/iivc.yaml exists
    assert "ready -> follow" not in proc.stdout  # quiet


def test_bad_mission_path_is_a_clear_error(tmp_path: Path) -> None:
    proc = _sim(str(tmp_path / "missing.yaml"))
    assert proc.returncode == 1
    assert "missing.yaml: no such mission file" in proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout


def test_mission_with_errors_is_reported_with_positions(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "missions" / "task1_path.yaml").read_text().replace(
        "corners: turn_in_place", "corners: turn_inplace"))
    proc = _sim(str(bad))
    assert proc.returncode == 1
    assert f"{bad}:" in proc.stderr and "turn_inplace" in proc.stderr
    assert "not run: the mission has errors" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_bad_world_is_a_clear_error(tmp_path: Path) -> None:
    world = tmp_path / "w.yaml"
    world.write_text("current:\n  sped_mps: 0.3\n")
    proc = _sim("missions/task1_path.yaml", "--world", str(world))
    assert proc.returncode == 1
    assert "sped_mps" in proc.stderr
    assert "Traceback" not in proc.stderr
