"""The tracker in the sensors closed loop: one track per ball (issue #7).

worlds/task2_sensors.yaml, seed 0, first 60 s: the synthetic camera sees obstacle 1
(a yellow ball 50 m up the course) from the start, 4-8 m short, and the lidar from
about 38 m. Before the line-of-sight covariances a camera track 4 m short and the
fused track of the ball were both confirmed from t = 8.3 s, the avoid action planned
on the short one and the boat hit the ball at t = 56.4 s.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from missionkit.simrun.run import RunRecorder, TickRecord, run_simulation

ROOT = Path(__file__).resolve().parents[2]
SEARCH_M = 8.0  # a confirmed track this close to a ball is a track of it


class ConfirmedTracks(RunRecorder):
    """Keeps each tick's time, true position and confirmed tracks."""

    def __init__(self) -> None:
        self.ticks: list[tuple[float, float, float, list[tuple[int, float, float]]]] = []

    def tick(self, record: TickRecord) -> None:
        self.ticks.append((record.t_s, record.truth.x_m, record.truth.y_m,
                           [(t.id, t.x_m, t.y_m) for t in record.tracks if t.confirmed]))


def test_task2_sensors_one_track_per_ball_and_obstacle_1_kept_clear() -> None:
    recorder = ConfirmedTracks()
    run = run_simulation(ROOT / "missions/task2_obstacle.yaml",
                         ROOT / "worlds/task2_sensors.yaml",
                         ROOT / "vessels/iivc_catamaran.yaml", 0, 60.0, recorder=recorder)
    balls = np.array([[o.x_m, o.y_m] for o in run.objects])
    obstacle = next(k for k, o in enumerate(run.objects) if o.role == "obstacle")
    ids_of: list[set[int]] = [set() for _ in balls]
    worst_duplicates = 0
    close_errors: list[float] = []
    for _t, bx, by, tracks in recorder.ticks:
        per_ball = [0] * len(balls)
        for tid, x, y in tracks:
            dist = np.hypot(balls[:, 0] - x, balls[:, 1] - y)
            k = int(np.argmin(dist))
            if dist[k] > SEARCH_M:
                continue
            per_ball[k] += 1
            ids_of[k].add(tid)
            if k == obstacle and math.hypot(balls[k, 0] - bx, balls[k, 1] - by) < 15.0:
                close_errors.append(float(dist[k]))
        worst_duplicates = max(worst_duplicates, *per_ball)
    assert worst_duplicates == 1  # never two confirmed tracks of one ball at once
    assert len(ids_of[obstacle]) == 1
    assert close_errors and max(close_errors) < 0.3  # at the lidar's position
    true_x, true_y = run.log.column("true_x_m"), run.log.column("true_y_m")
    centre_m = np.hypot(true_x - balls[obstacle, 0], true_y - balls[obstacle, 1]).min()
    assert centre_m > 2.5  # the boat's half-length is 1.25 m; it hit the ball before
