"""An onboard-style run log read back and replayed: the onboard control step
(:func:`recorded_control`) driven on uneven wall-clock steps with the runtime's
outside inputs (the ground station's start, a failsafe hold and its clearing, a live
retune), written by the run log, read by ``read_run`` and replayed by ``replay_run``."""

from __future__ import annotations

import itertools
import json
import shutil
from pathlib import Path
from typing import Any

import pytest

from missionkit.engine.registry import Registry
from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.requests import FollowLegs, HoldPosition
from missionkit.logs.inputs import decode_request, override_input
from missionkit.logs.read import read_run
from missionkit.logs.replay import ReplayError, replay_run
from missionkit.mission.load import load_mission
from missionkit.onboard.config import OnboardConfig
from missionkit.onboard.log import RunLog
from missionkit.onboard.recorded import recorded_control
from missionkit.onboard.status import mode_of
from missionkit.sim.params import load_vessel
from missionkit.testing import KinematicBoat

ROOT = Path(__file__).resolve().parents[2]
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
MISSION = """\
version: 1
mission: onboard_replay
description: two legs, for the onboard log's replay
origin: {lat: 22.0185, lon: 113.7120}
guidance: {speed: 1.5 m/s, victory_radius: 3 m}
params:
  corner: 12
initial: ready
states:
  ready: {description: wait for start, action: stop}
  legs:
    description: two legs
    action: {follow_path: {waypoints: [{x: 0, y: 0}, {x: $corner, y: 0}, {x: $corner, y: 10}]}}
  done: {description: finished, action: stop, final: true}
transitions:
  - {from: ready, to: legs, on: start}
  - {from: legs, to: done, when: path_done}
  - {from: legs, to: ready, on: abort}
"""
START, HOLD, RETUNE, CLEAR = 4, 60, 70, 90


def fly(folder: Path, ticks: int = 260, vessel: bool = True,
        keep_at: int | None = None) -> dict[str, Any]:
    """The runtime's part, by hand: steps of 80-140 ms, the ground station's start, a
    hold failsafe and its clearing, a PARAM_SET; the boat a kinematic one. With
    ``keep_at``, a copy of ``run.mcap`` as a kill at that tick would leave it."""
    registry = Registry.discover()
    path = folder.parent / "mission.yaml"
    path.write_text(MISSION)
    mission = load_mission(path, registry)
    model = load_vessel(VESSEL) if vessel else None
    log = RunLog(folder)
    log.run_folder.files = {"mission": str(path), "vessel": str(VESSEL)}
    control = recorded_control(mission, registry, model, OnboardConfig(), log)
    log.start(LocalFrame(22.0185, 113.7120), mission=mission.name)
    boat = KinematicBoat(y_m=-2.0, heading_rad=0.2)  # off the first leg: kp matters
    t = last = 0.0
    modes: list[str] = []
    for k in range(ticks):
        t += 0.08 + 0.03 * (k % 3)
        nav = boat.nav()
        if k == START:
            control.send("start")
        if k == HOLD:
            control.override(HoldPosition(nav.x_m, nav.y_m, 3.0), "ground station lost: hold")
        if k == RETUNE:
            control.retune("PID_KP", 1.3)
        if k == CLEAR:
            control.clear_override()
        result = control.step(t, nav, None, 0.0 if k == 0 else t - last)
        last = t
        mode = mode_of(True, False, control.overriding, control.engine)
        modes.append(mode)
        log.record_step(t, nav, result, result.command, mode)
        boat.step(result.command, 0.1)
        if keep_at is not None and k == keep_at:
            log.sync()
            shutil.copy(folder / "run.mcap", folder.parent / "killed.mcap")
    log.close(control.engine)
    return {"modes": modes, "state": control.engine.state}


@pytest.fixture(scope="module")
def flown(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    folder = tmp_path_factory.mktemp("onboard") / "run"
    return folder, fly(folder, keep_at=150)


def test_the_log_holds_each_step_as_a_simulated_run_does(
        flown: tuple[Path, dict[str, Any]]) -> None:
    folder, run = flown
    log = read_run(folder / "run.mcap")
    counts = log.counts()
    assert counts["/command"] == counts["/nav"] == counts["/tracks"] == 260
    assert [m.data["state"] for m in log.messages["/state"]] == ["ready", "legs", "done"] \
        or [m.data["state"] for m in log.messages["/state"]] == ["ready", "legs"]
    assert log.attachments["mission.yaml"].decode() == MISSION
    info = log.run_info()
    assert info["source"] == "onboard" and info["control"]["output"] == "ctrl"
    assert info["control"]["vessel_model"] is True
    ticks = list(log.ticks())
    assert [t.index for t in ticks] == list(range(260))
    assert [t.mode for t in ticks] == run["modes"]
    kinds = {t.index: [i["kind"] for i in t.inputs] for t in ticks if t.inputs}
    assert kinds[START] == ["event"] and kinds[HOLD] == ["override"]
    assert kinds[RETUNE] == ["retune"] and kinds[CLEAR] == ["clear_override"]
    assert ticks[RETUNE].inputs[0]["values"] == {"kp": 1.3}
    assert ticks[HOLD].override == "ground station lost: hold"
    assert sum(1 for t in ticks if t.inputs) == 4  # the steps' dt is their time apart
    assert log.messages["/command"][10].data["t_s"] == ticks[10].t_s


def test_the_step_records_follow_their_schemas(flown: tuple[Path, dict[str, Any]]) -> None:
    import jsonschema

    from missionkit.logs.onboard import ONBOARD_CHANNELS, ONBOARD_JSON_SCHEMAS

    log = read_run(flown[0] / "run.mcap")
    for topic in ("/control", "/mode", "/run"):
        for m in log.messages[topic]:
            jsonschema.validate(m.data, ONBOARD_JSON_SCHEMAS[ONBOARD_CHANNELS[topic]])
    # before the start, started, the failsafe's hold, cleared, done
    assert [(m.data["tick"], m.data["mode"], m.data["override"])
            for m in log.messages["/mode"]][:4] == [
        (0, "HOLD", ""), (START, "AUTO", ""), (HOLD, "HOLD", "ground station lost: hold"),
        (CLEAR, "AUTO", "")]
    assert log.messages["/mode"][4].data["mode"] == "HOLD"


def test_an_unchanged_replay_makes_every_onboard_decision(
        flown: tuple[Path, dict[str, Any]]) -> None:
    folder, run = flown
    result = replay_run(folder)
    assert result.identical and result.ticks == 260 and not result.stopped
    assert result.stepping == "recorded step times"
    # before the start, under the failsafe, once done (the mission's, but not AUTO)
    done = run["modes"].index("HOLD", CLEAR)
    assert result.not_compared == (("HOLD", START, 0, START - 1),
                                   ("HOLD (ground station lost: hold)", CLEAR - HOLD, HOLD,
                                    CLEAR - 1),
                                   ("HOLD", 260 - done, done, 259))
    assert run["state"] == "done" and "AUTO" not in run["modes"][done:]
    assert result.compared == run["modes"].count("AUTO")
    text = result.format_text()
    assert "every decision matches" in text and "not compared, under operator or failsafe" in text
    # the ticks under the hold replay exactly too: the recorded inputs are the runtime's
    everything = replay_run(folder, compare_all=True)
    assert everything.identical and everything.compared == 260


def test_a_changed_mission_differs_where_it_matters(
        flown: tuple[Path, dict[str, Any]]) -> None:
    folder, _run = flown
    result = replay_run(folder, overrides=["corner=14"])
    assert result.first is not None and result.first.tick == START  # the plan's waypoints
    assert result.first.mode == "AUTO"
    assert {d.field for d in result.first_tick()} >= {"request"}
    gain = replay_run(folder, overrides=["guidance.kp=2.5"])
    assert gain.first is not None and START <= gain.first.tick < HOLD  # from the start
    assert {d.field for d in gain.first_tick()}.isdisjoint({"state", "request"})
    # from the onboard retune on, kp is the ground station's in both
    assert all(d.tick < HOLD for d in gain.differences)


def test_a_killed_run_replays_to_its_last_whole_record(
        flown: tuple[Path, dict[str, Any]]) -> None:
    folder, _run = flown
    killed = folder.parent / "killed.mcap"
    assert read_run(killed, truncated_ok=True).truncated
    result = replay_run(killed)
    assert result.truncated and result.identical
    assert 150 <= result.ticks < 260  # everything up to the sync at tick 150
    assert "truncated log" in result.format_text()


def test_uneven_steps_replay_on_their_recorded_times(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    folder = tmp_path / "run"
    fly(folder, ticks=120, vessel=False)
    log = read_run(folder / "run.mcap")
    assert log.run_info()["control"]["vessel_model"] is False
    times = [m.data["t_s"] for m in log.messages["/command"]]
    steps = {round(b - a, 3) for a, b in itertools.pairwise(times)}
    assert steps == {0.08, 0.11, 0.14}
    assert replay_run(folder).identical
    # stepping a fixed 0.1 s instead (a simulated run's control_dt_s) does not reproduce it
    import missionkit.logs.replay as replay

    monkeypatch.setattr(replay, "step_dt", lambda t, last: 0.0 if last is None else 0.1)
    fixed = replay_run(folder)
    assert not fixed.identical and fixed.first is not None and fixed.first.mode == "AUTO"


def test_recorded_requests_decode_to_the_same_request() -> None:
    legs = FollowLegs(((0.0, 0.0), (12.0, 0.1 + 0.2)), victory_radius_m=3.0,
                      lookahead_m=None)
    for request in (legs, HoldPosition(1.0 / 3.0, -2.0, 3.0)):
        item = json.loads(json.dumps(override_input(request, "why")))
        assert decode_request(item["request"]) == request


def test_an_old_onboard_log_is_refused_with_a_reason(tmp_path: Path) -> None:
    """An onboard log of before (format 1: no control steps, /command the commands sent)."""
    from mcap.writer import Writer

    path = tmp_path / "run.mcap"
    with path.open("wb") as fh:
        writer = Writer(fh)
        writer.start()
        schema = writer.register_schema("missionkit.SentCommand", "jsonschema", b"{}")
        run = writer.register_schema("missionkit.OnboardRun", "jsonschema", b"{}")
        sent = writer.register_channel("/command", "json", schema)
        info = writer.register_channel("/run", "json", run)
        writer.add_message(info, 0, json.dumps({"format": 1, "mission": "m"}).encode(), 0)
        writer.add_message(sent, 1, json.dumps({"t_s": 0.1, "type": "CtrlCommand",
                                                "values": [0, 0]}).encode(), 1)
        writer.finish()
    with pytest.raises(ReplayError, match="no /state channel: not a log replay reads"):
        replay_run(path)
