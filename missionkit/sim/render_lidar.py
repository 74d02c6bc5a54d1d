"""Synthetic mechanical lidar: vectorised ray casting against balls and a wavy sea.

The model follows the boat's sensor of the paper (section 2.1.2): 20 channels
between +8 and -25 degrees of elevation, 360 degrees of azimuth, 10 Hz. No
published table for that unit was found, so the channels are evenly spaced
(1.74 degrees apart). Points come back in the sensor frame: x along the
sensor's zero azimuth, y to its right, z down (the body-frame convention of
the project, applied to the sensor head).

World frame: local north-east-down, water line at z = 0 (waves move it). The
boat's reference point sits ``reference_height_m`` above the water line and the
sensor at ``lever_arm_m`` (body frame x forward, y starboard, z down) from it.

Everything random (range noise, wave height, dropouts) is drawn from the
``numpy.random.Generator`` passed in: same seed, same scan.

A VLP-16 packet packer is included (`render_vlp16_packets`) so the driver in
``missionkit.links.lidar_drivers`` can be exercised end to end without a sensor.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "PAPER_20CH_ELEVATIONS_DEG",
    "VLP16_ELEVATIONS_DEG",
    "BallTarget",
    "LidarPose",
    "RenderedScan",
    "SyntheticLidar",
    "SyntheticLidarConfig",
    "SyntheticLidarError",
    "render_vlp16_packets",
    "rotation_rpy",
]

FloatArray = NDArray[np.float64]

PAPER_20CH_ELEVATIONS_DEG: tuple[float, ...] = tuple(float(v) for v in np.linspace(8.0, -25.0, 20))
"""Evenly spaced stand-in for the paper's 20-channel table, top to bottom."""

VLP16_ELEVATIONS_DEG: tuple[float, ...] = (
    -15.0, 1.0, -13.0, 3.0, -11.0, 5.0, -9.0, 7.0,
    -7.0, 9.0, -5.0, 11.0, -3.0, 13.0, -1.0, 15.0,
)  # fmt: skip
"""Velodyne VLP-16 laser elevations in firing order (laser id 0..15)."""

_VLP16_FIRING_US = 2.304
_VLP16_SEQUENCE_US = 55.296


class SyntheticLidarError(ValueError):
    """Raised for an invalid synthetic-lidar configuration, pose or target."""


def rotation_rpy(roll_rad: float, pitch_rad: float, yaw_rad: float) -> FloatArray:
    """Rotation matrix from a body frame to its parent, ZYX Euler angles (Fossen).

    Args:
        roll_rad: Rotation about x, positive starboard side down.
        pitch_rad: Rotation about y, positive bow up.
        yaw_rad: Rotation about z, clockwise from north seen from above.

    Returns:
        3x3 matrix R such that v_parent = R @ v_body.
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


@dataclass(frozen=True, slots=True)
class BallTarget:
    """A floating ball in the local frame.

    Attributes:
        x_m: North position of the ball's vertical axis.
        y_m: East position of the ball's vertical axis.
        diameter_m: Ball diameter.
        centre_height_fraction: Centre height above the water line as a fraction
            of the radius (0 = half submerged, 1 = sitting on the water).
    """

    x_m: float
    y_m: float
    diameter_m: float = 1.0
    centre_height_fraction: float = 0.25


@dataclass(frozen=True, slots=True)
class LidarPose:
    """Boat pose at the start of a scan (local north-east-down frame), and its motion.

    During the 0.1 s of a revolution the boat moves on at constant body-frame
    velocity and yaw rate (roll and pitch held): each ray is cast from the pose
    at its own firing time, as a real rotating sensor sees it.

    Attributes:
        x_m: North position of the reference point.
        y_m: East position of the reference point.
        heading_rad: Heading, clockwise from north.
        roll_rad: Roll, positive starboard side down.
        pitch_rad: Pitch, positive bow up.
        u_mps: Surge speed over ground.
        v_mps: Sway speed over ground, positive to starboard.
        yaw_rate_rps: Yaw rate, positive turning to starboard.
    """

    x_m: float = 0.0
    y_m: float = 0.0
    heading_rad: float = 0.0
    roll_rad: float = 0.0
    pitch_rad: float = 0.0
    u_mps: float = 0.0
    v_mps: float = 0.0
    yaw_rate_rps: float = 0.0


@dataclass(frozen=True, slots=True)
class SyntheticLidarConfig:
    """Sensor geometry and error model.

    Attributes:
        elevations_deg: Channel elevations, positive up, any order.
        azimuth_step_deg: Azimuth between two firings of one channel.
        rate_hz: Rotation rate (one scan per revolution).
        lever_arm_m: Sensor origin from the reference point, body frame (z down).
        mount_rpy_rad: Sensor head tilt relative to the body (roll, pitch, yaw).
        reference_height_m: Height of the reference point above the water line.
        min_range_m: Blind zone of the sensor.
        max_range_m: Returns beyond this are lost.
        range_sigma_m: One-sigma range noise.
        wave_sigma_m: One-sigma water height at each hit point.
        dropout_prob: Probability that any return is missing.
        water_max_range_m: Water returns beyond this range are lost (grazing angle).
    """

    elevations_deg: tuple[float, ...] = PAPER_20CH_ELEVATIONS_DEG
    azimuth_step_deg: float = 0.2
    rate_hz: float = 10.0
    lever_arm_m: tuple[float, float, float] = (0.0, 0.0, -1.2)
    mount_rpy_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    reference_height_m: float = 0.0
    min_range_m: float = 0.5
    max_range_m: float = 100.0
    range_sigma_m: float = 0.02
    wave_sigma_m: float = 0.02
    dropout_prob: float = 0.05
    water_max_range_m: float = 100.0

    def __post_init__(self) -> None:
        if not self.elevations_deg:
            raise SyntheticLidarError("elevations_deg: at least one channel is needed")
        if not 0.0 < self.azimuth_step_deg <= 10.0:
            raise SyntheticLidarError(f"azimuth_step_deg: {self.azimuth_step_deg} not in (0, 10]")
        if self.rate_hz <= 0.0:
            raise SyntheticLidarError(f"rate_hz: {self.rate_hz} must be positive")
        if not 0.0 <= self.dropout_prob < 1.0:
            raise SyntheticLidarError(f"dropout_prob: {self.dropout_prob} not in [0, 1)")
        if self.range_sigma_m < 0.0 or self.wave_sigma_m < 0.0:
            raise SyntheticLidarError("range_sigma_m and wave_sigma_m must be >= 0")
        if not 0.0 <= self.min_range_m < self.max_range_m:
            raise SyntheticLidarError(
                f"ranges: need 0 <= min_range_m ({self.min_range_m}) "
                f"< max_range_m ({self.max_range_m})"
            )

    @property
    def sensor_height_m(self) -> float:
        """Height of the sensor origin above the calm water line, level boat."""
        return self.reference_height_m - self.lever_arm_m[2]


@dataclass(frozen=True, slots=True)
class RenderedScan:
    """One synthetic revolution.

    Attributes:
        points_xyz: (N, 3) returns in the sensor frame, metres.
        channel: (N,) index into the configuration's elevation table.
        azimuth_rad: (N,) firing azimuth, clockwise from the sensor's x axis.
        range_m: (N,) measured range (with noise).
        is_water: (N,) True where the return came from the sea surface.
        t_s: Time of the scan start.
    """

    points_xyz: FloatArray
    channel: NDArray[np.int64]
    azimuth_rad: FloatArray
    range_m: FloatArray
    is_water: NDArray[np.bool_]
    t_s: float = 0.0


@dataclass(frozen=True, slots=True)
class _Grid:
    """The rays of one full revolution, for one configuration."""

    config: SyntheticLidarConfig
    n_azimuth: int
    step_rad: float
    azimuth_rad: FloatArray
    channel: NDArray[np.int64]
    dirs_s: FloatArray
    ray_time_s: FloatArray


@dataclass(slots=True)
class SyntheticLidar:
    """Vectorised ray caster for a rotating multi-channel lidar.

    Attributes:
        config: Sensor geometry and error model.
    """

    config: SyntheticLidarConfig = field(default_factory=SyntheticLidarConfig)
    _grid_cache: _Grid | None = field(default=None, init=False, repr=False, compare=False)

    def ray_grid(self) -> tuple[FloatArray, FloatArray]:
        """Elevation and azimuth of every firing, flattened channel-major.

        Returns:
            (elevation_rad, azimuth_rad), each of shape (channels * firings,).
        """
        n_az = round(360.0 / self.config.azimuth_step_deg)
        az = np.deg2rad(np.arange(n_az) * self.config.azimuth_step_deg)
        el = np.deg2rad(np.asarray(self.config.elevations_deg, dtype=float))
        return np.repeat(el, n_az), np.tile(az, el.size)

    def render(
        self,
        pose: LidarPose,
        balls: Sequence[BallTarget],
        rng: np.random.Generator,
        t_s: float = 0.0,
    ) -> RenderedScan:
        """Cast one revolution of rays.

        Args:
            pose: Boat pose at the scan start (sensor azimuth 0) and its motion.
            balls: Floating balls in the local frame.
            rng: Seeded generator for noise, waves and dropouts.
            t_s: Time stamp carried into the result.

        Returns:
            The scan, points in the sensor frame.

        Raises:
            SyntheticLidarError: If a pose value or a ball is not finite or valid.
        """
        self._check(pose, balls)
        grid = self._grid()
        n_az, step = grid.n_azimuth, grid.step_rad
        starts = np.arange(len(self.config.elevations_deg)) * n_az

        def window(centre_rad: float, half_rad: float) -> NDArray[np.int64]:
            # Firing k of every channel is at azimuth k * step: index the window directly.
            if 2.0 * half_rad + step >= 2.0 * math.pi:
                return np.arange(grid.azimuth_rad.size)
            first = math.ceil((centre_rad - half_rad) / step)
            last = math.floor((centre_rad + half_rad) / step)
            ks = np.mod(np.arange(first, last + 1), n_az)
            return np.add.outer(starts, ks).ravel()

        return self._cast(pose, balls, rng, grid.dirs_s, grid.azimuth_rad, grid.channel, t_s,
                          False, grid.ray_time_s, window)

    @staticmethod
    def _check(pose: LidarPose, balls: Sequence[BallTarget]) -> None:
        values = (
            pose.x_m, pose.y_m, pose.heading_rad, pose.roll_rad, pose.pitch_rad,
            pose.u_mps, pose.v_mps, pose.yaw_rate_rps,
        )  # fmt: skip
        if not all(math.isfinite(v) for v in values):
            raise SyntheticLidarError(f"pose: non-finite value in {pose}")
        for i, ball in enumerate(balls):
            if not (ball.diameter_m > 0.0 and math.isfinite(ball.x_m + ball.y_m)):
                raise SyntheticLidarError(f"balls[{i}]: invalid ball {ball}")

    def render_rays(
        self,
        pose: LidarPose,
        balls: Sequence[BallTarget],
        rng: np.random.Generator,
        elevation_rad: FloatArray,
        azimuth_rad: FloatArray,
        channel: NDArray[np.int64],
        t_s: float = 0.0,
        keep_misses: bool = False,
        ray_time_s: FloatArray | None = None,
    ) -> RenderedScan:
        """Cast an arbitrary set of rays (sensor-frame elevation and azimuth).

        Args:
            pose: Boat pose.
            balls: Floating balls in the local frame.
            rng: Seeded generator.
            elevation_rad: (M,) ray elevations, positive up.
            azimuth_rad: (M,) ray azimuths, clockwise from the sensor x axis.
            channel: (M,) channel index carried into the result.
            t_s: Time stamp carried into the result.
            keep_misses: Keep rays without a return, with range 0 and NaN points
                (used by the packet packer, which needs every firing).
            ray_time_s: (M,) firing time of each ray after the pose's time, for
                the boat's motion; None casts every ray from the pose itself.

        Returns:
            The scan, points in the sensor frame.

        Raises:
            SyntheticLidarError: If a pose value or a ball is not finite or valid.
        """
        self._check(pose, balls)
        cos_el = np.cos(elevation_rad)
        dirs_s = np.stack(
            [cos_el * np.cos(azimuth_rad), cos_el * np.sin(azimuth_rad), -np.sin(elevation_rad)],
            axis=1,
        )
        dt = None if ray_time_s is None else np.asarray(ray_time_s, dtype=float)
        azimuth = np.asarray(azimuth_rad, dtype=float)

        def window(centre_rad: float, half_rad: float) -> NDArray[np.int64]:
            off = np.abs(np.mod(azimuth - centre_rad + math.pi, 2.0 * math.pi) - math.pi)
            return np.flatnonzero(off <= half_rad)

        return self._cast(pose, balls, rng, dirs_s, azimuth, channel, t_s, keep_misses, dt,
                          window)

    def _grid(self) -> _Grid:
        """The full scan's rays, computed once per configuration."""
        cfg = self.config
        if self._grid_cache is None or self._grid_cache.config is not cfg:
            el, az = self.ray_grid()
            n_ch = len(cfg.elevations_deg)
            cos_el = np.cos(el)
            dirs = np.stack([cos_el * np.cos(az), cos_el * np.sin(az), -np.sin(el)], axis=1)
            self._grid_cache = _Grid(
                config=cfg, n_azimuth=az.size // n_ch, step_rad=math.radians(cfg.azimuth_step_deg),
                azimuth_rad=az, channel=np.repeat(np.arange(n_ch), az.size // n_ch),
                dirs_s=dirs, ray_time_s=az / (2.0 * math.pi * cfg.rate_hz),
            )
        return self._grid_cache

    def _cast(
        self,
        pose: LidarPose,
        balls: Sequence[BallTarget],
        rng: np.random.Generator,
        dirs_s: FloatArray,
        azimuth_rad: FloatArray,
        channel: NDArray[np.int64],
        t_s: float,
        keep_misses: bool,
        ray_time_s: FloatArray | None,
        window: Callable[[float, float], NDArray[np.int64]],
    ) -> RenderedScan:
        """Cast rays: the sea for every ray, each ball only on the rays near its bearing.

        ``window(centre, half)`` gives the rays whose sensor azimuth is within ``half``
        of ``centre``. A ray at azimuth ``a`` passes at least ``asin(cos(e) sin|a - b|)``
        from a direction of azimuth ``b`` and elevation ``e``, so a ball of angular
        radius ``alpha`` can only be hit within ``asin(sin(alpha) / cos(e))`` of its
        bearing; the boat's motion during the sweep widens that. Random draws are the
        same (three per ray) whichever rays meet a ball.
        """
        cfg = self.config
        # Level (yaw-free) frame first, then each ray's own heading.
        r_level = rotation_rpy(pose.roll_rad, pose.pitch_rad, 0.0)
        r_sensor = r_level @ rotation_rpy(*cfg.mount_rpy_rad)
        lever_l = r_level @ np.asarray(cfg.lever_arm_m, dtype=float)
        n = int(dirs_s.shape[0])
        origin_z = lever_l[2] - cfg.reference_height_m
        # Water: each ray meets its own wave height (up is negative z); heading and
        # position do not change where a ray meets a level sea.
        wave_z: FloatArray = -cfg.wave_sigma_m * rng.standard_normal(size=n)
        dirs_z = dirs_s @ r_sensor[2]
        down = dirs_z > 1e-9
        t_water = np.full(n, np.inf)
        wave_z -= origin_z
        np.divide(wave_z, dirs_z, out=t_water, where=down)
        t_water[t_water > cfg.water_max_range_m] = np.inf
        t_hit = t_water.copy()

        sweep_s = 1.0 / cfg.rate_hz if ray_time_s is None else float(np.max(ray_time_s, initial=0))
        c0, s0 = math.cos(pose.heading_rad), math.sin(pose.heading_rad)
        sensor = np.array([pose.x_m + c0 * lever_l[0] - s0 * lever_l[1],
                           pose.y_m + s0 * lever_l[0] + c0 * lever_l[1], origin_z])
        # How far the sensor can move during the sweep (boat speed, lever arm swing).
        shift_m = (math.hypot(pose.u_mps, pose.v_mps)
                   + math.hypot(lever_l[0], lever_l[1]) * abs(pose.yaw_rate_rps)) * sweep_s
        turn_rad = abs(pose.yaw_rate_rps) * sweep_s
        sensor_to_world = rotation_rpy(0.0, 0.0, pose.heading_rad) @ r_sensor
        for ball in balls:
            radius = 0.5 * ball.diameter_m
            centre = np.array([ball.x_m, ball.y_m, -ball.centre_height_fraction * radius])
            rel = sensor_to_world.T @ (centre - sensor)
            dist = float(np.linalg.norm(rel))
            reach = radius + shift_m
            if dist - reach > cfg.max_range_m + 6.0 * cfg.range_sigma_m + 0.1:
                continue  # every return would be beyond the sensor's range
            if dist <= reach * 1.001 + 1e-6:
                rays = np.arange(n)
            else:
                cos_elev = math.hypot(rel[0], rel[1]) / dist
                ratio = (reach / dist) / max(cos_elev, 1e-9)
                if ratio >= 1.0:
                    rays = np.arange(n)
                else:
                    half = math.asin(ratio) + turn_rad + 1e-6
                    rays = window(math.atan2(rel[1], rel[0]), half)
            if rays.size == 0:
                continue
            d_l = dirs_s[rays] @ r_sensor.T
            if ray_time_s is None:
                ch = np.full(rays.size, c0)
                sh = np.full(rays.size, s0)
                dx = dy = np.zeros(rays.size)
            else:
                dt = ray_time_s[rays]
                heading = pose.heading_rad + pose.yaw_rate_rps * dt
                ch, sh = np.cos(heading), np.sin(heading)
                dx, dy = pose.u_mps * dt, pose.v_mps * dt
            dirs_w = np.column_stack([ch * d_l[:, 0] - sh * d_l[:, 1],
                                      sh * d_l[:, 0] + ch * d_l[:, 1], d_l[:, 2]])
            # Reference point moves at constant body velocity in the start heading's axes.
            oc = np.column_stack([
                pose.x_m + c0 * dx - s0 * dy + ch * lever_l[0] - sh * lever_l[1] - centre[0],
                pose.y_m + s0 * dx + c0 * dy + sh * lever_l[0] + ch * lever_l[1] - centre[1],
                np.full(rays.size, origin_z - centre[2]),
            ])
            b = np.einsum("ij,ij->i", dirs_w, oc)
            disc = b * b - (np.einsum("ij,ij->i", oc, oc) - radius * radius)
            hit = disc >= 0.0
            t_ball = np.full(rays.size, np.inf)
            t_ball[hit] = -b[hit] - np.sqrt(disc[hit])
            t_ball[t_ball <= 0.0] = np.inf
            t_hit[rays] = np.minimum(t_hit[rays], t_ball)
        is_water = np.isfinite(t_water) & (t_water <= t_hit)

        measured = t_hit + cfg.range_sigma_m * rng.standard_normal(n)
        keep = np.isfinite(t_hit) & (measured >= cfg.min_range_m) & (measured <= cfg.max_range_m)
        keep &= rng.random(n) >= cfg.dropout_prob
        if keep_misses:
            measured = np.where(keep, measured, 0.0)
            points = np.where(keep[:, None], dirs_s * measured[:, None], np.nan)
            return RenderedScan(
                points, channel.astype(np.int64), azimuth_rad, measured, is_water & keep, t_s
            )
        index = np.flatnonzero(keep)
        kept_range = measured[index]
        points = np.take(dirs_s, index, axis=0)
        points *= kept_range[:, None]
        return RenderedScan(
            points_xyz=points,
            channel=channel[index].astype(np.int64, copy=False),
            azimuth_rad=azimuth_rad[index],
            range_m=kept_range,
            is_water=is_water[index],
            t_s=t_s,
        )


def render_vlp16_packets(
    lidar: SyntheticLidar,
    pose: LidarPose,
    balls: Sequence[BallTarget],
    rng: np.random.Generator,
    start_azimuth_deg: float = 0.0,
    revolutions: float = 1.0,
    timestamp_us: int = 0,
) -> list[bytes]:
    """Render with the VLP-16 laser table and pack into 1206-byte data packets.

    The configuration's elevation table is replaced by the VLP-16 one; the
    azimuth step is the time between two firing sequences. Each laser is cast at
    its own firing time (2.304 us apart) so the driver's per-laser azimuth
    interpolation recovers the exact ray.

    Args:
        lidar: Lidar whose mounting and error model are used.
        pose: Boat pose at the first firing, and its motion during the sweep.
        balls: Floating balls.
        rng: Seeded generator.
        start_azimuth_deg: Azimuth of the first firing.
        revolutions: How much of a turn to sweep (1.0 = one scan).
        timestamp_us: Time stamp of the first packet, microseconds past the hour.

    Returns:
        Packets in sending order (strongest-return mode, product id 0x22).
    """
    step = lidar.config.azimuth_step_deg
    firings_per_packet = 24
    n_packets = max(1, math.ceil(revolutions * 360.0 / step / firings_per_packet))
    n_firings = n_packets * firings_per_packet
    firing_az = start_azimuth_deg + step * np.arange(n_firings)
    laser_offset = np.arange(16) * _VLP16_FIRING_US / _VLP16_SEQUENCE_US * step
    az_deg = (firing_az[:, None] + laser_offset[None, :]).ravel()
    el_deg = np.tile(np.asarray(VLP16_ELEVATIONS_DEG), n_firings)
    channel = np.tile(np.arange(16), n_firings)
    scan = lidar.render_rays(
        pose,
        balls,
        rng,
        np.deg2rad(el_deg),
        np.deg2rad(az_deg),
        channel,
        keep_misses=True,
        ray_time_s=(az_deg - start_azimuth_deg) / 360.0 / lidar.config.rate_hz,
    )
    dist_units = np.clip(np.rint(scan.range_m / 0.002), 0, 65535).astype("<u2")
    dist_units = dist_units.reshape(n_packets, 12, 32)
    refl = np.where(scan.is_water, 5, 100).astype(np.uint8).reshape(n_packets, 12, 32)
    block_az = np.rint(np.mod(firing_az[::2], 360.0) * 100.0).astype(np.int64) % 36000
    block_az = block_az.reshape(n_packets, 12)
    packet_dtype = np.dtype(
        [
            ("flag", "<u2"), ("azimuth", "<u2"), ("records", [("d", "<u2"), ("r", "u1")], 32),
        ]
    )  # fmt: skip
    blocks = np.zeros((n_packets, 12), dtype=packet_dtype)
    blocks["flag"] = 0xEEFF  # bytes FF EE
    blocks["azimuth"] = block_az
    blocks["records"]["d"] = dist_units
    blocks["records"]["r"] = refl
    dt_us = step / 360.0 / lidar.config.rate_hz * 1e6 * firings_per_packet
    packets = [
        blocks[p].tobytes()
        + struct.pack("<I", (timestamp_us + round(p * dt_us)) % 3_600_000_000)
        + bytes((0x37, 0x22))
        for p in range(n_packets)
    ]
    return packets
