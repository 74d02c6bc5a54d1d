"""The run folder of an onboard run: the files a simulated run writes, from the boat's data.

Beside ``log.jsonl`` and ``run.mcap`` an onboard run writes what ``missionkit score`` and
``missionkit report`` read from a simulated run's folder (:mod:`missionkit.simrun.folder`):

- ``timeseries.csv``: one row per control step: the INS solution, the state and mode,
  guidance's desired heading and speed, the command sent. There is no ground truth on a
  boat: the ``true_*`` columns hold the INS solution (``summary.json`` says
  ``"truth": "ins"``), so the scorers judge the navigated track. Rows are written out
  with the run log (:data:`~missionkit.onboard.log.SYNC_S`), so a killed run keeps
  them to within that.
- ``summary.json``: mission, completed, final state, duration, the transitions; written
  again at each transition (a killed run keeps the last) and at the end.
- ``scene.json``: the hull, the plans flown (as the planned paths), the balls the boat
  tracked (their estimated positions), the mission and vessel files; written at the
  first step without plans and balls (a killed run keeps that), whole at the end.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from missionkit.guidance.mixing import mix

__all__ = ["COLUMNS", "OnboardFolder"]

#: The time series' columns (a subset of a simulated run's; the others read as NaN).
COLUMNS = ("t_s", "x_m", "y_m", "heading_rad", "course_rad", "sog_mps", "true_x_m",
           "true_y_m", "true_heading_rad", "true_sog_mps", "cross_track_m",
           "true_cross_track_m", "state", "mode", "desired_rad", "desired_speed_mps",
           "cmd_speed", "cmd_turn", "cmd_left", "cmd_right")


def _cell(v: Any) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return repr(round(v, 6)) if isinstance(v, float) else str(v)


class OnboardFolder:
    """Writes ``timeseries.csv``, ``summary.json`` and ``scene.json`` of an onboard run.

    Args:
        folder: The run's log folder.
    """

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self._fh = (folder / "timeseries.csv").open("w", encoding="utf-8")
        self._fh.write(",".join(COLUMNS) + "\n")
        self.mission = ""
        #: Mission and vessel files (``scene.json``'s ``files``).
        self.files: dict[str, str] = {}
        #: Hull length and beam (``scene.json``'s ``hull``).
        self.hull = (2.5, 1.4)
        self.transitions: list[dict[str, Any]] = []
        self._t = 0.0
        self._state = ""
        self._scene_written = False

    def row(self, t_s: float, nav: Any, result: Any, command: Any, mode: str) -> None:
        """One control step: the fix, the step's result, the command sent."""
        out = result.output
        speed = getattr(command, "speed", None)
        turn = getattr(command, "turn", None)
        left = getattr(command, "left", None)
        right = getattr(command, "right", None)
        if speed is not None and turn is not None:  # /Ctrl: the mix the controller makes
            left, right = mix(speed, turn)
        xtrack = out.cross_track_m if out is not None else None
        cells = (t_s, nav.x_m, nav.y_m, nav.heading_rad, nav.course_rad, nav.sog_mps,
                 nav.x_m, nav.y_m, nav.heading_rad, nav.sog_mps, xtrack, xtrack,
                 result.state, mode, out.desired_rad if out is not None else None,
                 out.desired_speed_mps if out is not None else None, speed, turn, left, right)
        self._fh.write(",".join(_cell(c) for c in cells) + "\n")
        self._t, self._state = t_s, result.state
        if not self._scene_written:  # a killed run keeps a scene (without its plans)
            self._write_scene([], [])
            self._scene_written = True

    def flush(self) -> None:
        """Write out the rows buffered (the run log's sync thread calls it)."""
        if not self._fh.closed:
            self._fh.flush()

    def transition(self, t_s: float, source: str, dest: str, trigger: str) -> None:
        """A state change: kept, and the summary written again."""
        self.transitions.append({"t_s": round(t_s, 3), "from": source, "to": dest,
                                 "trigger": trigger})
        self._state = dest
        self._write_summary(completed=False, halted_reason="")

    def close(self, engine: Any = None, victory_radius_m: float = math.nan) -> None:
        """The end: the summary and the scene (from the engine, if given)."""
        if self._fh.closed:
            return
        self._fh.close()
        completed = bool(engine is not None and engine.finished)
        self._write_summary(completed, getattr(engine, "halted_reason", "") or "")
        world = engine.world if engine is not None else None
        radius = {} if math.isnan(victory_radius_m) else {"victory_radius_m": victory_radius_m}
        paths = [] if world is None else [
            {"waypoints_m": [list(p) for p in plan.waypoints], **radius}
            for plan in world.plans.values()]
        objects = [] if world is None else [
            {"id": o.id, "colour": o.colour or "unknown", "x_m": round(o.x_m, 3),
             "y_m": round(o.y_m, 3), "size_m": o.size_m or 0.5, "role": None}
            for o in world.obstacles()]
        self._write_scene(objects, paths)

    def _write_scene(self, objects: list[dict[str, Any]], paths: list[dict[str, Any]]) -> None:
        scene = {"mission": self.mission, "world": "onboard", "vessel": self.files.get(
            "vessel", ""), "seed": -1, "files": self.files,
            "hull": {"length_m": self.hull[0], "beam_m": self.hull[1]},
            "objects": objects, "paths": paths}
        self._replace("scene.json", scene)

    def _write_summary(self, completed: bool, halted_reason: str) -> None:
        summary = {"mission": self.mission, "world": "onboard", "truth": "ins", "seed": -1,
                   "completed": completed, "final_state": self._state,
                   "halted_reason": halted_reason, "duration_s": round(self._t, 3),
                   "transitions": self.transitions}
        self._replace("summary.json", summary)

    def _replace(self, name: str, content: dict[str, Any]) -> None:
        path = self.folder / name
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(content, indent=2) + "\n", encoding="utf-8")
        tmp.replace(path)  # never half a file
