"""The mission author's guide and the plugin guide say what the code does.

Every complete mission in a ```yaml block validates clean; every `action:`
fragment validates inside a one-state mission; the generated reference tables
are current; every vocabulary word and every plugin param is documented.
"""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

from missionkit.engine.registry import Registry
from missionkit.mission.validate import validate_text
from missionkit.mission.vocabulary import EVENTS, FUNCTIONS, NAMES

ROOT = Path(__file__).resolve().parents[2]
GUIDE = ROOT / "docs" / "missions.md"
PLUGINS = ROOT / "docs" / "plugins.md"

SKELETON = """\
version: 1
mission: doc_example
description: an action from the docs
origin: {lat: 22.0185, lon: 113.7120}
initial: only
states:
  only:
    description: the example
    final: true
"""


def yaml_blocks(path: Path) -> list[str]:
    return re.findall(r"```yaml[^\n]*\n(.*?)```", path.read_text(encoding="utf-8"), re.DOTALL)


def test_generated_sections_are_current() -> None:
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "gen_docs.py"), "--check"],
        capture_output=True, text=True, timeout=60,
    )
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.parametrize("block", [b for b in yaml_blocks(GUIDE) if b.startswith("version:")])
def test_complete_examples_validate(block: str) -> None:
    result = validate_text(block, Registry.discover(), "docs/missions.md")
    assert result.diagnostics == []


def action_fragments() -> list[str]:
    out = []
    for block in yaml_blocks(GUIDE):
        if block.startswith("action:"):
            out += ["action:" + part for part in block.split("action:")[1:]]
    return out


@pytest.mark.parametrize("fragment", action_fragments())
def test_action_examples_validate(fragment: str) -> None:
    text = SKELETON + textwrap.indent(fragment.strip() + "\n", "    ")
    result = validate_text(text, Registry.discover(), "fragment")
    assert result.diagnostics == [], text


@pytest.mark.parametrize("block", yaml_blocks(GUIDE))
def test_every_block_is_yaml(block: str) -> None:
    yaml.safe_load(block)


def test_vocabulary_is_in_the_guide() -> None:
    text = GUIDE.read_text(encoding="utf-8")
    for word in [*NAMES, *FUNCTIONS, *EVENTS]:
        assert f"`{word}" in text, word


def test_every_plugin_param_is_in_the_plugin_guide() -> None:
    text = PLUGINS.read_text(encoding="utf-8")
    specs, _ = Registry.discover().load_all()
    # missionkit's own (a developer's venv may hold the zoo's example plugins too)
    for spec in (s for s in specs if s.params.__module__.startswith("missionkit_plugins")):
        assert f"### `{spec.name}`" in text
        for name in spec.params.model_fields:
            assert f"| `{name}` |" in text



def test_the_vessel_example_prints_what_the_guide_shows(tmp_path: Path) -> None:
    text = GUIDE.read_text(encoding="utf-8")
    (mission,) = [b for b in yaml_blocks(GUIDE) if "mission: fast\n" in b]
    (tmp_path / "fast.yaml").write_text(mission, encoding="utf-8")
    command = "$ missionkit validate --vessel vessels/iivc_catamaran.yaml fast.yaml\n"
    start = text.index(command) + len(command)
    shown = text[start:text.index("```", start)]
    out = subprocess.run(
        [sys.executable, "-m", "missionkit", "validate", "--vessel",
         str(ROOT / "vessels" / "iivc_catamaran.yaml"), "fast.yaml"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout == shown
