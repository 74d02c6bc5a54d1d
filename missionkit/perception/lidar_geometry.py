"""Frames and planes for the lidar pipeline (numpy only, no Open3D).

Level frame: origin at the boat's navigation reference point, x forward and y
to starboard in the horizontal plane (the heading is kept, roll and pitch are
removed), z down. The calm water surface is the plane z = reference_height_m.

Planes are kept as an upward unit normal ``n`` and offset ``d`` such that
``n @ p + d`` is the height of ``p`` above the plane (positive up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "WaterPlane",
    "cloud_frame_matrix",
    "fit_plane_svd",
    "plane_from_coefficients",
    "ransac_plane",
    "rotation_rpy",
]

FloatArray = NDArray[np.float64]


def rotation_rpy(roll_rad: float, pitch_rad: float, yaw_rad: float) -> FloatArray:
    """Rotation from a body frame to its parent, ZYX Euler angles (Fossen).

    Args:
        roll_rad: About x, positive starboard side down.
        pitch_rad: About y, positive bow up.
        yaw_rad: About z, clockwise seen from above.

    Returns:
        3x3 matrix R with v_parent = R @ v_body.
    """
    cr, sr = math.cos(roll_rad), math.sin(roll_rad)
    cp, sp = math.cos(pitch_rad), math.sin(pitch_rad)
    cy, sy = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


#: Rotation taking a file's axes to the sensor frame (x forward, y right, z down).
_CLOUD_AXES = {
    "flu": ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0)),
    "frd": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "rfu": ((0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0)),
}
_CLOUD_ALIASES = {"ros": "flu"}


def cloud_frame_matrix(frame: str) -> FloatArray:
    """Rotation R with p_sensor = R @ p_file for a named file frame.

    Args:
        frame: ``flu`` (or ``ros``): x forward, y left, z up; ``frd``: the sensor
            frame itself; ``rfu``: x right, y forward, z up.

    Raises:
        ValueError: For another name.
    """
    name = _CLOUD_ALIASES.get(frame, frame)
    if name not in _CLOUD_AXES:
        known = ", ".join(sorted([*_CLOUD_AXES, *_CLOUD_ALIASES]))
        raise ValueError(f"unknown cloud frame {frame!r} (known: {known})")
    return np.array(_CLOUD_AXES[name], dtype=np.float64)


@dataclass(frozen=True, slots=True)
class WaterPlane:
    """The sea surface in the level frame.

    Attributes:
        normal: Upward unit normal, shape (3,) (z component negative: z is down).
        offset_m: d in ``height = normal @ p + d``.
        refined: True when RANSAC and the least-squares refit were accepted,
            False when the attitude prior alone is used.
        n_inliers: Points the refit used (0 for the prior).
        sigma_m: Robust spread of the sea's heights about the plane (waves and
            range noise), 0 when unknown.
    """

    normal: FloatArray
    offset_m: float
    refined: bool
    n_inliers: int = 0
    sigma_m: float = 0.0

    @classmethod
    def level(cls, water_z_m: float) -> WaterPlane:
        """The prior: a horizontal plane at z = water_z_m."""
        return cls(np.array([0.0, 0.0, -1.0]), float(water_z_m), refined=False)

    def height_m(self, points: FloatArray) -> FloatArray:
        """Signed height of each (N, 3) point above the plane."""
        return np.asarray(points @ self.normal + self.offset_m, dtype=np.float64)

    @property
    def tilt_rad(self) -> float:
        """Angle between the normal and the vertical."""
        return math.acos(min(1.0, max(-1.0, -float(self.normal[2]))))

    def z_at_origin_m(self) -> float:
        """Depth coordinate of the plane below the level frame origin."""
        return -self.offset_m / float(self.normal[2])


def plane_from_coefficients(coefficients: FloatArray) -> WaterPlane | None:
    """Turn ``a x + b y + c z + d = 0`` into an upward-normal plane.

    Args:
        coefficients: (4,) plane coefficients, any scale.

    Returns:
        The plane, or None when the coefficients are degenerate.
    """
    coeffs = np.asarray(coefficients, dtype=float).reshape(-1)
    norm = float(np.linalg.norm(coeffs[:3]))
    if coeffs.size != 4 or not math.isfinite(norm) or norm < 1e-9:
        return None
    coeffs = coeffs / norm
    if coeffs[2] > 0.0:
        coeffs = -coeffs
    return WaterPlane(coeffs[:3].copy(), float(coeffs[3]), refined=True)


def fit_plane_svd(points: FloatArray) -> WaterPlane | None:
    """Least-squares plane through (N, 3) points, N >= 3.

    Args:
        points: Points assumed to be inliers.

    Returns:
        The plane with an upward normal, or None if the points are degenerate.
    """
    if points.shape[0] < 3:
        return None
    centroid = points.mean(axis=0)
    _, sing, vt = np.linalg.svd(points - centroid, full_matrices=False)
    if sing[1] < 1e-9:
        return None
    normal = vt[2]
    if normal[2] > 0.0:
        normal = -normal
    return WaterPlane(normal, float(-normal @ centroid), refined=True, n_inliers=points.shape[0])


def ransac_plane(
    points: FloatArray,
    distance_m: float,
    iterations: int,
    rng: np.random.Generator,
    max_tilt_rad: float = math.pi / 2,
) -> WaterPlane | None:
    """RANSAC plane over (M, 3) points, all hypotheses scored at once.

    Deterministic for a given generator state (Open3D's ``segment_plane`` is
    not, even after ``open3d.utility.random.seed``: repeated calls on the same
    cloud can return different planes). Hypotheses tilted more than
    ``max_tilt_rad`` from level are discarded before scoring.

    Args:
        points: Candidate points, M >= 3.
        distance_m: Inlier distance.
        iterations: Number of 3-point hypotheses.
        rng: Seeded generator choosing the samples.
        max_tilt_rad: Largest accepted angle between the normal and the vertical.

    Returns:
        The best hypothesis (upward normal, ``n_inliers`` set), or None.
    """
    m = points.shape[0]
    if m < 3 or iterations < 1:
        return None
    sample = rng.integers(0, m, size=(iterations, 3))
    p0, p1, p2 = points[sample[:, 0]], points[sample[:, 1]], points[sample[:, 2]]
    normals = np.cross(p1 - p0, p2 - p0)
    norms = np.linalg.norm(normals, axis=1)
    good = norms > 1e-9
    normals[good] /= norms[good, None]
    normals[normals[:, 2] > 0.0] *= -1.0
    good &= -normals[:, 2] >= math.cos(max_tilt_rad)
    if not np.any(good):
        return None
    normals = normals[good]
    offsets = -np.einsum("ij,ij->i", normals, p0[good])
    counts = np.count_nonzero(np.abs(points @ normals.T + offsets) <= distance_m, axis=0)
    best = int(np.argmax(counts))
    n_inliers = int(counts[best])
    return WaterPlane(normals[best], float(offsets[best]), refined=True, n_inliers=n_inliers)
