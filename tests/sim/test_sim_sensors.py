"""The ``sensors`` perception mode: synthetic camera and lidar through the real pipelines,
fusion and tracker, on the sim clock, with burst dropouts; a short Task 3 closed loop."""

from __future__ import annotations

import math
import shutil
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from missionkit.guidance.state import NavState
from missionkit.onboard.perception import PerceptionService
from missionkit.perception.config import load_perception
from missionkit.perception.tracking import TrackerConfig
from missionkit.sim.params import load_vessel
from missionkit.sim.perception.config import PerceptionSim
from missionkit.sim.perception.models import SimPerceptionError, make_perception
from missionkit.sim.perception.sensors import SensorPerception
from missionkit.sim.render_lidar import (
    BallTarget,
    LidarPose,
    SyntheticLidar,
    SyntheticLidarConfig,
    rotation_rpy,
)
from missionkit.sim.vessel import VesselState
from missionkit.sim.world import World, WorldObject, load_world
from missionkit.simrun.run import RunRecorder, TickRecord, run_simulation

ROOT = Path(__file__).resolve().parents[2]
VESSEL_FILE = ROOT / "vessels" / "iivc_catamaran.yaml"
AHEAD = (WorldObject(id=1, colour="yellow", x_m=12.0, y_m=1.0),
         WorldObject(id=2, colour="black", x_m=10.0, y_m=-3.0))


def _still(perception: SensorPerception, calls: int, start_s: float = 0.0
           ) -> list[dict[str, Any]]:
    """Call the model every 0.1 s with the boat still at the origin; frames of each call."""
    out = []
    for k in range(calls):
        t = start_s + 0.1 * k
        nav = NavState(t - 0.05, 0.0, 0.0, 0.0, roll_rad=0.01, pitch_rad=-0.005)
        perception.tracks(t, VesselState(), nav)
        out.append(dict(perception.frames))
    return out


def test_frames_of_the_configured_size_and_fused_tracks_at_the_balls() -> None:
    cfg = PerceptionSim(mode="sensors", camera_width_px=640, camera_height_px=360,
                        camera_fps=5.0, lidar_hz=10.0)
    p = SensorPerception(AHEAD, cfg, VESSEL_FILE, seed=0, timer=time.perf_counter)
    frames = _still(p, 12)
    counts = {name: len(v) for name, v in p.stage_s.items()}
    assert counts == {"render_camera": 6, "render_lidar": 12, "camera_pipeline": 6,
                      "lidar_pipeline": 12, "fusion_tracker": 12}
    assert [sorted(f) for f in frames[:3]] == [["camera", "lidar"], ["lidar"],
                                              ["camera", "lidar"]]
    image = frames[0]["camera"]
    assert image.shape == (360, 640, 3) and image.dtype == np.uint8
    points = frames[0]["lidar"]
    assert points.ndim == 2 and points.shape[1] == 3 and points.shape[0] > 10_000
    assert {d.colour for d in p.last_camera} == {"yellow", "black"}
    assert len(p.last_lidar) == 2
    tracks = {t.colour: t for t in p.tracker.tracks() if t.confirmed}
    assert set(tracks) == {"yellow", "black"}
    for ball in AHEAD:
        track = tracks[ball.colour]
        assert math.hypot(track.x_m - ball.x_m, track.y_m - ball.y_m) < 0.3
    assert p.errors == {"camera": 0, "lidar": 0}


def test_same_seed_same_tracks_and_no_frames_before_the_first_nav() -> None:
    cfg = PerceptionSim(mode="sensors", camera_width_px=320, camera_height_px=180)
    runs = []
    for seed in (4, 4, 5):
        p = SensorPerception(AHEAD, cfg, VESSEL_FILE, seed=seed)
        assert p.tracks(0.0, VesselState(), None) == [] and p.frames == {}
        _still(p, 8, start_s=0.1)
        runs.append(([(t.id, t.colour, t.x_m, t.y_m) for t in p.tracker.tracks()],
                     p.frames["lidar"]))
    assert runs[0][0] == runs[1][0] and np.array_equal(runs[0][1], runs[1][1])
    assert not np.array_equal(runs[0][1], runs[2][1])


def test_dropouts_lose_both_sensors_at_once_in_bursts() -> None:
    cfg = PerceptionSim(mode="sensors", camera_width_px=320, camera_height_px=180,
                        dropout_fraction=0.4, dropout_burst_s=0.5)
    p = SensorPerception(AHEAD[:1], cfg, VESSEL_FILE, seed=2)
    frames = _still(p, 150)
    kinds = [tuple(sorted(f)) for f in frames]
    assert set(kinds) == {(), ("camera", "lidar")}  # never one sensor without the other
    lost = sum(k == () for k in kinds) / len(kinds)
    assert lost == pytest.approx(0.4, abs=0.15)
    assert p.dropout.n_lost == sum(k == () for k in kinds)


def test_vessel_in_memory_uses_its_perception_file_or_says_what_is_missing() -> None:
    vessel = load_vessel(VESSEL_FILE)
    world = World(objects=AHEAD, perception=PerceptionSim(mode="sensors"))
    assert isinstance(make_perception(world, AHEAD, vessel, None, 0), SensorPerception)
    stranger = replace(vessel, name="no_such_boat")
    missing = r"no_such_boat.*vessels/perception/no_such_boat\.yaml"
    with pytest.raises(SimPerceptionError, match=missing):
        make_perception(world, AHEAD, stranger, None, 0)
    blue = (WorldObject(id=7, colour="blue", x_m=5.0, y_m=0.0),)
    with pytest.raises(SimPerceptionError, match=r"objects\[0\] \(id 7\).*'blue'"):
        make_perception(World(objects=blue, perception=PerceptionSim(mode="sensors")),
                        blue, vessel, str(VESSEL_FILE), 0)


def _boat_with_tracker(tmp_path: Path, tracker_text: str) -> Path:
    """A copy of the IIVC boat whose perception file adds a ``tracker:`` section."""
    vessel = tmp_path / "boat.yaml"
    shutil.copy(VESSEL_FILE, vessel)
    (tmp_path / "perception").mkdir()
    settings = (ROOT / "vessels" / "perception" / "iivc_catamaran.yaml").read_text()
    (tmp_path / "perception" / "boat.yaml").write_text(settings + tracker_text,
                                                        encoding="utf-8")
    return vessel


def test_sim_and_onboard_build_their_trackers_from_the_vessels_settings(tmp_path: Path) -> None:
    vessel = _boat_with_tracker(
        tmp_path, "  tracker:\n    hold_s: 9.0\n    confirm_hits: 2\n    gate_sigmas: 2.5\n")
    boat = load_perception(vessel)[0].tracker_config()
    assert (boat.hold_s, boat.confirm_hits, boat.gate_sigmas) == (9.0, 2, 2.5)
    params = load_vessel(vessel)

    def tracker_of(mode: str, **world: Any) -> TrackerConfig:
        cfg = PerceptionSim(mode=mode, **world)  # type: ignore[arg-type]
        model = make_perception(World(objects=AHEAD, perception=cfg), AHEAD, params,
                                str(vessel), 0)
        return model.tracker.config  # type: ignore[attr-defined, no-any-return]

    onboard = PerceptionService(vessel)
    assert onboard.tracker.config == boat
    assert tracker_of("sensors") == boat and tracker_of("tracks") == boat
    # A world's track_hold_s (a test-world knob) wins over the boat's hold, and only it.
    held = replace(boat, hold_s=60.0)
    assert tracker_of("sensors", track_hold_s=60.0) == held
    assert tracker_of("tracks", track_hold_s=60.0) == held


class _Frames(RunRecorder):
    def __init__(self) -> None:
        self.shapes: set[tuple[str, tuple[int, ...]]] = set()
        self.last: TickRecord | None = None

    def tick(self, record: TickRecord) -> None:
        for name, frame in record.frames.items():
            self.shapes.add((name, frame.shape if name == "camera" else frame.shape[1:]))
        self.last = record


def test_task3_short_closed_loop_on_the_synthetic_sensors() -> None:
    ball = WorldObject(id=1, colour="yellow", x_m=42.0, y_m=-12.0)  # by the first lane
    world = load_world(ROOT / "worlds" / "task3_demo.yaml").model_copy(
        update={"objects": (ball,), "perception": PerceptionSim(mode="sensors")})
    recorder = _Frames()
    run = run_simulation(ROOT / "missions" / "task3_rescue.yaml", world=world,
                         vessel=VESSEL_FILE, seed=0, duration_s=40.0, recorder=recorder)
    assert recorder.shapes == {("camera", (720, 1280, 3)), ("lidar", (3,))}
    assert recorder.last is not None
    yellow = [t for t in recorder.last.tracks if t.confirmed and t.colour == "yellow"]
    assert yellow, "no confirmed yellow track at the end"
    assert min(math.hypot(t.x_m - ball.x_m, t.y_m - ball.y_m) for t in yellow) < 0.5
    assert "S4" in [t.dest for t in run.transitions]  # found, approached and circled
    assert run.perception == "sensors"


def _brute_force_ranges(lidar: SyntheticLidar, pose: LidarPose,
                        balls: list[BallTarget]) -> np.ndarray:
    """Every ray against every ball and the sea, the slow way (noise-free sensor)."""
    cfg = lidar.config
    el, az = lidar.ray_grid()
    dirs = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), -np.sin(el)], axis=1)
    r_level = rotation_rpy(pose.roll_rad, pose.pitch_rad, 0.0)
    dirs_l = dirs @ (r_level @ rotation_rpy(*cfg.mount_rpy_rad)).T
    lever = r_level @ np.asarray(cfg.lever_arm_m)
    dt = az / (2 * math.pi * cfg.rate_hz)
    heading = pose.heading_rad + pose.yaw_rate_rps * dt
    ch, sh = np.cos(heading), np.sin(heading)
    c0, s0 = math.cos(pose.heading_rad), math.sin(pose.heading_rad)
    dx, dy = pose.u_mps * dt, pose.v_mps * dt
    d_w = np.column_stack([ch * dirs_l[:, 0] - sh * dirs_l[:, 1],
                           sh * dirs_l[:, 0] + ch * dirs_l[:, 1], dirs_l[:, 2]])
    origin = np.column_stack([pose.x_m + c0 * dx - s0 * dy + ch * lever[0] - sh * lever[1],
                              pose.y_m + s0 * dx + c0 * dy + sh * lever[0] + ch * lever[1],
                              np.full(az.size, lever[2] - cfg.reference_height_m)])
    best = np.full(az.size, np.inf)
    with np.errstate(divide="ignore"):
        water = np.where(d_w[:, 2] > 1e-9, -origin[:, 2] / d_w[:, 2], np.inf)
    best = np.minimum(best, np.where(water <= cfg.water_max_range_m, water, np.inf))
    for ball in balls:
        radius = ball.diameter_m / 2
        oc = origin - [ball.x_m, ball.y_m, -ball.centre_height_fraction * radius]
        b = np.sum(d_w * oc, axis=1)
        disc = b * b - (np.sum(oc * oc, axis=1) - radius**2)
        with np.errstate(invalid="ignore"):
            t = np.where(disc >= 0, -b - np.sqrt(disc), np.inf)
        best = np.minimum(best, np.where(t > 0, t, np.inf))
    keep = np.isfinite(best) & (best >= cfg.min_range_m) & (best <= cfg.max_range_m)
    return np.sort(best[keep])


@pytest.mark.parametrize("pose", [
    LidarPose(),
    LidarPose(2.0, -1.0, 0.3, 0.06, -0.04, 2.0, 0.3, 0.6),
    LidarPose(0.0, 0.0, -3.0, -0.1, 0.08, 1.0, -0.2, -0.8),
])
def test_lidar_casting_balls_near_their_bearing_misses_no_hit(pose: LidarPose) -> None:
    lidar = SyntheticLidar(SyntheticLidarConfig(
        range_sigma_m=0.0, wave_sigma_m=0.0, dropout_prob=0.0, lever_arm_m=(0.4, -0.3, -1.2),
        mount_rpy_rad=(0.02, -0.05, 0.4)))
    rng = np.random.default_rng(0)
    balls = [BallTarget(pose.x_m + 8.0 * math.cos(b), pose.y_m + 8.0 * math.sin(b), 0.5, 1.0)
             for b in np.linspace(-math.pi, math.pi, 13)]  # all round, across azimuth 0
    balls += [BallTarget(pose.x_m + 1.5, pose.y_m, 0.5, 1.0),  # next to the sensor
              BallTarget(pose.x_m + 35.0, pose.y_m + 3.0, 1.0, 0.25)]
    scan = lidar.render(pose, balls, rng)
    assert (~scan.is_water).sum() > 300
    np.testing.assert_allclose(np.sort(scan.range_m), _brute_force_ranges(lidar, pose, balls),
                               atol=1e-9)
