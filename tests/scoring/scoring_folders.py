"""A hand-written run folder for the scoring tests (no simulator needed)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

HEADER = "t_s,x_m,true_x_m,true_y_m,true_heading_rad,state,leg"


def write_folder(folder: Path, *, rows: int = 50, summary: dict[str, Any] | None = None,
                 scene: dict[str, Any] | None = None) -> Path:
    """A minimal run folder: a boat going north at 1 m/s along y = 0."""
    folder.mkdir(parents=True, exist_ok=True)
    lines = [HEADER] + [f"{k / 10},,{k / 10},0.0,0.0,{'S1' if k < 30 else 'S2'},0"
                        for k in range(rows)]
    (folder / "timeseries.csv").write_text("\n".join(lines) + "\n")
    base_summary = {
        "mission": "lap", "world": "calm", "seed": 3, "completed": True,
        "final_state": "S2", "duration_s": (rows - 1) / 10, "mean_cross_track_m": None,
        "transitions": [{"t_s": 3.0, "from": "S1", "to": "S2", "trigger": "y_e < 3 m"}],
    }
    base_scene = {
        "mission": "lap", "files": {}, "hull": {"length_m": 2.5, "beam_m": 1.4},
        "objects": [{"id": 1, "colour": "black", "x_m": 2.0, "y_m": 5.0, "size_m": 0.5,
                     "role": None}],
        "paths": [{"waypoints_m": [[0.0, 0.0], [5.0, 0.0]], "victory_radius_m": 2.0}],
    }
    (folder / "summary.json").write_text(json.dumps({**base_summary, **(summary or {})}))
    (folder / "scene.json").write_text(json.dumps({**base_scene, **(scene or {})}))
    return folder


def write_run(folder: Path, t_s: Any, x_m: Any, y_m: Any, states: Any, *,
              objects: list[dict[str, Any]] | None = None, mission: str = "lap",
              mission_file: str | None = None, completed: bool = True) -> Path:
    """A run folder with the given true track and state per tick.

    The heading is the direction of travel; the transitions are the changes of state.
    """
    folder.mkdir(parents=True, exist_ok=True)
    t, x, y = list(map(float, t_s)), list(map(float, x_m)), list(map(float, y_m))
    names = list(states)
    rows = [HEADER]
    for k in range(len(t)):
        j = min(k + 1, len(t) - 1)
        i = j - 1 if j == k else k
        heading = math.atan2(y[j] - y[i], x[j] - x[i]) if len(t) > 1 else 0.0
        rows.append(f"{t[k]!r},,{x[k]!r},{y[k]!r},{heading!r},{names[k]},0")
    (folder / "timeseries.csv").write_text("\n".join(rows) + "\n")
    transitions = [{"t_s": t[k], "from": names[k - 1], "to": names[k], "trigger": ""}
                   for k in range(1, len(t)) if names[k] != names[k - 1]]
    summary = {"mission": mission, "world": "test", "seed": 0, "completed": completed,
               "final_state": names[-1], "duration_s": t[-1] - t[0],
               "transitions": transitions}
    scene = {"mission": mission,
             "files": {"mission": mission_file} if mission_file else {},
             "hull": {"length_m": 2.5, "beam_m": 1.4}, "objects": objects or [], "paths": []}
    (folder / "summary.json").write_text(json.dumps(summary))
    (folder / "scene.json").write_text(json.dumps(scene))
    return folder
