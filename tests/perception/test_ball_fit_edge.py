"""A candidate cone at the image's side edge that reaches behind the camera: its samples
there are outside the image, not an error (task3_sensors, seed 0: a black ball cut by the
left edge raised CameraError from the projection and the frame was lost)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from missionkit.perception.ball_fit import BlobPixels
from missionkit.perception.config import load_perception
from missionkit.perception.vision import BallDetector


def test_support_of_a_cone_reaching_behind_the_camera() -> None:
    cfg, _ = load_perception(Path("vessels/perception/iivc_catamaran.yaml"))
    camera = cfg.camera.camera_model(Path("vessels"), (1280, 720))
    detector = BallDetector(camera, cfg.vision_config(), cfg.camera.mounting())
    fitter = detector._fitter
    # A cone 0.3 rad wide whose axis points almost sideways (z forward in the camera).
    axis = np.array([[0.999, 0.0, 0.045]])
    axis /= np.linalg.norm(axis)
    blob = BlobPixels(np.full((40, 40), 255, np.uint8), 0, 340)
    support, visible, px, _hits = fitter._support(axis, np.array([0.3]), blob, 0.001)
    assert 0.0 <= visible[0] < 1.0  # part of the disc is behind the camera: not visible
    assert np.isfinite(support).all() and px.shape[0] == 1
