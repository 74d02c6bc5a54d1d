"""Optional sensor feeds of the emulator: radar target lists over TCP, lidar over UDP.

On the boat the MMW radar sits behind the same serial server as the INS (its own TCP
port) and the lidar sends UDP packets straight to the autonomy computer (paper
Fig. 4). :class:`SensorFeeds` renders both from the true pose and the world file's
balls with the simulator's renderers: radar frames as ``missionkit-ascii`` lines
(:func:`missionkit.links.radar_driver.encode_frame`) and lidar revolutions as Velodyne
VLP-16 data packets (:func:`missionkit.sim.render_lidar.render_vlp16_packets`), which
the links' drivers decode. Nothing here opens a socket; the emulator sends the bytes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from missionkit.guidance.state import NavState
from missionkit.lowlevel.config import LowLevelSimError

__all__ = ["SensorFeeds", "balls_from_objects"]


def balls_from_objects(objects: Sequence[Mapping[str, Any]], where: str = "world") -> list[Any]:
    """Balls of a world file's ``objects`` (``x_m``/``y_m`` or ``x``/``y``, optional
    ``size_m`` or ``diameter_m``, default 0.5 m), as the renderers' ``BallTarget``.

    Raises:
        LowLevelSimError: An object without a numeric position or with a bad size.
    """
    from missionkit.sim.render_lidar import BallTarget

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
        balls.append(BallTarget(x, y, size))
    return balls


class SensorFeeds:
    """Renders radar lines and lidar packets for the boat's true pose.

    Args:
        balls: Balls in the local frame (:func:`balls_from_objects`).
        rng: Seeded generator for every random draw of both sensors.
        radar: Render radar frames.
        lidar: Render lidar revolutions.
    """

    def __init__(
        self, balls: Sequence[Any], rng: np.random.Generator, radar: bool, lidar: bool
    ) -> None:
        from missionkit.sim.render_lidar import SyntheticLidar
        from missionkit.sim.render_radar import SyntheticRadar

        self.balls = list(balls)
        self._radar_rng, self._lidar_rng = rng.spawn(2)
        self.radar = SyntheticRadar() if radar else None
        self.lidar = SyntheticLidar() if lidar else None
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
            self.lidar, pose, self.balls, self._lidar_rng, timestamp_us=timestamp_us
        )
