"""Point clouds read from files: their frame, the water-plane check, and `detect`'s reader.

A PCD or PLY file does not say which way its axes point. Lidar drivers and the
PCL/ROS tools write x forward, y left, z up (REP 103); the pipeline takes x
forward, y right, z down. :class:`CloudFileReader` reads each file in the frame
it is told (``LidarConfig.cloud_frame`` unless given, ``flu`` by default) with
:func:`missionkit.perception.lidar.load_point_cloud`, runs the pipeline, and
checks that a water plane was found near where the mounting puts the sea: a
cloud read in the wrong frame has its sea above the sensor, where no plane is
looked for, and its water rings then come out as obstacles.
:func:`water_plane_warning` says so in one line, naming the plane that was found
instead, or that none was.

Only files go through here: scans from the drivers and the simulator are in the
sensor frame already and go to :class:`LidarPipeline` directly.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from missionkit.perception.detect import FileResult, plot_cloud
from missionkit.perception.lidar import LidarInputError, LidarPipeline, load_point_cloud
from missionkit.perception.lidar_config import CloudFrame, LidarConfig
from missionkit.perception.lidar_geometry import WaterPlane, fit_plane_svd, ransac_plane

__all__ = ["CloudFileReader", "water_plane_warning"]

FloatArray = NDArray[np.float64]

#: Points the search for "the plane that was found instead" looks at, at most.
_SEARCH_POINTS = 5000
#: Hypotheses of that search (any tilt): a misread sea is most of the cloud.
_SEARCH_ITERATIONS = 200
#: The plane found instead must hold this share of the cropped points.
_SEARCH_MIN_SHARE = 0.1


def _describe(plane: WaterPlane, sensor_z_m: float) -> str:
    normal = ", ".join(f"{round(float(c), 2) + 0.0:+.2f}" for c in plane.normal)
    where = ""
    if plane.tilt_rad < math.radians(30.0):
        above = sensor_z_m - plane.z_at_origin_m()  # z is down: positive when above
        where = f", {abs(above):.2f} m {'above' if above > 0 else 'below'} the sensor"
    return (f"normal ({normal}), offset {plane.offset_m + 0.0:+.2f} m (level frame, z down)"
            f"{where}, tilted {math.degrees(plane.tilt_rad):.1f} deg")


def _dominant_plane(points: FloatArray, config: LidarConfig) -> WaterPlane | None:
    """The plane most points lie on, at any tilt and height, or None."""
    if points.shape[0] < 10:
        return None
    if points.shape[0] > _SEARCH_POINTS:
        pick = np.linspace(0, points.shape[0] - 1, _SEARCH_POINTS).astype(np.int64)
        points = points[pick]
    rng = np.random.default_rng(config.seed)
    raw = ransac_plane(points, config.ransac_distance_m, _SEARCH_ITERATIONS, rng)
    if raw is None:
        return None
    inliers = points[np.abs(raw.height_m(points)) <= config.ransac_distance_m]
    if inliers.shape[0] < max(10, _SEARCH_MIN_SHARE * points.shape[0]):
        return None
    return fit_plane_svd(inliers)


def water_plane_warning(
    pipeline: LidarPipeline, points: FloatArray, roll_rad: float = 0.0, pitch_rad: float = 0.0
) -> str | None:
    """One line when the last frame found no water plane near where the mounting puts it.

    Call it after ``pipeline.process(points, ...)`` with the same points and
    attitude. The pipeline then used its prior (level sea at
    ``reference_height_m``), which it does when its band around the expected sea
    held too few points or the plane fitted there was too tilted or too far off.

    Args:
        pipeline: The pipeline that has just processed ``points``.
        points: (N, 3) sensor-frame points of that frame.
        roll_rad: Roll passed to ``process``.
        pitch_rad: Pitch passed to ``process``.

    Returns:
        None when a water plane was found there; otherwise the warning, naming
        the plane most of the points lie on (level frame: normal, offset) or
        saying that there is none.
    """
    stats = pipeline.last_stats
    if stats is None or stats.plane.refined:
        return None
    cfg = pipeline.config
    finite = points[np.all(np.isfinite(points), axis=1)]
    level, origin = pipeline.to_level_frame(finite, roll_rad, pitch_rad)
    distance = np.linalg.norm(level - origin, axis=1)
    cropped = level[(distance >= cfg.min_range_m) & (distance <= cfg.max_range_m)]
    sensor_z = float(origin[2])
    expected = (f"no water plane where the lidar mounting puts the sea (level, "
                f"{cfg.reference_height_m - sensor_z:.2f} m below the sensor; "
                f"{stats.n_band} points near it)")
    found = _dominant_plane(cropped, cfg)
    if found is None:
        return f"{expected}, nor any other plane"
    return f"{expected}; the plane most points lie on: {_describe(found, sensor_z)}"


class CloudFileReader:
    """Reads point-cloud files in a stated frame and detects balls in them.

    Args:
        config: Lidar settings (mounting, pipeline); ``config.cloud_frame`` is the
            files' frame unless ``frame`` is given.
        frame: Axes of the files, overriding the setting (``flu``/``ros``, ``frd``,
            ``rfu``).
        roll_rad: Boat roll when the files were recorded.
        pitch_rad: Boat pitch when the files were recorded.
        min_confidence: Detections below this confidence are dropped.
        annotate_dir: Write a top-down plot of each cloud here when given.

    Attributes:
        frame: The frame files are read in.
        pipeline: The lidar pipeline (its ``last_stats`` describe the last file).
    """

    def __init__(
        self,
        config: LidarConfig,
        frame: CloudFrame | None = None,
        roll_rad: float = 0.0,
        pitch_rad: float = 0.0,
        min_confidence: float = 0.0,
        annotate_dir: Path | None = None,
    ) -> None:
        self.frame: CloudFrame = frame or config.cloud_frame
        self.pipeline = LidarPipeline(config)
        self.roll_rad = roll_rad
        self.pitch_rad = pitch_rad
        self.min_confidence = min_confidence
        self.annotate_dir = annotate_dir

    def run(self, path: Path) -> tuple[FileResult, str | None]:
        """Detections of one file and the water-plane warning, if any.

        A file that cannot be used gives a result with its one-line ``error``
        (never an exception), as :class:`RecordedPerception` does.
        """
        import open3d as o3d

        try:
            with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
                points = load_point_cloud(path, self.frame)
            detections = tuple(
                d for d in self.pipeline.process(points, 0.0, self.roll_rad, self.pitch_rad)
                if d.confidence >= self.min_confidence)
            warning = water_plane_warning(self.pipeline, points, self.roll_rad, self.pitch_rad)
        except (LidarInputError, OSError, ValueError) as exc:
            text = " ".join(str(exc).split()).removeprefix(f"{path}: ")
            if not isinstance(exc, LidarInputError):
                text = f"{type(exc).__name__}: {text}"
            return FileResult(path, "cloud", error=text), None
        if self.annotate_dir is None:
            return FileResult(path, "cloud", detections), warning
        self.annotate_dir.mkdir(parents=True, exist_ok=True)
        out = self.annotate_dir / f"{path.stem}_{path.suffix.lstrip('.').lower()}_detect.png"
        try:
            level, _ = self.pipeline.to_level_frame(
                points[np.all(np.isfinite(points), axis=1)], self.roll_rad, self.pitch_rad)
            plot_cloud(level, self.pipeline, detections, out, title=path.name)
        except ImportError as exc:
            return FileResult(path, "cloud", detections,
                              error=f"needs {exc.name or 'a module'} "
                              "(cloud annotations: pip install 'missionkit[plots]')"), warning
        return FileResult(path, "cloud", detections, annotated=out), warning
