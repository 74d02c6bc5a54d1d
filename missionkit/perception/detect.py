"""Perception on recorded files: images through the camera pipeline, clouds through the lidar's.

:class:`RecordedPerception` runs one file at a time and returns a :class:`FileResult`
(the detections, or the one-line reason the file could not be used); a bad file never
stops the others. :func:`expand_inputs` turns the command line's files and folders
into the sorted list of files to read. Optional annotations: the frame with each
ball's colour contour, fitted circle and label, and for clouds a top-down plot of
the points (water blue, the rest grey) with each cluster boxed and labelled.

The recorded attitude (roll, pitch) and, for local coordinates, the boat's pose are
given by the caller; files carry no time, so every detection has ``t_s = 0``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import cv2
import numpy as np
from numpy.typing import NDArray

from missionkit.guidance.state import NavState
from missionkit.perception.camera import CameraError
from missionkit.perception.colours import ColourSpec
from missionkit.perception.config import PerceptionConfig, PerceptionConfigError
from missionkit.perception.fusion import to_local
from missionkit.perception.lidar import LidarInputError, LidarPipeline, load_point_cloud
from missionkit.perception.types import Detection
from missionkit.perception.vision import BallDetector, BallObservation, VisionError

__all__ = [
    "CLOUD_SUFFIXES",
    "IMAGE_SUFFIXES",
    "FileResult",
    "InputFile",
    "RecordedPerception",
    "detection_record",
    "expand_inputs",
]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")
CLOUD_SUFFIXES = (".pcd", ".ply")

Kind = Literal["image", "cloud"]


@dataclass(frozen=True, slots=True)
class InputFile:
    """One command-line input: a file to read, or the reason there is none.

    Attributes:
        path: The file (or the folder or name given, when ``error`` is set).
        kind: Pipeline for the file; None with an error.
        error: Why this input gives nothing to read, or None.
    """

    path: Path
    kind: Kind | None
    error: str | None = None


@dataclass(frozen=True, slots=True)
class FileResult:
    """What one file gave.

    Attributes:
        path: The file.
        kind: ``"image"`` or ``"cloud"``.
        detections: Body-frame detections, nearest first (empty on error).
        error: One-line reason the file could not be used, or None.
        annotated: The annotation written for it, if any.
    """

    path: Path
    kind: Kind
    detections: tuple[Detection, ...] = ()
    error: str | None = None
    annotated: Path | None = None


def _kind(path: Path) -> Kind | None:
    suffix = path.suffix.lower()
    if suffix in IMAGE_SUFFIXES:
        return "image"
    if suffix in CLOUD_SUFFIXES:
        return "cloud"
    return None


def expand_inputs(paths: Iterable[str | Path]) -> list[InputFile]:
    """Files to read, in order: each file given, and each image or cloud of a folder (sorted).

    Args:
        paths: Files and folders from the command line.

    Returns:
        One entry per file to read, plus one entry with an ``error`` for a missing
        path, a file of another type, or a folder without images or clouds.
    """
    known = ", ".join(IMAGE_SUFFIXES + CLOUD_SUFFIXES)
    out: list[InputFile] = []
    for given in paths:
        path = Path(given)
        if path.is_dir():
            found = sorted(p for p in path.iterdir() if p.is_file() and _kind(p) is not None)
            if not found:
                out.append(InputFile(path, None, f"folder holds no image or cloud ({known})"))
            out.extend(InputFile(p, _kind(p)) for p in found)
        elif not path.exists():
            out.append(InputFile(path, None, "no such file or folder"))
        elif _kind(path) is None:
            out.append(InputFile(path, None, f"not an image or cloud file (expected {known})"))
        else:
            out.append(InputFile(path, _kind(path)))
    return out


def detection_record(path: Path | str, det: Detection, pose: NavState | None = None
                     ) -> dict[str, Any]:
    """One detection as the JSON object ``missionkit detect`` prints.

    Body-frame ``x_m`` (forward) and ``y_m`` (starboard); with a pose, ``local_x_m``
    (north) and ``local_y_m`` (east) too. Bearing in degrees, clockwise from the bow.
    """
    record: dict[str, Any] = {
        "file": str(path),
        "source": det.source,
        "colour": det.colour,
        "bearing_deg": round(math.degrees(det.bearing_rad), 3),
        "range_m": round(det.range_m, 3),
        "x_m": round(det.x_body_m, 3),
        "y_m": round(det.y_body_m, 3),
        "size_m": round(det.size_m, 3),
        "sigma_m": round(det.sigma_m, 4),
        "confidence": round(det.confidence, 3),
    }
    if pose is not None:
        local = to_local([det], pose)[0]
        record["local_x_m"] = round(local.x_m, 3)
        record["local_y_m"] = round(local.y_m, 3)
    return record


class RecordedPerception:
    """Runs the camera and lidar pipelines on files, one at a time.

    Args:
        config: The boat's perception settings.
        base_dir: Folder the calibration path is relative to (the vessel file's).
        roll_rad: Boat roll when the files were recorded.
        pitch_rad: Boat pitch when the files were recorded.
        annotate_dir: Write annotations here when given (created if needed).
    """

    def __init__(
        self,
        config: PerceptionConfig,
        base_dir: Path = Path("."),
        roll_rad: float = 0.0,
        pitch_rad: float = 0.0,
        annotate_dir: Path | None = None,
    ) -> None:
        if not (math.isfinite(roll_rad) and math.isfinite(pitch_rad)):
            raise PerceptionConfigError(f"roll/pitch must be finite: {roll_rad}, {pitch_rad}")
        self.config = config
        self.base_dir = base_dir
        self.roll_rad = roll_rad
        self.pitch_rad = pitch_rad
        self.annotate_dir = annotate_dir
        self._detectors: dict[tuple[int, int], BallDetector] = {}
        self._lidar: LidarPipeline | None = None

    def run(self, item: InputFile) -> FileResult:
        """Detections of one input (its error when it has one)."""
        kind: Kind = item.kind or "image"
        if item.error is not None:
            return FileResult(item.path, kind, error=item.error)
        try:
            if item.kind == "cloud":
                return self._cloud(item.path)
            return self._image(item.path)
        except (VisionError, CameraError, PerceptionConfigError, LidarInputError) as exc:
            return FileResult(item.path, kind, error=_one_line(exc, item.path))
        except (OSError, cv2.error, ValueError) as exc:
            return FileResult(item.path, kind, error=f"{type(exc).__name__}: {_one_line(exc)}")
        except ImportError as exc:
            return FileResult(item.path, kind, error=f"needs {exc.name or 'a module'} "
                              "(cloud annotations: pip install 'missionkit[plots]')")

    def _detector(self, width: int, height: int) -> BallDetector:
        size = (width, height)
        detector = self._detectors.get(size)
        if detector is None:
            cam_cfg = self.config.camera
            camera = cam_cfg.camera_model(self.base_dir, size)
            detector = BallDetector(camera, self.config.vision_config(), cam_cfg.mounting())
            self._detectors[size] = detector
        return detector

    def _image(self, path: Path) -> FileResult:
        decoded = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if decoded is None or decoded.size == 0:
            return FileResult(path, "image", error="cannot decode image (corrupt or not an image)")
        image: NDArray[np.uint8] = np.ascontiguousarray(decoded, np.uint8)
        detector = self._detector(image.shape[1], image.shape[0])
        observations = detector.observe(image, self.roll_rad, self.pitch_rad)
        detections = tuple(o.to_detection(0.0) for o in observations)
        annotated = None
        if self.annotate_dir is not None:
            annotated = self._out_path(path)
            drawn = annotate_image(image, observations, self.config.colours)
            if not cv2.imwrite(str(annotated), drawn):
                return FileResult(path, "image", detections,
                                  error=f"cannot write annotation {annotated}")
        return FileResult(path, "image", detections, annotated=annotated)

    def _cloud(self, path: Path) -> FileResult:
        import open3d as o3d

        with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
            points = load_point_cloud(path, self.config.lidar.cloud_frame)
        if self._lidar is None:
            self._lidar = LidarPipeline(self.config.lidar)
        lidar = self._lidar
        detections = tuple(lidar.process(points, 0.0, self.roll_rad, self.pitch_rad))
        annotated = None
        if self.annotate_dir is not None:
            annotated = self._out_path(path)
            level, _ = lidar.to_level_frame(points[np.all(np.isfinite(points), axis=1)],
                                            self.roll_rad, self.pitch_rad)
            plot_cloud(level, lidar, detections, annotated, title=path.name)
        return FileResult(path, "cloud", detections, annotated=annotated)

    def _out_path(self, path: Path) -> Path:
        assert self.annotate_dir is not None
        self.annotate_dir.mkdir(parents=True, exist_ok=True)
        return self.annotate_dir / f"{path.stem}_{path.suffix.lstrip('.').lower()}_detect.png"


def _one_line(exc: Exception, path: Path | None = None) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    if path is not None:
        text = text.removeprefix(f"{path}: ")
    return text


def _colour_mask(hsv: NDArray[np.uint8], spec: ColourSpec) -> NDArray[np.uint8]:
    mask = np.zeros(hsv.shape[:2], np.uint8)
    for box in spec.hsv:
        hue_ranges = ([(box.h_min, 179), (0, box.h_max)] if box.wraps
                      else [(box.h_min, box.h_max)])
        for h0, h1 in hue_ranges:
            part = cv2.inRange(hsv, (h0, box.s_min, box.v_min), (h1, box.s_max, box.v_max))
            mask = np.asarray(cv2.bitwise_or(mask, part), np.uint8)
    return mask


def annotate_image(image_bgr: NDArray[np.uint8], observations: Sequence[BallObservation],
                   colours: Sequence[ColourSpec]) -> NDArray[np.uint8]:
    """A copy of the frame with each ball's colour contour, fitted circle and label drawn.

    The circle (white, 2 px) is the fitted silhouette; contours (magenta, 1 px, on top)
    are the outlines of the colour's mask near the ball (reflections included, so a
    dropped mirror image shows as a contour without a circle); the label gives colour
    and range.
    """
    out = image_bgr.copy()
    specs = {c.name: c for c in colours}
    height, width = out.shape[:2]
    for obs in observations:
        u, v = obs.centre_px
        r = max(obs.radius_px, 1.0)
        x0, y0 = max(0, int(u - 2 * r) - 4), max(0, int(v - 2 * r) - 4)
        x1, y1 = min(width, int(u + 2 * r) + 5), min(height, int(v + 2 * r) + 5)
        centre = (round(u), round(v))
        cv2.circle(out, centre, round(r), (255, 255, 255), 2, cv2.LINE_AA)
        spec = specs.get(obs.colour)
        if spec is not None and x1 > x0 and y1 > y0:
            hsv = np.asarray(cv2.cvtColor(image_bgr[y0:y1, x0:x1], cv2.COLOR_BGR2HSV), np.uint8)
            contours, _ = cv2.findContours(_colour_mask(hsv, spec), cv2.RETR_EXTERNAL,
                                           cv2.CHAIN_APPROX_NONE)
            cv2.drawContours(out, contours, -1, (255, 0, 255), 1, offset=(x0, y0))
        cv2.drawMarker(out, centre, (255, 255, 255), cv2.MARKER_CROSS, 8, 1)
        label = f"{obs.colour} {obs.range_m:.1f} m"
        size, _ = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, 0.5, 1)
        tx = int(np.clip(u - size[0] / 2, 2, max(2, width - size[0] - 2)))
        ty = int(v - r - 8) if v - r - 8 > size[1] + 2 else int(v + r + size[1] + 8)
        cv2.rectangle(out, (tx - 2, ty - size[1] - 3), (tx + size[0] + 2, ty + 4), (0, 0, 0), -1)
        cv2.putText(out, label, (tx, ty), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1,
                    cv2.LINE_AA)
    return out


def plot_cloud(level_points: NDArray[np.float64], lidar: LidarPipeline,
               detections: Sequence[Detection], out_path: Path, title: str = "") -> None:
    """Top-down PNG of a cloud: water points blue, others grey, clusters boxed and labelled.

    Axes: starboard (y) to the right, forward (x) up, metres from the reference point.
    Accepted clusters are boxed red with their range, rejected ones dashed grey.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle

    stats = lidar.last_stats
    cfg = lidar.config
    fig, ax = plt.subplots(figsize=(7.0, 7.0), dpi=100)
    try:
        # Zoom on what stands above the water (clusters are ~1 m), not the whole crop.
        limit = 10.0
        if stats is not None and level_points.size:
            height = stats.plane.height_m(level_points)
            clearance = max(cfg.water_clearance_m, cfg.water_sigma_factor * stats.plane.sigma_m)
            water = height <= clearance
            ax.scatter(level_points[water, 1], level_points[water, 0], s=0.5, c="tab:blue",
                       alpha=0.35, linewidths=0)
            ax.scatter(level_points[~water, 1], level_points[~water, 0], s=3.0, c="0.2",
                       linewidths=0)
            for cluster in stats.clusters:
                lo, hi = cluster.box_min_m, cluster.box_max_m
                limit = max(limit, float(np.abs(np.concatenate((lo[:2], hi[:2]))).max()) + 4.0)
                pad = 0.3
                colour = "tab:red" if cluster.accepted else "0.45"
                ax.add_patch(Rectangle(
                    (lo[1] - pad, lo[0] - pad), hi[1] - lo[1] + 2 * pad, hi[0] - lo[0] + 2 * pad,
                    fill=False, lw=1.5, ec=colour, ls="-" if cluster.accepted else "--"))
                if not cluster.accepted:
                    size = max(cluster.lateral_extent_m, cluster.height_extent_m)
                    ax.annotate(f"rejected {size:.2f} m", (hi[1] + pad, hi[0] + pad),
                                fontsize=7, color=colour)
        for det in detections:
            ax.plot(det.y_body_m, det.x_body_m, "+", color="tab:red", ms=10, mew=1.5)
            ax.annotate(f"ball {det.range_m:.1f} m, {math.degrees(det.bearing_rad):+.1f} deg",
                        (det.y_body_m, det.x_body_m), xytext=(8, 8), textcoords="offset points",
                        color="tab:red", fontsize=8)
        ax.plot(0.0, 0.0, "^", color="k", ms=8)
        limit = min(limit, cfg.max_range_m)
        ax.set_xlim(-limit, limit)
        ax.set_ylim(-0.25 * limit, 1.75 * limit)
        ax.set_aspect("equal")
        ax.set_xlabel("starboard y, m")
        ax.set_ylabel("forward x, m")
        ax.set_title(f"{title}: {len(detections)} ball(s)" if title else "lidar, top-down")
        ax.grid(alpha=0.3)
        handles = [
            Line2D([], [], marker="o", ls="", color="tab:blue", alpha=0.5, label="water"),
            Line2D([], [], marker="o", ls="", color="0.2", label="above water"),
            Line2D([], [], ls="-", color="tab:red", label="ball cluster"),
            Line2D([], [], ls="--", color="0.45", label="rejected cluster"),
            Line2D([], [], marker="^", ls="", color="k", label="boat, bow up"),
        ]
        ax.legend(handles=handles, loc="lower right", fontsize=8)
        fig.savefig(out_path)
    finally:
        plt.close(fig)
