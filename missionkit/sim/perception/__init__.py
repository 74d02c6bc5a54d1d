"""What the simulated boat perceives: the world's balls turned into tracks each tick.

Three models, chosen by a world's ``perception:`` section (:mod:`.config`):
perfect tracks, track-level noise through the real tracker (:mod:`.models`), and the
synthetic camera and lidar through the onboard OpenCV and Open3D pipelines
(:mod:`.sensors`). Frames are lost in bursts (:mod:`.dropout`). Names are imported on
first use: the sensors model pulls in OpenCV and Open3D.
"""

from __future__ import annotations

from missionkit._lazy import lazy_getattr

_LAZY = {
    "BurstDropout": "dropout",
    "DETECTION_SALT": "dropout",
    "DROPOUT_SALT": "dropout",
    "PerceptionSim": "config",
    "PerfectPerception": "models",
    "SensorPerception": "sensors",
    "SensorSetupError": "sensors",
    "SimPerception": "models",
    "SimPerceptionError": "models",
    "TrackLevelPerception": "models",
    "make_perception": "models",
    "world_tracks": "models",
}

__all__ = sorted(_LAZY)

__getattr__ = lazy_getattr(__name__, _LAZY, globals())
