"""Run logs: MCAP writing (simulated and onboard runs), reading, and replay.

:class:`McapRecorder` writes a simulated run tick by tick, :class:`OnboardMcapSink` an
onboard one; :func:`read_run` reads either back; :func:`replay_run` re-runs the
mission logic on a recorded run through the same control step and names the first
tick whose decisions differ.

Names are imported on first use.
"""

from __future__ import annotations

from missionkit._lazy import lazy_getattr

_LAZY = {
    "ATTACHMENT_MISSION": "schemas",
    "ATTACHMENT_VESSEL": "schemas",
    "ATTACHMENT_WORLD": "schemas",
    "CHANNELS": "schemas",
    "Difference": "replay",
    "FORMAT_VERSION": "schemas",
    "JSON_SCHEMAS": "schemas",
    "LoggedMessage": "read",
    "MCAP_FILE": "replay",
    "McapLogError": "schemas",
    "McapReadError": "read",
    "McapRecorder": "recorder",
    "NAV_PROTO": "schemas",
    "ONBOARD_CHANNELS": "onboard",
    "ONBOARD_JSON_SCHEMAS": "onboard",
    "OnboardMcapSink": "onboard",
    "RecordedTick": "read",
    "ReplayError": "replay",
    "ReplayResult": "replay",
    "RunLogFile": "read",
    "SCENE_PERIOD_S": "scene",
    "TRUTH_PROTO": "schemas",
    "apply_overrides": "replay",
    "encode_nav": "encode",
    "encode_output": "encode",
    "encode_request": "encode",
    "encode_tracks": "encode",
    "parse_overrides": "replay",
    "read_run": "read",
    "replay_run": "replay",
    "time_ns": "encode",
}

__all__ = sorted(_LAZY)

__getattr__ = lazy_getattr(__name__, _LAZY, globals())
