"""Sensor frames of a simulated run as Foxglove messages: camera images and lidar clouds.

The simulated sensors' outputs (a BGR image, an N x 3 point array) go to ``/camera``
(``foxglove.CompressedImage``, JPEG) and ``/lidar`` (``foxglove.PointCloud``, float32
x, y, z in ``base_link``); :class:`~missionkit.logs.recorder.McapRecorder` rate-limits
them.
"""

from __future__ import annotations

from typing import Any

from missionkit.logs.schemas import McapLogError

__all__ = ["camera_message", "point_cloud_message"]


def camera_message(image: Any, stamp: Any, quality: int = 85, frame_id: str = "camera") -> Any:
    """A ``foxglove.CompressedImage`` (JPEG) of a BGR image.

    Raises:
        McapLogError: The image cannot be encoded.
    """
    import cv2
    from foxglove.messages import CompressedImage

    ok, buf = cv2.imencode(".jpg", image, [int(cv2.IMWRITE_JPEG_QUALITY), quality])
    if not ok:
        raise McapLogError(f"camera frame of shape {getattr(image, 'shape', '?')}: "
                           "JPEG encoding failed")
    return CompressedImage(timestamp=stamp, frame_id=frame_id, data=buf.tobytes(), format="jpeg")


def point_cloud_message(points: Any, stamp: Any, frame_id: str = "base_link") -> Any:
    """A ``foxglove.PointCloud`` of N x 3 points (x, y, z float32, 12-byte stride).

    Raises:
        McapLogError: ``points`` is not N x 3 (or N x more: the first three columns).
    """
    import numpy as np
    from foxglove.messages import (
        PackedElementField,
        PackedElementFieldNumericType,
        PointCloud,
        Pose,
        Quaternion,
        Vector3,
    )

    arr = np.asarray(points, dtype=np.float32)
    if arr.ndim != 2 or arr.shape[1] < 3:
        raise McapLogError(f"lidar frame: expected N x 3 points, got shape {arr.shape}")
    data = np.ascontiguousarray(arr[:, :3]).tobytes()
    f32 = PackedElementFieldNumericType.Float32
    fields = [PackedElementField(name=n, offset=4 * i, type=f32) for i, n in enumerate("xyz")]
    pose = Pose(position=Vector3(x=0.0, y=0.0, z=0.0),
                orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))
    return PointCloud(timestamp=stamp, frame_id=frame_id, pose=pose, point_stride=12,
                      fields=fields, data=data)
