"""Settings of the lidar pipeline (`missionkit.perception.lidar`), one typed model.

Frames: sensor x along its zero azimuth, y to its right, z down; body x forward,
y starboard, z down; lengths in metres, angles in radians. Point-cloud files are
in the axes ``cloud_frame`` names (by default those of the drivers and tools of
ROS, REP 103: x forward, y left, z up) and are turned into the sensor frame when
read; points handed to the pipeline in memory are always in the sensor frame.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

__all__ = ["CLOUD_FRAMES", "CloudFrame", "LidarConfig"]

#: Axes of a point-cloud file, by name (``load_point_cloud``, ``missionkit detect``).
CloudFrame = Literal["flu", "ros", "frd", "rfu"]

#: What each name means; ``ros`` is another name for ``flu``.
CLOUD_FRAMES: dict[str, str] = {
    "flu": "x forward, y left, z up (REP 103: ROS drivers, PCL, Open3D tools)",
    "ros": "same as flu",
    "frd": "x forward, y right, z down (missionkit's sensor frame)",
    "rfu": "x right, y forward, z up (the Velodyne manual's sensor frame)",
}


class LidarConfig(BaseModel):
    """Lidar pipeline settings. Frames: body x forward, y starboard, z down."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    lever_arm_m: tuple[float, float, float] = Field(
        default=(0.0, 0.0, -1.2),
        description="Sensor origin from the reference point, body frame, z down.",
    )
    mount_roll_rad: float = Field(default=0.0, description="Sensor head roll relative to the body.")
    mount_pitch_rad: float = Field(
        default=0.0, description="Sensor head pitch relative to the body."
    )
    mount_yaw_rad: float = Field(
        default=0.0, description="Sensor zero azimuth relative to the bow."
    )
    reference_height_m: float = Field(
        default=0.0, description="Height of the reference point above the calm water line."
    )
    min_range_m: float = Field(
        default=1.0, ge=0.0, description="Closer returns are dropped (own hull)."
    )
    max_range_m: float = Field(default=40.0, gt=0.0, description="Farther returns are dropped.")
    water_band_m: float = Field(
        default=0.3, gt=0.0, description="Half-height of the prior water band at zero range."
    )
    attitude_sigma_rad: float = Field(
        default=0.02,
        ge=0.0,
        description="INS roll/pitch error the band allows for, grows with range.",
    )
    ransac_distance_m: float = Field(default=0.08, gt=0.0, description="RANSAC inlier distance.")
    ransac_backend: Literal["numpy", "open3d"] = Field(
        default="numpy",
        description="numpy: seeded, vectorised, deterministic; open3d: segment_plane, which "
        "is not repeatable even after open3d.utility.random.seed.",
    )
    ransac_iterations: int = Field(default=30, ge=1, description="RANSAC hypotheses.")
    ransac_max_points: int = Field(default=1500, ge=10, description="Band points handed to RANSAC.")
    max_plane_tilt_rad: float = Field(
        default=0.1, gt=0.0, description="Refined plane rejected beyond this tilt from level."
    )
    max_plane_offset_m: float = Field(
        default=0.5, gt=0.0, description="Refined plane rejected beyond this height from the prior."
    )
    water_clearance_m: float = Field(
        default=0.1, ge=0.0, description="Points lower than this above the plane count as water."
    )
    water_sigma_factor: float = Field(
        default=4.0,
        ge=0.0,
        description="The clearance grows to this many times the measured spread of the sea's "
        "heights (waves), when that exceeds water_clearance_m.",
    )
    voxel_size_m: float = Field(default=0.1, gt=0.0, description="Voxel grid edge.")
    cluster_tolerance_m: float = Field(
        default=0.4, gt=0.0, description="Euclidean clustering distance."
    )
    cluster_vertical_scale: float = Field(
        default=0.5,
        gt=0.0,
        le=1.0,
        description="Heights are scaled by this before clustering: scan lines of one ball "
        "are ~1.7 deg apart, 0.4 m at 13 m, wider than the horizontal tolerance.",
    )
    cluster_min_points: int = Field(default=3, ge=1, description="Smallest cluster, in voxels.")
    min_ball_size_m: float = Field(default=0.3, gt=0.0, description="Smallest accepted extent.")
    max_ball_size_m: float = Field(default=1.2, gt=0.0, description="Largest accepted extent.")
    ball_diameter_m: float | None = Field(
        default=None, gt=0.0, description="Known ball diameter for the centre fit; None: estimated."
    )
    azimuth_resolution_rad: float = Field(
        default=math.radians(0.2),
        gt=0.0,
        description="Sensor azimuth step, for extent corrections.",
    )
    scan_rate_hz: float = Field(
        default=10.0, gt=0.0, description="Revolutions per second, for motion correction."
    )
    scan_start_azimuth_rad: float = Field(
        default=0.0,
        description="Sensor azimuth where a scan starts (the driver's wrap), clockwise rotation.",
    )
    range_sigma_m: float = Field(
        default=0.02, ge=0.0, description="Sensor range noise, for sigma_m."
    )
    sigma_floor_m: float = Field(
        default=0.015, ge=0.0, description="Smallest sigma_m reported (one axis)."
    )
    seed: int = Field(
        default=0, ge=0, description="Seed of the RANSAC generator (numpy, or Open3D's)."
    )
    cloud_frame: CloudFrame = Field(
        default="flu",
        description="Axes of point-cloud files read from disk (missionkit detect): flu/ros "
        "(x forward, y left, z up, REP 103), frd (the sensor frame), rfu (x right, y forward, "
        "z up); points given in memory are always the sensor frame.",
    )

    @model_validator(mode="after")
    def _check_ranges(self) -> LidarConfig:
        if self.min_range_m >= self.max_range_m:
            raise ValueError(
                f"min_range_m ({self.min_range_m}) must be below max_range_m ({self.max_range_m})"
            )
        if self.min_ball_size_m >= self.max_ball_size_m:
            raise ValueError(
                f"min_ball_size_m ({self.min_ball_size_m}) must be below "
                f"max_ball_size_m ({self.max_ball_size_m})"
            )
        return self
