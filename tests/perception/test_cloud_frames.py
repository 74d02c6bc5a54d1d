"""Point-cloud files in the tools' frame (REP 103) and in missionkit's own, read by detect.

Clouds are rendered by the synthetic lidar with the boat tilted +-3 deg (the files do
not say so) and written by Open3D in x forward, y left, z up or in the sensor frame;
read in the frame they were written in, every ball is found and nothing warns. Read in
the other frame, the sea is above the sensor and the water-plane warning says so.
"""

from __future__ import annotations

import json
import math
import re
import shutil
from pathlib import Path

import numpy as np
import open3d as o3d
import pytest

from missionkit.cli import main
from missionkit.cli.detect import _CLOUD_FRAMES, DEFAULT_MIN_CONFIDENCE
from missionkit.perception.config import load_perception
from missionkit.perception.lidar import LidarInputError, LidarPipeline, load_point_cloud
from missionkit.perception.lidar_config import CLOUD_FRAMES, LidarConfig
from missionkit.perception.lidar_files import CloudFileReader, water_plane_warning
from missionkit.sim.render_lidar import BallTarget, LidarPose, SyntheticLidar, SyntheticLidarConfig

ROOT = Path(__file__).resolve().parents[2]
RECORDED = ROOT / "tests" / "data" / "perception" / "recorded"
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
TRUTH = json.loads((RECORDED / "truth.json").read_text(encoding="utf-8"))
LIDAR = load_perception(VESSEL)[0].lidar
BALLS = [BallTarget(6.0, 1.5, 0.5, 1.0), BallTarget(9.0, -2.5, 0.5, 1.0),
         BallTarget(13.5, 3.0, 0.5, 1.0)]
#: Sensor frame (x forward, y right, z down) to x forward, y left, z up.
FRD_TO_FLU = np.array([1.0, -1.0, -1.0])


def _write(tmp_path: Path, frame: str, roll_deg: float, pitch_deg: float, suffix: str,
           seed: int) -> Path:
    lidar = SyntheticLidar(SyntheticLidarConfig(lever_arm_m=LIDAR.lever_arm_m,
                                                reference_height_m=LIDAR.reference_height_m))
    pose = LidarPose(roll_rad=math.radians(roll_deg), pitch_rad=math.radians(pitch_deg))
    points = lidar.render(pose, BALLS, np.random.default_rng(seed)).points_xyz
    if frame == "flu":
        points = points * FRD_TO_FLU
    path = tmp_path / f"{frame}_{roll_deg:+.0f}_{pitch_deg:+.0f}{suffix}"
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    assert o3d.io.write_point_cloud(str(path), cloud, write_ascii=False, compressed=True)
    return path


def _assert_balls(detections: tuple, balls: list[BallTarget], gate_m: float = 0.15) -> None:
    assert len(detections) == len(balls), [(d.x_body_m, d.y_body_m) for d in detections]
    for ball in balls:
        near = min(math.hypot(d.x_body_m - ball.x_m, d.y_body_m - ball.y_m) for d in detections)
        assert near < gate_m, (ball, near)


@pytest.mark.parametrize("frame", ["flu", "frd"])
@pytest.mark.parametrize(("roll_deg", "pitch_deg", "suffix"),
                         [(3.0, -3.0, ".pcd"), (-3.0, 3.0, ".ply"), (0.0, -3.0, ".ply"),
                          (3.0, 0.0, ".pcd")])
def test_cloud_read_in_its_frame_finds_every_ball_despite_an_unstated_tilt(
        tmp_path: Path, frame: str, roll_deg: float, pitch_deg: float, suffix: str) -> None:
    path = _write(tmp_path, frame, roll_deg, pitch_deg, suffix, seed=5)
    reader = CloudFileReader(LIDAR, frame, min_confidence=DEFAULT_MIN_CONFIDENCE)
    result, warning = reader.run(path)
    assert result.error is None and warning is None
    _assert_balls(result.detections, BALLS)
    assert reader.pipeline.last_stats is not None and reader.pipeline.last_stats.plane.refined


@pytest.mark.parametrize(("written", "read"), [("flu", "frd"), ("frd", "flu")])
def test_cloud_read_in_the_other_frame_is_caught_by_the_water_plane_warning(
        tmp_path: Path, written: str, read: str) -> None:
    path = _write(tmp_path, written, 3.0, -3.0, ".pcd", seed=6)
    result, warning = CloudFileReader(LIDAR, read).run(path)
    assert result.error is None and warning is not None
    assert warning.startswith("no water plane where the lidar mounting puts the sea "
                              "(level, 1.20 m below the sensor; ")
    # The sea, mirrored: level to within the tilt, 1.2 m above the sensor, not below.
    found = re.search(r"the plane most points lie on: normal \(([-+.\d]+), ([-+.\d]+), "
                      r"([-+.\d]+)\), offset ([-+.\d]+) m \(level frame, z down\), "
                      r"([.\d]+) m above the sensor, tilted ([.\d]+) deg$", warning)
    assert found is not None, warning
    normal, offset_m = [float(found[i]) for i in (1, 2, 3)], float(found[4])
    assert normal[2] == -1.0 and max(abs(normal[0]), abs(normal[1])) <= 0.06
    assert offset_m == pytest.approx(-2.4, abs=0.05)
    assert float(found[5]) == pytest.approx(1.2, abs=0.05) and float(found[6]) < 6.5


def test_recorded_fixtures_are_in_the_tools_frame() -> None:
    reader = CloudFileReader(LIDAR, min_confidence=DEFAULT_MIN_CONFIDENCE)
    assert reader.frame == "flu"  # the setting's default
    for name in ("scan_a.pcd", "scan_b.ply"):
        result, warning = reader.run(RECORDED / name)
        assert result.error is None and warning is None, name
        balls = [BallTarget(b["x_m"], b["y_m"]) for b in TRUTH[name]]
        _assert_balls(result.detections, balls, gate_m=0.1)
        # Drivers' z is up: the sea returns of the file are below z = 0, about 1.2 m down.
        raw = np.asarray(o3d.io.read_point_cloud(str(RECORDED / name)).points)
        assert raw[:, 2].min() > -1.3 and raw[:, 2].max() < -0.7
        _, warned = CloudFileReader(LIDAR, "frd").run(RECORDED / name)
        assert warned is not None and "1.20 m above the sensor" in warned, name


def test_frames_map_axes_exactly(tmp_path: Path) -> None:
    points = np.array([[1.0, 2.0, 3.0], [-4.5, 0.25, -7.0]])
    path = tmp_path / "p.ply"
    assert o3d.io.write_point_cloud(str(path), o3d.geometry.PointCloud(
        o3d.utility.Vector3dVector(points)))
    expected = {"flu": [[1.0, -2.0, -3.0], [-4.5, -0.25, 7.0]],
                "ros": [[1.0, -2.0, -3.0], [-4.5, -0.25, 7.0]],
                "frd": points.tolist(),
                "rfu": [[2.0, 1.0, -3.0], [0.25, -4.5, 7.0]]}
    assert set(expected) == set(CLOUD_FRAMES) == set(_CLOUD_FRAMES)
    for frame, want in expected.items():
        np.testing.assert_array_equal(load_point_cloud(path, frame), want)  # type: ignore[arg-type]
    np.testing.assert_array_equal(load_point_cloud(path), expected["flu"])
    with pytest.raises(LidarInputError, match="unknown cloud frame 'enu'"):
        load_point_cloud(path, "enu")  # type: ignore[arg-type]


def test_the_setting_leaves_the_in_memory_pipeline_alone() -> None:
    scan = SyntheticLidar().render(LidarPose(roll_rad=0.03), BALLS, np.random.default_rng(8))
    a = LidarPipeline(LidarConfig()).process(scan.points_xyz, 0.0, 0.03, 0.0)
    pipeline = LidarPipeline(LidarConfig(cloud_frame="frd"))
    assert pipeline.process(scan.points_xyz, 0.0, 0.03, 0.0) == a and a
    assert water_plane_warning(pipeline, scan.points_xyz, 0.03, 0.0) is None


def test_no_points_near_the_sea_and_no_plane_says_none_was_found() -> None:
    pipeline = LidarPipeline(LIDAR)
    points = np.random.default_rng(3).uniform(-10.0, 10.0, size=(400, 3))
    points[:, 2] = np.random.default_rng(4).uniform(-8.0, -3.0, size=400)  # all well above
    pipeline.process(points, 0.0)
    warning = water_plane_warning(pipeline, points)
    assert warning is not None and warning.endswith(", nor any other plane")


def _detect(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, list[dict], str]:
    code = main(["detect", *args])
    out, err = capsys.readouterr()
    return code, [json.loads(line) for line in out.splitlines() if line.strip()], err


def test_detect_warns_once_per_misread_file_and_the_flag_overrides_the_setting(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, records, err = _detect(capsys, str(RECORDED / "scan_a.pcd"), str(RECORDED / "scan_b.ply"),
                                 "--vessel", str(VESSEL), "--cloud-frame", "frd")
    assert code == 0 and "Traceback" not in err
    warnings = [line for line in err.splitlines() if line.startswith("missionkit detect: warning:")]
    assert len(warnings) == 2 and f"{RECORDED / 'scan_a.pcd'}: no water plane" in warnings[0]
    assert all("read as frd; another frame? see --cloud-frame" in w for w in warnings)
    assert all(r["confidence"] >= DEFAULT_MIN_CONFIDENCE for r in records)
    # The perception file's setting, and the flag over it.
    (tmp_path / "perception").mkdir()
    vessel = tmp_path / "boat.yaml"
    shutil.copy(VESSEL, vessel)
    text = (ROOT / "vessels" / "perception" / "iivc_catamaran.yaml").read_text(encoding="utf-8")
    (tmp_path / "perception" / "boat.yaml").write_text(
        text.replace("cloud_frame: flu", "cloud_frame: frd", 1), encoding="utf-8")
    _, _, err = _detect(capsys, str(RECORDED / "scan_b.ply"), "--vessel", str(vessel))
    assert "warning:" in err and "read as frd" in err
    code, records, err = _detect(capsys, str(RECORDED / "scan_b.ply"), "--vessel", str(vessel),
                                 "--cloud-frame", "flu")
    assert code == 0 and "warning" not in err and len(records) == 1


def test_min_confidence_filters_and_is_checked(capsys: pytest.CaptureFixture[str]) -> None:
    cloud = str(RECORDED / "scan_a.pcd")
    _, every, _ = _detect(capsys, cloud, "--cloud-frame", "frd", "--min-confidence", "0")
    _, kept, _ = _detect(capsys, cloud, "--cloud-frame", "frd")
    assert len(kept) < len(every)
    assert kept == [r for r in every if r["confidence"] >= DEFAULT_MIN_CONFIDENCE]
    for bad in ("1.5", "-0.1", "nan"):
        code, _, err = _detect(capsys, cloud, "--min-confidence", bad)
        assert code == 2 and "--min-confidence must be in [0, 1]" in err
