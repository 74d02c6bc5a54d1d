"""The control step: one tick of a mission, the same in simulation, onboard, scenarios and replay.

:class:`ControlStep` owns the order of a tick (navigation in, tracks in, engine,
override, safety layer, autopilot, feedback, command out); :func:`build_autopilot`
builds a mission's autopilot from the mission, the vessel and live tuning
(:class:`Tuning`, :data:`PARAMS`); :class:`SafetyLayer` is the geofence and keep-clear
every request passes. Drivers supply their clock, sources and sinks.
"""

from __future__ import annotations

from .safety import SafetyLayer, nearest_inside
from .step import CONTROL_DT_S, ControlStep, StepResult
from .tuning import (
    PARAMS,
    ControlSetupError,
    LiveParam,
    Tuning,
    autopilot_config,
    build_autopilot,
)

__all__ = [
    "CONTROL_DT_S",
    "PARAMS",
    "ControlSetupError",
    "ControlStep",
    "LiveParam",
    "SafetyLayer",
    "StepResult",
    "Tuning",
    "autopilot_config",
    "build_autopilot",
    "nearest_inside",
]
