"""The ``tracker:`` section of a vessel's perception file: TrackerConfig's fields and
defaults, typed, every bad value reported at its line and column."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import pytest

from missionkit.perception.config import (
    PerceptionConfig,
    PerceptionConfigError,
    TrackerSettings,
    load_perception,
)
from missionkit.perception.tracking import TrackerConfig

ROOT = Path(__file__).resolve().parents[2]


def _vessel_with(tmp_path: Path, perception_text: str) -> Path:
    vessel = tmp_path / "boat.yaml"
    shutil.copy(ROOT / "vessels" / "otter.yaml", vessel)
    (tmp_path / "perception").mkdir(exist_ok=True)
    (tmp_path / "perception" / "boat.yaml").write_text(perception_text, encoding="utf-8")
    return vessel


def test_the_section_has_every_tracker_field_with_the_trackers_defaults() -> None:
    fields = [f.name for f in dataclasses.fields(TrackerConfig)]
    assert list(TrackerSettings.model_fields) == fields
    assert TrackerSettings().tracker_config() == TrackerConfig()
    assert PerceptionConfig().tracker_config() == TrackerConfig()


@pytest.mark.parametrize("name", ["otter", "iivc_catamaran"])
def test_the_shipped_boats_track_with_the_defaults(name: str) -> None:
    config, _ = load_perception(ROOT / "vessels" / f"{name}.yaml")
    assert config.tracker_config() == TrackerConfig()


def test_a_tracker_section_is_read(tmp_path: Path) -> None:
    text = ("perception:\n"
            "  tracker:\n"
            "    hold_s: 8.0\n"
            "    confirm_hits: 2\n"
            "    confirm_window: 4\n"
            "    birth_sources: [fused, lidar]\n")
    config, _ = load_perception(_vessel_with(tmp_path, text))
    tracker = config.tracker_config()
    assert tracker == TrackerConfig(hold_s=8.0, confirm_hits=2, confirm_window=4,
                                    birth_sources=frozenset({"fused", "lidar"}))
    assert config.camera == PerceptionConfig().camera  # the other sections keep theirs


def test_every_bad_tracker_value_is_reported_with_its_position(tmp_path: Path) -> None:
    text = ("perception:\n"
            "  tracker:\n"
            "    hold_s: 1.0\n"
            "    gate_sigma: 3.0\n"
            "    min_gate_m: 4.0\n"
            "    max_gate_m: 2.0\n"
            "    confirm_hits: 4\n"
            "    confirm_window: 3\n"
            "    process_noise_m2ps: .inf\n"
            "    birth_sources: [fused, sonar]\n"
            "    size_smoothing: lots\n")
    vessel = _vessel_with(tmp_path, text)
    with pytest.raises(PerceptionConfigError) as exc:
        load_perception(vessel)
    where = tmp_path / "perception" / "boat.yaml"
    lines = str(exc.value).splitlines()
    assert len(lines) == 7, lines
    assert lines[0].startswith(f"{where}:3:13: error [bad-value] `hold_s`")
    assert "greater than or equal to 2" in lines[0]
    assert lines[1].startswith(f"{where}:4:5: error [unknown-key] unknown key `gate_sigma`")
    assert "did you mean `gate_sigmas`?" in lines[1]
    assert lines[2] == (f"{where}:6:17: error [bad-value] `max_gate_m` in perception: "
                        "must be at least min_gate_m (4), got 2")
    assert lines[3] == (f"{where}:8:21: error [bad-value] `confirm_window` in perception: "
                        "must be at least confirm_hits (4), got 3")
    assert lines[4].startswith(f"{where}:9:25: error [wrong-type] `process_noise_m2ps`")
    assert "finite" in lines[4]
    assert lines[5].startswith(f"{where}:10:28: error [bad-value] `birth_sources[1]`")
    assert "'fused'" in lines[5] and "'scripted'" in lines[5]
    assert lines[6].startswith(f"{where}:11:21: error [wrong-type] `size_smoothing`")


def test_a_tracker_section_that_is_not_a_mapping(tmp_path: Path) -> None:
    vessel = _vessel_with(tmp_path, "perception:\n  tracker: 5\n")
    with pytest.raises(PerceptionConfigError, match=r"boat\.yaml:2:12: error \[wrong-type\] "
                                                    r"`tracker`"):
        load_perception(vessel)
