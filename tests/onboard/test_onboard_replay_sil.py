"""`missionkit replay` on an onboard run: `missionkit run` flies the short mission against
`missionkit lowlevel-sim`'s emulator with a real mosquitto (the rig of
test_onboard_sil.py), then the run folder is replayed: the same decision at every tick,
and a changed gain differs from the first tick it matters on."""

from __future__ import annotations

import itertools
import json
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

from test_onboard_sil import arm_and_start, cli_run  # the same folder: on sys.path

from missionkit.logs.read import read_run


def replay(*args: str) -> tuple[int, dict[str, Any]]:
    out = subprocess.run([sys.executable, "-m", "missionkit", "replay", *args,
                          "--format", "json"], capture_output=True, text=True, timeout=120)
    assert out.returncode in (0, 1), out.stdout + out.stderr
    return out.returncode, json.loads(out.stdout)


def test_an_onboard_run_replays_to_the_same_decisions(tmp_path: Path) -> None:
    with cli_run(tmp_path) as (proc, gcs):
        arm_and_start(gcs)
        gcs.wait("STATUSTEXT", lambda m: "mission complete" in m.text, timeout_s=60.0)
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=15)
    (folder,) = (tmp_path / "runs").iterdir()
    log = read_run(folder / "run.mcap")
    ticks = list(log.ticks())
    assert len(ticks) > 100 and ticks[-1].state == "done"
    times = [t.t_s for t in ticks]
    steps = [b - a for a, b in itertools.pairwise(times)]
    assert max(steps) - min(steps) > 0.005  # wall-clock steps: not evenly spaced
    started = next(t.index for t in ticks if t.state == "legs")
    assert any(i["kind"] == "event" and i["name"] == "start"
               for t in ticks[: started + 1] for i in t.inputs)

    code, same = replay(str(folder))
    assert code == 0 and same["identical"] and same["differing_ticks"] == 0
    assert same["ticks"] == len(ticks) and same["stepping"] == "recorded step times"
    auto = sum(1 for t in ticks if t.mode == "AUTO")
    assert same["compared"] == auto > 50
    assert {g["control"] for g in same["not_compared"]} <= {"MANUAL", "HOLD"}
    # the ticks before the start and after the end replay exactly as well
    code, every = replay(str(folder), "--all-ticks")
    assert code == 0 and every["compared"] == len(ticks)

    code, changed = replay(str(folder), "--set", "guidance.kp=2.5")
    assert code == 1 and changed["differing_ticks"] > 10
    first = changed["first"]
    assert first["tick"] >= started  # nothing differs before the mission steers
    assert ticks[first["tick"]].mode == "AUTO"
    fields = {d["field"] for d in first["differences"]}
    assert fields and all(f.startswith("command.") for f in fields), fields
    text = subprocess.run([sys.executable, "-m", "missionkit", "replay", str(folder), "--set",
                           "guidance.kp=2.5"], capture_output=True, text=True, timeout=120)
    assert text.returncode == 1
    assert f"first difference at tick {first['tick']}" in text.stdout, text.stdout
    assert "mode AUTO" in text.stdout


def test_a_killed_onboard_run_replays_to_its_last_whole_record(tmp_path: Path) -> None:
    """SIGKILLed under way: the MCAP has no footer; replay reads it to the last chunk
    written out (within a second of the kill: the run log's sync) and finds the same
    decisions there."""
    import time

    with cli_run(tmp_path) as (proc, gcs):
        arm_and_start(gcs)
        end = time.monotonic() + 6.0
        while time.monotonic() < end:
            gcs.beat()
            time.sleep(0.05)
        killed_at = time.time()
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    (folder,) = (tmp_path / "runs").iterdir()
    start = json.loads((folder / "log.jsonl").read_text().splitlines()[0])
    log = read_run(folder / "run.mcap", truncated_ok=True)
    assert log.truncated
    last_t = max(m.data["t_s"] for m in log.messages["/command"])
    assert killed_at - start["wall_clock_s"] - last_t < 1.0
    code, result = replay(str(folder))
    assert code == 0 and result["truncated"] and result["identical"]
    assert result["ticks"] == len(log.messages["/command"]) > 40
    assert result["compared"] > 40
