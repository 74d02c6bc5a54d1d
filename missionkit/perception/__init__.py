"""Perception: camera ball detection (OpenCV), lidar clustering (Open3D), fusion, tracking.

:class:`PerceptionChain` runs one tick of fusion, placement and tracking with a
boat's settings (:func:`load_perception`, its ``tracker:`` section), onboard and in
the simulator alike.

Names are imported on first use, so that importing the package (for its types)
does not pull in OpenCV or Open3D: ``from missionkit.perception import
BallDetector`` imports OpenCV then, ``LidarPipeline`` Open3D.
"""

from __future__ import annotations

from missionkit._lazy import lazy_getattr

from .types import Detection, Source, TrackedObject

_LAZY = {
    "CameraModel": "camera",
    "CameraMounting": "camera",
    "BallDetector": "vision",
    "VisionConfig": "colours",
    "ColourSpec": "colours",
    "HsvRange": "colours",
    "calibrate_from_images": "calibration",
    "write_calibration": "calibration",
    "LidarPipeline": "lidar",
    "LidarConfig": "lidar_config",
    "LidarInputError": "lidar",
    "load_point_cloud": "lidar",
    "fuse": "fusion",
    "to_local": "fusion",
    "interpolate_nav": "fusion",
    "FusionConfig": "fusion",
    "FusionError": "fusion",
    "LocalDetection": "fusion",
    "Tracker": "tracking",
    "TrackerConfig": "tracking",
    "TrackerError": "tracking",
    "RadarTarget": "radar",
    "RadarFrame": "radar",
    "RadarConfig": "radar",
    "radar_detections": "radar",
    "PerceptionChain": "chain",
    "PerceptionConfig": "config",
    "TrackerSettings": "config",
    "load_perception": "config",
    "RecordedPerception": "detect",
}

__all__ = ["Detection", "Source", "TrackedObject", *sorted(_LAZY)]


__getattr__ = lazy_getattr(__name__, _LAZY, globals())
