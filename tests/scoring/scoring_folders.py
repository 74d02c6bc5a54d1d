"""A hand-written run folder for the scoring tests (no simulator needed)."""

from __future__ import annotations

import json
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
