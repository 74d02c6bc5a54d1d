"""Blob-level ball measurement: sphere-silhouette fit, ball tests, range, bearing, sigma.

:class:`BallFitter` takes one colour blob (outline, filled mask, brightness) found
by :class:`missionkit.perception.vision.BallDetector` and returns the balls in it:
outline pixels become undistorted camera rays, :func:`robust_cone` fits the
sphere's silhouette cone (repeatedly, for touching balls), each circle is tested
(inliers, arc coverage, support inside the blob, size, visibility) and measured:
the cone axis gives the bearing, the half-angle and the known diameter the range,
the ray grazing the ball's bottom a water-plane cross-check range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from missionkit.perception.camera import CameraModel, FloatArray
from missionkit.perception.colours import ColourSpec, VisionConfig
from missionkit.perception.sphere_fit import ConeFit, arc_coverage, disc_sample_rays, robust_cone
from missionkit.perception.types import Detection

__all__ = ["BallFitter", "BallObservation", "Blob", "BlobPixels", "FrameContext", "Rejection"]

_MAX_OUTLINE = 120  # outline points kept per blob (subsampled evenly)
_Support = tuple[FloatArray, FloatArray, NDArray[np.int64], NDArray[np.bool_]]


@dataclass(frozen=True, slots=True)
class BallObservation:
    """One ball that passed every test, with the detector's internals.

    Attributes:
        colour: Colour name from the config.
        centre_px: Image position (u, v) of the direction to the ball centre.
        radius_px: Apparent radius in pixels (angular radius over the local pixel scale).
        bearing_rad: Bearing from the bow, clockwise positive.
        range_m: Horizontal range from the reference point, from the known diameter.
        x_body_m: Forward offset of the ball centre.
        y_body_m: Starboard offset of the ball centre.
        range_water_m: Range of the water point under the ball's lowest edge, or None.
        sigma_m: One-sigma horizontal position uncertainty.
        confidence: In [0, 1].
        cut: True when the image border cuts the ball.
        arc_coverage: Share of the circle's outline backed by blob outline points.
        inlier_fraction: Share of the blob's free outline points on this circle.
        support: Share of the circle's interior samples inside the blob.
        visible_fraction: Share of the circle inside the image.
        fit_residual: RMS angular misfit of the inliers over the angular radius.
        mean_value: Mean HSV value (brightness) inside the circle.
        contrast: BGR distance of the circle's mean colour from the water around the blob.
        diameter_m: Diameter assumed for the range.
    """

    colour: str
    centre_px: tuple[float, float]
    radius_px: float
    bearing_rad: float
    range_m: float
    x_body_m: float
    y_body_m: float
    range_water_m: float | None
    sigma_m: float
    confidence: float
    cut: bool
    arc_coverage: float
    inlier_fraction: float
    support: float
    visible_fraction: float
    fit_residual: float
    mean_value: float
    contrast: float
    diameter_m: float

    def to_detection(self, t_s: float) -> Detection:
        """This observation as the shared :class:`Detection` (source "camera")."""
        return Detection(
            t_s=t_s, source="camera", colour=self.colour, bearing_rad=self.bearing_rad,
            range_m=self.range_m, x_body_m=self.x_body_m, y_body_m=self.y_body_m,
            size_m=self.diameter_m, sigma_m=self.sigma_m, confidence=self.confidence,
        )


@dataclass(frozen=True, slots=True)
class Rejection:
    """A blob or circle the detector looked at and dropped, and why (for tuning)."""

    colour: str
    centre_px: tuple[float, float]
    reason: str


@dataclass(frozen=True, slots=True, eq=False)
class FrameContext:
    """Per-frame context shared by every blob.

    Attributes:
        rot: Camera-to-level rotation for this frame's attitude.
        origin: Camera position in the level frame.
        value: HSV value channel of the searched part of the frame.
        bgr: The searched part of the frame.
        row0: Image row where the searched part starts.
    """

    rot: FloatArray
    origin: FloatArray
    value: NDArray[np.uint8]
    bgr: NDArray[np.uint8]
    row0: int


@dataclass(frozen=True, slots=True, eq=False)
class BlobPixels:
    """A blob's filled mask in its region of interest, placed at (x0, y0) in the frame."""

    mask: NDArray[np.uint8]
    x0: int
    y0: int


@dataclass(frozen=True, slots=True, eq=False)
class Blob:
    """One colour's connected blob: outline, filled mask, box (x, y, w, h) and brightness."""

    spec: ColourSpec
    contour: NDArray[np.int32]
    pixels: BlobPixels
    box: tuple[int, int, int, int]
    mean_value: float
    contrast: float
    background_bgr: FloatArray


class BallFitter:
    """Fits and measures balls in blobs; collects the reasons for what it drops.

    Args:
        camera: Geometry of the frames' pixels (distortion already removed from the
            image, or still in it and removed from the rays).
        config: Detector settings.
        water_checks: Use the water-plane range (needs a known mounting) to reject
            fragments and to lower the confidence of disagreeing balls.
    """

    def __init__(
        self, camera: CameraModel, config: VisionConfig, water_checks: bool = True
    ) -> None:
        self.camera = camera
        self.config = config
        self.water_checks = water_checks
        self.rejections: list[Rejection] = []
        self._support_cache: tuple[tuple[bytes, bytes, float, int], _Support] | None = None

    def _reject(self, colour: str, centre: tuple[float, float], reason: str) -> None:
        self.rejections.append(Rejection(colour, centre, reason))

    def fit_blob(self, blob: Blob, frame: FrameContext) -> list[BallObservation]:
        """Fit up to ``max_balls_per_blob`` sphere silhouettes to one blob's outline."""
        cfg = self.config
        cam = self.camera
        spec = blob.spec
        bx, by, bw, bh = blob.box
        m = cfg.border_margin_px
        cut = bx <= m or by <= m or bx + bw >= cam.image_width - m or (
            by + bh >= cam.image_height - m
        )
        where = (bx + bw / 2.0, by + bh / 2.0)
        if not cut and bh < cfg.min_blob_aspect * bw:
            self._reject(spec.name, where, f"flat blob {bw}x{bh} px (streak or reflection)")
            return []
        pts = blob.contour.reshape(-1, 2).astype(np.float64)
        pts += (blob.pixels.x0, blob.pixels.y0)
        centroid = pts.mean(axis=0)
        # Outline pixels are the outermost pixel centres: the edge is half a pixel further
        # out, along the outline's local normal.
        tangent = np.roll(pts, -2, axis=0) - np.roll(pts, 2, axis=0)
        normal = np.column_stack((tangent[:, 1], -tangent[:, 0]))
        normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-9)
        if np.sum(normal * (pts - centroid)) < 0.0:
            normal = -normal
        step = max(1, math.ceil(len(pts) / _MAX_OUTLINE))
        pts = pts[::step]
        edge = pts + 0.5 * normal[::step]
        free = ~(
            (pts[:, 0] <= m) | (pts[:, 1] <= m)
            | (pts[:, 0] >= cam.image_width - 1 - m) | (pts[:, 1] >= cam.image_height - 1 - m)
        )
        rays = cam.pixel_rays(edge[free])
        if rays.shape[0] < cfg.min_inliers:
            self._reject(spec.name, where, "too few free outline points")
            return []
        probe = cam.pixel_rays(np.array([centroid, (centroid[0] + 1.0, centroid[1])]))
        pixel_rad = math.acos(min(1.0, float(probe[0] @ probe[1])))
        results: list[BallObservation] = []
        remaining = np.arange(rays.shape[0])
        for _ in range(cfg.max_balls_per_blob):
            if remaining.size < cfg.min_inliers:
                break
            fit = self._robust_cone(rays[remaining], pixel_rad, blob.pixels)
            if fit is None:
                if not results:
                    self._reject(spec.name, where, "no circle inside the blob")
                break
            axis, half, inliers, residual = fit.axis, fit.half_rad, fit.inliers, fit.residual
            tol = max(cfg.fit_tolerance * half, pixel_rad)
            inside = np.arccos(np.clip(rays[remaining] @ axis, -1.0, 1.0)) < half + tol
            obs = self._ball(
                spec, axis, half, rays[remaining[inliers]], residual, cut,
                inliers.sum() / rays.shape[0], pixel_rad, blob, frame, step,
            )
            remaining = remaining[~(inside | inliers)]
            if obs is None:
                break
            if any(math.dist(obs.centre_px, r.centre_px) < r.radius_px for r in results):
                self._reject(spec.name, obs.centre_px, "centre inside a ball found before")
                break
            results.append(obs)
            # Outline hanging below the ball is its reflection, not another ball.
            left = edge[free][remaining]
            below = (left[:, 1] > obs.centre_px[1] + 0.5 * obs.radius_px) & (
                np.abs(left[:, 0] - obs.centre_px[0]) < 1.3 * obs.radius_px
            )
            remaining = remaining[~below]
        return results

    def _support(
        self, axes: FloatArray, halves: FloatArray, blob: BlobPixels, pixel_rad: float
    ) -> _Support:
        """Share of each circle's interior samples inside the blob and inside the image.

        Returns:
            (support (K,), visible (K,), sample pixels (K, S, 2), sample in blob (K, S)).
        """
        key = (axes.tobytes(), halves.tobytes(), pixel_rad, id(blob))
        if self._support_cache is not None and self._support_cache[0] == key:
            return self._support_cache[1]
        cam = self.camera
        samples = disc_sample_rays(axes, halves, pixel_rad)
        k, s = samples.shape[:2]
        flat = samples.reshape(-1, 3)
        # A wide candidate cone at the image's side edge can reach behind the camera:
        # those samples are simply not in the image (the projection is undefined).
        front = flat[:, 2] > 1e-6
        px = np.full((k * s, 2), -1, dtype=np.int64)
        if front.any():
            px[front] = np.round(cam.project(flat[front])).astype(np.int64)
        px = px.reshape(k, s, 2)
        in_image = (
            (px[..., 0] >= 0) & (px[..., 1] >= 0)
            & (px[..., 0] < cam.image_width) & (px[..., 1] < cam.image_height)
        )
        lx, ly = px[..., 0] - blob.x0, px[..., 1] - blob.y0
        h, w = blob.mask.shape
        in_roi = (lx >= 0) & (ly >= 0) & (lx < w) & (ly < h)
        hits = np.zeros((k, s), bool)
        hits[in_roi] = blob.mask[ly[in_roi], lx[in_roi]] > 0
        seen = in_image.sum(axis=1)
        result = (hits.sum(axis=1) / np.maximum(seen, 1), seen / s, px, hits)
        self._support_cache = (key, result)  # the accepted fit is tested again in _ball
        return result

    def _robust_cone(self, rays: FloatArray, pixel_rad: float, blob: BlobPixels) -> ConeFit | None:
        cfg = self.config

        def inside_blob(axes: FloatArray, halves: FloatArray) -> NDArray[np.bool_]:
            support, visible, _, _ = self._support(axes, halves, blob, pixel_rad)
            ok: NDArray[np.bool_] = (support >= cfg.min_support) & (
                visible >= cfg.min_visible_fraction
            )
            return ok

        return robust_cone(
            rays, pixel_rad, tolerance=cfg.fit_tolerance, min_inliers=cfg.min_inliers,
            min_half_rad=0.5 * cfg.min_radius_px * pixel_rad, accept=inside_blob,
        )

    def _ball(
        self, spec: ColourSpec, axis: FloatArray, half: float, inlier_rays: FloatArray,
        residual: float, cut: bool, inlier_fraction: float, pixel_rad: float,
        blob: Blob, frame: FrameContext, outline_step: int,
    ) -> BallObservation | None:
        """Tests and measurements of one fitted circle; None (and a Rejection) if it fails."""
        cfg = self.config
        cam = self.camera
        centre_px = cam.project(axis[None, :])[0]
        where = (float(centre_px[0]), float(centre_px[1]))
        radius_px = half / max(pixel_rad, 1e-12)
        if inlier_rays.shape[0] < cfg.min_inliers:
            self._reject(spec.name, where, f"only {inlier_rays.shape[0]} outline points on circle")
            return None
        if radius_px < cfg.min_radius_px:
            self._reject(spec.name, where, f"radius {radius_px:.1f} px < min_radius_px")
            return None
        coverage = arc_coverage(inlier_rays, axis)
        need = cfg.min_arc_coverage_cut if cut else cfg.min_arc_coverage
        if coverage < need:
            self._reject(spec.name, where, f"arc coverage {coverage:.2f} < {need}")
            return None
        # Outline points along the covered arc, per point an unbroken outline would give
        # (about one per 1.1 px of 8-connected chain): low for circles through stray points.
        density = inlier_rays.shape[0] * outline_step * 1.1 / (
            coverage * 2.0 * math.pi * radius_px
        )
        if density < cfg.min_outline_density:
            self._reject(spec.name, where, f"outline density {density:.2f} too low")
            return None
        sup, vis, px, hits = self._support(
            axis[None, :], np.array([half]), blob.pixels, pixel_rad
        )
        support, visible = float(sup[0]), float(vis[0])
        if visible < cfg.min_visible_fraction or support < cfg.min_support:
            self._reject(spec.name, where, f"support {support:.2f}, visible {visible:.2f}")
            return None
        inside_px = px[0][hits[0]]
        rows = np.clip(inside_px[:, 1] - frame.row0, 0, frame.value.shape[0] - 1)
        mean_value = float(frame.value[rows, inside_px[:, 0]].mean())
        mean_bgr = frame.bgr[rows, inside_px[:, 0]].mean(axis=0)
        radius_m = spec.diameter_m / 2.0
        axis_level = frame.rot @ axis
        centre = frame.origin + (radius_m / math.sin(half)) * axis_level
        range_m = math.hypot(centre[0], centre[1])
        if range_m > cfg.max_range_m:
            self._reject(spec.name, where, f"range {range_m:.0f} m > max_range_m")
            return None
        range_water = _water_range(axis_level, half, frame.origin)
        floor = cfg.min_water_range_ratio if self.water_checks else None
        if floor is not None and range_water is not None and range_water < floor * range_m:
            # Much nearer water under it than its size says: a fragment, not a whole ball.
            self._reject(spec.name, where, f"water-plane range {range_water:.1f} m vs "
                         f"{range_m:.1f} m from size (fragment)")
            return None
        # An edge error of edge_sigma_px on the radius gives dL / L = d(half) / half.
        rel_range = math.hypot(cfg.edge_sigma_px * pixel_rad / half, cfg.diameter_rel_sigma)
        lateral = range_m * math.hypot(cfg.bearing_sigma_rad, 0.5 * pixel_rad)
        sigma = math.hypot(rel_range * range_m, lateral)
        confidence = (
            min(1.0, radius_px / (3.0 * cfg.min_radius_px)) * max(0.0, 1.0 - 2.0 * residual)
            * coverage * support
        )
        if cut:
            sigma *= cfg.cut_sigma_factor / math.sqrt(max(visible, 1e-3))
            confidence *= visible
        if self.water_checks and (
            range_water is None or abs(range_water / range_m - 1.0) > cfg.water_range_tolerance
        ):
            confidence *= 0.5
        return BallObservation(
            colour=spec.name, centre_px=where, radius_px=radius_px,
            bearing_rad=math.atan2(centre[1], centre[0]), range_m=range_m,
            x_body_m=float(centre[0]), y_body_m=float(centre[1]), range_water_m=range_water,
            sigma_m=sigma, confidence=float(np.clip(confidence, 0.0, 1.0)), cut=cut,
            arc_coverage=coverage, inlier_fraction=float(inlier_fraction), support=support,
            visible_fraction=visible, fit_residual=residual, mean_value=mean_value,
            contrast=float(np.linalg.norm(mean_bgr - blob.background_bgr)),
            diameter_m=spec.diameter_m,
        )


def _water_range(axis_level: FloatArray, half_angle: float, origin: FloatArray) -> float | None:
    """Horizontal range where the ray grazing the ball's lowest edge meets the water."""
    down = np.array([0.0, 0.0, 1.0]) - axis_level[2] * axis_level
    norm = float(np.linalg.norm(down))
    if norm < 1e-9:
        return None
    bottom = math.cos(half_angle) * axis_level + math.sin(half_angle) * down / norm
    if bottom[2] <= 1e-9 or origin[2] >= 0.0:
        return None
    t = -origin[2] / bottom[2]
    return math.hypot(origin[0] + t * bottom[0], origin[1] + t * bottom[1])
