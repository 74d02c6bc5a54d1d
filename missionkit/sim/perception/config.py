"""How a simulated boat perceives the world's balls: the ``perception:`` section of a world.

Three modes, from cheapest to most faithful:

``perfect``
    Every ball within ``range_m`` of the true position is a perfect, confirmed track.
``tracks``
    Track-level noise: each frame (``rate_hz``) every ball within range is detected
    with ``detect_probability``, displaced by ``position_sigma_m``, its colour
    swapped with ``colour_error_probability``; frames are dropped in bursts
    (``dropout_fraction`` of them, bursts of ``dropout_burst_s`` on average); the
    detections go through the real tracker.
``sensors``
    The synthetic camera and lidar render each frame and the real OpenCV and
    Open3D pipelines, fusion and tracker turn them into tracks (the onboard chain).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

if TYPE_CHECKING:
    from missionkit.perception.config import PerceptionConfig
    from missionkit.perception.tracking import TrackerConfig

__all__ = ["PerceptionSim"]


class PerceptionSim(BaseModel):
    """The ``perception:`` section of a world file.

    Attributes:
        mode: ``perfect``, ``tracks`` or ``sensors`` (see the module docstring).
        range_m: Detection range of the ``perfect`` and ``tracks`` modes.
        rate_hz: Detection frames per second (``tracks``).
        detect_probability: Chance a ball in range is detected in one frame.
        position_sigma_m: One-sigma position noise of a detection.
        colour_error_probability: Chance a detection reports another ball colour.
        false_alarms_per_frame: Mean number of spurious detections per frame.
        dropout_fraction: Long-run fraction of frames lost (all sensors at once).
        dropout_burst_s: Mean length of a burst of lost frames.
        camera_fps: Camera frame rate (``sensors``).
        lidar_hz: Lidar scan rate (``sensors``).
        camera_width_px: Rendered image width (``sensors``).
        camera_height_px: Rendered image height (``sensors``).
        track_hold_s: How long the tracker keeps a confirmed track without a detection
            (``tracks`` and ``sensors``), over the vessel's ``tracker.hold_s``; None
            keeps the vessel's (5 s by default). A test-world knob: every other tracker
            setting is the vessel's (:meth:`tracker_config`). A ball that leaves the
            range for longer than this comes back as a new track (docs/sim-perception.md).

    The dropout chain steps once per frame (``rate_hz`` in ``tracks``, the faster of
    ``camera_fps`` and ``lidar_hz`` in ``sensors``); a burst lasts at least one frame,
    so a loss fraction above one half needs bursts of several frames.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    mode: Literal["perfect", "tracks", "sensors"] = "perfect"
    range_m: float = Field(25.0, gt=0.0, le=500.0)
    rate_hz: float = Field(10.0, gt=0.0, le=100.0)
    detect_probability: float = Field(1.0, ge=0.0, le=1.0)
    position_sigma_m: float = Field(0.0, ge=0.0, le=20.0)
    colour_error_probability: float = Field(0.0, ge=0.0, le=1.0)
    false_alarms_per_frame: float = Field(0.0, ge=0.0, le=20.0)
    dropout_fraction: float = Field(0.0, ge=0.0, lt=1.0)
    dropout_burst_s: float = Field(2.0, gt=0.0, le=600.0)
    camera_fps: float = Field(10.0, gt=0.0, le=60.0)
    lidar_hz: float = Field(10.0, gt=0.0, le=40.0)
    camera_width_px: int = Field(1280, ge=64, le=4096)
    camera_height_px: int = Field(720, ge=48, le=4096)
    track_hold_s: float | None = Field(None, ge=2.0, le=86400.0)

    def tracker_config(self, boat: PerceptionConfig | None = None) -> TrackerConfig:
        """The simulated boat's tracker settings (``tracks`` and ``sensors`` modes).

        The boat's own (the ``tracker:`` section of its perception file, as onboard),
        with this world's ``track_hold_s``, when given, over their ``hold_s``: the
        world's knob wins, every other field is the boat's.

        Args:
            boat: The vessel's perception settings, or None (no perception file for
                the vessel): the tracker's defaults.
        """
        from missionkit.perception.config import PerceptionConfig

        config = (boat or PerceptionConfig()).tracker_config()
        if self.track_hold_s is None:
            return config
        return replace(config, hold_s=self.track_hold_s)

    @property
    def frame_rate_hz(self) -> float:
        """Steps per second of the dropout chain: one per frame of the fastest source."""
        if self.mode == "sensors":
            return max(self.camera_fps, self.lidar_hz)
        return self.rate_hz

    @model_validator(mode="after")
    def _dropout_possible(self) -> PerceptionSim:
        # Mean burst in frames L >= 1; the chain leaves the good state with
        # p = f / (1 - f) / L per frame, which must not exceed 1.
        f = self.dropout_fraction
        if f > 0.0:
            burst_frames = max(1.0, self.dropout_burst_s * self.frame_rate_hz)
            if f / (1.0 - f) / burst_frames > 1.0:
                need_s = f / (1.0 - f) / self.frame_rate_hz
                raise ValueError(
                    f"dropout_fraction {f} with bursts of {self.dropout_burst_s} s at "
                    f"{self.frame_rate_hz:g} frames/s is impossible (the gaps between bursts "
                    f"would be shorter than a frame): make dropout_burst_s at least "
                    f"{need_s:.3g} s"
                )
        return self
