"""Lidar ball detection with Open3D (paper section 3.3, Fig. 12).

Chain, per frame: sensor mounting and the INS roll/pitch put the points in the
level body frame (see `missionkit.perception.lidar_geometry`); non-finite
points are dropped; range crop; water removal: the attitude prior selects a
band of candidate points around the expected sea plane, RANSAC on (a subsample
of) that band finds the plane, a least-squares refit on its inliers refines it,
and every point is then classified against the refined plane (a RANSAC result
is only its best 3-point guess, whose inliers leave water behind); voxel
downsampling (Open3D) of what stands above the water; Euclidean clustering
(Open3D ``cluster_dbscan``, over its KD-tree, heights squashed so the scan
lines of one ball join); a ray-aligned box per cluster, a size filter, and the
ball centre from a sphere fit behind the visible surface
(`missionkit.perception.lidar_fit`).

The paper downsamples first. Here the crop and the water cut (cheap numpy) run
before the voxel grid: a voxel grid over a full 25-40k point scan costs about
5.6 ms on one core, more than the whole frame budget, while over the few
hundred points above the water it costs microseconds.

RANSAC runs in numpy from a generator seeded by the configuration, so the
same input gives the same detections. Open3D's ``segment_plane`` is available
(``ransac_backend="open3d"``) but is not repeatable even after
``open3d.utility.random.seed``: repeated calls on one cloud return different
planes.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import open3d as o3d
from numpy.typing import NDArray

from missionkit.perception.lidar_config import CloudFrame, LidarConfig
from missionkit.perception.lidar_fit import estimate_ball_centre
from missionkit.perception.lidar_geometry import (
    WaterPlane,
    cloud_frame_matrix,
    fit_plane_svd,
    plane_from_coefficients,
    ransac_plane,
    rotation_rpy,
)
from missionkit.perception.lidar_types import LidarCluster, LidarFrameStats
from missionkit.perception.types import Detection

__all__ = [
    "LidarCluster",
    "LidarConfig",
    "LidarFrameStats",
    "LidarInputError",
    "LidarPipeline",
    "load_point_cloud",
]

FloatArray = NDArray[np.float64]


class LidarInputError(ValueError):
    """Raised for a point array or point-cloud file the pipeline cannot use."""


def _as_points(points_xyz: object) -> FloatArray:
    try:
        points = np.asarray(points_xyz, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise LidarInputError(f"points_xyz: not a numeric array ({exc})") from exc
    if points.size == 0:
        return np.empty((0, 3))
    if points.ndim != 2 or points.shape[1] != 3:
        raise LidarInputError(f"points_xyz: expected shape (N, 3), got {points.shape}")
    return points


def load_point_cloud(path: str | Path, frame: CloudFrame = "flu") -> FloatArray:
    """Read a PCD/PLY/XYZ file with Open3D into an (N, 3) float64 sensor-frame array.

    Files carry no frame. Lidar drivers and the PCL/ROS tools write x forward,
    y left, z up (REP 103), hence the default; ``frd`` reads a file already in
    the sensor frame (x forward, y right, z down) unchanged.

    Args:
        path: File to read; the format follows the extension.
        frame: Axes of the file: ``flu``/``ros``, ``frd`` or ``rfu``
            (x right, y forward, z up).

    Returns:
        The points in the sensor frame (x forward, y right, z down).

    Raises:
        LidarInputError: If the file is missing, unreadable or holds no points,
            or the frame is unknown.
    """
    file = Path(path)
    try:
        to_sensor = cloud_frame_matrix(frame)
    except ValueError as exc:
        raise LidarInputError(f"{file}: {exc}") from None
    if not file.is_file():
        raise LidarInputError(f"{file}: no such point-cloud file")
    cloud = o3d.io.read_point_cloud(file)
    points = np.asarray(cloud.points, dtype=np.float64)
    if points.shape[0] == 0:
        raise LidarInputError(f"{file}: no points read (unsupported format or empty file)")
    # The axes only swap and change sign, so this is exact (no rounding).
    return np.ascontiguousarray(points @ to_sensor.T)


class LidarPipeline:
    """Point cloud to ball detections, one frame at a time.

    Args:
        config: Pipeline settings; defaults suit the paper's boat.

    Attributes:
        config: The settings in use.
        last_stats: Counts and clusters of the last processed frame.
    """

    def __init__(self, config: LidarConfig | None = None) -> None:
        self.config = config or LidarConfig()
        self.last_stats: LidarFrameStats | None = None
        cfg = self.config
        self._mount = rotation_rpy(cfg.mount_roll_rad, cfg.mount_pitch_rad, cfg.mount_yaw_rad)
        self._lever = np.asarray(cfg.lever_arm_m, dtype=np.float64)
        self._water_z = cfg.reference_height_m

    def to_level_frame(
        self, points: FloatArray, roll_rad: float, pitch_rad: float
    ) -> tuple[FloatArray, FloatArray]:
        """Rotate and shift sensor-frame points into the level frame.

        Args:
            points: (N, 3) finite points in the sensor frame.
            roll_rad: Boat roll from the INS.
            pitch_rad: Boat pitch from the INS.

        Returns:
            (points in the level frame, sensor origin in the level frame).
        """
        level = rotation_rpy(roll_rad, pitch_rad, 0.0)
        rotation = level @ self._mount
        origin = level @ self._lever
        return points @ rotation.T + origin, origin

    def _open3d_plane(self, band: FloatArray) -> WaterPlane | None:
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(band))
        o3d.utility.random.seed(self.config.seed)
        coefficients, _ = cloud.segment_plane(
            distance_threshold=self.config.ransac_distance_m,
            ransac_n=3,
            num_iterations=self.config.ransac_iterations,
        )
        return plane_from_coefficients(np.asarray(coefficients, dtype=np.float64))

    def _deskew(
        self,
        sensor: FloatArray,
        level: FloatArray,
        yaw_rate_rps: float,
        u_mps: float,
        v_mps: float,
    ) -> FloatArray:
        """Move points taken during the sweep into the level frame at the scan start.

        A point fired dt after the start is in the level frame of that instant;
        the boat has since turned by r dt and moved by (u dt, v dt), so
        p_start = Rz(r dt) p + (u dt, v dt, 0). Heights do not change, so the
        water cut done before this stays valid.
        """
        cfg = self.config
        azimuth = np.arctan2(sensor[:, 1], sensor[:, 0]) - cfg.scan_start_azimuth_rad
        dt = np.mod(azimuth, 2.0 * math.pi) / (2.0 * math.pi * cfg.scan_rate_hz)
        angle = yaw_rate_rps * dt
        c, s = np.cos(angle), np.sin(angle)
        x, y = level[:, 0], level[:, 1]
        return np.column_stack(
            [c * x - s * y + u_mps * dt, s * x + c * y + v_mps * dt, level[:, 2]]
        )

    def _water_plane(self, band: FloatArray) -> WaterPlane:
        cfg = self.config
        prior = WaterPlane.level(self._water_z)
        if band.shape[0] < 10:
            return prior
        if cfg.ransac_backend == "numpy":
            rng = np.random.default_rng(cfg.seed)
            raw = ransac_plane(
                band, cfg.ransac_distance_m, cfg.ransac_iterations, rng, cfg.max_plane_tilt_rad
            )
        else:
            raw = self._open3d_plane(band)
        if raw is None:
            return prior
        # RANSAC reports its best 3-point guess; refit on what it explains.
        inliers = band[np.abs(raw.height_m(band)) <= cfg.ransac_distance_m]
        refined = fit_plane_svd(inliers)
        if refined is None:
            return prior
        if refined.tilt_rad > cfg.max_plane_tilt_rad:
            return prior
        if abs(refined.z_at_origin_m() - self._water_z) > cfg.max_plane_offset_m:
            return prior
        # Wave spread from the median absolute deviation of the band (balls are few in it).
        residual = refined.height_m(band)
        near = np.abs(residual[np.abs(residual) <= cfg.water_band_m])
        sigma = 1.4826 * float(np.median(near)) if near.size else 0.0
        return replace(refined, sigma_m=sigma)

    def _cluster(
        self, points: FloatArray, origin: FloatArray, plane: WaterPlane
    ) -> tuple[int, list[LidarCluster]]:
        cfg = self.config
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        voxels = cloud.voxel_down_sample(cfg.voxel_size_m)
        centres = np.asarray(voxels.points, dtype=np.float64)
        if centres.shape[0] < cfg.cluster_min_points:
            return centres.shape[0], []
        if cfg.cluster_vertical_scale != 1.0:
            squashed = centres * np.array([1.0, 1.0, cfg.cluster_vertical_scale])
            voxels = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(squashed))
        labels = np.asarray(
            voxels.cluster_dbscan(cfg.cluster_tolerance_m, cfg.cluster_min_points, False)
        )
        clusters = []
        for label in range(int(labels.max(initial=-1)) + 1):
            members = centres[labels == label]
            if members.shape[0] == 0:
                continue
            clusters.append(self._describe(members, origin, plane))
        return centres.shape[0], clusters

    def _describe(self, members: FloatArray, origin: FloatArray, plane: WaterPlane) -> LidarCluster:
        cfg = self.config
        rel = members - origin
        centroid = rel.mean(axis=0)
        range_h = max(math.hypot(float(centroid[0]), float(centroid[1])), 1e-6)
        along = np.array([centroid[0], centroid[1]]) / range_h
        across = np.array([-along[1], along[0]])
        lateral = rel[:, :2] @ across
        radial = rel[:, :2] @ along
        heights = plane.height_m(members)
        spacing = max(range_h * cfg.azimuth_resolution_rad, cfg.voxel_size_m)
        lateral_extent = float(lateral.max() - lateral.min()) + spacing
        radial_extent = float(radial.max() - radial.min())
        height_extent = float(heights.max() - heights.min())
        size = max(lateral_extent, height_extent)
        accepted = (
            cfg.min_ball_size_m <= size <= cfg.max_ball_size_m
            and radial_extent <= cfg.max_ball_size_m
        )
        section_radius = 0.5 * min(lateral_extent, cfg.max_ball_size_m)
        radius = 0.5 * cfg.ball_diameter_m if cfg.ball_diameter_m else section_radius
        # Rejected clusters only need a rough centre (logs, live view): no fit.
        iterations = 4 if accepted else 0
        estimate = estimate_ball_centre(members, origin, radius, section_radius, iterations)
        return LidarCluster(
            n_voxels=int(members.shape[0]),
            box_min_m=members.min(axis=0),
            box_max_m=members.max(axis=0),
            lateral_extent_m=lateral_extent,
            radial_extent_m=radial_extent,
            height_extent_m=height_extent,
            centre_m=estimate.centre_m,
            fit_rms_m=estimate.rms_m,
            fitted=estimate.fitted,
            accepted=accepted,
        )

    def _detection(self, cluster: LidarCluster, t_s: float, wave_sigma_m: float) -> Detection:
        cfg = self.config
        x_m, y_m = float(cluster.centre_m[0]), float(cluster.centre_m[1])
        range_m = math.hypot(x_m, y_m)
        n = cluster.n_voxels
        sigma = math.sqrt(
            cfg.sigma_floor_m**2
            + (cfg.range_sigma_m**2 + cluster.fit_rms_m**2) / n
            + (range_m * cfg.azimuth_resolution_rad) ** 2 / (12.0 * n)
            # Push-back alone is a mean-geometry guess: a quarter of the section seen.
            + (0.0 if cluster.fitted else (0.25 * cluster.lateral_extent_m) ** 2)
            # Waves hide the lower part by a varying amount and move the sea cut.
            + wave_sigma_m**2
        )
        confidence = (1.0 - math.exp(-n / 4.0)) * math.exp(-((cluster.fit_rms_m / 0.1) ** 2))
        size = max(cluster.lateral_extent_m, cluster.height_extent_m)
        return Detection(
            t_s=t_s,
            source="lidar",
            colour=None,
            bearing_rad=math.atan2(y_m, x_m),
            range_m=range_m,
            x_body_m=x_m,
            y_body_m=y_m,
            size_m=size,
            sigma_m=sigma,
            confidence=float(min(1.0, max(0.0, confidence))),
        )

    def process(
        self,
        points_xyz: FloatArray,
        t_s: float,
        roll_rad: float = 0.0,
        pitch_rad: float = 0.0,
        yaw_rate_rps: float = 0.0,
        u_mps: float = 0.0,
        v_mps: float = 0.0,
    ) -> list[Detection]:
        """Detect balls in one frame.

        Args:
            points_xyz: (N, 3) points in the sensor frame (x along zero azimuth,
                y to its right, z down); NaN/inf rows are ignored.
            t_s: Time of the scan start (sensor azimuth ``scan_start_azimuth_rad``),
                carried into the detections.
            roll_rad: Boat roll from the INS at the frame time.
            pitch_rad: Boat pitch from the INS at the frame time.
            yaw_rate_rps: Yaw rate during the scan, for motion correction.
            u_mps: Surge speed over ground during the scan.
            v_mps: Sway speed over ground during the scan.

        Returns:
            Detections (source "lidar", colour None) sorted by range, in the
            level body frame at ``t_s`` relative to the reference point.

        Raises:
            LidarInputError: If the array is not (N, 3) numeric or a scalar is
                not finite.
        """
        scalars = {
            "t_s": t_s, "roll_rad": roll_rad, "pitch_rad": pitch_rad,
            "yaw_rate_rps": yaw_rate_rps, "u_mps": u_mps, "v_mps": v_mps,
        }  # fmt: skip
        bad = {k: v for k, v in scalars.items() if not math.isfinite(v)}
        if bad:
            raise LidarInputError(f"process: {bad} must be finite")
        cfg = self.config
        points = _as_points(points_xyz)
        n_input = points.shape[0]
        # NaN and inf rows fail the range comparisons, so the crop mask drops them
        # too; the big (N, 3) array is never copied, only indexed at the end.
        range2 = np.einsum("ij,ij->i", points, points)
        finite = np.isfinite(range2)
        n_finite = int(np.count_nonzero(finite))
        if n_finite < n_input:  # rare: drop NaN/inf rows once, so matmul sees none
            points, range2 = points[finite], range2[finite]
        in_range = (range2 >= cfg.min_range_m**2) & (range2 <= cfg.max_range_m**2)
        n_cropped = int(np.count_nonzero(in_range))
        level_rotation = rotation_rpy(roll_rad, pitch_rad, 0.0)
        rotation = level_rotation @ self._mount
        origin = level_rotation @ self._lever

        # Only the depth coordinate is needed for the prior water band.
        prior_height = (self._water_z - origin[2]) - points @ rotation[2]
        band_limit = cfg.water_band_m + np.sqrt(range2) * math.tan(cfg.attitude_sigma_rad)
        band_index = np.flatnonzero(in_range & (np.abs(prior_height) <= band_limit))
        n_band = int(band_index.size)
        if band_index.size > cfg.ransac_max_points:
            pick = np.linspace(0, band_index.size - 1, cfg.ransac_max_points).astype(np.int64)
            band_index = band_index[pick]
        plane = self._water_plane(points[band_index] @ rotation.T + origin)
        # Height above the plane straight from sensor coordinates: n.(R p + o) + d.
        height = points @ (rotation.T @ plane.normal) + (plane.normal @ origin + plane.offset_m)
        clearance = max(cfg.water_clearance_m, cfg.water_sigma_factor * plane.sigma_m)
        above = np.flatnonzero(in_range & (height > clearance))
        obstacles = points[above] @ rotation.T + origin
        if yaw_rate_rps or u_mps or v_mps:
            obstacles = self._deskew(points[above], obstacles, yaw_rate_rps, u_mps, v_mps)

        n_voxels, clusters = 0, list[LidarCluster]()
        if obstacles.shape[0] >= cfg.cluster_min_points:
            n_voxels, clusters = self._cluster(obstacles, origin, plane)
        self.last_stats = LidarFrameStats(
            n_input=n_input,
            n_finite=n_finite,
            n_cropped=n_cropped,
            n_band=n_band,
            n_obstacle=obstacles.shape[0],
            n_voxels=n_voxels,
            plane=plane,
            clusters=tuple(clusters),
        )
        detections = [self._detection(c, t_s, plane.sigma_m) for c in clusters if c.accepted]
        detections.sort(key=lambda d: (d.range_m, d.bearing_rad))
        return detections
