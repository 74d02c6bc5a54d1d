"""A mission's promises checked from the true track alone, without missionkit's scorer.

An independent check of the scorer on missions nobody tuned on (BENCHMARKS.md, the
mission zoo): for each run folder of MISSION, the nearest approach of the true track
(``true_x_m``, ``true_y_m`` of ``timeseries.csv``) to each ball's centre (``scene.json``)
against the mission's ``keep_clear``; for each ``lawnmower`` state, the share of its
polygon (0.5 m grid, even-odd rule) within footprint/2 of the true track; for each
``hold`` state with a position, the largest distance from it once the boat has first
come inside the radius, and the largest 10 s later (after the transit's entry point).
Only numpy, csv, json and yaml: it shares no code with missionkit.

Usage:
    for s in 0 1 2 3; do .venv/bin/missionkit sim examples/zoo/missions/survey_hold.yaml \\
        --world examples/zoo/worlds/zoo_survey_buoys.yaml --seed $s --out /tmp/sh$s --no-mcap; done
    .venv/bin/python benchmarks/check_declared.py examples/zoo/missions/survey_hold.yaml \\
        /tmp/sh0 /tmp/sh1 /tmp/sh2 /tmp/sh3
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml


def _metres(text: object) -> float:
    return float(str(text).split()[0])


def _leaves(states: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, state in states.items():
        if isinstance(state, dict) and "states" in state:
            out.update(_leaves(state["states"]))
        else:
            out[name] = state
    return out


def _inside(px: np.ndarray, py: np.ndarray, poly: list[tuple[float, float]]) -> np.ndarray:
    inside = np.zeros(px.shape, dtype=bool)
    for (x0, y0), (x1, y1) in zip(poly, poly[1:] + poly[:1], strict=True):
        if y0 == y1:
            continue
        crosses = (y0 > py) != (y1 > py)
        inside ^= crosses & (px < (x1 - x0) * (py - y0) / (y1 - y0) + x0)
    return inside


def check(folder: Path, mission: dict[str, Any]) -> str:
    rows = list(csv.DictReader((folder / "timeseries.csv").open()))
    t = np.array([float(r["t_s"]) for r in rows])
    x = np.array([float(r["true_x_m"]) for r in rows])
    y = np.array([float(r["true_y_m"]) for r in rows])
    states = np.array([r["state"] for r in rows])
    keep = {k["colour"]: _metres(k["clearance"]) for k in mission.get("keep_clear", [])}
    out = []
    for ball in json.loads((folder / "scene.json").read_text())["objects"]:
        need = keep.get(ball["colour"])
        if need is not None:
            d = float(np.hypot(x - ball["x_m"], y - ball["y_m"]).min())
            out.append(f"{ball['colour']} {ball['id']} {d:.2f}/{need:g} m"
                       + ("" if d >= need else " BROKEN"))
    track = np.stack([x, y], axis=1)[::5]
    for name, state in _leaves(mission["states"]).items():
        action = state.get("action")
        if isinstance(action, dict) and "lawnmower" in action:
            sweep = action["lawnmower"]
            poly = [(float(p["x"]), float(p["y"])) for p in sweep["area"]]
            half = _metres(sweep["footprint"]) / 2.0
            xs, ys = [p[0] for p in poly], [p[1] for p in poly]
            gx, gy = np.meshgrid(np.arange(min(xs) + 0.25, max(xs), 0.5),
                                 np.arange(min(ys) + 0.25, max(ys), 0.5))
            keep_cells = _inside(gx.ravel(), gy.ravel(), poly)
            grid = np.stack([gx.ravel(), gy.ravel()], axis=1)[keep_cells]
            covered = np.zeros(len(grid), dtype=bool)
            for k in range(0, len(track), 500):
                d2 = ((grid[:, None, :] - track[None, k:k + 500, :]) ** 2).sum(axis=2)
                covered |= (d2 <= half * half).any(axis=1)
            out.append(f"{name} coverage {covered.mean():.3f}")
        if isinstance(action, dict) and "hold" in action and "position" in action["hold"]:
            hold = action["hold"]
            hx, hy, radius = hold["position"]["x"], hold["position"]["y"], _metres(hold["radius"])
            at = states == name
            dist = np.hypot(x[at] - hx, y[at] - hy)
            inside = np.flatnonzero(dist <= radius)
            if inside.size:
                held = float(dist[inside[0]:].max())
                later = dist[inside[0]:][t[at][inside[0]:] > t[at][inside[0]] + 10.0]
                settled = f", {later.max():.2f} m 10 s later" if later.size else ""
                out.append(f"{name} hold {held:.2f}/{radius:g} m once inside{settled}")
            else:
                out.append(f"{name} hold: never inside {radius:g} m")
    return f"{folder}: " + "; ".join(out)


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__)
        return 2
    mission = yaml.safe_load(Path(argv[0]).read_text())
    for folder in argv[1:]:
        print(check(Path(folder), mission))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
