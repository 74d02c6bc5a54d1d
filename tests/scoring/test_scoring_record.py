"""Reading run folders: a hand-written folder round trip, and every bad input named."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from scoring_folders import write_folder

from missionkit.scoring import ScoringError, load_run, record_from_run


def test_load_run_reads_a_hand_written_folder(tmp_path: Path) -> None:
    rec = load_run(write_folder(tmp_path / "run"))
    assert len(rec.t_s) == 50 and rec.x_m[-1] == pytest.approx(4.9)
    assert rec.state[0] == "S1" and rec.state[-1] == "S2"
    assert rec.transitions[0].source == "S1" and rec.transitions[0].label == "y_e < 3 m"
    assert rec.objects[0].colour == "black" and rec.objects[0].radius_m == 0.25
    assert rec.paths[0].waypoints_m == ((0.0, 0.0), (5.0, 0.0))
    assert (rec.mission, rec.seed, rec.world, rec.completed) == ("lap", 3, "calm", True)
    assert math.isnan(rec.mean_cross_track_m)  # null in the summary
    assert rec.source == str(tmp_path / "run")


def _error(folder: Path) -> str:
    with pytest.raises(ScoringError) as info:
        load_run(folder)
    message = str(info.value)
    assert "\n" not in message and "Traceback" not in message
    return message


def test_missing_folder_and_files(tmp_path: Path) -> None:
    assert _error(tmp_path / "nope") == f"{tmp_path / 'nope'}: no such run folder"
    folder = write_folder(tmp_path / "run")
    (folder / "scene.json").unlink()
    assert _error(folder) == f"{folder / 'scene.json'}: missing (not a run folder?)"
    folder = write_folder(tmp_path / "run2")
    (folder / "timeseries.csv").unlink()
    assert _error(folder).startswith(f"{folder / 'timeseries.csv'}: missing")


def test_bad_json_names_file_line_and_column(tmp_path: Path) -> None:
    folder = write_folder(tmp_path / "run")
    (folder / "scene.json").write_text('{"mission": "lap",\n  "hull": [1, }\n')
    message = _error(folder)
    assert message.startswith(f"{folder / 'scene.json'}:2:")
    assert "bad JSON" in message
    (folder / "scene.json").write_text("[1, 2]")
    assert "expected a JSON object, got list" in _error(folder)


def test_missing_keys_and_wrong_types(tmp_path: Path) -> None:
    folder = write_folder(tmp_path / "a", scene={"hull": {"length_m": 2.5}})
    assert _error(folder).endswith("scene.json: hull: missing key 'beam_m'")
    folder = write_folder(tmp_path / "b", summary={"completed": "yes"})
    assert _error(folder).endswith("summary.json: 'completed' has the wrong type (str)")
    folder = write_folder(tmp_path / "c", scene={"objects": [{"colour": "red", "x_m": 1}]})
    assert _error(folder).endswith("scene.json: objects[0]: missing key 'y_m'")
    folder = write_folder(tmp_path / "d", summary={"duration_s": True})
    assert _error(folder).endswith("summary.json: 'duration_s' must be a number, got True")
    folder = write_folder(tmp_path / "e", scene={"paths": [{"waypoints_m": [[1, 2, 3]]}]})
    assert _error(folder).endswith("scene.json: paths[0].waypoints_m[0]: expected [x_m, y_m]")


def test_csv_problems_name_the_line_and_column(tmp_path: Path) -> None:
    folder = write_folder(tmp_path / "run")
    csv_path = folder / "timeseries.csv"
    lines = csv_path.read_text().splitlines()
    csv_path.write_text("\n".join([lines[0].replace("true_y_m", "y_true"), *lines[1:]]))
    assert _error(folder) == f"{csv_path}:1: missing column(s) true_y_m"
    lines[5] = lines[5].replace(",0.0,0.0,", ",abc,0.0,", 1)
    csv_path.write_text("\n".join(lines))
    assert _error(folder) == f"{csv_path}:6: column true_y_m: 'abc' is not a number"
    lines[5] = "0.4,,0.4,,0.0,S1,0"
    csv_path.write_text("\n".join(lines))
    assert _error(folder) == f"{csv_path}:6: column true_y_m: is empty"
    lines[5] = "0.4,0.4"
    csv_path.write_text("\n".join(lines))
    assert _error(folder) == f"{csv_path}:6: 2 fields, the header has 7"
    csv_path.write_text(lines[0] + "\n")
    assert _error(folder) == f"{csv_path}: no samples after the header"
    csv_path.write_text("")
    assert _error(folder) == f"{csv_path}: empty file (no header)"


def test_record_from_run_rejects_what_is_not_a_run() -> None:
    with pytest.raises(ScoringError, match=r"^<memory>: not a simulated run: "):
        record_from_run(object())
