"""`missionkit lowlevel-sim`: the boat's embedded controller emulated on the simulator.

It speaks to `missionkit run` the way the real boat does: MQTT ``/Ctrl`` and ``/Diff``
in, the INS's NMEA over TCP out, radar and lidar feeds. This package and ``links/``
are the only ones that open sockets.

Names are imported on first use.
"""

from __future__ import annotations

from missionkit._lazy import lazy_getattr

_LAZY = {
    "BroadcastServer": "tcp",
    "BroadcastStats": "tcp",
    "CommandArbiter": "core",
    "EmbeddedController": "core",
    "EmulatorStatus": "core",
    "LowLevelEmulator": "emulator",
    "LowLevelSimConfig": "config",
    "LowLevelSimError": "config",
    "SensorFeeds": "sensors",
    "balls_from_objects": "sensors",
    "load_lowlevel_config": "config",
    "make_config": "config",
}

__all__ = sorted(_LAZY)

__getattr__ = lazy_getattr(__name__, _LAZY, globals())
