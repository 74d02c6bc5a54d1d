"""`missionkit run`: a mission on the boat, against the real (or emulated) links.

:class:`OnboardRuntime` runs the control step on the INS's fixes and the wall clock,
with the ground station, the low-level controller over MQTT, the perception
activities and the failsafes; :class:`RunLog` keeps every input and output.

Names are imported on first use.
"""

from __future__ import annotations

from missionkit._lazy import lazy_getattr

_LAZY = {
    "OnboardConfig": "config",
    "OnboardRuntime": "runtime",
    "PerceptionService": "perception",
    "RunLog": "runtime",
    "load_onboard": "config",
    "mission_with_waypoints": "uploaded",
}

__all__ = sorted(_LAZY)

__getattr__ = lazy_getattr(__name__, _LAZY, globals())
