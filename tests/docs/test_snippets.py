"""Every snippet in the docs that shows a file format is checked by the loader that reads it.

A fenced block says what it shows in its info string, after the language:

    ```yaml mission       a complete mission file: validates clean
    ```yaml action        an `action:` of a state: validates inside a one-state mission
    ```yaml scenario      a scenario file (paths relative to scenarios/): loads, and its
                          names are the mission's
    ```yaml vessel        a vessel file's `onboard:` or `perception:` sections: load clean
    ```yaml world         a simulator world (or one of its sections): loads
    ```yaml lowlevel      a `missionkit lowlevel-sim` config file: loads
    ```yaml fragment      deliberately part of a file (keys shown out of context): YAML only
    ```yaml wrong         deliberately wrong: its loader must reject it
    ```python plugin      a plugin module (run by test_guide_examples.py)
    ```python fragment    deliberately not a whole module: not compiled

A block without a mark is classified by its top-level keys (`version:` is a mission,
`mission:` with `expect:` a scenario, `onboard:` a vessel, ...). A ```yaml block that
is none of these fails until it is marked; a ```text or bare block that reads as one
of these formats is checked as one. Every other ```python block must compile.
"""

from __future__ import annotations

import re
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from missionkit.engine.registry import Registry
from missionkit.mission.validate import validate_text
from missionkit.sim.world import World
from missionkit.testing.scenario_file import ScenarioSpec

ROOT = Path(__file__).resolve().parents[2]
DOCS = [*sorted((ROOT / "docs").glob("*.md")), ROOT / "README.md"]
FENCE = re.compile(r"^```([\w-]*)[ \t]*([\w -]*)\n(.*?)^```[ \t]*$", re.MULTILINE | re.DOTALL)
YAML_MARKS = {"mission", "action", "scenario", "vessel", "world", "lowlevel", "fragment", "wrong"}
PYTHON_MARKS = {"plugin", "fragment"}

SCENARIO_KEYS = set(ScenarioSpec.model_fields)
WORLD_KEYS = set(World.model_fields) | {"seed"}
VESSEL_PERCEPTION = {"camera", "colours", "vision", "lidar", "tracker", "radar", "fusion"}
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


@dataclass(frozen=True)
class Block:
    path: Path
    line: int
    lang: str
    mark: str
    text: str

    @property
    def where(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}"


def blocks() -> list[Block]:
    out = []
    for path in DOCS:
        text = path.read_text(encoding="utf-8")
        for m in FENCE.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            out.append(Block(path, line, m.group(1), m.group(2).strip(), m.group(3)))
    return out


def infer(block: Block) -> str | None:
    """The format a block without a mark shows, from its top-level keys (None: not one)."""
    try:
        data = yaml.safe_load(block.text)
    except yaml.YAMLError:
        return None
    if not isinstance(data, dict) or not data:
        return None
    keys = set(data)
    if "version" in keys and "states" in keys:
        return "mission"
    if keys == {"action"}:
        return "action"
    if "mission" in keys and keys <= SCENARIO_KEYS:
        return "scenario"
    if keys == {"onboard"} or (keys == {"perception"} and isinstance(data["perception"], dict)
                               and set(data["perception"]) <= VESSEL_PERCEPTION):
        return "vessel"
    if keys <= WORLD_KEYS:
        return "world"
    if "broker_host" in keys or "nmea_port" in keys:
        return "lowlevel"
    return None


def kind(block: Block) -> str | None:
    if block.lang == "python":
        return block.mark or "python"
    if block.mark:
        return block.mark
    found = infer(block)
    if found is None and block.lang == "yaml":
        return "unclassified"
    return found


CHECKED = [(b, k) for b in blocks() if (k := kind(b)) is not None]


def test_the_marks_are_known() -> None:
    for b in blocks():
        if b.mark:
            marks = PYTHON_MARKS if b.lang == "python" else YAML_MARKS
            assert b.mark in marks, f"{b.where}: unknown mark `{b.mark}` (one of {marks})"


def test_every_format_is_checked_somewhere() -> None:
    kinds = {k for _, k in CHECKED}
    assert {"mission", "action", "scenario", "vessel", "world", "lowlevel", "plugin"} <= kinds


def _problems(b: Block, k: str, tmp_path: Path) -> str | None:
    """What its loader says is wrong with the block (None: it loads clean)."""
    if k == "mission":
        diags = validate_text(b.text, Registry.discover(), b.where).diagnostics
        return "\n".join(f"{d.line}:{d.col} [{d.code}] {d.message}" for d in diags) or None
    if k == "action":
        out = []
        for part in b.text.split("action:")[1:]:
            text = SKELETON + textwrap.indent(("action:" + part).strip() + "\n", "    ")
            diags = validate_text(text, Registry.discover(), b.where).diagnostics
            out += [f"[{d.code}] {d.message}" for d in diags]
        return "\n".join(out) or None
    if k == "scenario":
        return _scenario(b, tmp_path)
    if k == "vessel":
        return _vessel(b, tmp_path)
    if k == "world":
        from missionkit.sim.world import world_from_mapping

        try:
            world_from_mapping(yaml.safe_load(b.text), b.where)
        except Exception as exc:
            return str(exc)
        return None
    if k == "lowlevel":
        from missionkit.lowlevel.config import load_lowlevel_config

        path = tmp_path / "lowlevel.yaml"
        path.write_text(b.text, encoding="utf-8")
        try:
            load_lowlevel_config(path)
        except Exception as exc:
            return str(exc)
        return None
    raise AssertionError(f"no check for {k}")


def _scenario(b: Block, tmp_path: Path) -> str | None:
    from missionkit.mission.diagnostics import format_text
    from missionkit.testing.runner import ScenarioError, load
    from missionkit.testing.scenario_file import check_names, read_scenario

    (tmp_path / "scenarios").mkdir()
    for folder in ("missions", "vessels", "worlds"):
        (tmp_path / folder).symlink_to(ROOT / folder)
    path = tmp_path / "scenarios" / "doc.yaml"
    path.write_text(b.text, encoding="utf-8")
    sf, diags, lines = read_scenario(path)
    if sf is None:
        return format_text(diags, {str(path): lines})
    try:
        mission = load(sf.mission)
    except ScenarioError as exc:
        return str(exc)
    diags = check_names(sf, mission)
    return format_text(diags, {str(path): lines}) or None


def _vessel(b: Block, tmp_path: Path) -> str | None:
    from missionkit.mission.diagnostics import format_text
    from missionkit.onboard.config import load_onboard
    from missionkit.perception.config import load_perception

    data = yaml.safe_load(b.text)
    path = tmp_path / "boat.yaml"
    path.write_text(b.text, encoding="utf-8")
    if "onboard" in data:
        config, diags, lines = load_onboard(path)
        if config is None or diags:
            return format_text(diags, {str(path): lines})
    if "perception" in data:
        try:
            load_perception(path)
        except Exception as exc:
            return str(exc)
    return None


@pytest.mark.parametrize(("block", "k"), [(b, k) for b, k in CHECKED if k not in
                                         ("python", "plugin", "fragment", "unclassified")],
                         ids=lambda v: v.where if isinstance(v, Block) else v)
def test_the_block_loads_as_it_says(block: Block, k: str, tmp_path: Path) -> None:
    if k == "wrong":
        found = infer(block)
        assert found is not None, f"{block.where}: a `wrong` block must still look like a format"
        assert _problems(block, found, tmp_path) is not None, f"{block.where} is not wrong"
        return
    problems = _problems(block, k, tmp_path)
    assert problems is None, f"{block.where} ({k}):\n{problems}"


@pytest.mark.parametrize("block", [b for b, k in CHECKED if k == "unclassified"],
                         ids=lambda b: b.where)
def test_no_yaml_block_is_left_unchecked(block: Block) -> None:
    raise AssertionError(
        f"{block.where}: a ```yaml block of no known format; mark it (```yaml fragment, "
        f"```yaml mission, ...: see {Path(__file__).name})")


@pytest.mark.parametrize("block", [b for b, k in CHECKED if k == "fragment"],
                         ids=lambda b: b.where)
def test_fragments_are_still_yaml(block: Block) -> None:
    if block.lang == "yaml":
        yaml.safe_load(block.text)


@pytest.mark.parametrize("block", [b for b, k in CHECKED if k in ("python", "plugin")],
                         ids=lambda b: b.where)
def test_python_blocks_compile(block: Block) -> None:
    compile(block.text, block.where, "exec")


def test_the_yaml_11_on_pitfall_is_as_the_guide_says() -> None:
    import jsonschema

    from missionkit.mission.jsonschema import mission_schema

    guide = (ROOT / "docs" / "missions.md").read_text(encoding="utf-8")
    assert "**`on:` and YAML 1.1 parsers.**" in guide
    text = (ROOT / "missions" / "task3_rescue.yaml").read_text(encoding="utf-8")
    assert "{from: S0, to: rescue, on: start}" in text
    pyyaml = yaml.safe_load(text)
    assert {"from": "S0", "to": "rescue", True: "start"} in pyyaml["transitions"]
    schema = jsonschema.Draft202012Validator(mission_schema(Registry.discover().load_all()[0]))
    assert not schema.is_valid(pyyaml)
    quoted = re.sub(r"\bon: ", '"on": ', text)
    assert schema.is_valid(yaml.safe_load(quoted))
    ours = validate_text(text, Registry.discover()).mission
    theirs = validate_text(quoted, Registry.discover()).mission
    assert ours is not None and theirs is not None
    assert [(t.sources, t.dest, t.event) for t in ours.transitions] == [
        (t.sources, t.dest, t.event) for t in theirs.transitions]


def _shown(doc: str, command: str) -> list[str]:
    """The lines a ```console block of ``doc`` shows under ``$ command``."""
    text = (ROOT / "docs" / doc).read_text(encoding="utf-8")
    start = text.index(f"$ {command}")
    start = text.index("\n", start) + 1
    return text[start:text.index("```", start)].splitlines()


def _run(*args: str, cwd: Path = ROOT) -> list[str]:
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "missionkit", *args], capture_output=True,
                         text=True, timeout=300, cwd=cwd)
    return out.stdout.splitlines()


def test_the_testing_guide_shows_what_missionkit_test_prints(tmp_path: Path) -> None:
    shown = _shown("testing.md", "missionkit test scenarios/")
    printed = _run("test", "scenarios/")
    assert shown[:2] == printed[:2] and shown[2] == "..." and shown[-1] == printed[-1]
    text = (ROOT / "scenarios" / "task3_one_ball_left.yaml").read_text(encoding="utf-8")
    (tmp_path / "typo.yaml").write_text(
        text.replace("../missions/", str(ROOT / "missions") + "/").replace("S4", "S_4", 1))
    assert _shown("testing.md", "missionkit test typo.yaml") == _run("test", "typo.yaml",
                                                                      cwd=tmp_path)


def test_the_testing_guide_shows_what_plugins_check_prints() -> None:
    shown = _shown("testing.md", "missionkit plugins --check spiral")
    printed = _run("plugins", "--check", "orbit")
    assert shown == [line.replace("orbit", "spiral") for line in printed]


def test_the_testing_guides_scenario_passes(tmp_path: Path) -> None:
    from missionkit.testing.scenario_file import run_scenario_file

    (block,) = [b for b, k in CHECKED if k == "scenario" and b.path.name == "testing.md"]
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "missions").symlink_to(ROOT / "missions")
    path = tmp_path / "scenarios" / "doc.yaml"
    path.write_text(block.text, encoding="utf-8")
    outcome, diags, _ = run_scenario_file(path)
    assert diags == [] and outcome.passed, outcome.failures
