"""What the boat can do against what the mission asks: `validate --vessel`.

The language gets the boat's limits as plain data (:class:`BoatLimits`); the command
line computes them from the vessel model.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from missionkit.cli.mission import boat_check_text, boat_limits
from missionkit.engine.registry import Registry
from missionkit.mission.boat import BoatLimits, speed_params
from missionkit.mission.validate import validate_file

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = Path(__file__).resolve().parent / "golden"
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
LIMITS = BoatLimits(3.0, ((1.0, 3.0), (2.0, 8.0)), "test boat")


def test_turn_radius_is_interpolated_in_turn_rate() -> None:
    assert LIMITS.min_turn_radius_m(0.0) == 0.0
    assert LIMITS.min_turn_radius_m(0.5) == pytest.approx(1.5)  # the rate held below
    assert LIMITS.min_turn_radius_m(1.0) == pytest.approx(3.0)
    rate = (1 / 3 + 2 / 8) / 2
    assert LIMITS.min_turn_radius_m(1.5) == pytest.approx(1.5 / rate)
    assert LIMITS.min_turn_radius_m(2.5) == pytest.approx(2.5 / (0.25 * 0.5))
    assert LIMITS.min_turn_radius_m(3.0) == math.inf  # nothing left to turn with
    assert BoatLimits(3.0).min_turn_radius_m(1.0) is None
    fastest = LIMITS.fastest_for_radius(5.0)
    assert LIMITS.min_turn_radius_m(fastest) == pytest.approx(5.0, abs=1e-6)


@pytest.mark.parametrize(
    "args",
    [(0.0,), (math.nan,), (3.0, ((1.0, 0.0),)), (3.0, ((2.0, 3.0), (1.0, 2.0)))],
)
def test_bad_limits_are_refused(args: tuple[object, ...]) -> None:
    with pytest.raises(ValueError, match="BoatLimits"):
        BoatLimits(*args)  # type: ignore[arg-type]


def test_speed_params_come_from_the_declared_units() -> None:
    result = validate_file(GOLDEN / "too-tight-1.yaml", Registry.discover())
    assert result.mission is not None
    slow = result.mission.states["slow_circle"].action
    fast = result.mission.states["fast_circle"].action
    assert list(speed_params(slow.params)) == [("speed", 1.0)]  # type: ignore[union-attr]
    assert list(speed_params(fast.params)) == []  # type: ignore[union-attr]


def test_the_limits_of_the_iivc_catamaran_from_its_model() -> None:
    limits = boat_limits(str(VESSEL))
    assert limits.vessel == "iivc_catamaran"
    assert limits.top_speed_mps == pytest.approx(3.449, abs=0.01)  # its speed_table's 1.0
    radii = [limits.min_turn_radius_m(v) for v in (0.5, 1.0, 1.5, 2.0, 3.0)]
    assert radii == sorted(radii)
    assert 2.8 < radii[1] < 4.0  # task3_rescue's 4 m orbit at 1.0 m/s is flyable
    assert 4.5 < radii[2] < 6.5  # ... and is not at 1.5 m/s (its comment says so)


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "missionkit", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120, check=False)


def test_validate_vessel_on_the_iivc_missions_and_a_fast_one() -> None:
    missions = sorted(str(p) for p in (ROOT / "missions").glob("*.yaml"))
    ok = _cli("validate", "--strict", "--vessel", str(VESSEL), *missions)
    assert ok.returncode == 0 and "warning" not in ok.stdout, ok.stdout + ok.stderr
    fast = str(GOLDEN / "too-fast-1.yaml")
    warned = _cli("validate", "--vessel", str(VESSEL), fast)
    assert warned.returncode == 0
    assert warned.stdout.count("warning [too-fast]") == 2
    assert "top speed of iivc_catamaran (3.45 m/s" in warned.stdout
    assert _cli("validate", "--strict", "--vessel", str(VESSEL), fast).returncode == 1
    assert "[too-fast]" not in _cli("validate", fast).stdout  # no boat, no boat check


def test_validate_with_a_vessel_file_it_cannot_read_exits_2(tmp_path: Path) -> None:
    out = _cli("validate", "--vessel", str(tmp_path / "none.yaml"), str(GOLDEN / "too-fast-1.yaml"))
    assert out.returncode == 2 and out.stdout == ""
    (line,) = out.stderr.splitlines()
    assert line.startswith("missionkit validate: ") and "none.yaml" in line


def test_the_check_a_driver_runs_before_a_run() -> None:
    text = boat_check_text(str(GOLDEN / "too-tight-1.yaml"), str(VESSEL))
    assert "warning [too-tight] plugin `orbit`: a 4 m circle at 1.5 m/s" in text
    assert "slow it to" in text
    assert boat_check_text(str(ROOT / "missions" / "task3_rescue.yaml"), str(VESSEL)) == ""
