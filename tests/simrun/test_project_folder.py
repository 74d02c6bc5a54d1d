"""A user's own project: `missionkit init`, and the shipped files from any folder on a
core-only install (no OpenCV, Open3D, matplotlib, MCAP, Ray)."""

from __future__ import annotations

import fnmatch
import os
import subprocess
import sys
import tomllib
from pathlib import Path

from missionkit.builtin import DATA, builtin_names, resolve
from missionkit.cli import main

ROOT = Path(__file__).resolve().parents[2]
CORE_ONLY = Path(__file__).with_name("core_only.py")


def core_only(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(CORE_ONLY), *args], cwd=cwd, text=True,
                          capture_output=True, timeout=300)


def test_init_lays_out_a_project_and_never_overwrites(tmp_path: Path, capsys) -> None:
    project = tmp_path / "harbour"
    assert main(["init", str(project)]) == 0
    for folder in ("missions", "worlds", "vessels", "scenarios"):
        assert {p.name for p in (project / folder).glob("*.yaml")} == {
            p.name for p in (DATA / folder).glob("*.yaml")}, folder
    assert (project / "vessels" / "perception" / "iivc_catamaran.yaml").is_file()
    readme = (project / "README.md").read_text()
    assert "`missions/`" in readme and "`scenarios/`" in readme and "harbour" in readme
    assert "next: cd" in capsys.readouterr().out
    # a second init writes nothing, not even the files that are not there yet
    (project / "worlds" / "calm.yaml").write_text("# mine\n")
    (project / "README.md").unlink()
    assert main(["init", str(project)]) == 1
    assert "already there, nothing written" in capsys.readouterr().err
    assert not (project / "README.md").exists()
    assert (project / "worlds" / "calm.yaml").read_text() == "# mine\n"


def test_the_new_project_validates_and_its_scenarios_pass(tmp_path: Path) -> None:
    assert main(["init", str(tmp_path / "p")]) == 0
    project = tmp_path / "p"
    missions = sorted(str(p) for p in (project / "missions").glob("*.yaml"))
    assert main(["validate", *missions]) == 0
    assert main(["test", str(project / "scenarios" / "task1_course.yaml")]) == 0


def test_sim_from_any_folder_with_a_core_install_says_what_it_skipped(tmp_path: Path) -> None:
    (tmp_path / "my.yaml").write_text((ROOT / "missions" / "task1_path.yaml").read_text())
    done = core_only(["sim", "my.yaml", "-q", "--duration", "20"], tmp_path)
    assert done.returncode == 0, done.stderr
    # the shipped boat and the calm sea, each extra it lacked named with its install line
    assert "pip install 'missionkit[logs]'" in done.stderr
    assert "pip install 'missionkit[plots]'" in done.stderr
    assert "Traceback" not in done.stderr
    folder = tmp_path / "runs" / "task1_path-0"
    assert (folder / "summary.json").is_file() and (folder / "timeseries.csv").is_file()
    assert not (folder / "run.mcap").exists() and not (folder / "trajectory.png").exists()
    scored = core_only(["score", str(folder)], tmp_path)  # 20 s: the course is not done
    assert scored.returncode == 1 and "not reached" in scored.stdout, scored.stderr
    # a shipped vessel by its bare name
    other = core_only(["sim", "my.yaml", "-q", "--duration", "5", "--vessel", "otter",
                       "--out", "runs/otter"], tmp_path)
    assert other.returncode == 0, other.stderr


def test_a_campaign_on_a_core_install_writes_its_table_and_says_what_it_skipped(
        tmp_path: Path) -> None:
    (tmp_path / "my.yaml").write_text((ROOT / "missions" / "task1_path.yaml").read_text())
    done = core_only(["campaign", "my.yaml", "--trials", "2", "--jobs", "2", "--duration",
                      "10", "-q", "--out", "runs/c"], tmp_path)
    assert "Traceback" not in done.stderr, done.stderr
    assert "pip install 'missionkit[plots]'" in done.stderr
    assert (tmp_path / "runs" / "c" / "summary.json").is_file()
    assert not (tmp_path / "runs" / "c" / "report.html").exists()


def test_a_file_that_is_nowhere_names_the_flag_and_the_shipped_ones(tmp_path: Path) -> None:
    (tmp_path / "my.yaml").write_text((ROOT / "missions" / "task1_path.yaml").read_text())
    done = core_only(["sim", "my.yaml", "--world", "worlds/nope.yaml"], tmp_path)
    assert done.returncode == 1
    assert done.stderr.strip().endswith(
        "worlds/nope.yaml: no such world file (give another with --world; shipped worlds: "
        + ", ".join(builtin_names("world")) + ")")
    done = core_only(["campaign", "my.yaml", "--vessel", "boat.yaml", "--trials", "1"], tmp_path)
    assert done.returncode != 0 and "boat.yaml: no such vessel file (give another with " \
        "--vessel" in done.stderr and "Traceback" not in done.stderr


def test_a_file_of_ones_own_wins_over_the_shipped_one(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "worlds").mkdir()
    (tmp_path / "worlds" / "calm.yaml").write_text("name: mine\n")
    assert resolve("worlds/calm.yaml", "world") == Path("worlds/calm.yaml")
    assert resolve("worlds/iivc.yaml", "world") == DATA / "worlds" / "iivc.yaml"
    assert resolve("iivc", "world") == DATA / "worlds" / "iivc.yaml"


def test_every_shipped_file_is_in_the_wheel() -> None:
    """The package-data globs of pyproject.toml match every file of missionkit/data/."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = config["tool"]["setuptools"]["package-data"]["missionkit"]
    shipped = [(Path(d) / f).relative_to(DATA.parent).as_posix()
               for d, _, files in os.walk(DATA, followlinks=True) for f in files]
    assert shipped and len(shipped) >= 25
    missing = [f for f in shipped if not any(fnmatch.fnmatch(f, g) for g in globs)]
    assert missing == []
