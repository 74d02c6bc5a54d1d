"""Golden corpus of broken mission files: each file declares the diagnostics it must get.

Every file in ``golden/`` starts with comment lines::

    # about: what mistake the file shows
    # expect: 12:7 unknown-key
    # pad-to: 1100000        (optional: the test pads a copy to this many bytes)
    # boat: top_speed=3.45 turns=0.72:2.28,1.39:4.93   (optional: validate for this boat,
    #                                     top speed m/s, turning circles speed:radius)

The validator must report exactly the expected set of (line, col, code), errors and
warnings alike. The files are named ``<code>-<n>.yaml`` after the main code they show.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from dataclasses import dataclass
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

from missionkit.engine.plugin import ActionSpec
from missionkit.engine.registry import GROUP, Registry
from missionkit.mission.boat import BoatLimits
from missionkit.mission.diagnostics import CODES, Diagnostic, format_text
from missionkit.mission.validate import Result, validate_file, validate_text

HERE = Path(__file__).resolve().parent
GOLDEN = HERE / "golden"
ROOT = HERE.parent.parent
MISSIONS = sorted((ROOT / "missions").glob("*.yaml"))

#: Codes the corpus cannot hold as a file; tests below exercise them directly.
PROGRAMMATIC = {"plugin-unavailable", "plugin-error", "io-error"}

#: Codes that concern the whole file and so have no position (line 0, col 0).
FILE_LEVEL = {"io-error", "too-large", "empty", "yaml-syntax", "yaml-too-complex"}

#: Codes that are warnings: a file with only these still yields a mission.
WARNINGS = {"unused-param", "dead-end", "too-fast", "too-tight"}

_EXPECT = re.compile(r"^#\s*expect:\s*(\d+):(\d+)\s+([a-z-]+)\s*$")
_PAD = re.compile(r"^#\s*pad-to:\s*(\d+)\s*$")
_BOAT = re.compile(r"^#\s*boat:\s*top_speed=([\d.]+)\s+turns=([\d.:,]+)\s*$")

REGISTRY = Registry.discover()


@dataclass(frozen=True, slots=True)
class Golden:
    """One corpus file and what it declares."""

    path: Path
    expected: frozenset[tuple[int, int, str]]
    about: tuple[str, ...]
    pad_to: int = 0
    boat: BoatLimits | None = None


def read_golden(path: Path) -> Golden:
    """Parse the header comments of a corpus file (read as bytes: some are not UTF-8)."""
    expected: set[tuple[int, int, str]] = set()
    about: list[str] = []
    pad_to = 0
    boat = None
    for raw in path.read_bytes().splitlines():
        line = raw.decode("latin-1")
        if not line.startswith("#"):
            break
        if m := _EXPECT.match(line):
            expected.add((int(m[1]), int(m[2]), m[3]))
        elif m := _PAD.match(line):
            pad_to = int(m[1])
        elif m := _BOAT.match(line):
            turns = tuple(tuple(map(float, pair.split(":"))) for pair in m[2].split(","))
            boat = BoatLimits(float(m[1]), turns, "the test boat")  # type: ignore[arg-type]
        elif line.startswith("# about:"):
            about.append(line[len("# about:") :].strip())
    return Golden(path, frozenset(expected), tuple(about), pad_to, boat)


CORPUS = [read_golden(p) for p in sorted(GOLDEN.glob("*.yaml"))]


def materialise(golden: Golden, tmp_path: Path) -> Path:
    """The file to validate: the corpus file itself, or a padded copy in ``tmp_path``."""
    if not golden.pad_to:
        return golden.path
    data = golden.path.read_bytes()
    filler = b"# 2026-07-14T09:12:03Z INS 22.0185000 113.7120000 hdg 12.5 sog 1.49 fix rtk\n"
    copies = (golden.pad_to - len(data)) // len(filler) + 1
    out = tmp_path / golden.path.name
    out.write_bytes(data + filler * copies)
    assert out.stat().st_size > golden.pad_to
    return out


def run(golden: Golden, tmp_path: Path) -> Result:
    return validate_file(materialise(golden, tmp_path), REGISTRY, golden.boat)


def triples(diags: list[Diagnostic]) -> set[tuple[int, int, str]]:
    return {(d.line, d.col, d.code) for d in diags}


def test_corpus_is_big_and_well_formed() -> None:
    assert len(CORPUS) >= 45
    for g in CORPUS:
        stem = g.path.stem
        assert g.expected, f"{g.path.name} declares no `# expect:` line"
        assert g.about, f"{g.path.name} has no `# about:` line"
        main = re.sub(r"-\d+$", "", stem)
        assert main in CODES, f"{g.path.name}: name it `<code>-<n>.yaml` after a code of CODES"
        assert main in {c for _, _, c in g.expected}, f"{g.path.name} does not expect `{main}`"
        for line, col, code in g.expected:
            assert code in CODES, f"{g.path.name}: unknown code {code!r}"
            assert (line == 0) == (col == 0), f"{g.path.name}: {line}:{col}"


@pytest.mark.parametrize("golden", CORPUS, ids=[g.path.stem for g in CORPUS])
def test_golden(golden: Golden, tmp_path: Path) -> None:
    result = run(golden, tmp_path)
    got = triples(result.diagnostics)
    detail = "\n".join(
        f"  {d.line}:{d.col} {d.severity} [{d.code}] {d.message}" for d in result.diagnostics
    )
    assert got == golden.expected, f"{golden.path.name}: got\n{detail}"
    if {c for _, _, c in golden.expected} <= WARNINGS:
        assert result.ok and result.mission is not None
    else:
        assert result.mission is None and not result.ok


def test_every_code_has_golden_coverage() -> None:
    covered = {code for g in CORPUS for _, _, code in g.expected}
    missing = sorted(set(CODES) - covered - PROGRAMMATIC)
    assert not missing, f"codes without a golden file: {missing}"
    assert not covered - set(CODES)


@pytest.mark.parametrize("golden", CORPUS, ids=[g.path.stem for g in CORPUS])
def test_messages_and_text_format(golden: Golden, tmp_path: Path) -> None:
    result = run(golden, tmp_path)
    for d in result.diagnostics:
        assert d.message.strip(), f"{d.code} at {d.line}:{d.col} has no message"
        assert "\n" not in d.message + d.hint, f"{d.code} message spans lines: {d.message!r}"
        assert d.severity in ("error", "warning")
        # line/col inside the file; 0:0 only for whole-file findings
        if d.line == 0:
            assert d.col == 0 and d.code in FILE_LEVEL, d
            continue
        # files that are not text have no lines to show; bound them by their bytes
        lines = result.lines or golden.path.read_bytes().decode("latin-1").splitlines()
        assert 1 <= d.line <= len(lines), d
        assert 1 <= d.col <= len(lines[d.line - 1]) + 1, d
        if not result.lines:
            continue
        shown = format_text([d], {result.path: result.lines}).splitlines()
        assert shown[0].startswith(f"{result.path}:{d.line}:{d.col}: {d.severity} [{d.code}] ")
        src = result.lines[d.line - 1]
        assert shown[1] == "    " + src
        assert shown[2] == "    " + " " * (d.col - 1) + "^"


@pytest.mark.parametrize("golden", CORPUS, ids=[g.path.stem for g in CORPUS])
def test_one_mistake_is_reported_once(golden: Golden, tmp_path: Path) -> None:
    result = run(golden, tmp_path)
    seen: dict[tuple[int, int, str], str] = {}
    for d in result.diagnostics:
        key = (d.line, d.col, d.code)
        assert key not in seen, f"{key} reported twice: {seen[key]!r} and {d.message!r}"
        seen[key] = d.message


#: (file, code, text the hint must hold): a misspelled name gets a did-you-mean.
HINTS = [
    ("unknown-key-1", "unknown-key", "`description`"),
    ("unknown-key-2", "unknown-key", "`waypoints`"),
    ("unknown-key-3", "unknown-key", "`guidance`"),
    ("unknown-key-4", "unknown-key", "`from`"),
    ("unknown-key-5", "unknown-key", "`memory`"),
    ("unknown-key-6", "unknown-key", "`colour`"),
    ("unknown-unit-1", "unknown-unit", "`m`"),
    ("unknown-unit-2", "unknown-unit", "`m`"),
    ("undefined-param-1", "undefined-param", "`cruise`"),
    ("undefined-param-2", "undefined-param", "`engage`"),
    ("unknown-state-1", "unknown-state", "`finished`"),
    ("unknown-state-2", "unknown-state", "`S0`"),
    ("unknown-plugin-1", "unknown-plugin", "`follow_path`"),
    ("unknown-plugin-3", "unknown-plugin", "`stop`"),
    ("unknown-event-2", "unknown-event", "`start`"),
    ("unknown-state-3", "unknown-state", "`recover`"),
    ("unknown-plugin-2", "unknown-plugin", "`lawnmower`"),
    ("unknown-name-1", "unknown-name", "`y_e`"),
    ("unknown-name-2", "unknown-name", "seen(yellow)"),
    ("unknown-function-1", "unknown-function", "`seen`"),
    ("unknown-function-2", "unknown-function", "`dist`"),
    ("bad-argument-1", "bad-argument", "`yellow`"),
    ("bad-value-2", "bad-value", "`yellow`"),
    ("missing-unit-1", "missing-unit", "3 m"),
    ("trigger-syntax-1", "trigger-syntax", "`and`"),
]


@pytest.mark.parametrize(("stem", "code", "hint"), HINTS, ids=[h[0] for h in HINTS])
def test_did_you_mean(stem: str, code: str, hint: str) -> None:
    result = validate_file(GOLDEN / f"{stem}.yaml", REGISTRY)
    hints = [d.hint for d in result.diagnostics if d.code == code]
    assert hints, f"no {code} in {stem}"
    assert any(hint in h for h in hints), f"{stem}: {code} hints {hints} lack {hint}"


# --- codes exercised programmatically --------------------------------------------


def test_io_error_missing_file_and_directory(tmp_path: Path) -> None:
    for target in (tmp_path / "no_such_mission.yaml", tmp_path):
        result = validate_file(target, REGISTRY)
        assert triples(result.diagnostics) == {(0, 0, "io-error")}
        assert result.mission is None and not result.ok
        assert str(target) in result.diagnostics[0].message


def _mission_using(plugin: str) -> str:
    text = (ROOT / "missions" / "task1_path.yaml").read_text(encoding="utf-8")
    old = (
        "    description: Waiting at the departure point for the start command; thrusters at "
        "zero.\n    action: stop\n"
    )
    assert text.count(old) == 1
    return text.replace(old, old.replace("action: stop", f"action: {plugin}"))


@pytest.mark.parametrize(
    ("value", "why"),
    [
        ("missionkit_no_such_module_for_tests:ACTION", "ModuleNotFoundError"),
        ("json:dumps", "not an ActionSpec"),
    ],
)
def test_plugin_unavailable(value: str, why: str) -> None:
    registry = Registry.discover()
    registry.found["broken_sweep"] = EntryPoint(name="broken_sweep", value=value, group=GROUP)
    text = _mission_using("broken_sweep")
    result = validate_text(text, registry, "broken.yaml")
    lines = text.splitlines()
    row = next(i for i, ln in enumerate(lines) if ln.endswith("action: broken_sweep")) + 1
    col = lines[row - 1].index("broken_sweep") + 1
    assert triples(result.diagnostics) == {(row, col, "plugin-unavailable")}
    (diag,) = result.diagnostics
    assert "broken_sweep" in diag.message and why in diag.message
    # the other plugins keep working
    assert validate_text(_mission_using("stop"), registry).ok


def test_plugin_unavailable_through_a_subclassed_registry() -> None:
    class BrokenRegistry(Registry):
        def load_error(self, name: str) -> str | None:
            if name == "orbit":
                return "plugin `orbit` from package `fake-orbits` failed to load: ImportError"
            return super().load_error(name)

        def get(self, name: str) -> ActionSpec | None:
            return None if name == "orbit" else super().get(name)

    specs, errors = Registry.discover().load_all()
    assert not errors
    registry = BrokenRegistry.of(*specs)
    path = ROOT / "missions" / "task3_rescue.yaml"
    result = validate_file(path, registry)
    assert {c for _, _, c in triples(result.diagnostics)} == {"plugin-unavailable"}
    (diag,) = result.diagnostics
    assert result.lines[diag.line - 1].strip() == "orbit:"


# --- the command line ------------------------------------------------------------

CLI_FILES = ["unknown-key-1", "trigger-syntax-3", "dead-end-1", "unsupported-version"]


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "missionkit", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )


def test_cli_text_json_github() -> None:
    paths = [str(GOLDEN / f"{s}.yaml") for s in CLI_FILES]
    expected = {(p, *t) for p in paths for t in read_golden(Path(p)).expected}

    text = _cli("validate", *paths)
    assert text.returncode == 1, text.stderr
    shape = re.compile(r"^(\S+?):(\d+):(\d+): (error|warning) \[([a-z-]+)\] \S")
    found = {
        (m[1], int(m[2]), int(m[3]), m[5]) for m in map(shape.match, text.stdout.splitlines()) if m
    }
    assert found == expected

    js = _cli("validate", "--format", "json", *paths)
    assert js.returncode == 1, js.stderr
    items = json.loads(js.stdout)
    assert {(i["path"], i["line"], i["col"], i["code"]) for i in items} == expected
    for i in items:
        assert set(i) == {"path", "line", "col", "severity", "code", "message", "hint"}
        assert i["severity"] in ("error", "warning") and i["message"]

    gh = _cli("validate", "--format", "github", *paths)
    assert gh.returncode == 1, gh.stderr
    annotation = re.compile(
        r"^::(error|warning) file=([^,]+),line=(\d+),col=(\d+),title=([a-z-]+)::\S"
    )
    rows = gh.stdout.splitlines()
    assert rows and all(annotation.match(r) for r in rows), rows
    got = set()
    for r in rows:
        m = annotation.match(r)
        assert m is not None
        got.add((m[2], int(m[3]), int(m[4]), m[5]))
    assert got == expected


def test_cli_valid_missions_and_usage_error() -> None:
    ok = _cli("validate", *map(str, MISSIONS))
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert ok.stdout.count(": ok: mission `") == len(MISSIONS) == 3
    usage = _cli("validate", "--format", "yaml", str(MISSIONS[0]))
    assert usage.returncode == 2
    assert "usage:" in usage.stderr
    assert _cli("validate").returncode == 2


#: (file, codes in the order they must be listed): a follow-on comes right after its
#: cause even when it stands earlier in the file.
ORDER = [
    ("unknown-state-1", ["unknown-state", "unreachable-state"]),  # 61:24 before 54:3
    ("undefined-param-1", ["undefined-param", "unused-param"]),  # 26:10 before 18:3
    ("undefined-param-2", ["undefined-param", "unused-param"]),  # in a trigger
    ("unknown-key-1", ["unknown-key", "missing-key"]),  # the same position
    ("unknown-key-4", ["unknown-key", "missing-key"]),  # 62:6 before 62:5
    ("unknown-state-3", ["unknown-state", "unreachable-state"]),  # already in file order
    ("wrong-type-7", ["wrong-type", "undefined-param"]),
]


@pytest.mark.parametrize(("stem", "codes"), ORDER, ids=[o[0] for o in ORDER])
def test_the_cause_comes_first(stem: str, codes: list[str]) -> None:
    result = validate_file(GOLDEN / f"{stem}.yaml", REGISTRY)
    assert [d.code for d in result.diagnostics] == codes
    text = _cli("validate", str(GOLDEN / f"{stem}.yaml")).stdout
    shown = re.findall(r"^\S+:\d+:\d+: \w+ \[([a-z-]+)\]", text, re.MULTILINE)
    assert shown == codes


def test_a_follow_on_without_its_cause_keeps_its_place() -> None:
    from missionkit.mission.diagnostics import Report

    report = Report("m.yaml")
    report.warning(None, "unused-param", "param `a` is never used", after="param:a")
    report.error(None, "undefined-param", "`$b`", topic="param:b")
    report.warning(None, "dead-end", "state `x`", after="state:x")
    assert [d.code for d in report.sorted()] == ["dead-end", "undefined-param", "unused-param"]
