"""Synthetic camera: sky, sea, floating balls, their reflections, glare and sensor noise.

The renderer draws with OpenCV primitives on a preallocated frame (no per-pixel
Python): sky and sea as bands parallel to the horizon (which follows roll and
pitch), wave streaks, glare patches, each ball as shaded nested polygons of its
exact projected silhouette (the cone of rays tangent to the sphere), farthest
first so nearer balls hide farther ones, and each ball's mirror image in the
water, dimmed, squashed and rippled. Brightness gain and noise come last.
Randomness comes only from the ``numpy.random.Generator`` the renderer is given.

Geometry is shared with the detector (:mod:`missionkit.perception.camera`), and a
ball's centre floats ``ball_centre_height_fraction`` radii above the water.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import NDArray

from missionkit.guidance.state import NavState
from missionkit.perception.camera import CameraModel, CameraMounting, FloatArray, horizon_points

__all__ = [
    "BALL_BGR",
    "Ball",
    "BallTruth",
    "CameraRenderer",
    "RenderError",
    "RenderedFrame",
    "SceneConfig",
]

BGR = tuple[int, int, int]

#: Paint colours of the balls the renderer knows, BGR.
BALL_BGR: dict[str, BGR] = {
    "yellow": (0, 215, 240),
    "red": (35, 30, 205),
    "orange": (0, 120, 245),
    "green": (40, 170, 40),
    "black": (22, 22, 24),
    "white": (235, 235, 235),
}

_SHIFT = 4  # fixed-point bits for sub-pixel polygons
_SCALE = 1 << _SHIFT
_FILL_BLEED_PX = 0.6


class RenderError(ValueError):
    """A scene the renderer cannot draw (unknown colour, bad value)."""


@dataclass(frozen=True, slots=True)
class Ball:
    """A floating ball in the local NED frame.

    Attributes:
        x_m: North position of the ball centre.
        y_m: East position of the ball centre.
        colour: Key of :data:`BALL_BGR` (or of ``SceneConfig.ball_bgr``).
        diameter_m: Ball diameter.
    """

    x_m: float
    y_m: float
    colour: str
    diameter_m: float = 0.5


@dataclass(frozen=True, slots=True)
class BallTruth:
    """Ground truth of one ball in one frame.

    Attributes:
        ball: The ball.
        centre_px: Pixel of the direction to the ball centre (u, v).
        radius_px: Mean distance of the drawn silhouette from ``centre_px``.
        range_m: Horizontal range from the boat's reference point to the centre.
        bearing_rad: Bearing from the bow, clockwise positive.
        x_body_m: Forward offset (level frame).
        y_body_m: Starboard offset (level frame).
        in_view: True when the silhouette overlaps the image.
        cut: True when the silhouette crosses the image border.
    """

    ball: Ball
    centre_px: tuple[float, float]
    radius_px: float
    range_m: float
    bearing_rad: float
    x_body_m: float
    y_body_m: float
    in_view: bool
    cut: bool


@dataclass(frozen=True, slots=True)
class RenderedFrame:
    """A rendered image with the truth of every ball, in the order given."""

    image_bgr: NDArray[np.uint8]
    truth: tuple[BallTruth, ...]


@dataclass(frozen=True, slots=True)
class SceneConfig:
    """Look of the scene; every field has a daylight default.

    Attributes:
        sky_top_bgr: Sky colour at the top of the frame.
        sky_horizon_bgr: Sky colour at the horizon.
        sea_horizon_bgr: Sea colour at the horizon.
        sea_near_bgr: Sea colour at the bottom of the frame.
        wave_streaks: Number of faint wave lines drawn on the sea.
        glare_patches: Number of bright specular patches on the sea.
        glare_bgr: Colour of the glare.
        reflections: Draw the balls' mirror images on the water.
        reflection_gain: Brightness of a reflection relative to its ball.
        reflection_mix: Share of the reflection against the sea behind it.
        reflection_squash: Vertical scale of the reflection (wave slopes shorten it).
        ripple_amp_px: Horizontal ripple amplitude of reflections.
        brightness_gain: Global gain applied to the whole frame.
        noise_sigma: Sensor noise, standard deviation in grey levels.
        ball_centre_height_fraction: Ball centre height above the water, in radii.
        ball_bgr: Ball paint colours by name.
    """

    sky_top_bgr: BGR = (225, 180, 140)
    sky_horizon_bgr: BGR = (240, 220, 205)
    sea_horizon_bgr: BGR = (150, 125, 95)
    sea_near_bgr: BGR = (120, 90, 50)
    wave_streaks: int = 60
    glare_patches: int = 0
    glare_bgr: BGR = (245, 248, 250)
    reflections: bool = True
    reflection_gain: float = 0.6
    reflection_mix: float = 0.6
    reflection_squash: float = 0.75
    ripple_amp_px: float = 1.5
    brightness_gain: float = 1.0
    noise_sigma: float = 2.0
    ball_centre_height_fraction: float = 1.0
    ball_bgr: dict[str, BGR] = field(default_factory=lambda: dict(BALL_BGR))

    def __post_init__(self) -> None:
        for name in ("reflection_gain", "reflection_mix", "reflection_squash"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise RenderError(f"SceneConfig.{name} must be in [0, 1], got {value}")
        if self.brightness_gain < 0.0 or self.noise_sigma < 0.0:
            raise RenderError("SceneConfig: brightness_gain and noise_sigma must be >= 0")
        if self.wave_streaks < 0 or self.glare_patches < 0:
            raise RenderError("SceneConfig: wave_streaks and glare_patches must be >= 0")


def _mix(a: BGR, b: BGR, t: float) -> BGR:
    return (
        round(a[0] + (b[0] - a[0]) * t),
        round(a[1] + (b[1] - a[1]) * t),
        round(a[2] + (b[2] - a[2]) * t),
    )


def _fixed(points: FloatArray) -> NDArray[np.int32]:
    return np.round(points * _SCALE).astype(np.int32).reshape(-1, 1, 2)


class CameraRenderer:
    """Renders frames of a boat-mounted camera looking at floating balls.

    Args:
        camera: Intrinsics; with distortion, the frame is rendered ideal and then
            warped with the lens model (maps computed once).
        mounting: Camera placement on the boat.
        rng: Source of every random choice (glare, waves, ripples, noise).
        scene: Default scene look, overridable per frame.
    """

    def __init__(
        self,
        camera: CameraModel,
        mounting: CameraMounting,
        rng: np.random.Generator,
        scene: SceneConfig | None = None,
    ) -> None:
        self.camera = camera
        self.mounting = mounting
        self.scene = scene if scene is not None else SceneConfig()
        self._rng = rng
        self._frame = np.zeros((camera.image_height, camera.image_width, 3), np.uint8)
        self._noise: dict[float, tuple[NDArray[np.uint8], NDArray[np.uint8]]] = {}
        self._distort_maps: tuple[NDArray[np.float32], NDArray[np.float32]] | None = None
        if camera.is_distorted:
            self._distort_maps = self._build_distortion_maps()
        angles = np.linspace(0.0, 2.0 * math.pi, 48, endpoint=False)
        self._circle = np.column_stack((np.cos(angles), np.sin(angles)))

    def _build_distortion_maps(self) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        cam = self.camera
        us, vs = np.meshgrid(np.arange(cam.image_width), np.arange(cam.image_height))
        grid = np.column_stack((us.ravel(), vs.ravel())).astype(np.float64)
        ideal = cv2.undistortPoints(
            grid.reshape(-1, 1, 2), cam.camera_matrix, cam.dist_coeffs, P=cam.camera_matrix
        ).reshape(cam.image_height, cam.image_width, 2)
        return ideal[..., 0].astype(np.float32), ideal[..., 1].astype(np.float32)

    def render(
        self, pose: NavState, balls: Sequence[Ball], scene: SceneConfig | None = None
    ) -> RenderedFrame:
        """Render one frame.

        Args:
            pose: Boat pose; x_m, y_m, heading_rad, roll_rad and pitch_rad are used.
            balls: Balls in the local frame.
            scene: Look of this frame (defaults to the renderer's).

        Returns:
            The BGR frame (a new array) and the truth of each ball, in input order.
        """
        sc = scene if scene is not None else self.scene
        for ball in balls:
            if ball.colour not in sc.ball_bgr:
                raise RenderError(
                    f"Ball at ({ball.x_m}, {ball.y_m}): unknown colour '{ball.colour}', "
                    f"known: {sorted(sc.ball_bgr)}"
                )
            if not ball.diameter_m > 0.0:
                raise RenderError(f"Ball at ({ball.x_m}, {ball.y_m}): diameter_m must be > 0")
        img = self._frame
        rot = self.mounting.camera_to_level(pose.roll_rad, pose.pitch_rad)
        origin = self.mounting.position_level(pose.roll_rad, pose.pitch_rad)
        horizon_v = self._draw_background(img, sc, pose)
        self._draw_glare(img, sc, horizon_v)
        c, s = math.cos(pose.heading_rad), math.sin(pose.heading_rad)
        truths: list[BallTruth] = []
        drawables = []
        for ball in balls:
            dn, de = ball.x_m - pose.x_m, ball.y_m - pose.y_m
            fwd, stbd = c * dn + s * de, -s * dn + c * de
            radius = ball.diameter_m / 2.0
            centre = np.array([fwd, stbd, -radius * sc.ball_centre_height_fraction])
            truth, silhouette = self._truth(ball, centre, rot, origin)
            truths.append(truth)
            if silhouette is not None and truth.in_view:
                drawables.append((truth.range_m, ball, centre, silhouette))
        for _, ball, centre, silhouette in sorted(drawables, key=lambda d: -d[0]):
            colour = sc.ball_bgr[ball.colour]
            if sc.reflections:
                self._draw_reflection(img, sc, ball, centre, rot, origin, colour)
            self._draw_ball(img, silhouette, colour)
        out = img
        if self._distort_maps is not None:
            out = np.asarray(cv2.remap(img, *self._distort_maps, cv2.INTER_LINEAR), np.uint8)
        if sc.brightness_gain != 1.0:
            out = np.asarray(cv2.convertScaleAbs(out, alpha=sc.brightness_gain), np.uint8)
        if sc.noise_sigma > 0.0:
            out = self._add_noise(out, sc.noise_sigma)  # a new array
        elif out is img:
            out = img.copy()
        return RenderedFrame(out, tuple(truths))

    def _silhouette(self, centre_level: FloatArray, radius_m: float, rot: FloatArray,
                    origin: FloatArray) -> FloatArray | None:
        """Pixels of the sphere's outline (48 points), or None if it is not in front."""
        rel_cam = rot.T @ (centre_level - origin)
        dist = float(np.linalg.norm(rel_cam))
        if dist <= radius_m * 1.01:
            return None
        axis = rel_cam / dist
        half = math.asin(radius_m / dist)
        ax, ay, az = (float(c) for c in axis)
        e1 = np.array([-az, 0.0, ax])  # axis x (0, 1, 0)
        if ax * ax + az * az < 1e-18:
            e1 = np.array([0.0, az, -ay])  # axis x (1, 0, 0)
        e1 /= math.sqrt(float(e1 @ e1))
        e2 = np.array([ay * e1[2] - az * e1[1], az * e1[0] - ax * e1[2],
                       ax * e1[1] - ay * e1[0]])
        rays = math.cos(half) * axis + math.sin(half) * (
            self._circle[:, :1] * e1 + self._circle[:, 1:] * e2
        )
        if np.any(rays[:, 2] <= 1e-3):
            return None
        cam = self.camera
        x, y = rays[:, 0] / rays[:, 2], rays[:, 1] / rays[:, 2]
        return np.column_stack((cam.fx * x + cam.cx, cam.fy * y + cam.cy))

    def _truth(self, ball: Ball, centre: FloatArray, rot: FloatArray,
               origin: FloatArray) -> tuple[BallTruth, FloatArray | None]:
        cam = self.camera
        outline = self._silhouette(centre, ball.diameter_m / 2.0, rot, origin)
        rel_cam = rot.T @ (centre - origin)
        centre_px = (math.nan, math.nan)
        radius_px = 0.0
        in_view = cut = False
        if outline is not None:
            if self._distort_maps is not None:
                projected = cam.project(rel_cam[None, :])[0]
                centre_px = (float(projected[0]), float(projected[1]))
                outline_real = cam.project(
                    np.column_stack(((outline - (cam.cx, cam.cy)) / (cam.fx, cam.fy),
                                     np.ones(len(outline))))
                )
            else:
                centre_px = (cam.fx * rel_cam[0] / rel_cam[2] + cam.cx,
                             cam.fy * rel_cam[1] / rel_cam[2] + cam.cy)
                outline_real = outline
            radius_px = float(np.mean(np.linalg.norm(outline_real - centre_px, axis=1)))
            lo, hi = outline_real.min(axis=0), outline_real.max(axis=0)
            w, h = cam.image_width - 0.5, cam.image_height - 0.5
            in_view = bool(hi[0] > -0.5 and hi[1] > -0.5 and lo[0] < w and lo[1] < h)
            cut = in_view and bool(lo[0] < -0.5 or lo[1] < -0.5 or hi[0] > w or hi[1] > h)
        truth = BallTruth(
            ball=ball, centre_px=(float(centre_px[0]), float(centre_px[1])), radius_px=radius_px,
            range_m=math.hypot(centre[0], centre[1]), bearing_rad=math.atan2(centre[1], centre[0]),
            x_body_m=float(centre[0]), y_body_m=float(centre[1]), in_view=in_view, cut=cut,
        )
        return truth, outline

    def _draw_background(self, img: NDArray[np.uint8], sc: SceneConfig, pose: NavState) -> float:
        """Sky and sea bands; returns the horizon's row at the image centre (may be off-image)."""
        cam = self.camera
        w, h = cam.image_width, cam.image_height
        line = horizon_points(cam, self.mounting, pose.roll_rad, pose.pitch_rad)
        if line is None:
            looking_down = self.mounting.camera_to_level(pose.roll_rad, pose.pitch_rad)[2, 2] > 0
            img[:] = sc.sea_near_bgr if looking_down else sc.sky_top_bgr
            return -1e6 if looking_down else 1e6
        (u0, v0), (u1, v1) = line
        slope = (v1 - v0) / (u1 - u0)
        v_left = v0 + slope * (-1.0 - u0)
        v_right = v0 + slope * (w - u0)
        span = h + abs(v_right - v_left) + 2.0
        # Sky: bands from the top of the frame down to the horizon.
        sky_edges = np.linspace(-span, 0.0, 7)
        sea_edges = np.concatenate(([0.0], span * np.geomspace(0.01, 1.0, 10)))
        for edges, near, far, colour_at in (
            (sky_edges, sc.sky_top_bgr, sc.sky_horizon_bgr, lambda t: t),
            (sea_edges, sc.sea_horizon_bgr, sc.sea_near_bgr, lambda t: t),
        ):
            for i in range(len(edges) - 1):
                a, b = edges[i], edges[i + 1]
                t = colour_at(i / max(len(edges) - 2, 1))
                colour = _mix(near, far, t)
                poly = np.array([[-1.0, v_left + a], [w, v_right + a],
                                 [w, v_right + b], [-1.0, v_left + b]])
                cv2.fillPoly(img, [_fixed(poly)], colour, cv2.LINE_8, _SHIFT)
        centre_v = v0 + slope * (cam.cx - u0)
        if sc.wave_streaks:
            self._draw_streaks(img, sc, u0, v0, slope, centre_v)
        return centre_v

    def _draw_streaks(self, img: NDArray[np.uint8], sc: SceneConfig, u0: float, v0: float,
                      slope: float, centre_v: float) -> None:
        """Faint wave lines on the sea, parallel to the horizon, longer nearer the boat.

        One draw of three uniforms per streak (depth, column, tone), in that order:
        the same numbers the generator would give one call at a time.
        """
        h, w = img.shape[:2]
        draws = self._rng.random((sc.wave_streaks, 3))
        depth = draws[:, 0] ** 2 * (h - min(max(centre_v, 0.0), h))
        u = w * draws[:, 1]
        tone = -14.0 + 28.0 * draws[:, 2]
        v = v0 + slope * (u - u0) + 3.0 + depth
        length = 4.0 + 60.0 * depth / h
        t = np.minimum(1.0, depth / h + 0.2)[:, None]
        near = np.asarray(sc.sea_horizon_bgr, float)
        base = np.round(near + (np.asarray(sc.sea_near_bgr, float) - near) * t)
        toward = np.where(tone[:, None] > 0, 255.0, 0.0)
        colours = np.round(base + (toward - base) * (np.abs(tone) / 255.0)[:, None])
        ends = np.round(np.stack([u - length, v - slope * length, u + length,
                                  v + slope * length], axis=1) * _SCALE).astype(np.int64)
        line, aa = cv2.line, cv2.LINE_AA
        for (x0, y0, x1, y1), colour in zip(ends.tolist(), colours.tolist(), strict=True):
            line(img, (x0, y0), (x1, y1), colour, 1, aa, _SHIFT)

    def _draw_glare(self, img: NDArray[np.uint8], sc: SceneConfig, horizon_v: float) -> None:
        h, w = img.shape[:2]
        top = max(0.0, horizon_v + 4.0)
        if top >= h - 2:
            return
        for _ in range(sc.glare_patches):
            u, v = float(self._rng.uniform(0, w)), float(self._rng.uniform(top, h))
            axes = (int(self._rng.uniform(3, 28)), int(self._rng.uniform(1, 5)))
            cv2.ellipse(img, (int(u), int(v)), axes, 0.0, 0.0, 360.0, sc.glare_bgr, -1,
                        cv2.LINE_AA)

    def _draw_ball(self, img: NDArray[np.uint8], outline: FloatArray, colour: BGR,
                   light_down: bool = False) -> None:
        """Shaded sphere: nested polygons lit from above (from below in a mirror image)."""
        centre = outline.mean(axis=0)
        spokes = outline - centre
        lengths = np.linalg.norm(spokes, axis=1, keepdims=True)
        radius = float(lengths.mean())
        # OpenCV's polygon fill covers about 0.6 px beyond the outline: pull it in.
        outline = centre + spokes * np.maximum(lengths - _FILL_BLEED_PX, 0.1) / lengths
        light = np.array([-0.35, 0.65 if light_down else -0.65])  # from above, a bit left
        levels = 5 if radius > 6 else 2
        for k in range(levels):
            scale = 1.0 - 0.7 * k / levels
            shade = 0.6 + 0.4 * (k + 1) / levels
            offset = light * (1.0 - scale) * radius
            poly = centre + offset + scale * (outline - centre)
            cv2.fillPoly(img, [_fixed(poly)], _mix((0, 0, 0), colour, shade), cv2.LINE_AA, _SHIFT)
        if radius > 4:
            spot = centre + light * 0.55 * radius
            cv2.circle(img, tuple(_fixed(spot)[0, 0]), round(0.14 * radius * _SCALE),
                       _mix(colour, (255, 255, 255), 0.45), -1, cv2.LINE_AA, _SHIFT)

    def _draw_reflection(self, img: NDArray[np.uint8], sc: SceneConfig, ball: Ball,
                         centre: FloatArray, rot: FloatArray, origin: FloatArray,
                         colour: BGR) -> None:
        mirror = centre * np.array([1.0, 1.0, -1.0])
        outline = self._silhouette(mirror, ball.diameter_m / 2.0, rot, origin)
        contact = rot.T @ (np.array([centre[0], centre[1], 0.0]) - origin)
        if outline is None or contact[2] <= 0:
            return
        cam = self.camera
        contact_v = cam.fy * contact[1] / contact[2] + cam.cy
        outline = outline.copy()
        outline[:, 1] = contact_v + sc.reflection_squash * (outline[:, 1] - contact_v)
        h, w = img.shape[:2]
        x0, y0 = (math.floor(c) - 3 for c in outline.min(axis=0))
        x1, y1 = (math.ceil(c) + 4 for c in outline.max(axis=0))
        x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
        if x1 - x0 < 2 or y1 - y0 < 2:
            return
        mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
        cv2.fillPoly(mask, [_fixed(outline - (x0, y0))], 255, cv2.LINE_AA, _SHIFT)
        rows = np.arange(y1 - y0, dtype=np.float32)
        phase = float(self._rng.uniform(0.0, 2.0 * math.pi))
        wave = np.sin(rows * 0.9 + phase)
        map_x = np.arange(x1 - x0, dtype=np.float32)[None, :] + (
            sc.ripple_amp_px * wave
        ).astype(np.float32)[:, None]
        map_y = np.repeat(rows[:, None], x1 - x0, axis=1)
        mask = cv2.remap(mask, map_x, map_y, cv2.INTER_LINEAR)
        mask[wave > 0.75] = 0  # gaps between wavelets
        # The mirror image: the ball's shading upside down (lit from below), rippled.
        shaded = np.zeros((y1 - y0, x1 - x0, 3), np.uint8)
        self._draw_ball(shaded, outline - (x0, y0), colour, light_down=True)
        shaded = cv2.remap(shaded, map_x, map_y, cv2.INTER_LINEAR)
        alpha = (mask.astype(np.float32) * (sc.reflection_mix / 255.0))[:, :, None]
        tint = shaded.astype(np.float32) * sc.reflection_gain
        roi = img[y0:y1, x0:x1]
        roi[:] = (roi.astype(np.float32) * (1.0 - alpha) + tint * alpha).astype(np.uint8)

    def _add_noise(self, image: NDArray[np.uint8], sigma: float) -> NDArray[np.uint8]:
        """A new image: ``image`` plus a shifted window of a fixed bank of rounded noise.

        The signed bank is kept as its positive and negative parts in 8 bits: two
        saturating 8-bit operations give exactly the clipped signed sum, several
        times faster than one mixed 8/16-bit addition.
        """
        h, w = image.shape[:2]
        pad = 32
        bank = self._noise.get(sigma)
        if bank is None:
            signed = np.round(self._rng.normal(0.0, sigma, (h + pad, w + pad, 3)))
            bank = (np.clip(signed, 0, 255).astype(np.uint8),
                    np.clip(-signed, 0, 255).astype(np.uint8))
            self._noise[sigma] = bank
        dy, dx = (int(v) for v in self._rng.integers(0, pad, 2))
        up, down = bank[0][dy : dy + h, dx : dx + w], bank[1][dy : dy + h, dx : dx + w]
        noisy = cv2.subtract(cv2.add(image, up), down)
        return np.asarray(noisy, np.uint8)
