"""The ``sensors`` perception mode: synthetic camera and lidar through the onboard chain.

Each control tick, a camera frame is due every ``1 / camera_fps`` and a lidar scan
every ``1 / lidar_hz`` seconds of sim time (a frame is due when ``t >= next_t``; a
frame missed because the rate is above the control rate is skipped, as the
onboard latest-value links skip it). Both sensors render the run's balls from the
true pose (position and heading; roll and pitch from the INS solution) with the
vessel's perception settings (:func:`missionkit.perception.config.load_perception`):
:class:`~missionkit.sim.render_camera.CameraRenderer` and
:class:`~missionkit.sim.render_lidar.SyntheticLidar`. Then the onboard path, as in
:mod:`missionkit.onboard.perception`: the real
:class:`~missionkit.perception.vision.BallDetector` and
:class:`~missionkit.perception.lidar.LidarPipeline`, and the onboard
:class:`~missionkit.perception.chain.PerceptionChain` at every tick (fusion,
placement with the INS solution, not the truth, and the tracker), built with the
vessel's tracker settings and the world's ``track_hold_s`` over their hold
(:meth:`PerceptionSim.tracker_config
<missionkit.sim.perception.config.PerceptionSim.tracker_config>`). The frames of the
world's dropout chain (:class:`BurstDropout`, one step per frame of the faster
sensor) are lost for both sensors at once, and not rendered.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from missionkit.guidance.angles import wrap_pi
from missionkit.guidance.state import NavState
from missionkit.perception.chain import PerceptionChain
from missionkit.perception.config import PerceptionConfigError, load_perception, settings_folder
from missionkit.perception.fusion import FusionConfig
from missionkit.perception.lidar import LidarPipeline
from missionkit.perception.lidar_config import LidarConfig
from missionkit.perception.tracking import Tracker
from missionkit.perception.types import Detection, TrackedObject
from missionkit.perception.vision import BallDetector
from missionkit.sim.perception.config import PerceptionSim
from missionkit.sim.perception.dropout import DETECTION_SALT, DROPOUT_SALT, BurstDropout
from missionkit.sim.render_camera import BALL_BGR, Ball, CameraRenderer, SceneConfig
from missionkit.sim.render_lidar import BallTarget, LidarPose, SyntheticLidar, SyntheticLidarConfig
from missionkit.sim.vessel import VesselState
from missionkit.sim.world import WorldObject

__all__ = [
    "STAGES",
    "SensorPerception",
    "SensorSetupError",
    "check_paintable",
    "lidar_targets",
    "synthetic_lidar",
]

_LOG = logging.getLogger("missionkit.sim.perception")
_EPS_S = 1e-6
#: Names of the timed stages (:attr:`SensorPerception.stage_s`).
STAGES = ("render_camera", "render_lidar", "camera_pipeline", "lidar_pipeline",
          "fusion_tracker")


class SensorSetupError(ValueError):
    """Perception settings or balls the synthetic sensors cannot work with."""


def check_paintable(balls: Sequence[tuple[str, str | None]]) -> None:
    """Check that the synthetic camera can paint each ``(where, colour)``.

    Raises:
        SensorSetupError: The first ball whose colour the renderer does not know.
    """
    for where, colour in balls:
        if colour not in BALL_BGR:
            raise SensorSetupError(
                f"{where}: the synthetic camera cannot paint colour {colour!r}; "
                f"known: {', '.join(sorted(BALL_BGR))}")


def synthetic_lidar(lidar: LidarConfig) -> SyntheticLidar:
    """The synthetic lidar mounted and scanning as the vessel's ``lidar`` settings say
    (lever arm, mounting angles, reference height, rate, azimuth step, range noise)."""
    return SyntheticLidar(SyntheticLidarConfig(
        lever_arm_m=lidar.lever_arm_m,
        mount_rpy_rad=(lidar.mount_roll_rad, lidar.mount_pitch_rad, lidar.mount_yaw_rad),
        reference_height_m=lidar.reference_height_m,
        rate_hz=lidar.scan_rate_hz,
        azimuth_step_deg=math.degrees(lidar.azimuth_resolution_rad),
        range_sigma_m=lidar.range_sigma_m,
    ))


def lidar_targets(balls: Sequence[Any]) -> list[BallTarget]:
    """The lidar's targets for balls with ``x_m``, ``y_m`` and ``size_m`` (floating on
    the water, as the camera draws them)."""
    return [BallTarget(b.x_m, b.y_m, b.size_m, 1.0) for b in balls]


class SensorPerception:
    """Synthetic camera and lidar frames through the real pipelines, fusion and tracker.

    Args:
        objects: The run's balls.
        config: The world's ``perception`` section (rates, image size, dropouts).
        perception_path: The vessel file (or a perception file) whose settings give
            the camera and lidar models and mountings.
        seed: The run's seed: camera, lidar and dropout streams are
            ``default_rng([seed, salt, k])``.
        timer: A clock (``time.perf_counter``) to time the stages with, for
            benchmarks; None (the default) times nothing.

    Attributes:
        frames: Outputs of the last call: ``camera`` (BGR image, height x width x 3)
            and ``lidar`` (N x 3 points, sensor frame) for the frames made in it.
        chain: Fusion, placement and tracker (the onboard chain).
        tracker: The chain's tracker.
        fusion: The chain's fusion settings.
        dropout: The dropout chain.
        last_camera: Camera detections of the last camera frame made.
        last_lidar: Lidar detections of the last scan made.
        errors: Frames whose pipeline raised, by sensor (logged, then skipped).
        timer: The clock the stages are timed with, or None.
        stage_s: With a ``timer``, the duration of each stage each time it ran.

    Raises:
        SensorSetupError: The settings cannot be read, or a ball has a colour the
            camera cannot paint.
    """

    def __init__(self, objects: Sequence[WorldObject], config: PerceptionSim,
                 perception_path: Path, seed: int,
                 timer: Callable[[], float] | None = None) -> None:
        try:
            pcfg, _source = load_perception(perception_path)
        except PerceptionConfigError as exc:
            raise SensorSetupError(str(exc)) from None
        check_paintable([(f"objects[{k}] (id {o.id})", o.colour) for k, o in enumerate(objects)])
        base = settings_folder(perception_path)
        self.config = config
        camera = pcfg.camera.camera_model(base, (config.camera_width_px,
                                                 config.camera_height_px))
        mounting = pcfg.camera.mounting()
        self.renderer = CameraRenderer(camera, mounting,
                                       np.random.default_rng([seed, DETECTION_SALT, 1]),
                                       SceneConfig())
        self.detector = BallDetector(camera, pcfg.vision_config(), mounting)
        lid = pcfg.lidar.model_copy(update={"scan_rate_hz": config.lidar_hz})
        self.lidar = synthetic_lidar(lid)
        self.pipeline = LidarPipeline(lid)
        self._lidar_rng = np.random.default_rng([seed, DETECTION_SALT, 2])
        self.chain = PerceptionChain(config.tracker_config(pcfg))
        self._cam_period_s = 1.0 / config.camera_fps
        self._lidar_period_s = 1.0 / config.lidar_hz
        self.dropout = BurstDropout(config.dropout_fraction, config.dropout_burst_s,
                                    1.0 / config.frame_rate_hz,
                                    np.random.default_rng([seed, DROPOUT_SALT]))
        # Balls beyond this never give a return or more than a pixel or two.
        self._reach_m = max(self.lidar.config.max_range_m, 100.0)
        self._xy = np.array([[o.x_m, o.y_m] for o in objects], float).reshape(-1, 2)
        self._balls = [Ball(o.x_m, o.y_m, o.colour, o.size_m) for o in objects]
        self._targets = lidar_targets(objects)
        self._n_cam = self._n_lidar = 0
        self.frames: dict[str, Any] = {}
        self.last_camera: list[Detection] = []
        self.last_lidar: list[Detection] = []
        self.errors = {"camera": 0, "lidar": 0}
        self.timer = timer
        self.stage_s: dict[str, list[float]] = {name: [] for name in STAGES}

    @property
    def tracker(self) -> Tracker:
        """The chain's tracker."""
        return self.chain.tracker

    @property
    def fusion(self) -> FusionConfig:
        """The chain's fusion settings."""
        return self.chain.fusion

    def _due(self, t_s: float, camera: bool) -> bool:
        period = self._cam_period_s if camera else self._lidar_period_s
        n = self._n_cam if camera else self._n_lidar
        if n * period > t_s + _EPS_S:
            return False
        n = math.floor((t_s + _EPS_S) / period) + 1  # skip frames the tick rate missed
        if camera:
            self._n_cam = n
        else:
            self._n_lidar = n
        return True

    def _time(self, stage: str, start: float) -> float:
        if self.timer is None:
            return 0.0
        now = self.timer()
        self.stage_s[stage].append(now - start)
        return now

    def tracks(self, t_s: float, truth: VesselState, nav: NavState | None
               ) -> list[TrackedObject]:
        """Render the frames due at ``t_s``, run the pipelines, fuse and track."""
        self.frames = {}
        camera_due = self._due(t_s, camera=True)
        lidar_due = self._due(t_s, camera=False)
        clock = self.timer
        if nav is None or not (camera_due or lidar_due) or self.dropout.lost(t_s):
            start = clock() if clock is not None else 0.0
            out = self.chain.update([], [], [], nav, t_s)
            self._time("fusion_tracker", start)
            return out
        near = np.flatnonzero(
            np.hypot(self._xy[:, 0] - truth.x_m, self._xy[:, 1] - truth.y_m) < self._reach_m)
        camera: list[Detection] = []
        lidar: list[Detection] = []
        start = clock() if clock is not None else 0.0
        if camera_due:
            pose = NavState(t_s, truth.x_m, truth.y_m, wrap_pi(truth.psi_rad),
                            roll_rad=nav.roll_rad, pitch_rad=nav.pitch_rad)
            image = self.renderer.render(pose, [self._balls[k] for k in near]).image_bgr
            self.frames["camera"] = image
            start = self._time("render_camera", start)
            try:
                camera = self.detector.detect(image, t_s, nav.roll_rad, nav.pitch_rad)
            except Exception:  # as onboard: a failing frame is logged, counted, skipped
                self.errors["camera"] += 1
                _LOG.exception("camera pipeline failed at t=%.1f s", t_s)
            self.last_camera = camera
            start = self._time("camera_pipeline", start)
        if lidar_due:
            lpose = LidarPose(truth.x_m, truth.y_m, truth.psi_rad, nav.roll_rad,
                              nav.pitch_rad, truth.u_mps, truth.v_mps, truth.r_rps)
            scan = self.lidar.render(lpose, [self._targets[k] for k in near],
                                     self._lidar_rng, t_s)
            self.frames["lidar"] = scan.points_xyz
            start = self._time("render_lidar", start)
            try:
                lidar = self.pipeline.process(scan.points_xyz, t_s, nav.roll_rad,
                                              nav.pitch_rad, nav.yaw_rate_rps, nav.u_mps,
                                              nav.v_mps)
            except Exception:
                self.errors["lidar"] += 1
                _LOG.exception("lidar pipeline failed at t=%.1f s", t_s)
            self.last_lidar = lidar
            start = self._time("lidar_pipeline", start)
        out = self.chain.update(camera, lidar, [], nav, t_s)
        self._time("fusion_tracker", start)
        return out
