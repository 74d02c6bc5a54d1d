"""The perception chain on its own: fusion, placement with the INS solution and the
tracker, built from one boat's settings; a too-old solution places nothing that tick."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from missionkit.guidance.state import NavState
from missionkit.perception.chain import PerceptionChain
from missionkit.perception.config import load_perception
from missionkit.perception.fusion import FusionConfig, FusionError, fuse, to_local
from missionkit.perception.tracking import Tracker, TrackerConfig
from missionkit.perception.types import Detection, Source

ROOT = Path(__file__).resolve().parents[2]
# The boat at (100, 50) heading east; a yellow ball 10 m ahead, 2 m to starboard.
BALL_BODY = (10.0, 2.0)
BALL_LOCAL = (100.0 - 2.0, 50.0 + 10.0)


def nav_at(t: float) -> NavState:
    return NavState(t_s=t, x_m=100.0, y_m=50.0, heading_rad=math.pi / 2)


def seen(source: Source, t: float, dx: float = 0.0, sigma: float = 0.05,
         colour: str | None = None) -> Detection:
    x, y = BALL_BODY[0] + dx, BALL_BODY[1]
    return Detection(t, source, colour, math.atan2(y, x), math.hypot(x, y), x, y, 0.5, sigma)


def test_camera_and_lidar_become_one_fused_coloured_track_in_the_local_frame() -> None:
    chain = PerceptionChain()
    for k in range(3):
        t = 0.1 * k
        tracks = chain.update([seen("camera", t, dx=0.8, sigma=1.0, colour="yellow")],
                              [seen("lidar", t)], [], nav_at(t), t)
        assert [d.source for d in chain.last_local] == ["fused"]
    (track,) = tracks
    assert track.confirmed and track.colour == "yellow"  # 3 hits of 5 by default
    assert math.hypot(track.x_m - BALL_LOCAL[0], track.y_m - BALL_LOCAL[1]) < 0.05
    assert chain.placement_failures == 0


def test_fusion_and_tracker_come_from_one_boats_settings(tmp_path: Path) -> None:
    vessel = tmp_path / "boat.yaml"
    shutil.copy(ROOT / "vessels" / "otter.yaml", vessel)
    (tmp_path / "perception").mkdir()
    (tmp_path / "perception" / "boat.yaml").write_text(
        "perception:\n  tracker:\n    confirm_hits: 1\n    confirm_window: 1\n"
        "    hold_s: 2.0\n", encoding="utf-8")
    config, _ = load_perception(vessel)
    fusion = FusionConfig(max_nav_age_s=0.2)
    chain = PerceptionChain(config.tracker_config(), fusion)
    assert chain.tracker.config == config.tracker_config() and chain.fusion is fusion
    (track,) = chain.update([], [seen("lidar", 0.0)], [], nav_at(0.0), 0.0)
    assert track.confirmed  # one hit confirms, as the file says
    assert chain.update([], [], [], nav_at(1.9), 1.9)  # held for hold_s ...
    assert chain.update([], [], [], nav_at(2.1), 2.1) == []  # ... then deleted
    # the fusion settings place: 0.3 s between frame and solution is too old at 0.2 s
    chain.update([], [seen("lidar", 3.0)], [], nav_at(3.3), 3.3)
    assert chain.last_local == [] and chain.placement_failures == 1


def test_a_too_old_nav_solution_gives_no_detections_that_tick() -> None:
    chain = PerceptionChain()
    for k in range(3):
        chain.update([], [seen("lidar", 0.1 * k)], [], nav_at(0.1 * k), 0.1 * k)
    (held,) = chain.tracker.tracks()
    # an INS dropout: the frame at 0.3 s, the newest solution from 1 s before
    stale = nav_at(-0.7)
    (track,) = chain.update([seen("camera", 0.3, colour="yellow", sigma=1.0)],
                            [seen("lidar", 0.3, dx=0.5)], [], stale, 0.3)
    assert chain.last_local == [] and chain.placement_failures == 1
    assert track.confirmed and (track.x_m, track.y_m) == (held.x_m, held.y_m)
    assert track.last_detection_t_s == held.last_detection_t_s  # not re-timed: held
    assert chain.tracker.t_s == 0.3  # the tracker still ticked
    chain.update([], [seen("lidar", 0.4)], [], nav_at(0.4), 0.4)
    assert len(chain.last_local) == 1 and chain.placement_failures == 1


def test_no_nav_solution_yet_places_nothing_and_bad_detections_still_raise() -> None:
    chain = PerceptionChain()
    assert chain.update([], [seen("lidar", 0.0)], [], None, 0.0) == []
    assert chain.last_local == [] and chain.placement_failures == 0
    bad = Detection(0.1, "lidar", None, 0.0, math.nan, math.nan, 0.0, 0.5, 0.05)
    with pytest.raises(FusionError, match="not finite"):
        chain.update([], [bad], [], nav_at(0.1), 0.1)


def test_the_chain_is_the_sequence_fuse_to_local_update() -> None:
    rng = np.random.default_rng(7)
    chain = PerceptionChain(TrackerConfig(hold_s=3.0))
    fusion, tracker = FusionConfig(), Tracker(TrackerConfig(hold_s=3.0))
    for k in range(200):
        t = round(0.1 * k, 6)
        nav = NavState(t - float(rng.uniform(0.0, 0.8)), 0.1 * k, 0.0,
                       float(rng.uniform(-0.1, 0.1)))
        camera = [seen("camera", t, dx=float(rng.normal(0, 1.0)), sigma=1.0, colour="yellow")
                  for _ in range(int(rng.random() < 0.7))]
        lidar = [seen("lidar", t, dx=float(rng.normal(0, 0.05)))
                 for _ in range(int(rng.random() < 0.5))]
        radar = [seen("radar", t, dx=float(rng.normal(0, 0.5)), sigma=0.5)
                 for _ in range(int(rng.random() < 0.3))]
        got = chain.update(camera, lidar, radar, nav, t)
        try:
            local = to_local(fuse(camera, lidar, radar, fusion), nav, fusion)
        except FusionError:
            local = []
        assert got == tracker.update(local, t)
    assert 0 < chain.placement_failures < 200


def turning_nav(t: float) -> NavState:
    """The boat at (100, 50) turning to starboard at 20 deg/s, heading east at t = 0."""
    rate = math.radians(20.0)
    return NavState(t_s=t, x_m=100.0, y_m=50.0, heading_rad=math.pi / 2 + rate * t,
                    yaw_rate_rps=rate)


def test_a_late_frame_is_placed_with_the_solution_of_its_own_time() -> None:
    """A lidar frame taken at t = 0 reaches the chain at t = 0.4 s, the boat having turned
    8 deg: placed with the solution of its time it lands on the ball; with the newest
    it lands 1.4 m off. A frame outside the history's reach loses only its own."""
    history = tuple(turning_nav(0.1 * k) for k in range(5))  # 0 .. 0.4 s
    late = [seen("lidar", 0.0)]
    chain = PerceptionChain()
    chain.update([], late, [], history[-1], 0.4, history)
    (placed,) = chain.last_local
    assert math.hypot(placed.x_m - BALL_LOCAL[0], placed.y_m - BALL_LOCAL[1]) < 1e-6
    newest = PerceptionChain()
    newest.update([], late, [], history[-1], 0.4)
    (off,) = newest.last_local
    assert math.hypot(off.x_m - BALL_LOCAL[0], off.y_m - BALL_LOCAL[1]) > 1.2
    # a radar frame 5 s old cannot be placed; the lidar frame of the same call still is
    mixed = PerceptionChain()
    mixed.update([], late, [seen("radar", -5.0, dx=15.0, sigma=1.0)], history[-1], 0.4, history)
    assert len(mixed.last_local) == 1 and mixed.placement_failures == 1
