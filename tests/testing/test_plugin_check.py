"""`missionkit plugins --check`: the plugin contract from the command line, and its report."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from missionkit.engine.registry import Registry
from missionkit.testing.contract import ContractError, check_plugin_contract, run_plugin_contract

#: The plugins missionkit ships (entry points into missionkit_plugins).
BUILT_IN = [n for n, ep in Registry.discover().found.items()
            if ep.value.startswith("missionkit_plugins.")]
BROKEN = '''\
from py_trees.common import Status

from missionkit.engine.behaviour import ActionBehaviour
from missionkit.engine.plugin import ActionSpec, Params


class Silent(ActionBehaviour):
    def step(self) -> Status:
        self.feedback_message = "thinking"
        return Status.RUNNING


ACTION = ActionSpec("silent", Params, "never asks guidance", behaviour=Silent)
'''


def missionkit(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "missionkit", *args], capture_output=True,
                          text=True, timeout=120, env=env)


@pytest.fixture()
def broken_plugin_env(tmp_path: Path) -> dict[str, str]:
    """An environment where a plugin `silent` (running without a request) is installed."""
    (tmp_path / "silent_plugin.py").write_text(BROKEN)
    info = tmp_path / "silent_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: silent-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        '[missionkit.actions]\nsilent = "silent_plugin:ACTION"\n'.replace('"', ""))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), env.get("PYTHONPATH", "")])
    return env


def test_a_plugin_that_keeps_the_contract_passes() -> None:
    out = missionkit("plugins", "--check", "orbit")
    assert out.returncode == 0, out.stdout + out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == "orbit"
    assert "  pass  params validate" in lines
    assert "  pass  ticks: navigation and tracks" in lines
    assert lines[-1] == "orbit: keeps the contract"


def test_every_plugin_is_checked_without_a_name() -> None:
    out = missionkit("plugins", "--check", "--builtin")
    assert out.returncode == 0, out.stdout + out.stderr
    n = len(BUILT_IN)
    assert out.stdout.splitlines()[-1] == f"{n} of {n} plugins keep the contract"


def test_a_broken_plugin_fails_with_the_reason(broken_plugin_env: dict[str, str]) -> None:
    out = missionkit("plugins", "--check", "silent", env=broken_plugin_env)
    assert out.returncode == 1, out.stdout + out.stderr
    assert out.stdout.splitlines() == [
        "silent",
        "  pass  params validate",
        "  pass  params survive a dump/validate round trip",
        "  pass  the plugin's own check accepts them",
        "  pass  declarations are of its declaration_kinds",
        "  pass  params give a JSON Schema",
        "  pass  behaviour imports and is an ActionBehaviour",
        "  pass  ticks: an empty world",
        "  FAIL  ticks: navigation only: running without a request, though it has navigation",
        "  FAIL  ticks: navigation and tracks: running without a request, though it has "
        "navigation",
        "silent: breaks the contract (2 of 9 clauses failed)",
    ]
    out = missionkit("plugins", "--check", env=broken_plugin_env)
    assert out.returncode == 1
    n = len(BUILT_IN)
    assert out.stdout.splitlines()[-1] == (
        f"{n} of {n + 1} plugins keep the contract; broken: silent")


def test_a_misspelled_name_gets_a_suggestion() -> None:
    out = missionkit("plugins", "--check", "orbt")
    assert out.returncode == 2
    assert out.stderr == "missionkit plugins: no plugin named `orbt` (did you mean `orbit`?)\n"


def test_params_from_the_command_line() -> None:
    area = "{area: [{x: 0, y: 0}, {x: 1, y: 0}, {x: 1, y: 1}], spacing: 10 m}"
    out = missionkit("plugins", "--check", "lawnmower", "--params", area)
    assert out.returncode == 1
    assert ("  FAIL  the plugin's own check accepts them: the params given fail it (`area` "
            "encloses less than 1 square metre)") in out.stdout
    assert "  skip  ticks: an empty world: the plugin's own check rejects the params" in (
        out.stdout)
    out = missionkit("plugins", "--check", "lawnmower", "--params", "[1, 2]")
    assert out.returncode == 2 and "--params is a mapping" in out.stderr
    out = missionkit("plugins", "--format", "json", "--check", "stop")
    assert out.returncode == 0 and '"ok": true' in out.stdout


def test_the_python_api_returns_a_report() -> None:
    spec = Registry.discover().get("goto")
    assert spec is not None
    report = check_plugin_contract(spec)
    assert report.ok and report.failures == [] and len(report.results) == 9
    assert report.text().endswith("goto: keeps the contract")
    broken = run_plugin_contract(spec, {"target": "nowhere"})
    assert not broken.ok
    assert broken.failures[0].clause == "params validate"
    assert all(r.passed is None for r in broken.results[1:4])
    with pytest.raises(ContractError, match="goto: params validate: the params given do not"):
        broken.raise_for_failure()
    assert broken.text().splitlines()[-1] == (
        "goto: breaks the contract (1 of 9 clauses failed)")
