"""Perception settings of one boat (camera, ball colours, lidar), read from a vessel's files.

The settings live under a top-level ``perception:`` key. The vessel loader
(:func:`missionkit.sim.params.load_vessel`) refuses unknown top-level keys, so the
section sits in a file of its own, ``perception/<vessel stem>.yaml`` in the vessel
file's folder (``vessels/perception/otter.yaml`` for ``vessels/otter.yaml``); the
``vessels/*.yaml`` globs of the vessel tools then do not see it. A ``perception:``
key in the vessel file itself is read first, should the vessel loader ever take it.

Relative paths (the camera calibration) are taken from the vessel file's folder
(:func:`settings_folder`). Angles are radians and lengths metres, as in
:class:`CameraMounting`, :class:`LidarConfig` and :class:`TrackerConfig`, whose field
names these sections reuse.

The ``tracker:`` section is the boat's one tracker configuration: the perception
chain (:class:`missionkit.perception.chain.PerceptionChain`) is built from it onboard
and in the simulator, so the same boat tracks the same way in both (a simulated
world may still set the hold, see docs/sim-perception.md).

Problems are reported as ``path:line:col: error [code] message`` lines, every
problem at once, through the mission loader's position-keeping YAML reader.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator

from missionkit.perception.colours import DEFAULT_COLOURS, ColourSpec, VisionConfig
from missionkit.perception.lidar_config import LidarConfig
from missionkit.perception.tracking import TrackerConfig, TrackerError
from missionkit.perception.types import Source

if TYPE_CHECKING:
    from missionkit.perception.camera import CameraModel, CameraMounting

__all__ = [
    "CameraSettings",
    "PerceptionConfig",
    "PerceptionConfigError",
    "TrackerSettings",
    "load_perception",
    "perception_file_for",
    "settings_folder",
]

#: Default horizontal field of view: the paper's camera (section 2.1.2).
_PAPER_HFOV_RAD = math.radians(98.2)


class PerceptionConfigError(ValueError):
    """A perception file that is missing, not YAML, or holds bad settings (with positions)."""


class CameraSettings(BaseModel):
    """Camera intrinsics (a calibration file or an ideal lens) and mounting.

    The mounting fields are those of :class:`missionkit.perception.camera.CameraMounting`.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    calibration: str | None = Field(
        None, description="OpenCV FileStorage calibration (missionkit calibrate), relative "
        "to the vessel file's folder; when set, hfov_rad and the image size are not used.")
    hfov_rad: float = Field(_PAPER_HFOV_RAD, gt=0.0, lt=math.pi,
                            description="Horizontal field of view of an ideal lens.")
    image_width: int = Field(1280, gt=0, description="Image width of the ideal lens, pixels.")
    image_height: int = Field(720, gt=0, description="Image height of the ideal lens, pixels.")
    height_m: float = Field(1.5, gt=0.0, description="Optical centre above the waterline.")
    x_m: float = Field(0.0, description="Optical centre forward of the reference point.")
    y_m: float = Field(0.0, description="Optical centre to starboard of the reference point.")
    yaw_rad: float = Field(0.0, description="Optical axis azimuth from the bow, clockwise.")
    pitch_rad: float = Field(0.0, ge=-1.5, le=1.5,
                             description="Optical axis elevation, positive up (tilted down < 0).")
    roll_rad: float = Field(0.0, ge=-1.5, le=1.5, description="Rotation about the optical axis.")

    def mounting(self) -> CameraMounting:
        """The mounting as the detector takes it."""
        from missionkit.perception.camera import CameraMounting

        return CameraMounting(height_m=self.height_m, x_m=self.x_m, y_m=self.y_m,
                              yaw_rad=self.yaw_rad, pitch_rad=self.pitch_rad,
                              roll_rad=self.roll_rad)

    def camera_model(self, base_dir: Path, image_size: tuple[int, int] | None = None
                     ) -> CameraModel:
        """The intrinsics: read from the calibration file, else an ideal lens.

        Args:
            base_dir: Folder relative calibration paths start from.
            image_size: (width, height) of the frames; an ideal lens keeps its field of
                view across the frame's own width when given (a resized recording).

        Raises:
            PerceptionConfigError: The calibration file is missing or bad.
        """
        from missionkit.perception.camera import CameraError, CameraModel

        if self.calibration is not None:
            path = Path(self.calibration)
            if not path.is_absolute():
                path = base_dir / path
            try:
                return CameraModel.from_file(path)
            except CameraError as exc:
                raise PerceptionConfigError(f"camera.calibration: {exc}") from None
        width, height = image_size or (self.image_width, self.image_height)
        return CameraModel.from_fov(self.hfov_rad, width, height)


#: The tracker's own defaults: the ``tracker:`` section's defaults are these, not copies.
_TRACKER = TrackerConfig()


class TrackerSettings(BaseModel):
    """The tracker section: the fields of :class:`TrackerConfig`, typed and bounded.

    Defaults are :class:`TrackerConfig`'s. The bounds are its own checks, each on the
    field it concerns so that a bad value is reported at its line and column, with
    ``hold_s`` at least 2 s (as the tracker's docs and a simulated world's
    ``track_hold_s`` ask) and every number finite.
    """

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    gate_sigmas: float = Field(_TRACKER.gate_sigmas, gt=0.0,
                               description="Association gate in combined sigmas.")
    min_gate_m: float = Field(_TRACKER.min_gate_m, gt=0.0,
                              description="Smallest gate (each axis of the gate ellipse).")
    max_gate_m: float = Field(_TRACKER.max_gate_m, gt=0.0,
                              description="Largest gate (each axis), at least min_gate_m.")
    process_noise_m2ps: float = Field(_TRACKER.process_noise_m2ps, ge=0.0,
                                      description="Position variance added per second.")
    max_sigma_m: float = Field(_TRACKER.max_sigma_m, gt=0.0,
                               description="Cap of a held track's sigma.")
    confirm_hits: int = Field(_TRACKER.confirm_hits, ge=1,
                              description="M of the M-of-N confirmation.")
    confirm_window: int = Field(_TRACKER.confirm_window, ge=1,
                                description="N: calls after birth, at least confirm_hits.")
    hold_s: float = Field(_TRACKER.hold_s, ge=2.0,
                          description="How long a confirmed track is kept without detection.")
    merge_distance_m: float = Field(_TRACKER.merge_distance_m, ge=0.0,
                                    description="Tracks closer than this are merged.")
    merge_sigmas: float = Field(_TRACKER.merge_sigmas, ge=0.0,
                                description="Tracks within this many combined sigmas merge.")
    colour_mismatch_cost: float = Field(_TRACKER.colour_mismatch_cost, ge=0.0,
                                        description="Cost added for a colour disagreement.")
    size_smoothing: float = Field(_TRACKER.size_smoothing, gt=0.0, le=1.0,
                                  description="Weight of a new size measurement.")
    weak_birth_exclusion_m: float = Field(
        _TRACKER.weak_birth_exclusion_m, ge=0.0,
        description="No camera- or radar-born track this close to a confirmed one.")
    camera_floor_fraction: float = Field(
        _TRACKER.camera_floor_fraction, ge=0.0, le=1.0,
        description="A camera-only track keeps this fraction of its latest fix's sigma.")
    birth_sources: frozenset[Source] = Field(
        cast("frozenset[Source]", _TRACKER.birth_sources),
        description="Sources whose unassigned detections start tracks.")
    vote_sources: frozenset[Source] = Field(
        cast("frozenset[Source]", _TRACKER.vote_sources),
        description="Sources whose colour counts in the vote.")

    @field_validator("max_gate_m")
    @classmethod
    def _gate_bounds_ordered(cls, value: float, info: ValidationInfo) -> float:
        low = info.data.get("min_gate_m")
        if low is not None and value < low:
            raise ValueError(f"must be at least min_gate_m ({low:g}), got {value:g}")
        return value

    @field_validator("confirm_window")
    @classmethod
    def _window_holds_the_hits(cls, value: int, info: ValidationInfo) -> int:
        hits = info.data.get("confirm_hits")
        if hits is not None and value < hits:
            raise ValueError(f"must be at least confirm_hits ({hits}), got {value}")
        return value

    @model_validator(mode="after")
    def _tracker_takes_it(self) -> TrackerSettings:
        try:  # every check of the tracker's own, should one be added there only
            self.tracker_config()
        except TrackerError as exc:
            raise ValueError(str(exc)) from None
        return self

    def tracker_config(self) -> TrackerConfig:
        """The settings as the tracker takes them."""
        return TrackerConfig(**{name: getattr(self, name) for name in type(self).model_fields})


class PerceptionConfig(BaseModel):
    """Every perception setting of one boat; each section has working defaults.

    Attributes:
        camera: Intrinsics and mounting of the camera.
        colours: Ball colours (HSV boxes, diameters); defaults from ``DEFAULT_COLOURS``.
        vision: Detector tuning (:class:`VisionConfig` fields other than ``colours``).
        lidar: Lidar mounting and pipeline settings (:class:`LidarConfig` fields).
        tracker: Tracker settings (:class:`TrackerConfig` fields, its defaults).
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    camera: CameraSettings = Field(default_factory=CameraSettings)
    colours: tuple[ColourSpec, ...] = Field(DEFAULT_COLOURS, min_length=1, max_length=8)
    vision: VisionConfig = Field(default_factory=VisionConfig)
    lidar: LidarConfig = Field(default_factory=LidarConfig)
    tracker: TrackerSettings = Field(default_factory=TrackerSettings)

    @model_validator(mode="after")
    def _colours_in_one_place(self) -> PerceptionConfig:
        if "colours" in self.vision.model_fields_set:
            raise ValueError("vision.colours: give the colours in the `colours` section")
        names = [c.name for c in self.colours]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"colours: names must be unique, repeated: {', '.join(twice)}")
        return self

    def vision_config(self) -> VisionConfig:
        """The detector settings with this boat's colours."""
        return self.vision.model_copy(update={"colours": self.colours})

    def tracker_config(self) -> TrackerConfig:
        """This boat's tracker settings: the one source of them, onboard and simulated."""
        return self.tracker.tracker_config()


def perception_file_for(vessel_path: str | Path) -> Path:
    """Where a vessel's separate perception file is: ``<folder>/perception/<stem>.yaml``."""
    vessel = Path(vessel_path)
    return vessel.parent / "perception" / f"{vessel.stem}.yaml"


def settings_folder(path: str | Path) -> Path:
    """The folder a perception setting's relative paths start from: the vessel file's.

    Args:
        path: The vessel file, or its perception file (``<folder>/perception/<stem>.yaml``,
            whose settings are then relative to ``<folder>``).
    """
    folder = Path(path).parent
    return folder.parent if folder.name == "perception" else folder


def _read(path: Path) -> tuple[Any, Any, Any]:
    """Parse ``path`` keeping positions; returns (data, source map, report)."""
    from missionkit.mission.diagnostics import Report
    from missionkit.mission.loader import SourceMap, parse_yaml

    report = Report(str(path))
    smap = SourceMap()
    try:
        raw = path.read_bytes()
    except IsADirectoryError:
        raise PerceptionConfigError(f"{path}: error [io-error] is a directory") from None
    except FileNotFoundError:
        raise PerceptionConfigError(f"{path}: error [io-error] no such file") from None
    except OSError as exc:
        raise PerceptionConfigError(
            f"{path}: error [io-error] cannot read: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise PerceptionConfigError(
            f"{path}: error [encoding] byte {exc.start} is not UTF-8") from None
    data = parse_yaml(text, report, smap) if text.strip() else {}
    return data, smap, report


def _fail(report: Any) -> PerceptionConfigError:
    diags = report.sorted()
    # Pydantic also calls a tuple "too short" when one of its items failed (the failed
    # item is left out of the count): keep that only when it is the sole complaint.
    if len(diags) > 1:
        diags = [d for d in diags if "after validation, not" not in d.message] or diags
    lines = []
    for d in diags:
        where = f"{d.path}:{d.line}:{d.col}" if d.line else d.path
        hint = f" ({d.hint})" if d.hint else ""
        lines.append(f"{where}: {d.severity} [{d.code}] {d.message}{hint}")
    return PerceptionConfigError("\n".join(lines))


def load_perception(vessel_path: str | Path) -> tuple[PerceptionConfig, Path | None]:
    """Read a vessel's perception settings.

    The vessel file's own ``perception:`` key is used if there is one, else the
    separate file :func:`perception_file_for` names; with neither, the defaults.

    Args:
        vessel_path: The vessel file (``vessels/otter.yaml``). A perception file
            itself (one whose only top-level key is ``perception``) is taken too.

    Returns:
        (settings, file they were read from or None for the defaults).

    Raises:
        PerceptionConfigError: The vessel file is missing or not YAML, or the
            settings are bad: one ``path:line:col: error [code] message`` line each.
    """
    from missionkit.mission.structure import validate_model

    vessel = Path(vessel_path)
    data, smap, report = _read(vessel)
    source = vessel
    if report.has_errors:
        raise _fail(report)
    if not isinstance(data, dict):
        raise PerceptionConfigError(f"{vessel}: error [not-a-mapping] expected a mapping of "
                                    f"keys, got {type(data).__name__}")
    if "perception" not in data:
        sidecar = perception_file_for(vessel)
        if not sidecar.is_file():
            return PerceptionConfig(), None
        data, smap, report = _read(sidecar)
        source = sidecar
        if report.has_errors:
            raise _fail(report)
        if not isinstance(data, dict) or "perception" not in data:
            raise PerceptionConfigError(
                f"{sidecar}: error [missing-key] missing key `perception` at the top")
        extra = sorted(k for k in data if k != "perception")
        for key in extra:
            report.error(smap.key((key,)), "unknown-key",
                         f"unknown key `{key}` beside `perception`")
    section = data["perception"]
    if section is None:
        section = {}
    if not isinstance(section, dict):
        report.error(smap.value(("perception",)), "wrong-type",
                     "`perception` must be a mapping")
        raise _fail(report)
    config = validate_model(PerceptionConfig, section, ("perception",), smap, report,
                            what="perception")
    if config is None or report.has_errors:
        raise _fail(report)
    return config, source
