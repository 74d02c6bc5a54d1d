"""Lidar pipeline on synthetic scans: detection, accuracy, water, attitude, input errors."""

from __future__ import annotations

import math

import numpy as np
import open3d as o3d
import pydantic
import pytest

from missionkit.perception.lidar import (
    LidarConfig,
    LidarInputError,
    LidarPipeline,
    load_point_cloud,
)
from missionkit.sim.render_lidar import (
    BallTarget,
    LidarPose,
    SyntheticLidar,
    SyntheticLidarConfig,
)


def _random_balls(rng: np.random.Generator, count: int) -> list[BallTarget]:
    balls: list[BallTarget] = []
    while len(balls) < count:
        range_m = rng.uniform(5.0, 30.0)
        bearing = rng.uniform(-math.pi, math.pi)
        ball = BallTarget(range_m * math.cos(bearing), range_m * math.sin(bearing), 1.0)
        if all(math.hypot(ball.x_m - b.x_m, ball.y_m - b.y_m) > 3.0 for b in balls):
            balls.append(ball)
    return balls


def _match(detections: list, balls: list[BallTarget], gate_m: float = 1.0):
    errors: dict[int, float] = {}
    false_positives = 0
    for det in detections:
        dists = [math.hypot(det.x_body_m - b.x_m, det.y_body_m - b.y_m) for b in balls]
        i = int(np.argmin(dists))
        if dists[i] <= gate_m and i not in errors:
            errors[i] = dists[i]
        else:
            false_positives += 1
    return errors, false_positives


@pytest.fixture(scope="module")
def pipeline() -> LidarPipeline:
    return LidarPipeline()


def test_balls_within_20m_found_with_small_position_error(pipeline: LidarPipeline) -> None:
    lidar = SyntheticLidar()
    all_errors: list[float] = []
    false_positives = 0
    n_scans = 4
    for seed in range(n_scans):
        rng = np.random.default_rng(100 + seed)
        balls = _random_balls(rng, 6)
        pose = LidarPose(roll_rad=rng.normal(0, 0.03), pitch_rad=rng.normal(0, 0.03))
        scan = lidar.render(pose, balls, rng)
        assert 20_000 <= scan.points_xyz.shape[0] <= 40_000
        dets = pipeline.process(scan.points_xyz, 1.5, pose.roll_rad, pose.pitch_rad)
        errors, fp = _match(dets, balls)
        false_positives += fp
        for i, ball in enumerate(balls):
            if math.hypot(ball.x_m, ball.y_m) <= 20.0:
                assert i in errors, f"seed {seed}: ball {ball} within 20 m not found"
        all_errors.extend(errors.values())
        for det in dets:
            assert det.source == "lidar" and det.colour is None and det.t_s == 1.5
            assert 0.0 < det.sigma_m < 0.5 and 0.0 <= det.confidence <= 1.0
            assert det.range_m == pytest.approx(math.hypot(det.x_body_m, det.y_body_m))
            assert det.bearing_rad == pytest.approx(math.atan2(det.y_body_m, det.x_body_m))
    assert np.median(all_errors) <= 0.1
    assert max(all_errors) <= 0.4
    assert false_positives / n_scans <= 0.3


def test_centre_is_better_than_the_visible_surface(pipeline: LidarPipeline) -> None:
    ball = BallTarget(8.0, 0.0, 1.0)
    scan = SyntheticLidar().render(LidarPose(), [ball], np.random.default_rng(3))
    (det,) = pipeline.process(scan.points_xyz, 0.0)
    # The surface facing the sensor is ~0.4 m nearer; the estimate must not sit there.
    assert abs(det.x_body_m - 8.0) < 0.08
    assert abs(det.y_body_m) < 0.05
    assert 0.7 <= det.size_m <= 1.2


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_all_water_gives_no_detection(pipeline: LidarPipeline, seed: int) -> None:
    rng = np.random.default_rng(seed)
    pose = LidarPose(roll_rad=0.05 * (seed - 1), pitch_rad=0.04)
    wave_m = 0.02 + 0.015 * seed  # up to 5 cm: the clearance must follow the sea
    config = SyntheticLidarConfig(wave_sigma_m=wave_m)
    scan = SyntheticLidar(config).render(pose, [], rng)
    assert pipeline.process(scan.points_xyz, 0.0, pose.roll_rad, pose.pitch_rad) == []
    stats = pipeline.last_stats
    assert stats is not None and stats.plane.refined
    assert stats.plane.sigma_m == pytest.approx(wave_m, rel=0.3)
    assert stats.clusters == ()
    assert stats.n_obstacle <= 0.002 * stats.n_cropped  # isolated wave tops only


def test_empty_and_nan_clouds(pipeline: LidarPipeline) -> None:
    assert pipeline.process(np.empty((0, 3)), 0.0) == []
    assert pipeline.process([], 0.0) == []
    assert pipeline.process(np.full((50, 3), np.nan), 0.0) == []

    scan = SyntheticLidar().render(LidarPose(), [BallTarget(10.0, 4.0)], np.random.default_rng(5))
    clean = pipeline.process(scan.points_xyz, 0.0)
    dirty = np.vstack([scan.points_xyz, np.full((100, 3), np.nan), [[np.inf, 0.0, 1.0]]])
    dirty[::7, 1] = np.nan
    got = pipeline.process(dirty, 0.0)
    assert pipeline.last_stats is not None
    assert pipeline.last_stats.n_finite == int(np.isfinite(dirty).all(axis=1).sum())
    assert len(clean) == len(got) == 1
    assert got[0].x_body_m == pytest.approx(clean[0].x_body_m, abs=0.1)


def test_bad_input_raises_module_error(pipeline: LidarPipeline) -> None:
    with pytest.raises(LidarInputError, match=r"\(N, 3\)"):
        pipeline.process(np.zeros((10, 2)), 0.0)
    with pytest.raises(LidarInputError, match="numeric"):
        pipeline.process([["a", "b", "c"]], 0.0)
    with pytest.raises(LidarInputError, match="roll_rad"):
        pipeline.process(np.zeros((3, 3)), 0.0, roll_rad=math.nan)
    with pytest.raises(pydantic.ValidationError):
        LidarConfig(min_range_m=50.0, max_range_m=40.0)
    with pytest.raises(pydantic.ValidationError):
        LidarConfig(voxel_size_m=-1.0)


def test_two_balls_resolved_when_apart_merged_when_touching(pipeline: LidarPipeline) -> None:
    rng = np.random.default_rng(11)
    # Surfaces 1.0 m apart, more than the 0.4 m cluster tolerance: two balls.
    apart = [BallTarget(10.0, -1.0, 1.0), BallTarget(10.0, 1.0, 1.0)]
    dets = pipeline.process(SyntheticLidar().render(LidarPose(), apart, rng).points_xyz, 0.0)
    errors, fp = _match(dets, apart, gate_m=0.3)
    assert len(errors) == 2 and fp == 0
    # Touching balls make one cluster (documented): never two balls, never a wrong pair.
    touching = [BallTarget(10.0, -0.5, 1.0), BallTarget(10.0, 0.5, 1.0)]
    dets = pipeline.process(SyntheticLidar().render(LidarPose(), touching, rng).points_xyz, 0.0)
    assert len(dets) <= 1
    assert pipeline.last_stats is not None and len(pipeline.last_stats.clusters) == 1


def test_roll_and_pitch_are_applied() -> None:
    pose = LidarPose(roll_rad=0.12, pitch_rad=-0.09)
    balls = [BallTarget(9.0, 3.0), BallTarget(-6.0, -7.0)]
    scan = SyntheticLidar().render(pose, balls, np.random.default_rng(21))
    pipeline = LidarPipeline()
    dets = pipeline.process(scan.points_xyz, 0.0, pose.roll_rad, pose.pitch_rad)
    stats = pipeline.last_stats
    assert stats is not None and stats.plane.refined and stats.plane.tilt_rad < 0.01
    errors, fp = _match(dets, balls, gate_m=0.3)
    assert len(errors) == 2 and fp == 0
    # Ignoring the attitude, the tilted sea is not removed: water shows up as clutter.
    pipeline.process(scan.points_xyz, 0.0, 0.0, 0.0)
    assert pipeline.last_stats is not None
    assert pipeline.last_stats.n_obstacle > 20 * stats.n_obstacle


def test_mounting_lever_arm_and_tilt() -> None:
    lever = (1.5, 0.4, -1.6)
    mount = (0.0, -0.05, 0.3)
    sim = SyntheticLidarConfig(lever_arm_m=lever, mount_rpy_rad=mount, reference_height_m=0.2)
    config = LidarConfig(
        lever_arm_m=lever,
        mount_roll_rad=mount[0],
        mount_pitch_rad=mount[1],
        mount_yaw_rad=mount[2],
        reference_height_m=0.2,
    )
    balls = [BallTarget(12.0, -2.0), BallTarget(4.0, 6.0)]
    scan = SyntheticLidar(sim).render(LidarPose(), balls, np.random.default_rng(8))
    dets = LidarPipeline(config).process(scan.points_xyz, 0.0)
    errors, fp = _match(dets, balls, gate_m=0.3)
    assert len(errors) == 2 and fp == 0


def test_same_input_same_output() -> None:
    rng = np.random.default_rng(31)
    balls = _random_balls(rng, 5)
    scan = SyntheticLidar().render(LidarPose(roll_rad=0.03), balls, rng)
    first = LidarPipeline().process(scan.points_xyz, 2.0, 0.03, 0.0)
    pipeline = LidarPipeline()
    second = pipeline.process(scan.points_xyz, 2.0, 0.03, 0.0)
    third = pipeline.process(scan.points_xyz, 2.0, 0.03, 0.0)
    assert first and first == second == third


def test_load_pcd_written_by_open3d(tmp_path) -> None:
    points = np.random.default_rng(4).normal(size=(500, 3))
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    path = tmp_path / "frame.pcd"
    assert o3d.io.write_point_cloud(str(path), cloud)
    # Written in the sensor frame, so read as such; the default frame is REP 103's.
    loaded = load_point_cloud(path, "frd")
    assert loaded.shape == (500, 3) and loaded.dtype == np.float64
    np.testing.assert_allclose(loaded, points, atol=1e-5)
    np.testing.assert_allclose(load_point_cloud(path), points * [1.0, -1.0, -1.0], atol=1e-5)
    with pytest.raises(LidarInputError, match="no such"):
        load_point_cloud(tmp_path / "missing.pcd")
    bad = tmp_path / "bad.pcd"
    bad.write_text("not a point cloud\n")
    with pytest.raises(LidarInputError, match="no points"):
        load_point_cloud(bad)


def test_to_level_frame_applies_mount_then_attitude() -> None:
    config = LidarConfig(lever_arm_m=(1.0, 0.0, -1.0), mount_yaw_rad=math.pi / 2)
    pipeline = LidarPipeline(config)
    # Sensor x points to starboard (yaw 90 deg): a point 2 m along it is at y = +2 m.
    level, origin = pipeline.to_level_frame(np.array([[2.0, 0.0, 0.0]]), 0.0, 0.0)
    np.testing.assert_allclose(level, [[1.0, 2.0, -1.0]], atol=1e-12)
    np.testing.assert_allclose(origin, [1.0, 0.0, -1.0], atol=1e-12)
    # Bow up 0.1 rad: the sensor, 1 m forward and 1 m up, rises by sin(0.1) and moves aft.
    _, pitched = pipeline.to_level_frame(np.zeros((1, 3)), 0.0, 0.1)
    np.testing.assert_allclose(
        pitched, [math.cos(0.1) - math.sin(0.1), 0.0, -math.sin(0.1) - math.cos(0.1)], atol=1e-12
    )


def test_load_ply(tmp_path) -> None:
    points = np.random.default_rng(9).uniform(-5, 5, size=(200, 3))
    path = tmp_path / "frame.ply"
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    assert o3d.io.write_point_cloud(str(path), cloud)
    np.testing.assert_allclose(load_point_cloud(str(path), "frd"), points, atol=1e-6)


def test_motion_during_the_sweep_is_corrected() -> None:
    # Pivoting at 20 deg/s and 2 m/s: a ball fired 0.09 s into the scan is 0.4 m off.
    ball = BallTarget(15.0 * math.cos(-0.5), 15.0 * math.sin(-0.5))
    pose = LidarPose(u_mps=2.0, yaw_rate_rps=0.35)
    scan = SyntheticLidar().render(pose, [ball], np.random.default_rng(1))
    pipeline = LidarPipeline()
    (raw,) = pipeline.process(scan.points_xyz, 0.0)
    (fixed,) = pipeline.process(scan.points_xyz, 0.0, yaw_rate_rps=0.35, u_mps=2.0)
    assert math.hypot(raw.x_body_m - ball.x_m, raw.y_body_m - ball.y_m) > 0.4
    assert math.hypot(fixed.x_body_m - ball.x_m, fixed.y_body_m - ball.y_m) < 0.05
    with pytest.raises(LidarInputError, match="yaw_rate_rps"):
        pipeline.process(scan.points_xyz, 0.0, yaw_rate_rps=math.inf)
