"""survey_hold's promises checked from the true track alone, without missionkit's scorer.

An independent check of the scorer on a mission nobody tuned on (BENCHMARKS.md, the
mission zoo): for each run folder, the nearest approach of the true track
(``true_x_m``, ``true_y_m`` of ``timeseries.csv``) to each buoy's centre (``scene.json``)
against the mission's ``keep_clear``; the share of the survey box within footprint/2
of the true track on a 0.5 m grid; the largest distance from the hold point once the
boat has first come inside the radius. Only numpy, csv, json and yaml.

Usage:
    for s in 0 1 2 3; do .venv/bin/missionkit sim examples/zoo/missions/survey_hold.yaml \\
        --world examples/zoo/worlds/zoo_survey_buoys.yaml --seed $s --out /tmp/sh$s --no-mcap; done
    .venv/bin/python benchmarks/check_survey_hold.py /tmp/sh0 /tmp/sh1 /tmp/sh2 /tmp/sh3
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent
MISSION = ROOT / "examples" / "zoo" / "missions" / "survey_hold.yaml"


def _metres(text: object) -> float:
    return float(str(text).split()[0])


def check(folder: Path, mission: dict) -> str:
    rows = list(csv.DictReader((folder / "timeseries.csv").open()))
    x = np.array([float(r["true_x_m"]) for r in rows])
    y = np.array([float(r["true_y_m"]) for r in rows])
    states = [r["state"] for r in rows]
    keep = {k["colour"]: _metres(k["clearance"]) for k in mission["keep_clear"]}
    out = []
    for ball in json.loads((folder / "scene.json").read_text())["objects"]:
        need = keep.get(ball["colour"])
        if need is not None:
            d = float(np.hypot(x - ball["x_m"], y - ball["y_m"]).min())
            out.append(f"{ball['colour']} {ball['id']} {d:.2f}/{need:g} m"
                       + ("" if d >= need else " BROKEN"))
    sweep = mission["states"]["survey"]["action"]["lawnmower"]
    xs = [p["x"] for p in sweep["area"]]
    ys = [p["y"] for p in sweep["area"]]
    half = _metres(sweep["footprint"]) / 2.0
    gx, gy = np.meshgrid(np.arange(min(xs), max(xs) + 1e-9, 0.5),
                         np.arange(min(ys), max(ys) + 1e-9, 0.5))
    grid = np.stack([gx.ravel(), gy.ravel()], axis=1)
    track = np.stack([x, y], axis=1)[::5]
    covered = np.zeros(len(grid), dtype=bool)
    for k in range(0, len(track), 500):
        d2 = ((grid[:, None, :] - track[None, k:k + 500, :]) ** 2).sum(axis=2)
        covered |= (d2 <= half * half).any(axis=1)
    hold = mission["states"]["station"]["action"]["hold"]
    hx, hy, radius = hold["position"]["x"], hold["position"]["y"], _metres(hold["radius"])
    at = np.array([s == "station" for s in states])
    dist = np.hypot(x[at] - hx, y[at] - hy)
    inside = np.flatnonzero(dist <= radius)
    held = float(dist[inside[0]:].max()) if inside.size else float("nan")
    return (f"{folder}: " + "; ".join(out) + f"; coverage {covered.mean():.3f}; "
            f"hold {held:.2f}/{radius:g} m once inside")


def main(argv: list[str]) -> int:
    mission = yaml.safe_load(MISSION.read_text())
    for folder in argv:
        print(check(Path(folder), mission))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
