"""Optional sensor feeds of the emulator: radar over TCP, lidar over UDP, camera over RTSP.

On the boat the MMW radar sits behind the same serial server as the INS (its own TCP
port), the lidar sends UDP packets straight to the autonomy computer and the camera is
an IP camera read over RTSP (paper Fig. 4, section 2.2.2). :class:`SensorFeeds` renders
all three from the true pose and the world file's balls with the simulator's renderers,
mounted as the vessel's perception settings say (the ``sensors`` mode of ``missionkit
sim`` builds them the same way, :mod:`missionkit.sim.perception.sensors`): radar
frames as ``missionkit-ascii`` lines (:func:`missionkit.links.radar_driver.encode_frame`),
lidar revolutions as Velodyne VLP-16 data packets
(:func:`missionkit.sim.render_lidar.render_vlp16_packets`) and camera frames as BGR
images, which :class:`~missionkit.lowlevel.camera.CameraServer` serves. Nothing here
opens a socket; the emulator sends the bytes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from missionkit.guidance.state import NavState
from missionkit.lowlevel.config import LowLevelSimError

__all__ = ["SensorBall", "SensorFeeds", "balls_from_objects"]


@dataclass(frozen=True, slots=True)
class SensorBall:
    """A ball of the world for the emulator's sensors.

    Attributes:
        x_m: North position.
        y_m: East position.
        size_m: Diameter.
        colour: Paint colour (None: the camera cannot draw it).
    """

    x_m: float
    y_m: float
    size_m: float = 0.5
    colour: str | None = None

    @property
    def diameter_m(self) -> float:
        """The diameter, under the name the radar renderer reads."""
        return self.size_m


def balls_from_objects(
    objects: Sequence[Mapping[str, Any]], where: str = "world"
) -> list[SensorBall]:
    """Balls of a world file's ``objects`` (``x_m``/``y_m`` or ``x``/``y``, optional
    ``size_m`` or ``diameter_m``, default 0.5 m, and ``colour``).

    Raises:
        LowLevelSimError: An object without a numeric position or with a bad size.
    """
    balls = []
    for i, obj in enumerate(objects):
        try:
            x = float(obj.get("x_m", obj.get("x")))
            y = float(obj.get("y_m", obj.get("y")))
            size = float(obj.get("diameter_m", obj.get("size_m", 0.5)))
        except (TypeError, ValueError, AttributeError):
            raise LowLevelSimError(
                f"{where}: objects[{i}] needs numeric x_m and y_m (and optional size_m), "
                f"got {obj!r}"
            ) from None
        if not (math.isfinite(x) and math.isfinite(y) and size > 0.0 and math.isfinite(size)):
            raise LowLevelSimError(f"{where}: objects[{i}] has a bad position or size: {obj!r}")
        colour = obj.get("colour", obj.get("color"))
        balls.append(SensorBall(x, y, size, None if colour is None else str(colour)))
    return balls


class SensorFeeds:
    """Renders radar lines, lidar packets and camera frames for the boat's true pose.

    Args:
        balls: Balls in the local frame (:func:`balls_from_objects`).
        rng: Seeded generator for every random draw of the sensors.
        radar: Render radar frames.
        lidar: Render lidar revolutions.
        camera_size: Render camera frames of this (width, height), or None.
        perception_path: The vessel file (or its perception file) whose settings mount
            the lidar and the camera and give the camera's lens (None: the defaults).

    Raises:
        LowLevelSimError: The perception settings cannot be read, or the camera is on and
            a ball has a colour it cannot paint.
    """

    def __init__(
        self,
        balls: Sequence[SensorBall],
        rng: np.random.Generator,
        radar: bool,
        lidar: bool,
        camera_size: tuple[int, int] | None = None,
        perception_path: Path | None = None,
    ) -> None:
        from missionkit.perception.config import (
            PerceptionConfig,
            PerceptionConfigError,
            load_perception,
            settings_folder,
        )
        from missionkit.sim.perception.sensors import (
            SensorSetupError,
            check_paintable,
            lidar_targets,
            synthetic_lidar,
        )
        from missionkit.sim.render_camera import Ball, CameraRenderer, SceneConfig
        from missionkit.sim.render_radar import SyntheticRadar

        self.balls = list(balls)
        self._radar_rng, self._lidar_rng, camera_rng = rng.spawn(3)
        try:
            settings = (
                load_perception(perception_path)[0]
                if perception_path is not None
                else PerceptionConfig()
            )
        except PerceptionConfigError as exc:
            raise LowLevelSimError(str(exc)) from None
        self.radar = SyntheticRadar() if radar else None
        self.lidar = synthetic_lidar(settings.lidar) if lidar else None
        self._targets = lidar_targets(self.balls)
        self.camera: CameraRenderer | None = None
        self._painted: list[Any] = []
        if camera_size is not None:
            try:
                check_paintable([(f"objects[{k}]", b.colour) for k, b in enumerate(self.balls)])
            except SensorSetupError as exc:
                raise LowLevelSimError(str(exc)) from None
            base = settings_folder(perception_path) if perception_path is not None else Path()
            self.camera = CameraRenderer(
                settings.camera.camera_model(base, camera_size),
                settings.camera.mounting(),
                camera_rng,
                SceneConfig(),
            )
            self._painted = [Ball(b.x_m, b.y_m, str(b.colour), b.size_m) for b in self.balls]
        self.radar_refused = 0

    def radar_line(self, truth: NavState) -> bytes:
        """One target-list line (CRLF-terminated) for the boat at ``truth``.

        A frame the line format cannot carry (more than 64 targets, a value out of
        range) is counted in :attr:`radar_refused` and gives no bytes.
        """
        from missionkit.links.radar_driver import RadarDriverError, encode_frame

        if self.radar is None:
            return b""
        frame = self.radar.render(self.balls, truth, self._radar_rng)
        try:
            return encode_frame(frame)
        except RadarDriverError:
            self.radar_refused += 1
            return b""

    def lidar_packets(self, truth: NavState) -> list[bytes]:
        """One revolution as VLP-16 data packets, starting at the pose ``truth``."""
        from missionkit.sim.render_lidar import LidarPose, render_vlp16_packets

        if self.lidar is None:
            return []
        pose = LidarPose(
            x_m=truth.x_m,
            y_m=truth.y_m,
            heading_rad=truth.heading_rad,
            roll_rad=truth.roll_rad,
            pitch_rad=truth.pitch_rad,
            u_mps=truth.u_mps,
            v_mps=truth.v_mps,
            yaw_rate_rps=truth.yaw_rate_rps,
        )
        timestamp_us = round(truth.t_s * 1e6) % 3_600_000_000  # past the hour
        return render_vlp16_packets(
            self.lidar, pose, self._targets, self._lidar_rng, timestamp_us=timestamp_us
        )

    def camera_frame(self, truth: NavState) -> NDArray[np.uint8] | None:
        """One camera frame (BGR) for the boat at ``truth``, None without a camera."""
        if self.camera is None:
            return None
        return self.camera.render(truth, self._painted).image_bgr
