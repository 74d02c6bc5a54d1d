"""A third-party plugin that declares a sweep gets a Task 3 layout in its area and is
scored as the sweep, through the `missionkit.actions` entry points like any package.

The package is "installed" the way pip leaves one: a ``*.dist-info`` folder with
``entry_points.txt`` beside the module, on a temporary ``sys.path`` (the full pip
install into its own venv is ``test_third_party_plugin.py``).
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from missionkit.cli import main
from missionkit.engine.registry import Registry
from missionkit.mission.declarations import CirclesTargets, SweepsArea
from missionkit.mission.model import Mission
from missionkit.mission.types import Point
from missionkit.mission.validate import validate_file
from missionkit.scoring import load_run, score_task3
from missionkit.sim.layout import resolve_objects
from missionkit.sim.world import WorldObject, world_from_mapping

PLUGIN = '''\
"""A spiral search that circles every ball of a colour it meets (no behaviour: the
layouts and the scorers never run it)."""

from pydantic import Field

from missionkit.engine.plugin import (
    ActionSpec, CirclesTargets, Colour, Length, Params, Point, SweepsArea,
)


class RescueSpiralParams(Params):
    """Spiral out from a centre and circle the balls of a colour."""

    centre: Point = Field(description="where the spiral starts")
    turns: int = Field(3, ge=1, description="number of turns")
    spacing: Length = Field(10.0, gt=0, description="distance between turns")
    colour: Colour = Field("red", description="colour of the balls to circle")
    radius: Length = Field(5.0, gt=0, description="radius of the circle round a ball")


def declares(p):
    c, reach = p.centre, p.turns * p.spacing
    square = [(c.x + dx * reach, c.y + dy * reach)
              for dx, dy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    return [SweepsArea(area=square, start=c, lane_spacing_m=p.spacing),
            CirclesTargets(p.colour, radius_m=p.radius)]


ACTION = ActionSpec(
    name="rescue_spiral",
    params=RescueSpiralParams,
    summary="Spiral out from a point and circle every ball of a colour met.",
    needs=("nav", "tracks"),
    declares=declares,
    declaration_kinds=(SweepsArea, CirclesTargets),
)
'''

MISSION = """\
version: 1
mission: task3_spiral_rescue
description: Task 3 with a third-party search that sweeps a square round a datum
origin: {lat: 22.0, lon: 113.0}
limits: {time: 900 s}
initial: S0
states:
  S0: {description: wait for the start command, action: stop}
  search:
    description: spiral out from the datum, circling the red balls met
    action:
      rescue_spiral: {centre: {x: 60, y: 40}, turns: 3, spacing: 10 m, colour: red, radius: 5 m}
  close_in:
    description: head for the red ball seen
    action: {approach: {colour: red}}
  done: {description: finished, action: stop, final: true}
transitions:
  - {from: S0, to: search, on: start}
  - {from: search, to: close_in, when: seen(red)}
  - {from: close_in, to: search, when: "lost(red) > 3 s"}
  - {from: search, to: done, when: done}
"""

# The square the plugin declares for that mission: 30 m round (60, 40).
X0, X1, Y0, Y1 = 30.0, 90.0, 10.0, 70.0


@pytest.fixture()
def installed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    site = tmp_path / "site"
    dist = site / "mk_rescue-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: mk-rescue\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(
        "[missionkit.actions]\nrescue_spiral = mk_rescue:ACTION\n"
    )
    (site / "mk_rescue.py").write_text(PLUGIN)
    (tmp_path / "task3_spiral_rescue.yaml").write_text(MISSION)
    monkeypatch.syspath_prepend(str(site))
    yield tmp_path
    sys.modules.pop("mk_rescue", None)


def mission_of(root: Path) -> Mission:
    result = validate_file(root / "task3_spiral_rescue.yaml", Registry.discover())
    assert result.mission is not None, result.diagnostics
    return result.mission


def test_it_is_found_through_the_entry_points_and_says_what_it_declares(
    installed: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ep = Registry.discover().found["rescue_spiral"]
    assert ep.value == "mk_rescue:ACTION" and ep.dist is not None
    assert ep.dist.name == "mk-rescue"
    main(["plugins"])
    out = capsys.readouterr().out
    block = out[out.index("rescue_spiral:"):].split("\n\n")[0]
    assert "declares: SweepsArea (sweeps an area" in block and "CirclesTargets (" in block


def test_the_mission_carries_its_declarations(installed: Path) -> None:
    mission = mission_of(installed)
    square = tuple(Point(x=x, y=y) for x, y in ((X0, Y0), (X1, Y0), (X1, Y1), (X0, Y1)))
    assert mission.declared(SweepsArea) == [
        ("search", SweepsArea(square, Point(x=60.0, y=40.0), lane_spacing_m=10.0))
    ]
    assert mission.declared(CirclesTargets) == [("search", CirclesTargets("red", 5.0))]


def _inside(o: WorldObject, margin: float) -> bool:
    return X0 + margin <= o.x_m <= X1 - margin and Y0 + margin <= o.y_m <= Y1 - margin


def test_the_task3_layout_lays_its_balls_in_the_declared_area(installed: Path) -> None:
    mission = mission_of(installed)
    w = world_from_mapping({"name": "spiral", "sea_state": "calm",
                            "layout": {"generator": "task3"}})
    for seed in range(20):
        balls = resolve_objects(w, mission, seed)
        assert balls == resolve_objects(w, mission, seed)  # seeded
        targets = [o for o in balls if o.role == "target"]
        hazards = [o for o in balls if o.role == "hazard"]
        assert 2 <= len(targets) <= 3 and 2 <= len(hazards) <= 3
        assert {o.colour for o in targets} == {"red"}  # the declared colour
        assert {o.colour for o in hazards} == {"black"}
        for o in balls:
            assert _inside(o, 3.0), (seed, o)  # area_margin_m
            assert math.dist((o.x_m, o.y_m), (60.0, 40.0)) >= 10.0  # start_clear_m


def _run_folder(folder: Path, red: WorldObject, balls: tuple[WorldObject, ...]) -> Path:
    """A run that goes from the datum to a red ball, circles it once and a half at 5 m
    and stops; the engine lost the ball once on the way (close_in -> search)."""
    rows = ["t_s,x_m,true_x_m,true_y_m,true_heading_rad,state,leg"]
    t = 0.0
    x, y = 60.0, 40.0
    dx, dy = red.x_m - 5.0 - x, red.y_m - y
    steps = max(1, int(math.hypot(dx, dy) / 0.1))
    heading = math.atan2(dy, dx)
    for k in range(steps):
        rows.append(f"{t:.1f},,{x + dx * k / steps:.3f},{y + dy * k / steps:.3f},"
                    f"{heading:.4f},{'search' if k < steps // 2 else 'close_in'},0")
        t += 0.1
    for k in range(600):  # 1.5 turns round the ball from its south side
        a = math.pi + 3.0 * math.pi * k / 600
        rows.append(f"{t:.1f},,{red.x_m + 5.0 * math.cos(a):.3f},"
                    f"{red.y_m + 5.0 * math.sin(a):.3f},{a + math.pi / 2:.4f},search,0")
        t += 0.1
    folder.mkdir()
    (folder / "timeseries.csv").write_text("\n".join(rows) + "\n")
    summary = {
        "mission": "task3_spiral_rescue", "world": "spiral", "seed": 0, "completed": True,
        "final_state": "done", "duration_s": round(t - 0.1, 1), "mean_cross_track_m": None,
        "transitions": [
            {"t_s": 1.0, "from": "search", "to": "close_in", "trigger": "seen(red)"},
            {"t_s": 2.0, "from": "close_in", "to": "search", "trigger": "lost(red)"},
        ],
    }
    scene = {
        "mission": "task3_spiral_rescue", "files": {},
        "hull": {"length_m": 2.5, "beam_m": 1.4},
        # No roles: the scorer must tell targets by the colour the mission declares.
        "objects": [{"id": o.id, "colour": o.colour, "x_m": o.x_m, "y_m": o.y_m,
                     "size_m": o.size_m, "role": None} for o in balls],
        "paths": [],
    }
    (folder / "summary.json").write_text(json.dumps(summary))
    (folder / "scene.json").write_text(json.dumps(scene))
    return folder


def test_missionkit_score_scores_it_as_the_sweep_with_its_colour(
    installed: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mission = mission_of(installed)
    w = world_from_mapping({"name": "spiral", "sea_state": "calm",
                            "layout": {"generator": "task3"}})
    balls = resolve_objects(w, mission, 3)
    reds = [o for o in balls if o.colour == "red"]
    blacks = [o for o in balls if o.colour == "black"]
    folder = _run_folder(installed / "run", reds[0], balls)

    code = main(["score", str(folder), "--mission",
                 str(installed / "task3_spiral_rescue.yaml"), "--format", "json"])
    doc = json.loads(capsys.readouterr().out)
    assert doc["task"] == "task3" and code == (0 if doc["passed"] else 1)
    figures = doc["figures"]
    # Targets are the red balls (the plugin's declared colour), not the default yellow.
    assert figures["yellow_total"] == len(reds) and figures["yellow_circled"] == 1
    assert figures["black_total"] == len(blacks)
    # close_in (approaches) -> search (the third-party sweep) is a lost ball.
    assert figures["lost_ball_events"] == 1
    assert figures["time_limit_s"] == 900.0

    # Without the mission the defaults apply: no yellow ball, S3 -> S1 only.
    bare = score_task3(load_run(folder))
    assert bare.figures["yellow_total"] == 0 and bare.figures["lost_ball_events"] == 0


def test_without_the_package_the_mission_does_not_validate(tmp_path: Path) -> None:
    (tmp_path / "m.yaml").write_text(MISSION)
    result = validate_file(tmp_path / "m.yaml", Registry.discover())
    assert result.mission is None
    assert [d.code for d in result.diagnostics] == ["unknown-plugin"]
