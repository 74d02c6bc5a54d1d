"""World files and named sea states."""

from __future__ import annotations

from pathlib import Path

import pytest

from missionkit.sim.seastate import SEA_STATES, SeaStateError, sea_state
from missionkit.sim.world import WorldError, WorldObject, load_world

ROOT = Path(__file__).resolve().parents[2]
NAMED = ("calm", "iivc", "current_0.3", "current_0.5", "gusty_5", "poor_heading")


def test_named_sea_states_have_the_documented_levels() -> None:
    assert set(NAMED) <= set(SEA_STATES)
    assert sea_state("calm").current.speed_mps == 0.0 and sea_state("calm").wind.speed_mps == 0.0
    assert sea_state("iivc").current.speed_mps == 0.1
    assert sea_state("iivc").wind.speed_mps == 3.0
    assert sea_state("current_0.3").current.speed_mps == 0.3
    assert sea_state("current_0.5").current.speed_mps == 0.5
    gusty = sea_state("gusty_5").wind
    assert (gusty.speed_mps, gusty.gust_time_constant_s) == (5.0, 2.0) and gusty.gust_sigma_mps > 0
    poor = sea_state("poor_heading").ins
    assert (poor.heading_sigma_deg, poor.latency_s) == (2.0, 0.2)


def test_unknown_sea_state_lists_the_known_ones() -> None:
    with pytest.raises(SeaStateError, match=r"known: calm, current_0\.3"):
        sea_state("storm")


@pytest.mark.parametrize("name", NAMED)
def test_each_world_file_is_its_sea_state(name: str) -> None:
    world = load_world(ROOT / "worlds" / f"{name}.yaml")
    assert world.name == name and world.sea_state == name
    base = SEA_STATES[name]
    for section in ("current", "wind", "waves", "ins"):
        assert getattr(world, section) == getattr(base, section), section
    assert world.objects == ()


def test_sections_override_the_base_field_by_field(tmp_path: Path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text("sea_state: iivc\ncurrent:\n  speed_mps: 0.4\nins: {latency_s: 0.3}\n")
    world = load_world(path)
    assert world.name == "mine"
    assert world.current.speed_mps == 0.4
    assert world.current.toward_deg == SEA_STATES["iivc"].current.toward_deg
    assert world.wind == SEA_STATES["iivc"].wind
    assert world.ins.latency_s == 0.3
    assert world.ins.heading_sigma_deg == SEA_STATES["iivc"].ins.heading_sigma_deg


def test_no_base_means_calm_defaults(tmp_path: Path) -> None:
    path = tmp_path / "w.yaml"
    path.write_text("wind: {speed_mps: 4}\nobjects:\n  - {colour: red, x_m: 5, y_m: -2}\n")
    world = load_world(path)
    assert world.wind.speed_mps == 4.0 and world.current.speed_mps == 0.0
    assert world.objects == (WorldObject(colour="red", x_m=5.0, y_m=-2.0),)
    assert world.numbered_objects()[0].id == 1 and world.perception.mode == "perfect"


def test_unknown_keys_are_errors_with_name_and_position(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(
        "sea_state: calm\n"
        "current:\n"
        "  sped_mps: 0.2\n"
        "gravity: 9.8\n"
        "ins:\n"
        "  latency_s: -1\n"
    )
    with pytest.raises(WorldError) as info:
        load_world(path)
    lines = str(info.value).splitlines()
    assert f"{path}:3:3: error [unknown-field] current.sped_mps: unknown field" in lines
    assert f"{path}:4:1: error [unknown-field] gravity: unknown field" in lines
    assert any(line.startswith(f"{path}:6:3: error [bad-value] ins.latency_s") for line in lines)
    assert len(lines) == 3


def test_bad_sea_state_name_and_bad_objects(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\nsea_state: storm\n")
    with pytest.raises(WorldError, match=r"bad.yaml:2:1: error \[unknown-sea-state\]"):
        load_world(path)
    path.write_text("objects: 3\n")
    with pytest.raises(WorldError, match=r"objects"):
        load_world(path)
    path.write_text("objects:\n  - {colour: yellow}\n  - {colour: red, x_m: 1, y_m: 2, size: 1}\n")
    with pytest.raises(WorldError) as info:
        load_world(path)
    text = str(info.value)
    assert "bad.yaml:2:5: error [missing-field] objects.0.x_m" in text
    assert "bad.yaml:3:35: error [unknown-field] objects.1.size" in text
    path.write_text("- 1\n- 2\n")
    with pytest.raises(WorldError, match=r"not-a-mapping"):
        load_world(path)
    with pytest.raises(WorldError, match=r"unreadable"):
        load_world(tmp_path / "missing.yaml")
