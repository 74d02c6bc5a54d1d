"""What a mission declares holds in the simulator, in missions nobody tuned against.

Each mission here is written the way docs/missions.md says; each run is in the IIVC-like
sea (3 m/s wind) and checked on the true track: a keep-clear clearance is never broken
(reference point to the object's centre), a hold stays inside its radius, a sweep
interrupted by approaches and orbits still covers its area.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from missionkit.engine.registry import Registry
from missionkit.mission.load import load_mission_text
from missionkit.sim.world import load_world
from missionkit.simrun.run import SimRun, run_simulation

ROOT = Path(__file__).resolve().parents[2]
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"

HEAD = """\
version: 1
mission: {name}
description: {name}
origin: {{lat: 22.0185, lon: 113.7120}}
guidance: {{speed: 1.5 m/s, victory_radius: 3 m}}
"""

SWEEP_OVER_A_BALL = HEAD.format(name="sweep_over_black") + """\
keep_clear:
  - {colour: black, clearance: 3 m}
initial: ready
states:
  ready: {description: wait, action: stop}
  sweep:
    description: lanes straight over a black ball
    action:
      lawnmower:
        area: [{x: 0, y: -12}, {x: 50, y: -12}, {x: 50, y: 12}, {x: 0, y: 12}]
        footprint: 10 m
        overlap: 0.2
  done: {description: done, action: stop, final: true}
transitions:
  - {from: ready, to: sweep, on: start}
  - {from: sweep, to: done, when: path_done}
"""

HOLD = HEAD.format(name="hold_here") + """\
initial: ready
states:
  ready: {description: wait, action: stop}
  hold:
    description: station keeping where it starts
    action: {hold: {position: {x: 5, y: 5}, radius: 3 m}}
  done: {description: done, action: stop, final: true}
transitions:
  - {from: ready, to: hold, on: start}
  - {from: hold, to: done, when: t_state > 120 s}
"""


def _world(tmp_path: Path, objects: str, current_mps: float = 0.1) -> Path:
    """The IIVC-like sea of worlds/iivc.yaml with these balls and track-level noise."""
    text = (ROOT / "worlds" / "iivc.yaml").read_text(encoding="utf-8")
    assert "objects: []" in text and "  speed_mps: 0.1\n" in text
    text = text.replace("name: iivc", "name: guarantees", 1)
    text = text.replace("  speed_mps: 0.1\n", f"  speed_mps: {current_mps}\n", 1)
    text = text.replace("objects: []", f"objects: {objects}\n"
                        "perception: {mode: tracks, position_sigma_m: 0.3}", 1)
    path = tmp_path / "world.yaml"
    path.write_text(text, encoding="utf-8")
    assert load_world(path).current.speed_mps == pytest.approx(current_mps)
    return path


def _fly(mission_text: str, world: Path, seed: int, duration_s: float) -> SimRun:
    mission = load_mission_text(mission_text, Registry.discover())
    return run_simulation(mission, world=world, vessel=VESSEL, seed=seed,
                          duration_s=duration_s)


@pytest.mark.parametrize("seed", [0, 1])
def test_a_sweep_straight_over_a_black_ball_keeps_its_clearance(tmp_path: Path,
                                                               seed: int) -> None:
    ball = (25.0, -4.0)  # on the second lane
    world = _world(tmp_path, f"[{{id: 1, colour: black, x_m: {ball[0]}, y_m: {ball[1]}}}]")
    run = _fly(SWEEP_OVER_A_BALL, world, seed, 400.0)
    assert run.completed
    x, y = run.log.column("true_x_m"), run.log.column("true_y_m")
    assert float(np.min(np.hypot(x - ball[0], y - ball[1]))) >= 3.0
    assert run.coverage["sweep"] > 0.95  # and the lanes round it are still swept


@pytest.mark.parametrize("current_mps", [0.1, 0.3])
def test_hold_keeps_its_radius_in_wind_and_current(tmp_path: Path, current_mps: float) -> None:
    world = _world(tmp_path, "[]", current_mps)
    run = _fly(HOLD, world, 0, 140.0)
    assert run.completed
    x, y = run.log.column("true_x_m"), run.log.column("true_y_m")
    d = np.hypot(x - 5.0, y - 5.0)
    inside = np.flatnonzero(d < 3.0)
    assert inside.size  # it got there ...
    first = int(inside[0])
    states = run.log.text("state")
    holding = np.array([s == "hold" for s in states])
    assert float(np.max(d[first:][holding[first:]])) <= 3.0  # ... and stayed
    assert math.isfinite(float(np.max(d)))
