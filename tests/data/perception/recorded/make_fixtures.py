"""Regenerate the recorded-data fixtures of tests/perception/test_detect*.py.

Usage (from the repository root):
    .venv/bin/python tests/data/perception/recorded/make_fixtures.py

Renders, with the mounting of vessels/perception/iivc_catamaran.yaml, two camera
frames (a noiseless PNG and a noisy JPEG, 960 x 540) and two lidar scans (binary
PCD and PLY, forward half only to stay small), and writes truth.json: every ball's
body-frame position and range per file. Seeds: 11 (camera), 12 and 13 (lidar).

The scans are rendered by missionkit's synthetic lidar (they were never recorded by
a device) and written, as lidar drivers and the PCL/ROS tools write their files, in
x forward, y left, z up (REP 103, ``missionkit detect``'s default ``--cloud-frame flu``):
the renderer's sensor frame (x forward, y right, z down) with y and z negated.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import cv2
import numpy as np
import open3d as o3d

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[3]
sys.path.insert(0, str(ROOT))

from missionkit.guidance.state import NavState  # noqa: E402
from missionkit.perception.config import load_perception  # noqa: E402
from missionkit.sim.render_camera import Ball, CameraRenderer, SceneConfig  # noqa: E402
from missionkit.sim.render_lidar import (  # noqa: E402
    BallTarget,
    LidarPose,
    SyntheticLidar,
    SyntheticLidarConfig,
)

CAMERA_SCENES = {
    "frame_a.png": ([Ball(9.0, 1.5, "yellow"), Ball(14.0, -3.0, "red")],
                    SceneConfig(noise_sigma=0.0, wave_streaks=20)),
    "frame_b.jpg": ([Ball(7.0, -1.0, "green"), Ball(18.0, 4.0, "black")],
                    SceneConfig(noise_sigma=2.0)),
}
LIDAR_SCENES = {
    "scan_a.pcd": [BallTarget(8.0, 2.0, 0.5, 1.0), BallTarget(13.0, -4.0, 0.5, 1.0)],
    "scan_b.ply": [BallTarget(6.0, -1.5, 0.5, 1.0)],
}

#: Sensor frame (x forward, y right, z down) to the files' x forward, y left, z up.
FRD_TO_FLU = np.array([1.0, -1.0, -1.0])


def main() -> None:
    config, _ = load_perception(ROOT / "vessels" / "iivc_catamaran.yaml")
    truth: dict[str, list[dict[str, float | str]]] = {}
    camera = config.camera.camera_model(ROOT, (960, 540))
    renderer = CameraRenderer(camera, config.camera.mounting(), np.random.default_rng(11))
    pose = NavState(0.0, 0.0, 0.0, 0.0)
    for name, (balls, scene) in CAMERA_SCENES.items():
        frame = renderer.render(pose, balls, scene)
        params = [cv2.IMWRITE_JPEG_QUALITY, 92] if name.endswith(".jpg") else []
        cv2.imwrite(str(HERE / name), frame.image_bgr, params)
        truth[name] = [{"colour": t.ball.colour, "x_m": round(t.x_body_m, 4),
                        "y_m": round(t.y_body_m, 4), "range_m": round(t.range_m, 4)}
                       for t in frame.truth]
    lid = config.lidar
    lidar = SyntheticLidar(SyntheticLidarConfig(lever_arm_m=lid.lever_arm_m,
                                                reference_height_m=lid.reference_height_m))
    for seed, (name, balls) in enumerate(LIDAR_SCENES.items(), start=12):
        scan = lidar.render(LidarPose(), balls, np.random.default_rng(seed))
        points = scan.points_xyz[scan.points_xyz[:, 0] > 0.0] * FRD_TO_FLU
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        o3d.io.write_point_cloud(str(HERE / name), cloud, write_ascii=False, compressed=True)
        truth[name] = [{"colour": "", "x_m": b.x_m, "y_m": b.y_m,
                        "range_m": round(math.hypot(b.x_m, b.y_m), 4)} for b in balls]
    (HERE / "truth.json").write_text(json.dumps(truth, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
