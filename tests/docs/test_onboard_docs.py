"""docs/onboard.md tells the truth: its defaults table is the config model's defaults,
and the section it shows is the shipped vessel file's."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from missionkit.onboard.config import OnboardConfig, load_onboard

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "onboard.md"
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"


def _rows() -> list[tuple[list[str], str]]:
    text = DOC.read_text(encoding="utf-8")
    table = text[text.index("| key | default | meaning |"):]
    rows = []
    for line in table.splitlines()[2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        keys = re.findall(r"`([a-z_.]+)`", cells[0])
        rows.append((keys, cells[1]))
    return rows


def _value(config: Any, key: str) -> Any:
    for part in key.split("."):
        config = getattr(config, part)
    return config


def _shown(value: Any) -> str:
    if value is None:
        return "off"
    if isinstance(value, bool):
        return "`true`" if value else "`false`"
    return f"`{value}`"


def test_every_default_in_the_table_is_the_codes() -> None:
    rows = _rows()
    assert len(rows) > 30
    defaults = OnboardConfig()
    for keys, shown in rows:
        assert keys, shown
        for key in keys:
            assert _shown(_value(defaults, key)) == shown, key


def test_the_section_shown_is_the_shipped_vessel_files() -> None:
    text = DOC.read_text(encoding="utf-8")
    start = text.index("The shipped `vessels/iivc_catamaran.yaml` carries")
    block = text[text.index("```yaml\n", start) + 8:]
    block = block[: block.index("```")]
    shipped = yaml.safe_load(VESSEL.read_text(encoding="utf-8"))["onboard"]
    assert yaml.safe_load(block)["onboard"] == shipped
    config, diagnostics, _ = load_onboard(VESSEL)
    assert config is not None and diagnostics == []
    assert config.gcs.endpoint == "udpin:0.0.0.0:14550"
    assert config.failsafe.low_battery_v == 22.0 and config.mqtt.battery_topic
